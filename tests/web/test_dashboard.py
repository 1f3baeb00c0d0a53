"""The dashboard as a person uses it, in headless Chromium against the real daemon: submit
the example scene, watch the q/p curve grow and the packing drawn, resume the event
stream after a dropped connection, see a 422 with its pointers, cancel and delete a job,
filter the list, run a sweep, and log in with a token. The browser console must stay
free of errors (only the refusals a test provokes on purpose are allowed)."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from selenium.webdriver.common.by import By
from selenium.webdriver.support import expected_conditions as EC
from selenium.webdriver.support.ui import Select, WebDriverWait

from conftest import REPO, screenshot, shearcell, start_daemon

SCENES = REPO / "tests" / "client"
import sys  # noqa: E402

sys.path.insert(0, str(SCENES))
from scenes import long_scene, small_scene  # noqa: E402


def wait(driver, timeout=60):
    return WebDriverWait(driver, timeout, poll_frequency=0.1)


def points(driver, chart_id: str) -> int:
    value = driver.find_element(By.ID, chart_id).get_attribute("data-points")
    return int(value or 0)


def text_of(driver, css: str) -> str:
    """The text of an element the page may re-render at any moment (no stale handle)."""
    return driver.execute_script(
        "const e = document.querySelector(arguments[0]); return e ? e.textContent : '';", css)


def texts(driver, css: str) -> list:
    return driver.execute_script(
        "return [...document.querySelectorAll(arguments[0])].map(e => e.textContent);", css)


def attrs(driver, css: str, name: str) -> list:
    return driver.execute_script(
        "return [...document.querySelectorAll(arguments[0])].map(e => e.getAttribute(arguments[1]));", css, name)


def click(driver, css: str) -> None:
    """Clicks an element the page re-renders on every event (no stale handle)."""
    driver.execute_script("document.querySelector(arguments[0]).click();", css)


def enabled(driver, css: str) -> bool:
    return driver.execute_script("const e = document.querySelector(arguments[0]); return !!e && !e.disabled;", css)


def state_of(driver) -> str:
    return text_of(driver, ".job-header .state")


def paste(driver, scene) -> None:
    area = driver.find_element(By.ID, "scene-text")
    # Typing 1000 characters key by key is slow; set the value as a paste would.
    driver.execute_script("arguments[0].value = arguments[1];", area, json.dumps(scene, indent=1))


def open_page(driver, daemon, hash_: str) -> None:
    driver.get(daemon.url + "/#" + hash_)
    wait(driver, 15).until(lambda d: "Loading" not in d.find_element(By.ID, "page").text)


def canvas_coverage(driver) -> dict:
    """Share of the packing canvas that is not background, and of the two disc colours."""
    return driver.execute_script("""
        const c = document.getElementById('packing');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let ink = 0, rotating = 0, blocked = 0, dark = 0;
        for (let i = 0; i < d.length; i += 4) {
          const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
          if (!(r > 240 && g > 240 && b > 230)) ink++;
          if (Math.abs(r - 107) < 6 && Math.abs(g - 174) < 6 && Math.abs(b - 214) < 6) rotating++;
          if (Math.abs(r - 214) < 6 && Math.abs(g - 39) < 6 && Math.abs(b - 40) < 6) blocked++;
          if (r < 60 && g < 60 && b < 60) dark++;
        }
        const n = d.length / 4;
        return {ink: ink / n, rotating: rotating / n, blocked: blocked / n, dark: dark / n};
    """)


# Share of the disc pixels not in the most common colour (0 when every disc has one colour).
OTHER_COLOURS = """
    const c = document.getElementById('packing');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const count = new Map();
    let discs = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b] = [d[i], d[i + 1], d[i + 2]];
      if ((r > 240 && g > 240 && b > 230) || (r < 40 && g < 40 && b < 40)) continue;
      const key = (r >> 4) + ',' + (g >> 4) + ',' + (b >> 4);
      count.set(key, (count.get(key) || 0) + 1);
      discs++;
    }
    return 1 - Math.max(...count.values()) / discs;
"""


def submit_from_page(driver, daemon, scene) -> str:
    open_page(driver, daemon, "/submit")
    paste(driver, scene)
    driver.find_element(By.ID, "submit-job").click()
    wait(driver, 15).until(lambda d: d.current_url.split("#")[-1].startswith("/job/"))
    return driver.current_url.split("/job/")[-1]


def test_example_job_live_curves_packing_and_stream_resume(browser, daemon, console) -> None:
    open_page(browser, daemon, "/submit")
    Select(browser.find_element(By.ID, "example-picker")).select_by_value("quick_shear")
    wait(browser, 10).until(lambda d: '"quick-shear"' in d.find_element(By.ID, "scene-text").get_attribute("value"))
    example = json.loads((REPO / "api" / "examples" / "quick_shear.json").read_text())
    assert json.loads(browser.find_element(By.ID, "scene-text").get_attribute("value")) == example
    # Edited before submitting, as a user would: sheared to 0.25 instead of 0.5, so the
    # suite stays within its time budget (half the steps of the example).
    example["protocol"][1]["strain"] = 0.25
    paste(browser, example)
    browser.find_element(By.ID, "submit-job").click()
    wait(browser, 15).until(lambda d: "/job/" in d.current_url)
    job_id = browser.current_url.split("/job/")[-1]

    # The q/p chart gains points while the job is still running.
    wait(browser, 90).until(lambda d: points(d, "chart-qp") >= 3)
    first = points(browser, "chart-qp")
    assert state_of(browser) == "running", "the run ended before the curve could be seen growing"
    wait(browser, 60).until(lambda d: points(d, "chart-qp") > first + 2 or state_of(d) != "running")
    assert points(browser, "chart-qp") > first
    screenshot(browser, "job-running")

    # Drop the stream mid-run: it reconnects after the last seq it saw.
    browser.execute_script("window.shearcellStream.drop()")
    wait(browser, 20).until(lambda d: "reconnected" in d.find_element(By.ID, "stream-status").text
                            or "ended" in d.find_element(By.ID, "stream-status").text)

    # The packing is drawn (discs to scale: most of the canvas is ink, in the disc colours).
    wait(browser, 30).until(lambda d: d.find_element(By.ID, "packing").get_attribute("data-frame") is not None)
    cover = canvas_coverage(browser)
    assert cover["ink"] > 0.3, cover
    assert cover["rotating"] + cover["blocked"] > 0.2, cover

    wait(browser, 150).until(lambda d: state_of(d) in ("succeeded", "failed"))
    assert state_of(browser) == "succeeded"
    wait(browser, 20).until(lambda d: "ended" in d.find_element(By.ID, "stream-status").text)
    # Every shear record exactly once, despite the dropped connection.
    job = shearcell.Client(daemon.url).job(job_id)
    shear_records = [r for r in job.observables(follow=False) if r["stage"] == "shear"]
    wait(browser, 10).until(lambda d: points(d, "chart-qp") == len(shear_records))
    assert browser.execute_script("return window.shearcellStream.reconnects") >= 1

    # The finished job: analysis summary and the latest frame, as the API has them.
    wait(browser, 20).until(lambda d: text_of(d, "#critical-summary"))
    summary = job.status()["summary"]
    text = text_of(browser, "#critical-summary")
    assert ("Critical state from strain" in text) == bool(summary["critical_state"]["reached"])
    last = job.frame(-1)
    wait(browser, 20).until(lambda d: d.find_element(By.ID, "packing").get_attribute("data-frame") == str(last["index"]))
    assert f"step {last['step']}" in browser.find_element(By.ID, "frame-info").text
    screenshot(browser, "job-finished")
    assert console.errors() == []


def test_packing_with_contact_forces_and_a_chosen_frame(browser, daemon, console) -> None:
    scene = small_scene(0.05)
    # A low threshold leaves discs rotating (at 0.5 every disc in contact is blocked).
    scene["contact"]["rotation_threshold"]["mu_c"] = 0.02
    job_id = submit_from_page(browser, daemon, scene)
    wait(browser, 90).until(lambda d: state_of(d) == "succeeded")
    last = shearcell.Client(daemon.url).job(job_id).frame(-1)
    assert len(last["contacts"]["pair"]) > 0
    wait(browser, 20).until(lambda d: d.find_element(By.ID, "packing").get_attribute("data-frame") == str(last["index"]))
    assert f"{len(last['contacts']['pair'])} contacts" in browser.find_element(By.ID, "frame-info").text
    with_forces = canvas_coverage(browser)
    assert with_forces["dark"] > 0.002, with_forces  # the force chains
    screenshot(browser, "packing-forces")
    browser.find_element(By.ID, "show-contacts").click()
    without = canvas_coverage(browser)
    assert without["dark"] < with_forces["dark"] / 2, (without, with_forces)
    browser.find_element(By.ID, "show-contacts").click()
    # Frame 0 on request, as the API has it.
    box = browser.find_element(By.ID, "frame-index")
    box.clear()
    box.send_keys("0\n")
    wait(browser, 10).until(lambda d: d.find_element(By.ID, "packing").get_attribute("data-frame") == "0")
    assert not browser.find_element(By.ID, "frame-follow").is_selected()
    first = shearcell.Client(daemon.url).job(job_id).frame(0)
    assert f"step {first['step']}" in browser.find_element(By.ID, "frame-info").text
    # |omega| colours: frame 0 is at rest (one colour), the last frame is not.
    Select(browser.find_element(By.ID, "color-by")).select_by_value("omega")
    at_rest = browser.execute_script(OTHER_COLOURS)
    follow = browser.find_element(By.ID, "frame-follow")
    follow.click()
    wait(browser, 10).until(lambda d: d.find_element(By.ID, "packing").get_attribute("data-frame") == str(last["index"]))
    moving = browser.execute_script(OTHER_COLOURS)
    assert moving > at_rest + 0.1, (at_rest, moving)
    screenshot(browser, "packing-omega")
    # The trajectory download: fetched with the header, saved whole as <id>.h5.
    click(browser, "#job-download")
    saved = browser.download_dir / f"{job_id}.h5"
    wait(browser, 30).until(lambda d: saved.exists() and not list(browser.download_dir.glob("*.crdownload")))
    reference = shearcell.Client(daemon.url).job(job_id).download(browser.download_dir / "reference.h5")
    assert saved.read_bytes() == reference.read_bytes()
    assert console.errors() == []


def test_a_refused_scene_shows_each_pointer_and_message(browser, daemon, console, tmp_path) -> None:
    bad = small_scene()
    bad["particles"]["count"] = -3
    bad["contact"]["normal"]["stiffnes"] = 1.0
    open_page(browser, daemon, "/submit")
    # Uploaded as a file, the way a user picks one from disk.
    upload = tmp_path / "bad_scene.json"
    upload.write_text(json.dumps(bad))
    browser.find_element(By.ID, "scene-file").send_keys(str(upload))
    wait(browser, 10).until(lambda d: d.find_element(By.ID, "scene-text").get_attribute("value"))
    assert json.loads(browser.find_element(By.ID, "scene-text").get_attribute("value")) == bad
    browser.find_element(By.ID, "submit-job").click()
    box = wait(browser, 15).until(EC.visibility_of_element_located((By.CSS_SELECTOR, "#submit-result .problem")))
    assert "422" in box.text
    rows = {r.find_element(By.CSS_SELECTOR, ".pointer").text: r.text
            for r in box.find_elements(By.CSS_SELECTOR, ".problem-error")}
    assert "/particles/count" in rows, rows
    assert "/contact/normal/stiffnes" in rows, rows
    assert "stiffness" in rows["/contact/normal/stiffnes"]  # the daemon's suggestion
    assert browser.current_url.endswith("#/submit")
    screenshot(browser, "submit-422")
    assert console.errors(expected=["/v1/jobs - Failed to load resource: the server responded with a status of 422"]) == []


def test_cancel_then_delete_a_running_job(browser, daemon, console) -> None:
    job_id = submit_from_page(browser, daemon, long_scene(5.0))
    wait(browser, 60).until(lambda d: state_of(d) == "running")
    click(browser, "#job-cancel")
    wait(browser, 60).until(lambda d: state_of(d) == "cancelled")
    wait(browser, 10).until(lambda d: enabled(d, "#job-delete"))
    assert shearcell.Client(daemon.url).job(job_id).status()["state"] == "cancelled"
    screenshot(browser, "job-cancelled")
    click(browser, "#job-delete")
    wait(browser, 5).until(EC.alert_is_present())
    browser.switch_to.alert.accept()
    wait(browser, 10).until(lambda d: d.current_url.endswith("#/jobs"))
    with pytest.raises(shearcell.NotFound):
        shearcell.Client(daemon.url).job(job_id).status()
    assert console.errors() == []


def test_job_list_filters_by_state_and_tag(browser, daemon, console) -> None:
    client = shearcell.Client(daemon.url)
    tagged = client.submit(small_scene(0.02), tags={"suite": "web", "role": "listed"})
    untagged = client.submit(small_scene(0.02))
    for job in (tagged, untagged):
        job.wait(progress=False, timeout=90)
    open_page(browser, daemon, "/jobs")
    wait(browser, 10).until(lambda d: text_of(d, f'tr[data-job="{tagged.id}"]'))
    row = text_of(browser, f'tr[data-job="{tagged.id}"]')
    assert "role:listed" in row and "client-test" in row and "succeeded" in row, row
    Select(browser.find_element(By.ID, "filter-state")).select_by_value("cancelled")
    wait(browser, 10).until(lambda d: "state=cancelled" in d.current_url)
    wait(browser, 10).until(lambda d: "refreshed" in d.find_element(By.ID, "jobs-status").text
                            or "no job" in d.find_element(By.ID, "jobs-status").text)
    states = set(texts(browser, "#jobs-body .state"))
    assert states <= {"cancelled"}, states
    open_page(browser, daemon, "/jobs?tag=role:listed")
    wait(browser, 10).until(lambda d: attrs(d, "#jobs-body tr", "data-job"))
    assert attrs(browser, "#jobs-body tr", "data-job") == [tagged.id]
    # Paging with the daemon's page tokens: two pages of two, then back.
    everything = [j.id for j in client.jobs()]
    assert len(everything) >= 4
    open_page(browser, daemon, "/jobs?limit=2")
    wait(browser, 10).until(lambda d: len(attrs(d, "#jobs-body tr", "data-job")) == 2)
    page1 = attrs(browser, "#jobs-body tr", "data-job")
    click(browser, "#page-next")
    wait(browser, 10).until(lambda d: attrs(d, "#jobs-body tr", "data-job") not in ([], page1))
    page2 = attrs(browser, "#jobs-body tr", "data-job")
    assert page1 + page2 == everything[:4]
    assert enabled(browser, "#page-prev")
    click(browser, "#page-prev")
    wait(browser, 10).until(lambda d: attrs(d, "#jobs-body tr", "data-job") == page1)
    assert not enabled(browser, "#page-prev")
    open_page(browser, daemon, "/jobs")
    wait(browser, 10).until(lambda d: len(attrs(d, "#jobs-body tr", "data-job")) >= 3)
    screenshot(browser, "jobs")
    assert console.errors() == []


def test_sweep_page_plots_the_table_with_its_fit_and_links(browser, daemon, console) -> None:
    open_page(browser, daemon, "/submit")
    paste(browser, small_scene(0.4))  # long enough for a critical state, about 2 s a run
    browser.find_element(By.ID, "sweep-parameter").send_keys("/contact/rotation_threshold/mu_c")
    browser.find_element(By.ID, "sweep-values").send_keys("0.1, 0.3, 0.6")
    browser.find_element(By.ID, "sweep-seeds").send_keys("1, 2")
    Select(browser.find_element(By.ID, "sweep-fit")).select_by_value("saturating_exponential")
    browser.find_element(By.ID, "submit-sweep").click()
    wait(browser, 15).until(lambda d: "/sweep/" in d.current_url)
    sweep_id = browser.current_url.split("/sweep/")[-1]
    wait(browser, 120).until(lambda d: text_of(d, "h1 .state") == "succeeded")
    sweep = shearcell.Client(daemon.url).get_sweep(sweep_id).document
    links = attrs(browser, "#sweep-table a", "href")
    assert sorted(a.split("/job/")[-1] for a in links) == sorted(j["job_id"] for j in sweep["jobs"])
    assert len(links) == 6
    # One point per value whose runs reached a critical state, as the sweep table has it.
    plotted = [r for r in sweep["table"] if "mu_star" in r["quantities"]]
    assert plotted, sweep["table"]
    wait(browser, 10).until(lambda d: points(d, "sweep-chart") >= len(plotted))
    rows = texts(browser, "#sweep-table tbody tr")
    assert len(rows) == 3
    first = sweep["table"][0]["quantities"].get("mu_star")
    if first:
        assert f"{first['mean']:.4g}"[:4] in rows[0], (rows[0], first)
    fit_text = text_of(browser, "#sweep-fit")
    if sweep["fit"] and sweep["fit"].get("parameters"):
        a = sweep["fit"]["parameters"]["A"]["value"]
        assert "A = " in fit_text and f"{a:.4g}"[:4] in fit_text, (fit_text, sweep["fit"])
    else:
        assert "not converged" in fit_text or "fit" in fit_text, fit_text
    screenshot(browser, "sweep")
    # Any quantity of the table against the swept value.
    Select(browser.find_element(By.ID, "sweep-quantity")).select_by_value("solid_fraction")
    wait(browser, 10).until(lambda d: "solid_fraction against" in text_of(d, "#sweep-chart"))
    assert "solid_fraction mean" in text_of(browser, "#sweep-table thead")
    click(browser, "#sweep-table a")
    wait(browser, 10).until(lambda d: "/job/" in d.current_url)
    wait(browser, 20).until(lambda d: "ended" in d.find_element(By.ID, "stream-status").text)
    wait(browser, 20).until(lambda d: d.find_elements(By.CSS_SELECTOR, "#distributions .chart"))
    assert console.errors() == []


def test_token_is_asked_once_and_sent_as_a_bearer_header(browser, tmp_path_factory, console) -> None:
    root = tmp_path_factory.mktemp("token-daemon")
    secret = "web-test-token-7f3a"
    (root / "token").write_text(secret + "\n")
    daemon = start_daemon(root, ["--token-file", str(root / "token")])
    try:
        browser.get(daemon.url + "/#/jobs")
        dialog = wait(browser, 10).until(EC.visibility_of_element_located((By.ID, "token-dialog")))
        screenshot(browser, "token")
        dialog.find_element(By.ID, "token-input").send_keys(secret)
        dialog.find_element(By.ID, "token-save").click()
        wait(browser, 10).until(lambda d: "auth bearer" in d.find_element(By.ID, "service-info").text)
        wait(browser, 10).until(lambda d: "no job matches" in d.find_element(By.ID, "jobs-status").text)
        assert browser.execute_script("return sessionStorage.getItem('shearcell-token')") == secret
        urls = browser.execute_script("return performance.getEntries().map(e => e.name)")
        assert urls and not [u for u in urls if secret in u]
        # A reload keeps the tab's token: no second prompt.
        browser.refresh()
        wait(browser, 10).until(lambda d: "auth bearer" in d.find_element(By.ID, "service-info").text)
        assert not browser.find_element(By.ID, "token-dialog").is_displayed()
        assert console.errors() == []
    finally:
        browser.execute_script("sessionStorage.clear()")
        daemon.stop()

"""The dashboard in a real headless Chromium (Debian's chromium + chromium-driver through
python3-selenium) against the REAL shearcelld, which serves the page from its build tree.

The daemon process machinery is the client suite's (tests/client/conftest.py), loaded
from there rather than copied. Screenshots go to $SHEARCELL_WEB_ARTEFACTS (ctest sets
<build>/web-test-artefacts), else a temporary folder.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import tempfile
import urllib.request
from pathlib import Path
from typing import Iterator, List

import pytest

REPO = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("client_daemon", REPO / "tests" / "client" / "conftest.py")
client_daemon = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(client_daemon)  # type: ignore[union-attr]
Daemon = client_daemon.Daemon
shearcell = client_daemon.shearcell

CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"


def artefact_dir() -> Path:
    path = Path(os.environ.get("SHEARCELL_WEB_ARTEFACTS") or Path(tempfile.gettempdir()) / "shearcell-web-artefacts")
    path.mkdir(parents=True, exist_ok=True)
    return path


def start_daemon(root: Path, extra_args=()) -> Daemon:
    daemon = Daemon(root / "data", root, extra_args, workers=2)
    daemon.start()
    with urllib.request.urlopen(daemon.url + "/", timeout=5) as resp:
        if resp.status != 200:
            pytest.fail("the daemon does not serve the dashboard", pytrace=False)
    return daemon


@pytest.fixture(scope="session")
def daemon(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Daemon]:
    root = tmp_path_factory.mktemp("web-daemon")
    try:
        d = start_daemon(root)
    except Exception as exc:  # urllib's HTTPError: GET / answered 404 dashboard-not-built
        pytest.fail(f"GET / of the daemon failed ({exc}): build the dashboard (npm, then "
                    f"cmake --build build)", pytrace=False)
    yield d
    d.stop()


@pytest.fixture(scope="session")
def browser(tmp_path_factory: pytest.TempPathFactory):
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.fail("python3-selenium is missing: ./scripts/install-deps.sh installs it", pytrace=False)
    for tool in (CHROMIUM, CHROMEDRIVER):
        if not shutil.which(tool):
            pytest.fail(f"{tool} is missing: ./scripts/install-deps.sh installs chromium and "
                        f"chromium-driver", pytrace=False)
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    profile = tmp_path_factory.mktemp("chromium-profile")
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--disable-dev-shm-usage", "--window-size=1400,1800", f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    downloads = tmp_path_factory.mktemp("downloads")
    options.add_experimental_option("prefs", {"download.default_directory": str(downloads),
                                              "download.prompt_for_download": False})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(30)
    driver.download_dir = downloads
    yield driver
    driver.quit()


class Console:
    """The browser console since the last check: every SEVERE entry is a failure unless
    the test names it as expected (a refused request the test provoked)."""

    def __init__(self, driver) -> None:
        self.driver = driver

    def errors(self, expected: List[str] = ()) -> List[str]:
        found = []
        for entry in self.driver.get_log("browser"):
            if entry.get("level") != "SEVERE":
                continue
            message = entry.get("message", "")
            if any(e in message for e in expected):
                continue
            found.append(message)
        return found


@pytest.fixture
def console(browser) -> Console:
    browser.get_log("browser")  # drop what earlier tests left
    return Console(browser)


def screenshot(driver, name: str) -> Path:
    """The whole page (the window is stretched to its height for the shot)."""
    path = artefact_dir() / f"{name}.png"
    size = driver.get_window_size()
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(size["width"], max(size["height"], min(int(height) + 120, 6000)))
    driver.execute_script("window.scrollTo(0, 0)")
    try:
        driver.save_screenshot(str(path))
    finally:
        driver.set_window_size(size["width"], size["height"])
    return path

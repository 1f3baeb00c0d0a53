"""``python3 -m shearcell``: every subcommand against the real daemon."""

from __future__ import annotations

import json

import pytest

import shearcell
from conftest import run_cli
from scenes import long_scene, small_scene

SUBCOMMANDS = ["submit", "status", "watch", "download", "analysis", "cancel", "log", "sweep", "plot"]


@pytest.mark.parametrize("command", [None, *SUBCOMMANDS])
def test_help_everywhere(command) -> None:
    result = run_cli(([command] if command else []) + ["--help"])
    assert result.returncode == 0, result.stderr
    assert "--url" in result.stdout and "--token" in result.stdout


def test_submit_wait_status_download_analysis(daemon, tmp_path) -> None:
    scene_path = tmp_path / "scene.json"
    scene_path.write_text(json.dumps(small_scene(0.02)))
    result = run_cli(["submit", str(scene_path), "--wait", "--tag", "cli=yes", "--url", daemon.url])
    assert result.returncode == 0, result.stderr
    job_id = result.stdout.split()[0]
    assert result.stdout.strip().endswith("succeeded")
    assert "[" not in result.stderr, "no progress bar when stderr is not a terminal"

    status = run_cli(["status", job_id], env={"SHEARCELL_URL": daemon.url})
    assert status.returncode == 0, status.stderr
    assert "succeeded" in status.stdout
    as_json = json.loads(run_cli(["status", job_id, "--json", "--url", daemon.url]).stdout)
    assert as_json["id"] == job_id and as_json["tags"]["cli"] == "yes"
    listing = run_cli(["status", "--tag", "cli=yes", "--url", daemon.url])
    assert listing.returncode == 0 and job_id in listing.stdout

    out = tmp_path / "traj.h5"
    download = run_cli(["download", job_id, "-o", str(out), "--url", daemon.url])
    assert download.returncode == 0, download.stderr
    assert out.read_bytes()[:4] == b"\x89HDF"

    analysis = run_cli(["analysis", job_id, "--json", "--url", daemon.url])
    assert analysis.returncode == 0, analysis.stderr
    assert isinstance(json.loads(analysis.stdout), dict)
    assert run_cli(["analysis", job_id, "--url", daemon.url]).returncode == 0
    assert run_cli(["log", job_id, "--url", daemon.url]).returncode == 0


def test_watch_prints_progress_and_observables_until_the_end(daemon, client) -> None:
    job = client.submit(small_scene(0.02))
    result = run_cli(["watch", job.id, "--url", daemon.url])
    assert result.returncode == 0, result.stderr
    assert "strain=" in result.stdout and "q_over_p=" in result.stdout
    assert result.stdout.strip().endswith("succeeded")
    as_json = run_cli(["watch", job.id, "--json", "--url", daemon.url])
    events = [json.loads(line) for line in as_json.stdout.splitlines()]
    assert events[-1]["type"] == "end"


def test_cancel_and_exit_codes(daemon, client, finished_job) -> None:
    job = client.submit(long_scene())
    result = run_cli(["cancel", job.id, "--url", daemon.url])
    assert result.returncode == 0, result.stderr
    job.wait(progress=False, timeout=60)
    assert job.state == "cancelled"
    again = run_cli(["cancel", finished_job.id, "--url", daemon.url])
    assert again.returncode == 5 and "409" in again.stderr
    missing = run_cli(["status", "nosuchjob0000", "--url", daemon.url])
    assert missing.returncode == 4 and "404" in missing.stderr
    assert missing.stderr.count("\n") == 1


def test_invalid_scene_lists_pointers(daemon, tmp_path) -> None:
    scene = small_scene()
    scene["particles"]["radius"]["min"] = -1
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(scene))
    result = run_cli(["submit", str(path), "--url", daemon.url])
    assert result.returncode == 6
    assert "422" in result.stderr.splitlines()[0]
    assert "/particles/radius/min" in result.stderr
    missing = run_cli(["submit", str(tmp_path / "absent.json"), "--url", daemon.url])
    assert missing.returncode == 2 and "absent.json" in missing.stderr


def test_sweep_wait_prints_the_table(daemon, tmp_path) -> None:
    path = tmp_path / "base.json"
    path.write_text(json.dumps(small_scene(0.02)))
    result = run_cli(["sweep", str(path), "--parameter", "/contact/rotation_threshold/mu_c",
                      "--values", "0.2", "0.8", "--seeds", "3", "--wait", "--url", daemon.url], timeout=150)
    assert result.returncode == 0, result.stderr
    assert "mu_star" in result.stdout
    sweep_id = result.stdout.split()[0]
    assert shearcell.Client(daemon.url).get_sweep(sweep_id).finished()


@pytest.mark.parametrize("args, expected", [
    (["frobnicate"], "invalid choice: 'frobnicate'"),
    (["status", "--bogus"], "unrecognized arguments: --bogus"),
    (["submit", "scene.json", "--tag", "novalue"], "a tag is KEY=VALUE"),
    (["status", "--timeout", "-1"], "a timeout is a positive number of seconds"),
    (["status", "--url", "http://127.0.0.1:abc"], "not an http(s) URL"),
    (["status", "--url", "ftp://127.0.0.1"], "not an http(s) URL"),
    (["sweep", "scene.json", "--parameter", "/seed", "--values", "NaN"], "'NaN' is not a finite number"),
])
def test_usage_errors_are_one_line_with_exit_2(args, expected) -> None:
    result = run_cli(args)
    assert result.returncode == 2, result.stderr
    assert result.stderr.startswith("shearcell: error: ") and expected in result.stderr, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr


def test_local_file_errors_are_one_line_with_exit_2(daemon, finished_job, tmp_path) -> None:
    cases = {"bad.json": '{"name": ', "nan.json": '{"seed": NaN}', "list.json": "[1, 2]"}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
    not_a_dir = tmp_path / "plain-file"
    not_a_dir.write_text("")
    runs = [
        (["submit", str(tmp_path / "absent.json")], "absent.json"),
        (["submit", str(tmp_path / "bad.json")], "is not valid JSON"),
        (["submit", str(tmp_path / "nan.json"), "--tag", "a=b"], "NaN is not a JSON number"),
        (["sweep", str(tmp_path / "list.json"), "--parameter", "/seed", "--values", "1"], "must hold a JSON object"),
        (["download", finished_job.id, "-o", str(not_a_dir / "run.h5")], "plain-file"),
        (["status", "--token-file", str(tmp_path / "no-token")], "cannot read token file"),
    ]
    for args, expected in runs:
        result = run_cli([*args, "--url", daemon.url])
        assert result.returncode == 2, (args, result.stderr)
        assert expected in result.stderr and result.stderr.count("\n") == 1, (args, result.stderr)


def test_plot_of_an_unknown_id_says_what_was_looked_for(daemon) -> None:
    result = run_cli(["plot", "nosuchthing", "--url", daemon.url])
    assert result.returncode == 4
    assert "neither a job, a sweep nor a trajectory file" in result.stderr
    assert result.stderr.count("\n") == 1

"""Every problem type of the contract maps to its exception, with its details."""

from __future__ import annotations

import json
import socket
import time

import pytest

import shearcell
from scenes import small_scene
from conftest import run_cli


def test_invalid_scene_is_422_with_every_pointer(client: shearcell.Client) -> None:
    scene = small_scene()
    scene["particles"]["radius"]["min"] = -1.0
    scene["particlez"] = {}
    with pytest.raises(shearcell.InvalidScene) as info:
        client.submit(scene)
    err = info.value
    assert err.status == 422
    assert err.type and err.title
    pointers = [p for p, _ in err.errors]
    assert "/particles/radius/min" in pointers
    assert "/particlez" in pointers
    assert all(detail for _, detail in err.errors)
    assert "/particles/radius/min" in str(err)


def test_malformed_json_is_bad_request(client: shearcell.Client) -> None:
    with pytest.raises(shearcell.BadRequest) as info:
        client.transport.request("POST", "/v1/jobs", body=b'{"name": ')
    assert info.value.status == 400


def test_unknown_id_is_not_found(client: shearcell.Client) -> None:
    job = client.job("doesnotexist0000")
    with pytest.raises(shearcell.NotFound) as info:
        job.status()
    assert info.value.status == 404 and info.value.title
    with pytest.raises(shearcell.NotFound):
        job.cancel()
    with pytest.raises(shearcell.NotFound):
        list(job.stream())


def test_cancel_a_finished_job_is_conflict(finished_job: shearcell.Job) -> None:
    with pytest.raises(shearcell.Conflict) as info:
        finished_job.cancel()
    assert info.value.status == 409


def test_trajectory_of_a_running_job_is_conflict(client: shearcell.Client, tmp_path) -> None:
    from scenes import long_scene

    job = client.submit(long_scene())
    try:
        with pytest.raises(shearcell.Conflict):
            job.download(tmp_path / "x.h5")
        assert not list(tmp_path.iterdir()), "a failed download must leave no file"
    finally:
        job.cancel()
        job.wait(progress=False, timeout=60)


def test_bad_token_is_unauthorized(make_daemon, tmp_path) -> None:
    token_file = tmp_path / "token"
    token_file.write_text("s3cret-token\n")
    daemon = make_daemon(["--token-file", str(token_file)])
    with pytest.raises(shearcell.Unauthorized) as info:
        daemon.client(token="wrong").submit(small_scene(0.01))
    assert info.value.status == 401
    with pytest.raises(shearcell.Unauthorized):
        list(daemon.client().jobs())
    good = daemon.client(token="s3cret-token")
    assert list(good.jobs()) == []
    assert good.health()
    # The command line: --token-file, --token, and the environment variable.
    assert run_cli(["status", "--url", daemon.url, "--token-file", str(token_file)]).returncode == 0
    bad = run_cli(["status", "--url", daemon.url, "--token", "nope"])
    assert bad.returncode == 7
    assert "401" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
    assert run_cli(["status", "--url", daemon.url], env={"SHEARCELL_TOKEN": "s3cret-token"}).returncode == 0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_connection_refused_names_the_url() -> None:
    url = f"http://127.0.0.1:{_free_port()}"
    with pytest.raises(shearcell.ConnectionFailed) as info:
        shearcell.Client(url, timeout=5).submit(small_scene())
    assert url in str(info.value) and "refused" in str(info.value)
    result = run_cli(["status", "--url", url])
    assert result.returncode == 3
    assert url in result.stderr and "refused" in result.stderr
    assert result.stderr.count("\n") == 1, "one clear line"


def test_limits_queue_full_and_stream_cap(make_daemon, tmp_path) -> None:
    from scenes import long_scene

    daemon = make_daemon(["--max-queue", "1", "--max-particles", "100", "--max-streams", "1"], workers=1)
    client = daemon.client()
    big = small_scene()
    big["particles"]["count"] = 200
    with pytest.raises(shearcell.ShearcellError) as info:
        client.submit(big)
    assert info.value.status in (413, 422)
    assert info.value.limit and info.value.limit.get("name") == "max_particles"
    assert info.value.limit.get("value") == 100

    running = client.submit(long_scene())
    jobs = [running]
    try:
        stream = running.stream()
        next(stream)  # holds the only stream slot
        while running.status()["state"] == "queued":
            time.sleep(0.05)
        with pytest.raises(shearcell.ServiceUnavailable) as capped:
            client.transport.request("GET", f"/v1/jobs/{running.id}/events",
                                     headers={"Accept": "application/x-ndjson"}, stream=True)
        assert capped.value.status == 503 and capped.value.retry_after is not None
        stream.close()
        jobs.append(client.submit(long_scene()))  # fills the queue of one
        with pytest.raises(shearcell.ServiceUnavailable) as full:
            client.submit(long_scene())
        assert full.value.retry_after is not None and full.value.retry_after > 0
        assert full.value.limit and full.value.limit.get("name") == "max_queue"
        path = tmp_path / "scene.json"
        path.write_text(json.dumps(long_scene()))
        result = run_cli(["submit", str(path), "--url", daemon.url])
        assert result.returncode == 8 and "503" in result.stderr
    finally:
        for job in jobs:
            job.cancel()
        for job in jobs:
            job.wait(progress=False, timeout=60)

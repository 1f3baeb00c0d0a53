"""shearcelld --executor slurm against the real single-node Slurm of start_cluster.sh:
a job streams its events while it runs as a Slurm job; Slurm's states map onto ours
(a time limit fails the job with kind time_limit, scancel from outside cancels it with a
reason); a SIGKILLed daemon re-attaches to the pending and running jobs and collects one
that ended while it was down, submitting nothing twice; a sweep is one job array."""

from __future__ import annotations

import json
import subprocess
import time
import urllib.request
from pathlib import Path

import h5py
import pytest

import shearcell
from conftest import Daemon, client_conftest, squeue
from scenes import long_scene, small_scene


def record(daemon, job_id: str) -> dict:
    """slurm.json of the job: the attempt and the Slurm job id, written before the 201."""
    return json.loads((Path(daemon.data_dir) / "jobs" / job_id / "slurm.json").read_text())


def wait_for(predicate, timeout: float, what: str, interval: float = 0.1):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    pytest.fail(f"timed out after {timeout} s waiting for {what}")


def state_events(job: shearcell.Job) -> list:
    return [e.data for e in job.stream() if e.type == "state"]


def metrics(daemon) -> str:
    with urllib.request.urlopen(daemon.url + "/metrics", timeout=10) as resp:
        return resp.read().decode()


@pytest.fixture(scope="module")
def time_limited(make_daemon_module):
    """A job that runs past a 1-minute time limit. Slurm enforces limits on a 30 s
    timer, so it ends 60-90 s after it started: it is submitted first and checked by the
    last test of this file, while the others run."""
    d = make_daemon_module(["--slurm-time-limit", "1"])
    job = d.client().submit(long_scene(strain=200.0), tags={"role": "time-limit"})
    return d, job


@pytest.fixture(scope="module")
def make_daemon_module(tmp_path_factory):
    started = []

    def make(extra_args=(), workers=1):
        root = tmp_path_factory.mktemp("slurm-daemon")
        d = client_daemon(root, extra_args, workers)
        started.append(d)
        return d.start()

    yield make
    for d in started:
        d.stop()


def client_daemon(root, extra_args, workers):
    return Daemon(root / "data", root, extra_args, workers)


def test_time_limit_job_is_submitted_first(time_limited) -> None:
    d, job = time_limited
    wait_for(lambda: job.status()["state"] == "running", 60, "the time-limited job to run")


def test_bad_partition_is_refused_at_start(tmp_path) -> None:
    binary = str(client_conftest.daemon_binary())
    proc = subprocess.run([binary, "--port", "0", "--executor", "slurm",
                           "--shared-dir", str(tmp_path / "shared"), "--slurm-partition", "nosuch"],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 1
    assert "--slurm-partition nosuch does not exist; partitions: debug" in proc.stderr
    proc = subprocess.run([binary, "--port", "0", "--executor", "slurm"],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and "needs --shared-dir" in proc.stderr


def test_job_runs_as_a_slurm_job_and_streams_while_it_runs(daemon) -> None:
    c = daemon.client()
    info = c.service_info()
    assert info["executor"] == "slurm"
    assert info["slurm"]["partition"] == "debug" and info["slurm"]["shared_dir"] == str(daemon.data_dir)
    # Long enough that the node writes its partial analysis (every 5 s) during the shear
    # even on a quiet machine, where a short job could end before the first snapshot.
    job = c.submit(long_scene(strain=0.6))
    rec = record(daemon, job.id)
    assert rec["attempt"] == 1 and rec["slurm_id"].isdigit(), rec
    slurm_states_during_observables = set()
    types = []
    partial_analysis = None
    for event in job.stream():
        types.append(event.type)
        if event.type == "observables":
            slurm_states_during_observables.add(squeue()[rec["slurm_id"]].state)
            if event.data.get("stage") == "shear" and partial_analysis is None:
                try:  # the node's analysis-partial.json, served while the job runs there
                    got = job.analysis()
                    if got.get("partial"):  # else the first snapshot is not written yet
                        partial_analysis = got
                except shearcell.Conflict:
                    pass
    # Records arrived while Slurm ran the job, not after the end.
    assert "RUNNING" in slurm_states_during_observables, slurm_states_during_observables
    assert types[-1] == "end" and "progress" in types and "log" in types
    assert partial_analysis is not None, "no analysis while the job ran on the node"
    assert partial_analysis["partial"] is True and partial_analysis["state"] == "running"
    doc = job.status()
    assert doc["state"] == "succeeded", doc
    assert [s["state"] for s in state_events(job)] == ["queued", "running", "succeeded"]
    finished = wait_for(lambda: squeue()[rec["slurm_id"]].state != "COMPLETING" and squeue()[rec["slurm_id"]],
                        10, "Slurm to finish the job")
    assert finished.state == "COMPLETED" and finished.name == f"sc-{job.id}-1"
    out = Path(daemon.data_dir) / "jobs" / job.id / f"slurm-{rec['slurm_id']}.out"
    assert "shearcell-run-job" in out.read_text(), "the run happened inside the Slurm job"
    # The files and the analysis are the local executor's.
    path = job.download(Path(daemon.data_dir) / "downloaded.h5")
    with h5py.File(path, "r") as f:
        assert "observables" in f or "particles" in f
    assert job.analysis()["job_id"] == job.id
    text = metrics(daemon)
    assert "shearcell_slurm_submissions_total" in text
    submitted = [l for l in text.splitlines() if l.startswith("shearcell_slurm_submissions_total ")]
    assert int(float(submitted[0].split()[1])) >= 1


def test_scancel_from_outside_shows_as_cancelled_with_the_reason(daemon) -> None:
    job = daemon.client().submit(long_scene(strain=3.0))
    wait_for(lambda: job.status()["state"] == "running", 60, "the job to run")
    wait_for(lambda: job.status().get("progress"), 30, "progress from the node")
    slurm_id = record(daemon, job.id)["slurm_id"]
    subprocess.run(["scancel", slurm_id], check=True, timeout=30)
    doc = job.wait(progress=False, timeout=60)
    assert doc["state"] == "cancelled", doc
    last = state_events(job)[-1]
    assert last["state"] == "cancelled"
    assert f"Slurm job {slurm_id} was cancelled outside shearcelld" in last["reason"]
    # SIGTERM let the run write its checkpoint: it can be resumed.
    assert (Path(daemon.data_dir) / "jobs" / job.id / "checkpoint.h5").exists()
    exit_record = json.loads((Path(daemon.data_dir) / "jobs" / job.id / "exit-1.json").read_text())
    assert exit_record["kind"] == "cancelled" and exit_record["step"] > 0


def test_cancel_through_the_api_calls_scancel(daemon) -> None:
    job = daemon.client().submit(long_scene(strain=3.0))
    wait_for(lambda: job.status()["state"] == "running", 60, "the job to run")
    job.cancel()
    assert job.wait(progress=False, timeout=60)["state"] == "cancelled"
    slurm_id = record(daemon, job.id)["slurm_id"]
    assert squeue()[slurm_id].state == "CANCELLED"
    assert "reason" not in state_events(job)[-1], "our own cancel is not 'from outside'"


def test_sigkilled_daemon_reattaches_to_pending_and_running_jobs(make_daemon) -> None:
    # 3 CPUs per job on the 4-CPU test node: one job runs, the next waits (Resources).
    d = make_daemon(["--threads-per-job", "3"])
    c = d.client()
    first = c.submit(long_scene(strain=0.1), tags={"role": "ends-while-down"})
    second = c.submit(small_scene(0.05), tags={"role": "pending-at-kill"})
    ids = {first.id: record(d, first.id)["slurm_id"], second.id: record(d, second.id)["slurm_id"]}
    wait_for(lambda: squeue()[ids[first.id]].state == "RUNNING", 60, "the first job to run")
    assert squeue()[ids[second.id]].state == "PENDING"
    wait_for(lambda: first.status().get("progress"), 30, "the first job's progress")
    port = d.port
    d.kill()
    # While the daemon is down the first job ends and the second starts.
    wait_for(lambda: squeue()[ids[first.id]].state == "COMPLETED", 90, "the first job to end")
    wait_for(lambda: squeue()[ids[second.id]].state in ("RUNNING", "COMPLETED"), 30, "the second job to start")
    d.start(port=port)
    done = [j.wait(progress=False, timeout=120) for j in (first, second)]
    assert [x["state"] for x in done] == ["succeeded", "succeeded"], done
    for job in (first, second):
        rec = record(d, job.id)
        assert rec["attempt"] == 1 and rec["slurm_id"] == ids[job.id], "submitted twice"
        named = [s for s in squeue().values() if s.name == f"sc-{job.id}-1"]
        assert len(named) == 1, named
        # Nothing lost, nothing twice: every record of the trajectory is in the event log once.
        steps = [e.data["step"] for e in job.stream() if e.type == "observables"]
        assert steps == sorted(set(steps))
        path = job.download(Path(d.data_dir) / f"{job.id}.h5")
        with h5py.File(path, "r") as f:
            assert steps == [int(s) for s in f["observables/coordination/step"][()]]
        seqs = [e.seq for e in job.stream()]
        assert seqs == list(range(1, len(seqs) + 1))
    text = metrics(d)
    assert 'shearcell_slurm_submissions_total 0' in text, "the restarted daemon submitted again"


def test_sweep_is_one_job_array(daemon) -> None:
    c = daemon.client()
    sweep = c.sweep(small_scene(0.03), "/contact/rotation_threshold/mu_c", [0.2, 0.6], seeds=[1, 2])
    ids = [e["job_id"] for e in sweep.document["jobs"]]
    assert len(ids) == 4
    slurm_ids = [record(daemon, i)["slurm_id"] for i in ids]
    bases = {s.split("_")[0] for s in slurm_ids}
    assert len(bases) == 1, f"one array, got {slurm_ids}"
    assert sorted(s.split("_")[1] for s in slurm_ids) == ["0", "1", "2", "3"]
    names = {squeue()[s].name for s in slurm_ids}
    assert names == {f"sc-a{ids[0]}"}
    doc = sweep.wait(progress=False, timeout=150)
    assert doc["state"] == "succeeded", doc
    assert [r["runs_succeeded"] for r in sweep.table] == [2, 2]
    assert {squeue()[s].state for s in slurm_ids} == {"COMPLETED"}


def test_time_limit_fails_the_job_with_the_reason_and_it_resumes(time_limited) -> None:
    d, job = time_limited
    doc = job.wait(progress=False, timeout=150)
    assert doc["state"] == "failed", doc
    err = doc["error"]
    slurm_id = record(d, job.id)["slurm_id"]
    assert err["kind"] == "time_limit", err
    assert f"Slurm job {slurm_id} reached its time limit (--slurm-time-limit 1)" in err["message"]
    assert "wrote a checkpoint" in err["message"] and "/resume" in err["hint"]
    assert squeue()[slurm_id].state == "TIMEOUT"
    assert 'shearcell_slurm_failures_total{kind="time_limit"} 1' in metrics(d)
    # It continues as a new Slurm job (attempt 2) from the checkpoint.
    job.resume()
    wait_for(lambda: job.status()["state"] == "running", 60, "the resumed job to run")
    rec = record(d, job.id)
    assert rec["attempt"] == 2 and rec["slurm_id"] != slurm_id
    wait_for(lambda: "resumed from checkpoint at step" in job.log(), 30, "the node to say it resumed")
    job.cancel()
    assert job.wait(progress=False, timeout=60)["state"] == "cancelled"

"""The library against the real daemon: submit, wait, list, records, stream, cancel, files."""

from __future__ import annotations

import uuid

import pytest

import shearcell
from shearcell import TERMINAL_STATES
from shearcell.trajectory import FREE, Trajectory
from scenes import long_scene, small_scene


def test_submit_returns_a_job_that_waits_to_success(finished_job: shearcell.Job) -> None:
    doc = finished_job.status()
    assert doc["id"] == finished_job.id
    assert doc["state"] == "succeeded"
    assert finished_job.tags.get("suite") == "client"
    assert finished_job.progress["strain"] == pytest.approx(0.05, rel=0.2)


def test_submit_from_a_file_sends_the_scene(client: shearcell.Client, tmp_path) -> None:
    import json

    path = tmp_path / "scene.json"
    path.write_text(json.dumps(small_scene(0.01), indent=2))
    job = client.submit(path)
    assert job.document.get("state") in {"queued", "running", "succeeded"}
    doc = job.wait(progress=False, timeout=120)
    assert doc["state"] == "succeeded"
    assert doc["scene"]["protocol"][1]["strain"] == 0.01, "the job runs the file's scene"


def test_idempotency_key_returns_the_original_job(client: shearcell.Client) -> None:
    key = str(uuid.uuid4())
    scene = small_scene(0.01)
    first = client.submit(scene, idempotency_key=key)
    again = client.submit(scene, idempotency_key=key)
    assert again.id == first.id
    first.wait(progress=False, timeout=120)


def test_jobs_listing_filters_by_tag_and_follows_pages(client: shearcell.Client, finished_job: shearcell.Job) -> None:
    tagged = [j.id for j in client.jobs(tag="role=finished")]
    assert tagged == [finished_job.id]
    everything = [j.id for j in client.jobs(page_size=1)]
    assert finished_job.id in everything
    assert len(everything) == len(set(everything)), "a page repeated a job"
    succeeded = list(client.jobs(state="succeeded"))
    assert finished_job.id in [j.id for j in succeeded]
    assert all(j.state == "succeeded" for j in succeeded)


def test_observables_returns_every_record_in_order(finished_job: shearcell.Job) -> None:
    records = finished_job.observables()
    assert len(records) >= 5
    shear = [r for r in records if r.get("stage") == "shear"]
    assert shear, "no record of the shear stage"
    strains = [r["strain"] for r in shear]
    assert strains == sorted(strains)
    assert strains[-1] == pytest.approx(0.05, rel=0.2)
    for name in ("p", "q_over_p", "mu_star", "stress"):
        assert name in shear[-1], name
    assert len(shear[-1]["stress"]) == 2


def test_stream_of_a_finished_job_is_its_whole_history(finished_job: shearcell.Job) -> None:
    events = list(finished_job.stream())
    seqs = [e.seq for e in events]
    assert seqs == sorted(set(seqs)), "seq must increase strictly"
    assert events[-1].type == "end"
    states = [e.data.get("state") for e in events if e.type == "state"]
    assert "running" in states and states[-1] == "succeeded"
    observed = [e.data for e in events if e.type == "observables"]
    assert [r["step"] for r in observed] == [r["step"] for r in finished_job.observables()]


def test_stream_after_a_seq_starts_there(finished_job: shearcell.Job) -> None:
    events = list(finished_job.stream())
    middle = events[len(events) // 2].seq
    rest = list(finished_job.stream(after=middle))
    assert [e.seq for e in rest] == [e.seq for e in events if e.seq > middle]


def test_live_stream_follows_a_running_job_to_its_end(client: shearcell.Client) -> None:
    job = client.submit(small_scene(0.03))
    types = []
    with job.stream() as events:
        for event in events:
            types.append(event.type)
    assert types[-1] == "end"
    assert "progress" in types and "observables" in types
    assert job.status()["state"] == "succeeded"


def test_cancel_a_running_job(client: shearcell.Client) -> None:
    job = client.submit(long_scene())
    for event in job.stream():
        if event.type == "progress" or event.type == "observables":
            break
    with pytest.raises(shearcell.Conflict):
        job.delete()  # only finished jobs can be forgotten
    answer = job.cancel()
    assert answer.get("state") in {"cancelling", "cancelled"}
    doc = job.wait(progress=False, timeout=60)
    assert doc["state"] == "cancelled"
    assert job.cancel().get("state") == "cancelled", "cancel is idempotent"
    with pytest.raises(shearcell.JobFailed) as info:
        job.wait(progress=False, check=True)
    assert info.value.state == "cancelled"


def test_download_streams_the_trajectory_and_the_reader_opens_it(finished_job: shearcell.Job, tmp_path) -> None:
    path = finished_job.download(tmp_path / "run.h5")
    assert path == tmp_path / "run.h5"
    assert path.read_bytes()[:8] == b"\x89HDF\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".part")], "temporary file left behind"
    with Trajectory(path) as traj:
        assert traj.n_frames >= 2
        assert traj.n_discs >= 64
        assert (traj.kind == FREE).sum() == 64
        frame = traj.frame(-1)
        assert frame.position.shape == (traj.n_discs, 2)
        assert frame.velocity.shape == (traj.n_discs, 2)
        assert frame.angle.shape == frame.angular_velocity.shape == (traj.n_discs,)
        assert frame.box is not None and len(frame.box) == 2
        assert traj.boundary == ["periodic", "periodic"]
        assert traj.scene is not None and traj.scene["particles"]["count"] == 64
        q_over_p = traj.observable("q_over_p")
        assert len(q_over_p.value) == len(q_over_p.step) >= 5
        assert traj.observable("stress").value.shape[1:] == (2, 2)
        assert traj.has_contacts
        contacts = frame.contacts
        assert contacts is not None and len(contacts) > 0
        assert contacts.pair.shape == (len(contacts), 2)
        assert contacts.pair.max() < traj.n_discs
        assert (contacts.normal_force >= 0).all()


def test_download_into_a_directory_names_the_file_by_id(finished_job: shearcell.Job, tmp_path) -> None:
    path = finished_job.download(tmp_path)
    assert path == tmp_path / f"{finished_job.id}.h5"


def test_analysis_and_log(finished_job: shearcell.Job) -> None:
    analysis = finished_job.analysis()
    assert isinstance(analysis, dict) and analysis
    text = finished_job.log()
    assert "running" in text, "the log of a finished job says that it ran"


def test_sweep_runs_one_job_per_value_and_seed(client: shearcell.Client) -> None:
    sweep = client.sweep(small_scene(0.03), "/contact/rotation_threshold/mu_c", [0.1, 0.5], seeds=[1])
    assert len(sweep.document["jobs"]) == 2
    doc = sweep.wait(progress=False, timeout=150)
    assert all(e["state"] in TERMINAL_STATES for e in doc["jobs"])
    assert sweep.finished()
    assert {float(e["value"]) for e in doc["jobs"]} == {0.1, 0.5}
    assert len(sweep.table) == 2
    assert {float(r["value"]) for r in sweep.table} == {0.1, 0.5}
    members = sweep.members
    assert sorted(float(m.value) for m in members) == [0.1, 0.5]
    assert all(m.job.status()["state"] in TERMINAL_STATES for m in members)
    again = client.get_sweep(sweep.id)
    assert again.state == sweep.state


def test_sweep_idempotency_key_returns_the_original_sweep(client: shearcell.Client) -> None:
    key = str(uuid.uuid4())
    args = (small_scene(0.01), "/contact/rotation_threshold/mu_c", [0.2])
    first = client.sweep(*args, fit=None, idempotency_key=key)
    again = client.sweep(*args, fit=None, idempotency_key=key)
    assert again.id == first.id
    assert [m.job.id for m in again.members] == [m.job.id for m in first.members]
    with pytest.raises(shearcell.InvalidScene) as reused:
        client.sweep(small_scene(0.01), "/contact/rotation_threshold/mu_c", [0.3], fit=None,
                     idempotency_key=key)
    assert reused.value.status == 422 and (reused.value.type or "").endswith("/idempotency-key-reused")
    first.wait(progress=False, timeout=120)


def test_delete_forgets_a_finished_job(client: shearcell.Client) -> None:
    job = client.submit(small_scene(0.01))
    job.wait(progress=False, timeout=120)
    job.delete()
    with pytest.raises(shearcell.NotFound):
        job.status()


def test_service_endpoints(client: shearcell.Client) -> None:
    assert client.health()
    info = client.service_info()
    assert isinstance(info, dict) and info


def test_observables_of_a_running_job_long_poll_to_its_end(client: shearcell.Client) -> None:
    job = client.submit(small_scene(0.03))
    records = job.observables(wait=5)  # starts while the job is queued or running
    assert job.status()["state"] == "succeeded"
    from_stream = [e.data["step"] for e in job.stream() if e.type == "observables"]
    assert [r["step"] for r in records] == from_stream
    partial = job.observables(after=0, follow=False)
    assert len(partial) == len(records)

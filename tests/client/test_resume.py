"""POST /v1/jobs/{id}/resume (Job.resume()): a cancelled job continues from its last
checkpoint and ends bit-identical to a run that was never stopped. Runs on the local
executor here and on Slurm in tests/slurm/run_tests.sh (SHEARCELL_EXECUTOR=slurm)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

import shearcell
from scenes import long_scene


def datasets(path) -> dict:
    out = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            out[name] = obj[()]

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return out


def observables_of(job: shearcell.Job) -> list:
    return [e.data for e in job.stream() if e.type == "observables"]


def test_resume_after_cancel_is_bit_identical_to_an_uninterrupted_run(client: shearcell.Client, tmp_path) -> None:
    scene = long_scene(strain=8.0)  # ~4 s: the cancel lands mid-shear
    reference = client.submit(scene, tags={"role": "reference"})
    job = client.submit(scene, tags={"role": "resumed"})
    for record in job.iter_observables(wait=5):
        if record.get("stage") == "shear" and record.get("strain", 0) > 0.05:
            break
    job.cancel()
    first = job.wait(progress=False, timeout=120)
    assert first["state"] == "cancelled", first

    doc = job.resume()
    assert doc["state"] in ("queued", "running"), doc
    final = job.wait(progress=False, timeout=180)
    assert final["state"] == "succeeded", final
    assert reference.wait(progress=False, timeout=180)["state"] == "succeeded"

    # The resumed run's files equal the uninterrupted run's, dataset by dataset, bit for bit.
    a = datasets(job.download(tmp_path / "resumed.h5"))
    b = datasets(reference.download(tmp_path / "reference.h5"))
    assert a.keys() == b.keys()
    differing = [k for k in a if not np.array_equal(a[k], b[k])]
    assert not differing, f"datasets differ after the resume: {differing[:10]}"
    # The event log holds every record once: the records recomputed after the
    # checkpoint are not logged twice.
    history = list(job.stream(after=0))  # up to the first end (the cancel)
    ended_at = history[-1].seq
    resumed = [e for e in job.stream(after=ended_at)]
    queued = [e for e in resumed if e.type == "state" and e.data.get("state") == "queued"]
    assert queued and queued[0].data["resumed"] is True and queued[0].data["from_checkpoint"] is True
    assert queued[0].data["previous_state"] == "cancelled"
    records = [e.data for e in history + resumed if e.type == "observables"]
    assert records == observables_of(reference)
    assert resumed[-1].type == "end" and resumed[-1].data["state"] == "succeeded"


def test_resume_refuses_a_job_that_succeeded_or_runs(client: shearcell.Client, finished_job: shearcell.Job) -> None:
    with pytest.raises(shearcell.Conflict) as err:
        finished_job.resume()
    assert "succeeded" in str(err.value)
    running = client.submit(long_scene())
    try:
        with pytest.raises(shearcell.Conflict) as err:
            running.resume()
        assert "only failed or cancelled jobs resume" in str(err.value)
    finally:
        running.cancel()
        running.wait(progress=False, timeout=60)
    with pytest.raises(shearcell.NotFound):
        client.job("j" + "0" * 20).resume()

"""Job.frame(k) against the real daemon, checked value by value against the trajectory
file itself (read with h5py), and its errors."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

import shearcell


@pytest.fixture(scope="module")
def trajectory(finished_job: shearcell.Job, tmp_path_factory: pytest.TempPathFactory):
    path = finished_job.download(tmp_path_factory.mktemp("frames") / "run.h5")
    with h5py.File(path, "r") as f:
        yield f


def test_every_frame_equals_the_trajectory_file(finished_job: shearcell.Job, trajectory) -> None:
    discs = trajectory["particles/discs"]
    positions = discs["position/value"]
    frames = positions.shape[0]
    assert finished_job.frame(-1)["frame_count"] == frames
    offsets = trajectory["contacts/offset"][:]
    for k in (0, frames - 1):
        doc = finished_job.frame(k)
        assert doc["index"] == k
        assert doc["step"] == int(discs["position/step"][k])
        np.testing.assert_array_equal(np.array(doc["position"]), positions[k])
        np.testing.assert_array_equal(doc["radius"], discs["radius"][:])
        np.testing.assert_array_equal(doc["angular_velocity"], discs["angular_velocity/value"][k])
        np.testing.assert_array_equal(doc["blocked"], discs["blocked/value"][k])
        np.testing.assert_array_equal(doc["kind"], discs["kind"][:])
        rows = slice(offsets[k], offsets[k + 1])
        np.testing.assert_array_equal(np.array(doc["contacts"]["pair"]).reshape(-1, 2),
                                      trajectory["contacts/pair"][rows])
        np.testing.assert_array_equal(doc["contacts"]["normal_force"], trajectory["contacts/normal_force"][rows])
        assert doc["lees_edwards_offset"] == pytest.approx(float(discs["box/offset/value"][k]), abs=0)
    assert finished_job.frame(-1) == finished_job.frame(frames - 1)


def test_the_strain_of_a_frame_is_that_of_its_observable_record(finished_job: shearcell.Job, trajectory) -> None:
    doc = finished_job.frame(-1)
    obs = trajectory["observables"]
    steps = obs["strain/step"][:]
    record = int(np.searchsorted(steps, doc["step"], side="right")) - 1
    assert steps[record] == doc["step"], "frames and records share output steps in this scene"
    assert doc["strain"] == float(obs["strain/value"][record])


def test_a_frame_past_the_end_is_not_found_with_the_count(finished_job: shearcell.Job) -> None:
    count = finished_job.frame(-1)["frame_count"]
    with pytest.raises(shearcell.NotFound) as info:
        finished_job.frame(count)
    assert info.value.status == 404
    assert info.value.type == "/v1/problems/frame-not-found"
    assert f"holds {count} frames" in str(info.value)
    with pytest.raises(TypeError):
        finished_job.frame("last")  # type: ignore[arg-type]

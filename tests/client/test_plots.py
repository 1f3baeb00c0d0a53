"""Figures from a short real run are valid PNG files matplotlib can read back."""

from __future__ import annotations

from pathlib import Path

import matplotlib.image
import pytest

from shearcell import plots
from shearcell.trajectory import Trajectory
from conftest import run_cli

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def assert_png(path: Path, min_pixels: int = 200) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, f"{path} is not a PNG"
    assert len(data) > 2000, f"{path} is suspiciously small"
    image = matplotlib.image.imread(str(path))
    assert image.shape[0] >= min_pixels and image.shape[1] >= min_pixels
    assert image.std() > 0, f"{path} is a blank image"


@pytest.fixture(scope="module")
def trajectory_file(finished_job, tmp_path_factory) -> Path:
    return finished_job.download(tmp_path_factory.mktemp("plots") / "run.h5")


def test_stress_ratio_from_records(finished_job, tmp_path) -> None:
    assert_png(plots.plot_stress_ratio(finished_job.observables(), tmp_path / "qp.png"))


def test_snapshots_with_force_chains(trajectory_file, tmp_path) -> None:
    with Trajectory(trajectory_file) as traj:
        assert traj.frame(-1).contacts is not None
        assert_png(plots.plot_snapshot(traj, tmp_path / "spin.png", color_by="spin"))
        assert_png(plots.plot_snapshot(traj, tmp_path / "blocked.png", color_by="blocked"))
        assert_png(plots.plot_stress_ratio(traj, tmp_path / "qp-file.png"))
        profile = plots.velocity_profile_from_trajectory(traj)
        assert_png(plots.plot_velocity_profile(profile, tmp_path / "profile.png"))


def test_analysis_figures(finished_job, tmp_path) -> None:
    analysis = finished_job.analysis()
    written = []
    for fn, name in ((plots.plot_force_distributions, "forces.png"), (plots.plot_velocity_profile, "vprof.png")):
        try:
            written.append(fn(analysis, tmp_path / name))
        except ValueError as exc:  # the analysis of a 0.05-strain run may lack one
            pytest.skip(f"the analysis of the short run has no data for {name}: {exc}")
    for path in written:
        assert_png(path)


def test_sweep_figure_with_its_fit(tmp_path) -> None:
    table = [{"value": x, "mu_star": {"mean": 0.3 - 0.1 * 2.718 ** (-3 * x), "error": 0.01}} for x in (0.0, 0.2, 0.5, 1.0)]
    fit = {"A": 0.3, "B": 0.1, "C": 3.0}
    assert_png(plots.plot_sweep(table, tmp_path / "sweep.png", fit=fit, parameter="/contact/rotation_threshold/mu_c"))


def test_plot_command_for_a_job_and_a_file(daemon, finished_job, trajectory_file, tmp_path) -> None:
    result = run_cli(["plot", finished_job.id, "--out", str(tmp_path / "job"), "--url", daemon.url])
    assert result.returncode == 0, result.stderr
    pngs = [Path(line) for line in result.stdout.split() if line.endswith(".png")]
    assert len(pngs) >= 3
    for path in pngs:
        assert_png(path)
    result = run_cli(["plot", str(trajectory_file), "--out", str(tmp_path / "file")])
    assert result.returncode == 0, result.stderr
    pngs = [Path(line) for line in result.stdout.split()]
    assert any("snapshot" in p.name for p in pngs)
    for path in pngs:
        assert_png(path)

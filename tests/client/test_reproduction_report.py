"""The numbers docs/reproduction.md quotes from scripts/studies/reproduction_report.py: the
fit of mu*(mu_c) recovers a known curve and its error bars match the scatter of refits of
noisy copies; the seed mean's error bar follows its rule; --check reads mu* from
sigma_xy (sum f_x l_y), not sigma_yx, the shear rate from the stored strain, and where
the loading ramp ends."""

from __future__ import annotations

import json
import math
import os
import random
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "studies"))
import reproduction_report as report  # noqa: E402

MU_C = [0, 0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 1, 2]


def paper(x: float) -> float:
    return 0.292 - 0.043 * math.exp(-12 * x)


def test_fit_recovers_the_papers_curve_from_exact_points():
    fit = report.saturating_fit(MU_C, [paper(x) for x in MU_C], [0.001] * len(MU_C))
    assert fit["converged"]
    assert fit["A"] == pytest.approx(0.292, abs=1e-9)
    assert fit["B"] == pytest.approx(0.043, abs=1e-9)
    assert fit["C"] == pytest.approx(12.0, abs=1e-9)
    assert fit["chi2_reduced"] == pytest.approx(0.0, abs=1e-12)


def test_fit_errors_match_the_scatter_of_refits():
    rng = random.Random(7)
    sigma = 0.004
    fits = [report.saturating_fit(MU_C, [paper(x) + rng.gauss(0, sigma) for x in MU_C],
                                  [sigma] * len(MU_C)) for _ in range(200)]
    for name in ("A", "B"):
        values = [f[name] for f in fits]
        mean = sum(values) / len(values)
        scatter = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))
        reported = sorted(f[name + "_err"] for f in fits)[len(fits) // 2]
        assert 0.7 < scatter / reported < 1.4, (name, scatter, reported)


def test_fit_with_too_few_points_is_refused():
    assert report.saturating_fit([0, 0.1, 1], [0.25, 0.28, 0.29], [0.01] * 3) is None


def test_seed_mean_error_is_the_larger_of_spread_and_combined_error():
    mean, err, n = report.mean_over_seeds([0.30, 0.32, 0.34], [0.001, 0.001, 0.001])
    assert (mean, n) == (pytest.approx(0.32), 3)
    assert err == pytest.approx(3 * 0.02 / math.sqrt(3))  # the spread dominates
    mean, err, n = report.mean_over_seeds([0.30, 0.30], [0.03, 0.04])
    assert err == pytest.approx(math.sqrt(0.03 ** 2 + 0.04 ** 2) / 2)


def test_check_reads_sigma_xy_and_the_stored_shear_rate(tmp_path):
    h5py = pytest.importorskip("h5py")
    np = pytest.importorskip("numpy")
    job = tmp_path / "jobs" / "j1"
    job.mkdir(parents=True)
    records = 50
    time = np.linspace(0.0, 100.0, records)
    strain = 0.002 * time  # shear rate 0.002
    sigma = np.zeros((records, 2, 2))
    sigma[:, 0, 0] = sigma[:, 1, 1] = 1.0
    sigma[:, 0, 1] = -0.30  # sum f_x l_y: the wall traction's component
    sigma[:, 1, 0] = -0.20  # a blocked disc's torque makes sigma asymmetric
    with h5py.File(job / "trajectory.h5", "w") as f:
        o = f.create_group("observables")
        for name, value in [("strain", strain), ("stage_index", np.ones(records)),
                            ("stress", sigma), ("stress_kinetic", np.zeros((records, 2, 2))),
                            ("mean_abs_omega", np.full(records, 0.001)),
                            ("q_over_p", np.where(np.arange(records) < 5, 0.05, 0.30))]:
            o.create_dataset(f"{name}/value", data=value)
            o.create_dataset(f"{name}/time", data=time)
    # Walls: the profile judged is the translation between frames, not the velocity profile.
    (job / "status.json").write_text(json.dumps({"summary": {
        "velocity_profile": {"slope": None, "homogeneous": False},
        "translation_profile": {"slope": 0.84, "residual": 0.15, "homogeneous": False}}}))
    row = {"job_id": "j1", "state": "succeeded", "reached": "True", "geometry": "walls",
           "seed": "1", "mu_c": "0.5", "window": "0.05-0.2", "mu_star_bulk": "0.3",
           "mu_star": "0.31"}
    (checked,) = report.check_trajectories([row], [str(tmp_path)])
    assert checked["mu_star_bulk_file"] == pytest.approx(0.30)
    assert checked["mu_star_from_sigma_yx"] == pytest.approx(0.20)
    assert checked["shear_rate_file"] == pytest.approx(0.002)
    assert checked["omega_over_shear_rate"] == pytest.approx(0.5)
    assert checked["records"] == int(((strain >= 0.05) & (strain <= 0.2)).sum())
    assert checked["ramp_end_strain"] == pytest.approx(strain[5])  # the loading ramp's end
    assert (checked["profile_slope"], checked["profile_homogeneous"]) == (0.84, False)


def _reproduce_paper():
    import reproduce_paper  # beside reproduction_report; imports the client, not the service

    return reproduce_paper


def test_resume_key_tells_stop_rules_apart_but_not_strain_caps():
    rp = _reproduce_paper()
    base = {"geometry": "lees_edwards", "reading": "default", "seed": "1", "mu_c": "0.1",
            "discs": "1024", "dt_fraction": "0.05"}
    fixed_old = dict(base)  # a row of an older part: no stop-rule columns
    fixed = dict(base, strain_cap="2.0", until_critical_state="False", mu_star_error_target="")
    detector = dict(base, strain_cap="2.0", until_critical_state="True", mu_star_error_target="")
    precise = dict(base, strain_cap="2.0", until_critical_state="True",
                   mu_star_error_target="0.05")
    tighter = dict(precise, mu_star_error_target="0.03")
    assert rp.row_key(fixed_old) == rp.row_key(fixed) == rp.row_key(dict(fixed, strain_cap="1.0"))
    keys = [rp.row_key(r) for r in (fixed, detector, precise, tighter)]
    assert len(set(keys)) == 4
    assert rp.row_key(precise)[-1] == rp.stop_rule(True, 0.05)
    assert rp.stop_rule(False, 0.05) == (False, None), "a target without the detector is no rule"


def test_rough_walls_are_a_geometry_of_their_own_prepared_with_polydisperse_wall_discs():
    rp = _reproduce_paper()
    prep = rp.preparation("walls_polydisperse", 1024, 1, 0.05)
    assert prep["boundary"] == {"type": "walls", "confining_pressure": 1.0,
                                "wall_discs": "polydisperse"}
    assert "pressure_tolerance" not in prep["protocol"][0]["until"], "walls hold sigma_conf"
    shear = rp.shear_scene("jprep", "walls_polydisperse", 2.0, "default", 0.05, None)
    assert shear["boundary"] == {"type": "walls", "confining_pressure": 1.0}, \
        "the packing brings its wall discs"
    assert shear["name"] == "paper-walls_polydisperse-default"
    summary = {"translation_profile": {"slope": 0.97, "rms": 0.01, "homogeneous": True}}
    assert report.profile(summary, "walls_polydisperse") == report.profile(summary, "walls")


def test_a_table_of_another_stop_rule_is_refused_before_any_job(tmp_path, monkeypatch, capsys):
    rp = _reproduce_paper()
    row = {"geometry": "lees_edwards", "reading": "default", "seed": "1", "mu_c": "0.1",
           "discs": "1024", "dt_fraction": "0.05", "state": "succeeded", "reached": "True",
           "until_critical_state": "False"}
    report.write_rows(str(tmp_path / "reproduction.csv"), [row])
    monkeypatch.setattr(sys, "argv", ["reproduce_paper.py", "--url", "http://127.0.0.1:9",
                                      "--out", str(tmp_path), "--until-critical-state",
                                      "--mu-star-error", "0.05"])
    with pytest.raises(SystemExit) as stop:
        rp.main()
    assert "another stop rule" in str(stop.value) and "own --out" in str(stop.value)


def test_a_full_queue_makes_the_study_wait_and_retry_not_fail(monkeypatch):
    rp = _reproduce_paper()
    from shearcell.errors import ServiceUnavailable

    waits = []
    monkeypatch.setattr(rp.time, "sleep", waits.append)
    answers = [ServiceUnavailable("the sweep needs 12 queue slots, 5 are free", retry_after=3),
               ServiceUnavailable("still full"), "sweep s1"]

    def submit():
        answer = answers.pop(0)
        if isinstance(answer, Exception):
            raise answer
        return answer

    assert rp.when_queue_has_room(submit, "the sweep of seed 1") == "sweep s1"
    assert waits == [3, 15], "Retry-After when the daemon gives one, else 15 s"

"""The sweep table and its figure on synthetic sweep documents of the API's shape
(api/openapi.yaml, Sweep; issue 17): a fit is drawn only when converged, every value
without a critical state is shown with its reason and job id, and the table says partial.
The real daemon's sweeps are tested in test_cli.py and tests/server (jobs_api_test)."""

from __future__ import annotations

import math
from typing import Any, Dict

from shearcell import plots
from shearcell.cli import _print_sweep_table

SWEEP_ID = "s" + "0" * 19 + "1"


def row(value: float, mu: float, err: float = 0.004) -> Dict[str, Any]:
    return {"value": value, "runs_succeeded": 1, "critical_state_reached": 1, "complete": True,
            "quantities": {"mu_star": {"mean": mu, "error": err, "seed_stddev": 0.0, "seeds": 1},
                           "q_over_p": {"mean": mu + 0.01, "error": err, "seed_stddev": 0.0, "seeds": 1}},
            "missing": []}


def missing_row(value: float, job_id: str, reason: str) -> Dict[str, Any]:
    return {"value": value, "runs_succeeded": 1, "critical_state_reached": 0, "complete": False,
            "quantities": {}, "reason": reason,
            "missing": [{"job_id": job_id, "seed": 1, "state": "succeeded", "reason": reason}]}


def paper(x: float) -> float:
    return 0.292 - 0.043 * math.exp(-12 * x)


CONVERGED_FIT = {"model": "saturating_exponential", "formula": "mu_star = A - B exp(-C x)", "points": 6,
                 "converged": True, "message": "", "dof": 3, "reduced_chi2": 0.8, "chi2": 2.4,
                 "parameters": {"A": {"value": 0.292, "error": 0.001}, "B": {"value": 0.043, "error": 0.002},
                                "C": {"value": 12.0, "error": 1.0}}}
SINGULAR_FIT = {"model": "saturating_exponential", "formula": "mu_star = A - B exp(-C x)", "points": 4,
                "converged": False, "dof": 1,
                "message": "singular covariance: the data do not determine A, B and C separately"}
REASON = ("the strain cap 2 was sheared without a critical state; no critical state yet: "
          "void_ratio falls (slope -0.021 +- 0.003 per strain, p = 1e-05 < 0.002)")


def sweep_doc(table, fit, partial: bool) -> Dict[str, Any]:
    jobs = [{"value": r["value"], "seed": 1, "job_id": f"j{k:020x}", "state": "succeeded"} for k, r in enumerate(table)]
    return {"id": SWEEP_ID, "state": "succeeded", "created_at": "2026-01-01T00:00:00Z",
            "parameter": "/contact/rotation_threshold/mu_c", "values": [r["value"] for r in table],
            "seeds": [1], "fit_model": "saturating_exponential", "counts": {"succeeded": len(table)},
            "jobs": jobs, "partial": partial, "table": table, "fit": fit}


def converging() -> Dict[str, Any]:
    return sweep_doc([row(x, paper(x)) for x in (0, 0.05, 0.1, 0.3, 0.5, 2)], CONVERGED_FIT, False)


def singular_with_missing() -> Dict[str, Any]:
    table = [missing_row(0.0, "j" + "a" * 20, REASON), missing_row(0.05, "j" + "b" * 20, REASON)]
    table += [row(x, 0.31 + 0.001 * k) for k, x in enumerate((0.1, 0.3, 0.5, 2))]
    return sweep_doc(table, SINGULAR_FIT, True)


def curves(fig) -> list:
    """Lines of more than a few points: the fit's curve (points are errorbar markers)."""
    return [line for line in fig.axes[0].get_lines() if len(line.get_xdata()) > 10]


def legend_text(fig) -> str:
    legend = fig.axes[0].get_legend()
    return " ".join(t.get_text() for t in legend.get_texts()) if legend else ""


def test_a_converged_fit_is_drawn() -> None:
    doc = converging()
    fig = plots.sweep_figure(doc["table"], fit=doc["fit"], parameter=doc["parameter"])
    assert len(curves(fig)) == 1
    assert "fit 0.292" in legend_text(fig)
    assert "partial" not in fig.axes[0].get_title()


def test_a_singular_fit_is_not_drawn_and_says_why() -> None:
    doc = singular_with_missing()
    fig = plots.sweep_figure(doc["table"], fit=doc["fit"], parameter=doc["parameter"])
    assert curves(fig) == []
    assert "no fit: singular covariance" in legend_text(fig)
    # The axis fits the points, not a runaway curve (the issue's -1e6).
    low, high = fig.axes[0].get_ylim()
    assert 0.2 < low < 0.31 and 0.31 < high < 0.4


def test_a_fit_marked_unconverged_is_not_drawn_even_with_parameters() -> None:
    fit = dict(CONVERGED_FIT, converged=False, message="C at its upper bound 400")
    doc = converging()
    fig = plots.sweep_figure(doc["table"], fit=fit)
    assert curves(fig) == []
    assert "no fit: C at its upper bound" in legend_text(fig)


def test_missing_rows_are_marked_with_their_reason() -> None:
    doc = singular_with_missing()
    assert plots.missing_rows(doc["table"]) == [(0.0, REASON), (0.05, REASON)]
    fig = plots.sweep_figure(doc["table"], fit=doc["fit"])
    assert "partial: 2 of 6 values missing" in fig.axes[0].get_title()
    assert "0.0: the strain cap 2 was sheared" in legend_text(fig)
    # Every value with a critical state is a point.
    points = fig.axes[0].containers[0].lines[0]  # the errorbar's data line
    assert sorted(points.get_xdata()) == [0.1, 0.3, 0.5, 2.0]


def test_a_table_without_any_value_still_plots_its_reasons(tmp_path) -> None:
    table = [missing_row(0.0, "j" + "c" * 20, REASON)]
    path = plots.plot_sweep(table, tmp_path / "none.png", fit=SINGULAR_FIT)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_table_prints_partial_rows_with_job_and_reason(capsys) -> None:
    _print_sweep_table(singular_with_missing())
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("table: partial")
    assert f"missing: job j{'a' * 20} (seed 1, succeeded): {REASON}" in out
    assert f"missing: job j{'b' * 20}" in out
    assert "fit: not converged: singular covariance" in out
    assert "mu* =" not in out


def test_the_table_prints_a_converged_fit_with_errors(capsys) -> None:
    _print_sweep_table(converging())
    out = capsys.readouterr().out
    assert "partial" not in out and "missing" not in out
    assert "fit: mu* = 0.292(0.001) - 0.043(0.002) exp(-12(1) x), reduced chi^2 = 0.8" in out

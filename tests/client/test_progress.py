"""The progress bar draws on terminals only, and says stage, strain, rate and ETA."""

from __future__ import annotations

import io

from shearcell.progress import ProgressBar, describe_progress, format_duration, progress_fraction

PROGRESS = {"stage": "shear", "step": 5000, "total_steps": 10000, "strain": 0.02, "target_strain": 0.05,
            "fraction": 0.4, "steps_per_second": 12345.0, "eta_s": 75.0}


class FakeTTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_quiet_when_the_stream_is_not_a_terminal() -> None:
    out = io.StringIO()
    bar = ProgressBar(out)
    bar.update(PROGRESS, "running", force=True)
    bar.close(PROGRESS, "succeeded")
    assert out.getvalue() == ""


def test_draws_in_place_on_a_terminal() -> None:
    out = FakeTTY()
    bar = ProgressBar(out, label="j1")
    bar.update(PROGRESS, "running", force=True)
    bar.update({**PROGRESS, "fraction": 0.5}, "running", force=True)
    bar.close()
    text = out.getvalue()
    assert text.count("\r") == 2 and text.endswith("\n")
    last = text.split("\r")[-1]
    assert "50.0%" in last and "shear" in last and "strain 0.02/0.05" in last
    assert "12.3k steps/s" in last and "ETA 1:15" in last


def test_descriptions() -> None:
    assert progress_fraction(PROGRESS) == 0.4
    assert progress_fraction({"strain": 0.01, "target_strain": 0.04}) == 0.25
    assert progress_fraction({"step": 3, "total_steps": 4}) == 0.75
    assert progress_fraction({}) is None
    assert format_duration(3725) == "1:02:05" and format_duration(None) == "--:--"
    assert "ETA" not in describe_progress(PROGRESS, "succeeded")

"""Terminal rendering of a job's progress object.

One line, rewritten in place with a carriage return, only when the stream is a
terminal: logs and pipes (CI, ``2> file``) must not fill with hundreds of partial
lines, so the bar stays silent there unless forced.
"""

from __future__ import annotations

import shutil
import sys
import time
from typing import Any, Mapping, Optional, TextIO

__all__ = ["ProgressBar", "describe_progress", "format_duration", "progress_fraction"]


def format_duration(seconds: Optional[float]) -> str:
    """H:MM:SS, or '--:--' when unknown."""
    if seconds is None or seconds != seconds or seconds < 0 or seconds > 1e8:
        return "--:--"
    s = int(round(seconds))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:d}:{s:02d}"


def _num(progress: Mapping[str, Any], key: str) -> Optional[float]:
    value = progress.get(key)
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None


def progress_fraction(progress: Mapping[str, Any]) -> Optional[float]:
    """The fraction done: the service's own, else strain or steps against their targets."""
    frac = _num(progress, "fraction")
    if frac is None:
        strain, target = _num(progress, "strain"), _num(progress, "target_strain")
        if strain is not None and target:
            frac = strain / target
    if frac is None:
        step, total = _num(progress, "step"), _num(progress, "total_steps")
        if step is not None and total:
            frac = step / total
    return None if frac is None else min(max(frac, 0.0), 1.0)


def _compact(value: float) -> str:
    """1234567 -> '1.23M': rates stay short enough for one terminal line."""
    for factor, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(value) >= factor:
            return f"{value / factor:.3g}{suffix}"
    return f"{value:.3g}"


def describe_progress(progress: Optional[Mapping[str, Any]], state: Optional[str] = None) -> str:
    """'shear  strain 0.021/0.050  1.2e+04 steps/s  ETA 0:03' (the fields that are known)."""
    parts = []
    progress = progress or {}
    if progress.get("stage"):
        parts.append(str(progress["stage"]))
    strain, target = _num(progress, "strain"), _num(progress, "target_strain")
    if strain is not None:
        parts.append(f"strain {strain:.4g}" + (f"/{target:.4g}" if target else ""))
    step, total = _num(progress, "step"), _num(progress, "total_steps")
    if step is not None and strain is None:
        parts.append(f"step {int(step)}" + (f"/{int(total)}" if total else ""))
    rate = _num(progress, "steps_per_second")
    if rate is not None:
        parts.append(f"{_compact(rate)} steps/s")
    eta = _num(progress, "eta_s")
    if eta is not None and state not in ("succeeded", "failed", "cancelled"):
        parts.append(f"ETA {format_duration(eta)}")
    if state:
        parts.append(state)
    return "  ".join(parts)


class ProgressBar:
    """A one-line bar for ``Job.wait``: fraction, stage, strain, rate, ETA.

    ``enabled=None`` means "only if ``stream`` is a TTY". Updates are throttled to
    ``min_interval`` seconds; ``close`` prints the final line and a newline.
    """

    def __init__(self, stream: Optional[TextIO] = None, enabled: Optional[bool] = None,
                 label: str = "", min_interval: float = 0.1) -> None:
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.label = label
        self.min_interval = min_interval
        self._last_draw = 0.0
        self._drawn = False
        self._last_line = ""

    def render(self, progress: Optional[Mapping[str, Any]], state: Optional[str] = None) -> str:
        columns = shutil.get_terminal_size((80, 24)).columns
        frac = progress_fraction(progress or {})
        if state == "succeeded":
            frac = 1.0
        text = describe_progress(progress, state)
        label = self.label + " " if self.label and columns >= len(text) + len(self.label) + 30 else ""
        width = max(10, min(30, columns - len(text) - len(label) - 12))
        filled = int(round((frac or 0.0) * width))
        bar = "#" * filled + "-" * (width - filled)
        pct = f"{frac * 100:5.1f}%" if frac is not None else "  ?  "
        line = f"{label}[{bar}] {pct}  {text}"
        return line[: columns - 1]

    def update(self, progress: Optional[Mapping[str, Any]], state: Optional[str] = None, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self._last_draw < self.min_interval:
            return
        line = self.render(progress, state)
        pad = max(0, len(self._last_line) - len(line))
        self.stream.write("\r" + line + " " * pad)
        self.stream.flush()
        self._last_line = line
        self._last_draw = now
        self._drawn = True

    def clear(self) -> None:
        """Erase the bar so that a log line can be printed in its place (redraw with update)."""
        if not self.enabled or not self._drawn:
            return
        self.stream.write("\r" + " " * len(self._last_line) + "\r")
        self.stream.flush()
        self._last_line = ""
        self._drawn = False

    def close(self, progress: Optional[Mapping[str, Any]] = None, state: Optional[str] = None) -> None:
        if not self.enabled:
            return
        if progress is not None or state is not None:
            self.update(progress, state, force=True)
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
        self._drawn = False

"""A parameter sweep: one job per value and seed, aggregated and fitted by the service."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

from .events import Backoff
from .job import TERMINAL_STATES, Job
from .progress import ProgressBar
from .resource import Resource

__all__ = ["Sweep", "SweepMember"]


@dataclass(frozen=True)
class SweepMember:
    """One job of a sweep with the parameter value and seed it runs."""

    value: Any
    seed: Optional[int]
    job: Job


class Sweep(Resource):
    """A handle on one sweep; ``document`` is the last sweep resource fetched.

    ``table`` (one row per value: critical-state means and error bars over seeds) and
    ``fit`` (e.g. μ* = A − B e^{−C x} with uncertainties) are the service's; the client
    does not recompute them, so every client sees the same numbers.
    """

    collection = "sweeps"

    @property
    def parameter(self) -> Optional[str]:
        return self.document.get("parameter")

    @property
    def members(self) -> List[SweepMember]:
        """One entry per job of the sweep, in submission order."""
        out = []
        for entry in self.document.get("jobs") or []:
            job_id = str(entry.get("job_id") or entry.get("id"))
            job = Job(self._transport, job_id, {"id": job_id, "state": entry.get("state")})
            out.append(SweepMember(value=entry.get("value"), seed=entry.get("seed"), job=job))
        return out

    @property
    def jobs(self) -> List[Job]:
        """The member jobs (see ``members`` for their value and seed)."""
        return [m.job for m in self.members]

    @property
    def table(self) -> List[Dict[str, Any]]:
        """Rows of the last fetched document (fetches once if none was fetched yet)."""
        if "table" not in self.document:
            self.status()
        return list(self.document.get("table") or [])

    @property
    def fit(self) -> Optional[Dict[str, Any]]:
        if "fit" not in self.document and "table" not in self.document:
            self.status()
        fit = self.document.get("fit")
        return dict(fit) if isinstance(fit, dict) else None

    def finished(self) -> bool:
        """True when the aggregate state, or else every member job, is terminal."""
        if self.state in TERMINAL_STATES:
            return True
        entries = self.document.get("jobs") or []
        return bool(entries) and all(e.get("state") in TERMINAL_STATES for e in entries)

    def cancel(self) -> Dict[str, Any]:
        doc = self._transport.json("POST", self._path("/cancel"))
        return doc if isinstance(doc, dict) else {}

    def wait(self, progress: bool = True, *, timeout: Optional[float] = None,
             poll_interval: float = 1.0, progress_stream: Any = None,
             reconnect_for: float = 60.0) -> Dict[str, Any]:
        """Block until every job of the sweep is terminal; return the final document.

        The bar counts finished jobs; connection failures are retried like Job.wait.
        """
        bar = ProgressBar(progress_stream, enabled=None if progress else False, label=self.id)
        deadline = None if timeout is None else time.monotonic() + timeout
        backoff = Backoff(initial=poll_interval, maximum=5.0, give_up_after=reconnect_for)
        try:
            while True:
                doc = self._status_retrying(backoff)
                entries = doc.get("jobs") or []
                done = sum(1 for e in entries if e.get("state") in TERMINAL_STATES)
                bar.update({"fraction": done / len(entries) if entries else None,
                            "stage": f"{done}/{len(entries)} jobs"}, doc.get("state"))
                if self.finished():
                    # The aggregate (table, fit) may trail the last job by one update.
                    if self.state not in TERMINAL_STATES:
                        time.sleep(poll_interval)
                        self.status()
                    return self.document
                if deadline is not None and time.monotonic() >= deadline:
                    raise TimeoutError(f"sweep {self.id} is still {doc.get('state')} after {timeout} s")
                time.sleep(poll_interval)
        finally:
            bar.close()

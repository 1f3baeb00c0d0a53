"""One job of the service: its state, records, events and files."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Union

from .errors import ConnectionFailed, JobFailed, ProtocolError
from .events import Backoff, EventStream
from .progress import ProgressBar
from .resource import Resource

__all__ = ["Job", "TERMINAL_STATES", "describe_failure"]

TERMINAL_STATES = frozenset({"succeeded", "failed", "cancelled"})


def _record_of(item: Any) -> Dict[str, Any]:
    """An observables item is either the record itself or an event wrapping it in ``data``."""
    if isinstance(item, dict) and isinstance(item.get("data"), dict) and "seq" in item:
        return item["data"]
    if not isinstance(item, dict):
        raise ProtocolError(f"an observables item is not an object: {item!r}")
    return item


class Job(Resource):
    """A handle on one job; ``document`` is the last job resource fetched (state,
    scene, progress, timings, error, summary).

    The handle is cheap: creating one does not contact the daemon, and every method
    asks the daemon afresh, so a Job survives a daemon restart.
    """

    collection = "jobs"

    @property
    def progress(self) -> Dict[str, Any]:
        return dict(self.document.get("progress") or {})

    @property
    def tags(self) -> Dict[str, Any]:
        return dict(self.document.get("tags") or {})

    def wait(
        self,
        progress: bool = True,
        *,
        timeout: Optional[float] = None,
        poll_interval: float = 0.5,
        check: bool = False,
        progress_stream: Any = None,
        reconnect_for: float = 60.0,
    ) -> Dict[str, Any]:
        """Block until the job is terminal and return its final document.

        Polls the job resource rather than holding an event stream, because streams are
        a capped resource of the daemon and a waiting client does not need every event.
        Connection failures are retried for ``reconnect_for`` seconds, so a wait outlives
        a daemon restart. ``progress`` draws a bar on stderr when it is a terminal.
        With ``check=True`` a job that ends failed or cancelled raises JobFailed.
        """
        bar = ProgressBar(progress_stream, enabled=None if progress else False, label=self.id)
        deadline = None if timeout is None else time.monotonic() + timeout
        backoff = Backoff(initial=poll_interval, maximum=5.0, give_up_after=reconnect_for)
        doc = self.document
        try:
            while True:
                doc = self._status_retrying(backoff)
                state = doc.get("state")
                bar.update(doc.get("progress"), state)
                if state in TERMINAL_STATES:
                    break
                if deadline is not None and time.monotonic() >= deadline:
                    raise TimeoutError(f"job {self.id} is still {state} after {timeout} s")
                time.sleep(poll_interval)
        finally:
            bar.close(doc.get("progress"), doc.get("state"))
        if check and doc.get("state") != "succeeded":
            raise JobFailed(describe_failure(doc), job=doc)
        return doc

    def iter_observables(
        self, after: Optional[int] = None, *, follow: bool = True, wait: float = 10.0,
        limit: Optional[int] = None,
    ) -> Iterator[Dict[str, Any]]:
        """Yield observable records in order through the long-poll endpoint.

        The cursor (``next``) is the server's, so nothing is skipped or repeated. With
        ``follow`` the iterator long-polls until the job is done; without, it stops at
        the first empty page.
        """
        cursor = after
        while True:
            query: Dict[str, Any] = {"after": cursor, "limit": limit, "wait": wait if follow else 0}
            page = self._transport.json(
                "GET", self._path("/observables"), query=query, timeout=self._transport.timeout + wait
            )
            if not isinstance(page, dict):
                raise ProtocolError("the observables endpoint did not answer a JSON object")
            items = page.get("items") or []
            for item in items:
                yield _record_of(item)
            if page.get("next") is not None:
                cursor = page["next"]
            if page.get("done") or (not follow and not items):
                return
            if not items:
                # The daemon answers a long-poll at once when its stream cap is reached;
                # pause so that a busy daemon is not polled in a tight loop.
                time.sleep(0.25)

    def observables(self, after: Optional[int] = None, *, follow: bool = True, wait: float = 10.0) -> List[Dict[str, Any]]:
        """All observable records (of a finished job, or until the running one finishes)."""
        return list(self.iter_observables(after, follow=follow, wait=wait))

    def stream(self, after: Optional[int] = None, **kwargs: Any) -> EventStream:
        """Iterator over the job's events (NDJSON), resuming from the last seq after a drop.

        Keyword arguments go to EventStream (``read_timeout``, ``backoff``, ``on_reconnect``).
        """
        return EventStream(self._transport, self.id, after, **kwargs)

    def frame(self, index: int = -1) -> Dict[str, Any]:
        """One stored frame of the trajectory (``-1``: the latest, also while the job runs):
        ``position`` [[x, y]], ``radius``, ``angular_velocity``, ``kind``, ``blocked`` (None
        when not stored), ``contacts`` ({pair, normal_force, tangential_force, sliding} or
        None), ``box``, ``lees_edwards_offset``, ``step``, ``time``, ``strain``, ``index``
        and ``frame_count``. Raises NotFound past the last frame."""
        if isinstance(index, bool) or not isinstance(index, int):
            raise TypeError(f"a frame index is an int (-1 for the latest), not {index!r}")
        doc = self._transport.json("GET", self._path(f"/frames/{index}"))
        if not isinstance(doc, dict):
            raise ProtocolError("the frames endpoint did not answer a JSON object")
        return doc

    def cancel(self) -> Dict[str, Any]:
        """Ask the job to stop (idempotent); raises Conflict if it already finished."""
        doc = self._transport.json("POST", self._path("/cancel"))
        if isinstance(doc, dict) and doc.get("state"):
            self.document.update(doc)
        return doc if isinstance(doc, dict) else {}

    def resume(self) -> Dict[str, Any]:
        """Continue a failed or cancelled job from its last checkpoint (bit-identical to a
        run that was never stopped); it is queued again and ``wait()`` follows it to its
        new end. Raises Conflict if it succeeded or has not finished."""
        doc = self._transport.json("POST", self._path("/resume"))
        if isinstance(doc, dict) and doc.get("state"):
            self.document.update(doc)
        return doc if isinstance(doc, dict) else {}

    def delete(self) -> None:
        """Forget a finished job and its files; raises Conflict while it is not finished."""
        self._transport.request("DELETE", self._path())

    def download(self, path: Union[str, os.PathLike, None] = None, *, chunk_size: int = 1 << 20) -> Path:
        """Save the trajectory (HDF5) to ``path`` and return where it went.

        Streams to a temporary file in the target directory and renames it into place
        only when every byte announced by Content-Length arrived, so ``path`` is either
        absent, the previous file, or the complete trajectory. A directory (or None, the
        working directory) gets ``<id>.h5``.
        """
        target = Path(path) if path is not None else Path.cwd()
        if target.is_dir():
            target = target / f"{self.id}.h5"
        target.parent.mkdir(parents=True, exist_ok=True)
        resp = self._transport.request(
            "GET", self._path("/trajectory"), headers={"Accept": "application/x-hdf5"}, stream=True,
        )
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part", dir=str(target.parent))
        try:
            expected = resp.header("content-length")
            received = 0
            with os.fdopen(fd, "wb") as out:
                assert resp.raw is not None
                while True:
                    try:
                        chunk = resp.raw.read(chunk_size)
                    except OSError as exc:
                        raise ConnectionFailed(f"download of job {self.id}'s trajectory broke: {exc}") from exc
                    if not chunk:
                        break
                    out.write(chunk)
                    received += len(chunk)
                out.flush()
                os.fsync(out.fileno())
            if expected is not None and int(expected) != received:
                raise ConnectionFailed(
                    f"download of job {self.id}'s trajectory stopped at {received} of {expected} bytes"
                )
            os.replace(tmp_name, target)
        except BaseException:
            try:
                os.unlink(tmp_name)
            except FileNotFoundError:
                pass
            raise
        finally:
            resp.close()
        return target

    def analysis(self) -> Dict[str, Any]:
        """Critical-state averages, distributions, fits, velocity profile (409 until enough strain)."""
        doc = self._transport.json("GET", self._path("/analysis"))
        if not isinstance(doc, dict):
            raise ProtocolError("the analysis endpoint did not answer a JSON object")
        return doc

    def log(self) -> str:
        """The job's own log text."""
        resp = self._transport.request("GET", self._path("/log"), headers={"Accept": "text/plain"})
        return resp.body.decode("utf-8", "replace")


def describe_failure(doc: Dict[str, Any]) -> str:
    job_id = doc.get("id", "?")
    state = doc.get("state")
    error = doc.get("error") or {}
    if state == "cancelled":
        return f"job {job_id} was cancelled"
    if isinstance(error, dict) and error:
        text = f"job {job_id} failed ({error.get('kind', 'unknown')}): {error.get('message', '')}".rstrip(": ")
        if error.get("step") is not None:
            text += f" at step {error['step']}"
        if error.get("hint"):
            text += f"; hint: {error['hint']}"
        return text
    return f"job {job_id} ended {state}"

"""A job's event log as a Python iterator that survives dropped connections.

``GET /v1/jobs/{id}/events`` streams the log as NDJSON (one event a line) and ends
after the job's terminal ``end`` event. Connections drop: the daemon restarts, a proxy
times out, the stream cap answers 503. Because every event carries a per-job,
monotonically increasing ``seq`` and the endpoint takes ``?after=SEQ``, the iterator
reconnects from the last event it delivered and drops anything it has already seen, so
the caller sees each event exactly once and in order.
"""

from __future__ import annotations

import http.client
import json
import random
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterator, Optional

from .errors import (
    ConnectionFailed,
    ProtocolError,
    ServerError,
    ServiceUnavailable,
)
from .transport import Response, Transport

__all__ = ["Event", "EventStream", "Backoff"]


@dataclass(frozen=True)
class Event:
    """One entry of a job's event log: ``type`` is state, progress, observables, log or end."""

    seq: int
    type: str
    time: Optional[str] = None
    data: Dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_json(cls, obj: Dict[str, Any]) -> "Event":
        data = obj.get("data")
        return cls(
            seq=int(obj["seq"]),
            type=str(obj.get("type", "")),
            time=obj.get("time"),
            data=data if isinstance(data, dict) else {"value": data},
        )

    def to_json(self) -> Dict[str, Any]:
        return {"seq": self.seq, "type": self.type, "time": self.time, "data": self.data}


class Backoff:
    """Exponential backoff with jitter, reset after each success.

    ``give_up_after`` bounds the time spent failing in a row, so that a daemon that is
    gone for good ends in an error instead of an endless loop.
    """

    def __init__(self, initial: float = 0.2, maximum: float = 5.0, give_up_after: Optional[float] = 60.0) -> None:
        self.initial = initial
        self.maximum = maximum
        self.give_up_after = give_up_after
        self._delay = initial
        self._failing_since: Optional[float] = None

    def reset(self) -> None:
        self._delay = self.initial
        self._failing_since = None

    def wait(self, error: BaseException, hint: Optional[float] = None) -> None:
        """Sleep before the next attempt, or re-raise ``error`` once the budget is spent."""
        now = time.monotonic()
        if self._failing_since is None:
            self._failing_since = now
        if self.give_up_after is not None and now - self._failing_since > self.give_up_after:
            raise error
        delay = self._delay if hint is None else max(hint, self.initial)
        delay = min(delay, self.maximum) * (0.8 + 0.4 * random.random())
        self._delay = min(self._delay * 2, self.maximum)
        time.sleep(delay)


# Answers after which trying again can help; anything else (401, 404, 422...) is final.
_RETRYABLE = (ConnectionFailed, ServiceUnavailable, ServerError)


class EventStream(Iterator[Event]):
    """Iterate over a job's events until its ``end`` event, reconnecting with backoff.

    ``after`` starts after that seq (None: the whole history). ``last_seq`` is the seq
    of the last event delivered and ``reconnects`` counts resumed connections;
    ``on_reconnect(error)`` is called before each resume attempt.
    """

    def __init__(
        self,
        transport: Transport,
        job_id: str,
        after: Optional[int] = None,
        *,
        read_timeout: float = 60.0,
        backoff: Optional[Backoff] = None,
        on_reconnect: Optional[Callable[[BaseException], None]] = None,
    ) -> None:
        self._transport = transport
        self.job_id = job_id
        self.last_seq: Optional[int] = after
        self.reconnects = 0
        self.ended = False
        self._read_timeout = read_timeout
        self._backoff = backoff or Backoff()
        self._on_reconnect = on_reconnect
        self._response: Optional[Response] = None
        self._connected_once = False

    def __iter__(self) -> "EventStream":
        return self

    def __enter__(self) -> "EventStream":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        """Drop the connection; iteration can continue later and will resume."""
        if self._response is not None:
            self._response.close()
            self._response = None

    def _connect(self) -> Response:
        query = {"after": self.last_seq} if self.last_seq is not None else None
        return self._transport.request(
            "GET",
            f"/v1/jobs/{self.job_id}/events",
            query=query,
            headers={"Accept": "application/x-ndjson"},
            stream=True,
            timeout=self._read_timeout,
        )

    def _dropped(self, error: BaseException, hint: Optional[float] = None) -> None:
        """Forget the broken connection and wait before the next attempt."""
        self.close()
        if self._on_reconnect is not None:
            self._on_reconnect(error)
        self._backoff.wait(error, hint)

    def _readline(self) -> bytes:
        assert self._response is not None and self._response.raw is not None
        return self._response.raw.readline()

    def __next__(self) -> Event:
        while not self.ended:
            if self._response is None:
                try:
                    self._response = self._connect()
                except _RETRYABLE as exc:
                    hint = exc.retry_after if isinstance(exc, ServiceUnavailable) else None
                    self._dropped(exc, hint)
                    continue
                if self._connected_once:
                    self.reconnects += 1
                self._connected_once = True
            try:
                line = self._readline()
            except (OSError, http.client.HTTPException, ValueError) as exc:
                self._dropped(ConnectionFailed(f"event stream of job {self.job_id} broke: {exc}"))
                continue
            if not line or not line.endswith(b"\n"):
                # EOF before the terminal event, or a line cut in the middle: the
                # connection dropped; the partial line is resent after the resume.
                self._dropped(ConnectionFailed(
                    f"event stream of job {self.job_id} at {self._transport.base_url} "
                    "closed before its end event"
                ))
                continue
            text = line.strip()
            if not text:
                continue  # heartbeat
            try:
                obj = json.loads(text)
            except ValueError as exc:
                self.close()
                raise ProtocolError(f"event stream of job {self.job_id}: a line is not JSON: {text[:120]!r}") from exc
            if not isinstance(obj, dict) or "seq" not in obj:
                continue  # heartbeat or comment objects carry no seq
            event = Event.from_json(obj)
            if event.type == "heartbeat":
                continue
            if self.last_seq is not None and event.seq <= self.last_seq:
                continue  # already delivered before a reconnect
            self.last_seq = event.seq
            self._backoff.reset()
            if event.type == "end":
                self.ended = True
                self.close()
            return event
        raise StopIteration

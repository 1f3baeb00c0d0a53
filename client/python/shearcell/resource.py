"""What a Job and a Sweep handle have in common: a resource of the service known by id."""

from __future__ import annotations

from typing import Any, Dict, Optional

from .errors import ConnectionFailed, ProtocolError, ServiceUnavailable
from .events import Backoff
from .transport import Transport

__all__ = ["Resource"]


class Resource:
    """A handle on ``/v1/<collection>/<id>``; ``document`` is the last resource fetched.

    The handle is cheap: creating one does not contact the daemon, and every method
    asks the daemon afresh, so a handle survives a daemon restart.
    """

    collection = ""  # "jobs", "sweeps": the URL segment of the subclass

    def __init__(self, transport: Transport, resource_id: str, document: Optional[Dict[str, Any]] = None) -> None:
        self._transport = transport
        self.id = resource_id
        self.document: Dict[str, Any] = dict(document or {"id": resource_id})

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.id!r}, state={self.state!r})"

    @property
    def state(self) -> Optional[str]:
        """The state in the last fetched document (call ``status()`` to refresh)."""
        return self.document.get("state")

    def _path(self, suffix: str = "") -> str:
        return f"/v1/{self.collection}/{self.id}{suffix}"

    def status(self) -> Dict[str, Any]:
        """Fetch the resource, keep it as ``document`` and return it."""
        doc = self._transport.json("GET", self._path())
        if not isinstance(doc, dict):
            raise ProtocolError(f"GET {self._path()} did not answer a JSON object")
        self.document = doc
        return doc

    def refresh(self) -> Dict[str, Any]:
        """Same as ``status()``."""
        return self.status()

    def _status_retrying(self, backoff: Backoff) -> Dict[str, Any]:
        """``status()``, retried through connection failures and 503s until ``backoff`` gives up."""
        while True:
            try:
                doc = self.status()
            except (ConnectionFailed, ServiceUnavailable) as exc:
                backoff.wait(exc, getattr(exc, "retry_after", None))
                continue
            backoff.reset()
            return doc

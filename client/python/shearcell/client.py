"""Entry point of the library: a Client talks to one shearcelld."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, Iterable, Iterator, Mapping, Optional, Sequence, Tuple, Union

from .errors import ProtocolError, ShearcellError
from .job import Job
from .sweep import Sweep
from .transport import Transport

__all__ = ["Client", "DEFAULT_URL", "load_scene", "tag_filter"]

DEFAULT_URL = "http://127.0.0.1:8080"

SceneLike = Union[Mapping[str, Any], str, "os.PathLike[str]"]


def load_scene(scene: SceneLike) -> Tuple[Dict[str, Any], Optional[bytes]]:
    """A scene as (parsed JSON, original bytes or None).

    A path is read here, not by the daemon, so that the error names the file; its
    bytes are sent unchanged because the service stores the submitted scene verbatim.
    """
    if isinstance(scene, Mapping):
        return dict(scene), None
    path = Path(scene)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ShearcellError(f"cannot read scene file {path}: {exc.strerror or exc}") from exc
    try:
        parsed = json.loads(raw.decode("utf-8"), parse_constant=_reject_constant)
    except (UnicodeDecodeError, ValueError) as exc:
        raise ShearcellError(f"scene file {path} is not valid JSON: {exc}") from exc
    if not isinstance(parsed, dict):
        raise ShearcellError(f"scene file {path} must hold a JSON object")
    return parsed, raw


def _reject_constant(name: str) -> Any:
    """Python's json accepts NaN and Infinity; JSON (and the daemon) does not."""
    raise ValueError(f"{name} is not a JSON number")


def tag_filter(tag: Union[str, Tuple[str, str], None]) -> Optional[str]:
    """The service's ``KEY:VALUE`` tag filter from 'K=V', 'K:V' or a (K, V) pair."""
    if tag is None:
        return None
    if isinstance(tag, tuple):
        return f"{tag[0]}:{tag[1]}"
    if "=" in tag and (":" not in tag or tag.index("=") < tag.index(":")):
        key, value = tag.split("=", 1)
        return f"{key}:{value}"
    return tag


class Client:
    """A connection to one shearcelld.

    ``base_url`` defaults to $SHEARCELL_URL, else http://127.0.0.1:8080; ``token``
    (bearer) to $SHEARCELL_TOKEN. ``timeout`` is the socket timeout of one request.
    """

    def __init__(self, base_url: Optional[str] = None, token: Optional[str] = None,
                 timeout: float = 30.0) -> None:
        base_url = base_url or os.environ.get("SHEARCELL_URL") or DEFAULT_URL
        if token is None:
            token = os.environ.get("SHEARCELL_TOKEN") or None
        self.transport = Transport(base_url, token=token, timeout=timeout)

    @property
    def base_url(self) -> str:
        return self.transport.base_url

    def __repr__(self) -> str:
        return f"Client({self.base_url!r})"

    # --- jobs -------------------------------------------------------------------------

    def submit(self, scene: SceneLike, tags: Optional[Mapping[str, Any]] = None,
               idempotency_key: Optional[str] = None) -> Job:
        """Submit a scene (a dict or a JSON file); returns the new (or, for a repeated
        ``idempotency_key`` with the same body, the original) job."""
        parsed, raw = load_scene(scene)
        body: Any
        if tags:
            body = {"scene": parsed, "tags": {str(k): str(v) for k, v in tags.items()}}
        else:
            body = raw if raw is not None else parsed
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        doc = self.transport.json("POST", "/v1/jobs", body=body, headers=headers)
        return self._job_from(doc)

    def job(self, job_id: str) -> Job:
        """A handle on an existing job, without asking the daemon."""
        return Job(self.transport, job_id)

    def get_job(self, job_id: str) -> Job:
        """A handle on an existing job, fetched (raises NotFound for an unknown id)."""
        job = Job(self.transport, job_id)
        job.status()
        return job

    def jobs(self, state: Optional[str] = None, tag: Union[str, Tuple[str, str], None] = None,
             *, page_size: Optional[int] = None) -> Iterator[Job]:
        """Every job, newest first, following ``next_page_token`` page after page."""
        token: Optional[str] = None
        while True:
            page = self.transport.json("GET", "/v1/jobs", query={
                "state": state, "tag": tag_filter(tag), "limit": page_size, "page_token": token,
            })
            if not isinstance(page, dict):
                raise ProtocolError("GET /v1/jobs did not answer a JSON object")
            for doc in page.get("jobs") or []:
                yield self._job_from(doc)
            token = page.get("next_page_token")
            if not token:
                return

    def _job_from(self, doc: Any) -> Job:
        if not isinstance(doc, dict) or not doc.get("id"):
            raise ProtocolError(f"expected a job object with an id, got {str(doc)[:200]}")
        return Job(self.transport, str(doc["id"]), doc)

    # --- sweeps -----------------------------------------------------------------------

    def sweep(self, base_scene: SceneLike, parameter: str, values: Sequence[Any],
              seeds: Optional[Iterable[int]] = None,
              fit: Optional[str] = "saturating_exponential",
              tags: Optional[Mapping[str, Any]] = None,
              idempotency_key: Optional[str] = None) -> Sweep:
        """Submit a sweep: one job per value of the JSON Pointer ``parameter`` and seed.

        ``fit=None`` asks for no fit; ``tags`` are given to every job of the sweep. A
        repeated ``idempotency_key`` with the same request returns the original sweep
        (no new jobs), so a request retried after a lost answer is safe.
        """
        scene, _ = load_scene(base_scene)
        body: Dict[str, Any] = {"scene": scene, "parameter": parameter, "values": list(values)}
        if seeds is not None:
            body["seeds"] = [int(s) for s in seeds]
        body["fit"] = fit or "none"
        if tags:
            body["tags"] = {str(k): str(v) for k, v in tags.items()}
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        doc = self.transport.json("POST", "/v1/sweeps", body=body, headers=headers)
        if not isinstance(doc, dict) or not doc.get("id"):
            raise ProtocolError(f"expected a sweep object with an id, got {str(doc)[:200]}")
        return Sweep(self.transport, str(doc["id"]), doc)

    def get_sweep(self, sweep_id: str) -> Sweep:
        sweep = Sweep(self.transport, sweep_id)
        sweep.status()
        return sweep

    # --- service ----------------------------------------------------------------------

    def health(self) -> bool:
        """True when /healthz answers 200 (raises ConnectionFailed when unreachable)."""
        return self.transport.request("GET", "/healthz", headers={"Accept": "*/*"}).status == 200

    def service_info(self) -> Dict[str, Any]:
        """Limits and versions of the daemon."""
        doc = self.transport.json("GET", "/v1/service-info")
        return doc if isinstance(doc, dict) else {}

"""Exceptions raised by the client, one class per family of service answers.

The daemon answers every error with an RFC 9457 ``application/problem+json`` body.
The client keeps all of it on the exception (status, title, type, detail, the list of
``(pointer, detail)`` problems of an invalid scene, the exceeded limit) so that callers
can react to the kind of failure without parsing messages, and so that the command line
can print one precise line.
"""

from __future__ import annotations

import json
from typing import Any, Dict, List, Mapping, Optional, Tuple, Type

__all__ = [
    "ShearcellError",
    "ConnectionFailed",
    "ProtocolError",
    "BadRequest",
    "Unauthorized",
    "Forbidden",
    "NotFound",
    "Conflict",
    "PayloadTooLarge",
    "UnsupportedMediaType",
    "InvalidScene",
    "ServiceUnavailable",
    "ServerError",
    "JobFailed",
]


class ShearcellError(Exception):
    """Base of every error the client raises.

    Attributes mirror the problem+json members; ``errors`` is a list of
    ``(pointer, detail)`` tuples (JSON Pointers into the submitted document) and
    ``limit`` the ``{"name", "value"}`` object of an exceeded limit, when the service
    sent them.
    """

    def __init__(
        self,
        message: str,
        *,
        status: Optional[int] = None,
        title: Optional[str] = None,
        type: Optional[str] = None,  # noqa: A002 - the RFC 9457 member name
        detail: Optional[str] = None,
        errors: Optional[List[Tuple[str, str]]] = None,
        limit: Optional[Dict[str, Any]] = None,
        url: Optional[str] = None,
        problem: Optional[Dict[str, Any]] = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.status = status
        self.title = title
        self.type = type
        self.detail = detail
        self.errors: List[Tuple[str, str]] = list(errors or [])
        self.limit = limit
        self.url = url
        self.problem: Dict[str, Any] = dict(problem or {})

    def __str__(self) -> str:
        text = self.message
        # An item without a pointer that only repeats the message adds nothing.
        items = [(p, d) for p, d in self.errors if p or d not in text]
        return text + "".join(f"\n  {p or '/'}: {d}" for p, d in items)


class ConnectionFailed(ShearcellError):
    """The daemon could not be reached at all (refused, unknown host, reset, timeout)."""


class ProtocolError(ShearcellError):
    """The daemon answered something this client cannot understand."""


class BadRequest(ShearcellError):
    """400: malformed JSON or a bad query parameter."""


class Unauthorized(ShearcellError):
    """401: the daemon wants a bearer token (``--token``/``SHEARCELL_TOKEN``) or a different one."""


class Forbidden(ShearcellError):
    """403."""


class NotFound(ShearcellError):
    """404: unknown job or sweep id (the service never reports unknown ids as queued)."""


class Conflict(ShearcellError):
    """409: the request does not fit the job's state (cancel a finished job, fetch the
    trajectory of a running one, analysis before enough strain)."""


class PayloadTooLarge(ShearcellError):
    """413: the body, or the scene, exceeds a limit of the service (see ``limit``)."""


class UnsupportedMediaType(ShearcellError):
    """415: the body is not JSON."""


class InvalidScene(ShearcellError):
    """422: the scene (or sweep) is invalid; ``errors`` names every offending pointer."""


class ServiceUnavailable(ShearcellError):
    """503: queue full or stream cap reached; ``retry_after`` is the advised wait in seconds."""

    def __init__(self, message: str, *, retry_after: Optional[float] = None, **kw: Any) -> None:
        super().__init__(message, **kw)
        self.retry_after = retry_after


class ServerError(ShearcellError):
    """5xx other than 503: a fault of the daemon."""


class JobFailed(ShearcellError):
    """A job that was waited for ended ``failed`` or ``cancelled``.

    ``job`` is the final job document, ``kind`` the failure kind of the service
    (invalid_scene, numerical_instability, interrupted, internal, resource_limit).
    """

    def __init__(self, message: str, *, job: Mapping[str, Any], **kw: Any) -> None:
        super().__init__(message, **kw)
        self.job = dict(job)
        error = self.job.get("error") or {}
        self.kind: Optional[str] = error.get("kind") if isinstance(error, dict) else None
        self.state: Optional[str] = self.job.get("state")


_BY_STATUS: Dict[int, Type[ShearcellError]] = {
    400: BadRequest,
    401: Unauthorized,
    403: Forbidden,
    404: NotFound,
    409: Conflict,
    413: PayloadTooLarge,
    415: UnsupportedMediaType,
    422: InvalidScene,
    503: ServiceUnavailable,
}


def _parse_retry_after(value: Optional[str]) -> Optional[float]:
    """Retry-After in seconds; the HTTP-date form is rare for a local daemon and is ignored."""
    if not value:
        return None
    try:
        return max(0.0, float(value.strip()))
    except ValueError:
        return None


def _problem_errors(raw: Any) -> List[Tuple[str, str]]:
    """Normalise ``errors`` to (pointer, detail) whatever shape the items take."""
    out: List[Tuple[str, str]] = []
    if not isinstance(raw, list):
        return out
    for item in raw:
        if isinstance(item, dict):
            pointer = item.get("pointer", item.get("path", ""))
            detail = item.get("detail", item.get("message", ""))
            out.append((str(pointer), str(detail)))
        else:
            out.append(("", str(item)))
    return out


def error_from_response(
    status: int,
    reason: str,
    headers: Mapping[str, str],
    body: bytes,
    *,
    method: str,
    url: str,
) -> ShearcellError:
    """Build the exception for an HTTP error answer, problem+json or not.

    A body that is not problem+json (a proxy, a crash page) still gives a useful
    message: the status line and the start of the text.
    """
    problem: Dict[str, Any] = {}
    text = body.decode("utf-8", "replace")
    try:
        parsed = json.loads(text) if text.strip() else {}
        if isinstance(parsed, dict):
            problem = parsed
    except ValueError:
        pass
    title = problem.get("title") or reason or f"HTTP {status}"
    detail = problem.get("detail")
    if not problem and text.strip():
        detail = text.strip().splitlines()[0][:300]
    message = f"{method} {url}: {status} {title}"
    if detail and detail != title:
        message += f": {detail}"
    cls = _BY_STATUS.get(status)
    if cls is None:
        cls = ServerError if status >= 500 else ShearcellError
    kw: Dict[str, Any] = dict(
        status=status,
        title=title,
        type=problem.get("type"),
        detail=detail,
        errors=_problem_errors(problem.get("errors")),
        limit=problem.get("limit") if isinstance(problem.get("limit"), dict) else None,
        url=url,
        problem=problem,
    )
    if cls is ServiceUnavailable:
        lower = {k.lower(): v for k, v in headers.items()}
        return ServiceUnavailable(
            message, retry_after=_parse_retry_after(lower.get("retry-after")), **kw
        )
    return cls(message, **kw)

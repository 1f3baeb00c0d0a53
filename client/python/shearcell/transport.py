"""HTTP plumbing shared by every request the client makes.

``http.client`` rather than ``urllib.request``: the event stream and the trajectory
download need the raw response object (read line by line, or chunk by chunk, with a
socket timeout per read), error answers must not be turned into exceptions before the
problem+json body is read, and ``Location``/``Retry-After`` headers are needed. One
connection per request keeps the client safe to use from several threads and lets a
restarted daemon be reached again without stale keep-alive sockets.
"""

from __future__ import annotations

import errno
import http.client
import json
import socket
import ssl
import urllib.parse
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Union

from . import __version__
from .errors import ConnectionFailed, ProtocolError, error_from_response

__all__ = ["Transport", "Response", "JSONType"]

JSONType = Any

_USER_AGENT = f"shearcell-python/{__version__}"


@dataclass
class Response:
    """An answer with a status below 400; ``raw`` is open only for ``stream=True``."""

    status: int
    headers: Dict[str, str]
    body: bytes
    raw: Optional[http.client.HTTPResponse] = None
    connection: Optional[http.client.HTTPConnection] = None

    def json(self) -> JSONType:
        if not self.body:
            return None
        try:
            return json.loads(self.body.decode("utf-8"))
        except ValueError as exc:
            raise ProtocolError(f"the daemon answered {self.status} with a body that is not JSON: {exc}") from exc

    def header(self, name: str) -> Optional[str]:
        return self.headers.get(name.lower())

    def close(self) -> None:
        """Release a streaming answer's socket (a no-op for buffered answers)."""
        if self.raw is not None:
            self.raw.close()
        if self.connection is not None:
            self.connection.close()


def _describe_os_error(exc: BaseException) -> str:
    if isinstance(exc, ConnectionRefusedError) or getattr(exc, "errno", None) == errno.ECONNREFUSED:
        return "connection refused (is shearcelld running there? set --url or SHEARCELL_URL)"
    if isinstance(exc, socket.gaierror):
        return f"cannot resolve the host name ({exc.strerror or exc})"
    if isinstance(exc, (socket.timeout, TimeoutError)):
        return "timed out"
    if isinstance(exc, ConnectionResetError):
        return "connection reset by the daemon"
    if isinstance(exc, http.client.RemoteDisconnected):
        return "the daemon closed the connection without answering"
    return str(exc) or exc.__class__.__name__


class Transport:
    """Sends requests to one daemon; knows the base URL, the token and the timeout."""

    def __init__(self, base_url: str, token: Optional[str] = None, timeout: float = 30.0) -> None:
        if "://" not in base_url:
            base_url = "http://" + base_url
        parts = urllib.parse.urlsplit(base_url)
        try:
            port = parts.port
        except ValueError:  # "host:abc", or a port above 65535
            port = -1
        if parts.scheme not in ("http", "https") or not parts.hostname or port == -1:
            raise ValueError(f"not an http(s) URL: {base_url!r} (expected e.g. http://127.0.0.1:8080)")
        self.base_url = base_url.rstrip("/")
        self._scheme = parts.scheme
        self._host = parts.hostname
        self._port = port or (443 if parts.scheme == "https" else 80)
        self._prefix = parts.path.rstrip("/")
        self.token = token
        self.timeout = timeout

    def url(self, path: str, query: Optional[Mapping[str, Any]] = None) -> str:
        """The full URL of ``path``; ``None`` query values are left out."""
        return self.base_url + self._path(path, query)[len(self._prefix):]

    def _path(self, path: str, query: Optional[Mapping[str, Any]]) -> str:
        full = self._prefix + path
        if query:
            items = [(k, str(v)) for k, v in query.items() if v is not None]
            if items:
                full += "?" + urllib.parse.urlencode(items)
        return full

    def _connection(self, timeout: Optional[float]) -> http.client.HTTPConnection:
        if self._scheme == "https":
            return http.client.HTTPSConnection(
                self._host, self._port, timeout=timeout, context=ssl.create_default_context()
            )
        return http.client.HTTPConnection(self._host, self._port, timeout=timeout)

    def request(
        self,
        method: str,
        path: str,
        *,
        query: Optional[Mapping[str, Any]] = None,
        body: Union[None, bytes, JSONType] = None,
        headers: Optional[Mapping[str, str]] = None,
        stream: bool = False,
        timeout: Optional[float] = None,
    ) -> Response:
        """Send one request; raise the mapped ShearcellError for any status >= 400.

        ``body`` that is not bytes is sent as JSON. With ``stream=True`` the answer is
        returned unread (``Response.raw``) and the caller must ``close()`` it.
        """
        target = self._path(path, query)
        url = self.url(path, query)
        hdrs = {"User-Agent": _USER_AGENT, "Accept": "application/json"}
        if self.token:
            hdrs["Authorization"] = f"Bearer {self.token}"
        payload: Optional[bytes] = None
        if body is not None:
            if isinstance(body, (bytes, bytearray)):
                payload = bytes(body)
            else:
                payload = json.dumps(body, allow_nan=False).encode("utf-8")
            hdrs["Content-Type"] = "application/json"
        if headers:
            hdrs.update(headers)
        conn = self._connection(self.timeout if timeout is None else timeout)
        try:
            conn.request(method, target, body=payload, headers=hdrs)
            raw = conn.getresponse()
        except (OSError, http.client.HTTPException) as exc:
            conn.close()
            raise ConnectionFailed(
                f"cannot reach shearcelld at {self.base_url}: {_describe_os_error(exc)}", url=url
            ) from exc
        resp_headers = {k.lower(): v for k, v in raw.getheaders()}
        if raw.status >= 400 or not stream:
            try:
                data = raw.read()
            except (OSError, http.client.HTTPException) as exc:
                conn.close()
                raise ConnectionFailed(
                    f"lost the connection to shearcelld at {self.base_url} while reading "
                    f"the answer: {_describe_os_error(exc)}",
                    url=url,
                ) from exc
            finally:
                conn.close()
            if raw.status >= 400:
                raise error_from_response(
                    raw.status, raw.reason, resp_headers, data, method=method, url=url
                )
            return Response(raw.status, resp_headers, data)
        return Response(raw.status, resp_headers, b"", raw=raw, connection=conn)

    def json(self, method: str, path: str, **kw: Any) -> JSONType:
        """``request`` and decode the JSON answer."""
        return self.request(method, path, **kw).json()

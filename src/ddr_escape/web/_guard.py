"""The explorer server's guards: the headers of every answer, refusals, who may ask.

* :data:`SECURITY_HEADERS` go on every answer, the standard library's refusals and
  the I/O thread's own (:func:`canned`) included.
* :func:`allowed_hosts` and :func:`host_refusal`: a request whose ``Host`` (or
  ``Origin``) is not the server's own address is refused (403), so that a page
  from elsewhere that points its own name at this machine (DNS rebinding) cannot
  use the server.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from email.message import Message
from http import HTTPStatus
from typing import Any

from ._query import ApiError

__all__ = ["LOOPBACK_NAMES", "SECURITY_HEADERS", "allowed_hosts", "bracket", "canned",
           "host_refusal"]

SECURITY_HEADERS: dict[str, str] = {
    "Cache-Control": "no-store",
    "Content-Security-Policy": (
        "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
        "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    ),
    "X-Content-Type-Options": "nosniff",
}
"""Headers on every answer of the server: nothing cached, nothing loaded from outside the
server, no content type guessed."""

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "[::1]")
"""The names of this machine that a ``Host`` may give (with the served port)."""


def canned(status: int, message: str, extra: Mapping[str, str] | None = None) -> bytes:
    """A whole HTTP/1.0 answer with a JSON error body, for refusals made without a worker."""
    body = json.dumps({"error": message, "parameter": None, "status": int(status)},
                      separators=(",", ":")).encode("utf-8")
    lines = [f"HTTP/1.0 {int(status)} {HTTPStatus(status).phrase}",
             "Server: ddr-escape-explorer",
             "Content-Type: application/json; charset=utf-8",
             f"Content-Length: {len(body)}",
             "Connection: close"]
    lines += [f"{k}: {v}" for k, v in {**SECURITY_HEADERS, **(extra or {})}.items()]
    return ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1") + body


def bracket(host: str) -> str:
    """An IPv6 address in brackets, as in a URL or a ``Host`` header; other hosts as they are."""
    return f"[{host}]" if ":" in host and not host.startswith("[") else host


def allowed_hosts(bound: str, port: int, local: tuple[Any, ...] = ()) -> set[str]:
    """The ``Host`` values of a server bound to ``bound``:``port`` (lower case).

    The loopback names, the host it was bound to and the address the client connected
    to (``local``: a server bound to every interface is reached by the machine's own
    addresses), each with the port (and alone on port 80).
    """
    names = {*LOOPBACK_NAMES, bracket(bound.lower())}
    if local:
        ip = str(local[0]).lower()
        names.add(bracket(ip))
        if ip.startswith("::ffff:") and "." in ip:  # IPv4 on a dual-stack socket
            names.add(ip.removeprefix("::ffff:"))
    names.discard("")
    return {f"{n}:{port}" for n in names} | (names if port == 80 else set())


def host_refusal(headers: Message, allowed: set[str], url: str) -> ApiError | None:
    """A 400 (no ``Host``, or two) or a 403 (another address) for a request, else None."""
    hosts = headers.get_all("Host") or []
    if len(hosts) != 1:
        return ApiError("give one Host header, the server's address", None, 400)
    host = hosts[0].strip().lower()
    if host not in allowed:
        return ApiError(f"Host {host[:100]!r} is not this server's address ({url}); "
                        "refused (DNS rebinding)", None, 403)
    origins = headers.get_all("Origin") or []
    if any(o.strip().lower() not in {f"http://{h}" for h in allowed} for o in origins):
        return ApiError(f"Origin {origins[0][:100]!r} is not this server's address ({url}); "
                        "refused", None, 403)
    return None

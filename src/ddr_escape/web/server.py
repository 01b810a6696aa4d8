"""The explorer's HTTP server: the standard library's ``ThreadingHTTPServer``.

Routes (GET only; every other method answers 405):

* ``/`` — the page (``static/index.html``), whatever its query string: the page
  reads the state and the parameters from it;
* ``/static/NAME`` — the page's scripts, style sheet and icon, read from the
  package data (:data:`STATIC_FILES`; any other name answers 404);
* ``/api/...`` — the JSON API of :mod:`ddr_escape.web.api`.

Bad input answers 4xx with a JSON body ``{"error": message, "parameter": name,
"status": code}``; an unexpected failure answers 500 with one line, never a
traceback. Every answer says ``Cache-Control: no-store`` and carries a
Content-Security-Policy that lets the page load nothing from outside the server.
API answers carry ``Server-Timing: app;dur=MS``, the time spent computing them.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any
from urllib.parse import parse_qs, urlsplit

from .api import ENDPOINTS
from .query import MAX_QUERY_LENGTH, ApiError

__all__ = ["STATIC_FILES", "ExplorerHandler", "ExplorerServer", "make_server", "serve_in_thread"]

STATIC_FILES: dict[str, str] = {
    "index.html": "text/html; charset=utf-8",
    "explorer.css": "text/css; charset=utf-8",
    "app.js": "text/javascript; charset=utf-8",
    "api.js": "text/javascript; charset=utf-8",
    "view.js": "text/javascript; charset=utf-8",
    "reduced.js": "text/javascript; charset=utf-8",
    "realistic.js": "text/javascript; charset=utf-8",
    "player.js": "text/javascript; charset=utf-8",
    "contours.js": "text/javascript; charset=utf-8",
    "readouts.js": "text/javascript; charset=utf-8",
    "favicon.svg": "image/svg+xml",
}
"""The files under ``static/`` that the server serves, and their content types."""

_CSP = (
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
)


def _read_static(name: str) -> bytes:
    return resources.files(__package__).joinpath("static", name).read_bytes()


class ExplorerHandler(BaseHTTPRequestHandler):
    """Answers one request: the page, its static files or the JSON API."""

    server: ExplorerServer
    server_version = "ddr-escape-explorer"
    timeout = 30  # s: a client that stops sending is dropped, not waited for forever

    # ------------------------------------------------------------------ responses
    def _send(self, status: int, body: bytes, content_type: str,
              extra: dict[str, str] | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("Content-Security-Policy", _CSP)
        self.send_header("X-Content-Type-Options", "nosniff")
        for key, value in (extra or {}).items():
            self.send_header(key, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, payload: Any, extra: dict[str, str] | None = None) -> None:
        body = json.dumps(payload, allow_nan=False, separators=(",", ":")).encode("utf-8")
        self._send(status, body, "application/json; charset=utf-8", extra)

    def _error(self, error: ApiError) -> None:
        self._json(error.status, error.to_dict())

    # ------------------------------------------------------------------ methods
    def do_GET(self) -> None:  # noqa: N802 (the name http.server calls)
        """Route a GET request."""
        try:
            parts = urlsplit(self.path)
            if len(parts.query) > MAX_QUERY_LENGTH:
                raise ApiError(f"the query string must be at most {MAX_QUERY_LENGTH} "
                               "characters long", None, HTTPStatus.REQUEST_URI_TOO_LONG)
            path = parts.path
            if path in ("/", "/index.html"):
                self._send(200, self.server.static("index.html"), STATIC_FILES["index.html"])
            elif path.startswith("/static/"):
                name = path[len("/static/"):]
                if name not in STATIC_FILES:
                    raise ApiError(f"no such file: {path}", None, HTTPStatus.NOT_FOUND)
                self._send(200, self.server.static(name), STATIC_FILES[name])
            elif path == "/favicon.ico":
                self._send(204, b"", "image/x-icon")
            elif path in ENDPOINTS:
                self._api(path, parts.query)
            else:
                raise ApiError(f"no such path: {path}; the API is "
                               f"{', '.join(ENDPOINTS)}", None, HTTPStatus.NOT_FOUND)
        except ApiError as exc:
            self._error(exc)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client went away
        except Exception as exc:  # never a traceback to the client
            self.server.failures += 1
            self._json(500, {"error": f"internal error: {type(exc).__name__}: {exc}",
                             "parameter": None, "status": 500})

    def _api(self, path: str, query_string: str) -> None:
        try:
            pairs = parse_qs(query_string, keep_blank_values=True, strict_parsing=False,
                             max_num_fields=64)
        except ValueError:
            raise ApiError("too many query parameters (at most 64)") from None
        query: dict[str, str] = {}
        for name, values in pairs.items():
            if len(values) > 1:
                raise ApiError(f"{name} is given {len(values)} times; give it once", name)
            query[name] = values[0]
        start = time.perf_counter()
        try:
            payload = ENDPOINTS[path](query)
        except ApiError:
            raise
        except ValueError as exc:  # the library's validation, naming the parameter
            raise ApiError(str(exc)) from None
        ms = (time.perf_counter() - start) * 1e3
        self._json(200, payload, {"Server-Timing": f"app;dur={ms:.3f}"})

    def _not_allowed(self) -> None:
        self._json(405, {"error": f"method {self.command} is not allowed; use GET",
                         "parameter": None, "status": 405}, {"Allow": "GET"})

    do_POST = do_PUT = do_DELETE = do_PATCH = do_OPTIONS = do_HEAD = _not_allowed

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 (the base's name)
        """Log requests only when the server is verbose."""
        if self.server.verbose:
            super().log_message(format, *args)


class ExplorerServer(ThreadingHTTPServer):
    """The explorer's server: one thread per request, the static files read once.

    Parameters
    ----------
    address : (str, int)
        Host and port to bind; port 0 picks a free one (see :attr:`url`).
    verbose : bool
        Log every request on stderr.
    """

    daemon_threads = True
    allow_reuse_address = True
    request_queue_size = 256  # the listen backlog: a burst of clients waits, is not refused

    def __init__(self, address: tuple[str, int], verbose: bool = False) -> None:
        self.verbose = verbose
        self.failures = 0
        self._static: dict[str, bytes] = {name: _read_static(name) for name in STATIC_FILES}
        if ":" in str(address[0]):
            self.address_family = socket.AF_INET6  # an IPv6 host such as ::1
        super().__init__(address, ExplorerHandler)

    def static(self, name: str) -> bytes:
        """The bytes of a file of :data:`STATIC_FILES`."""
        return self._static[name]

    @property
    def url(self) -> str:
        """The page's address, e.g. ``http://127.0.0.1:8050/``."""
        host, port = self.server_address[:2]
        host = host if ":" not in str(host) else f"[{host}]"
        return f"http://{host}:{port}/"

    def warm_up(self) -> None:
        """Solve and play once, so that the first click does not pay for imports."""
        ENDPOINTS["/api/play"]({"x": "1.0", "y": "0.5"})
        ENDPOINTS["/api/play"]({"x": "1.0", "y": "0.5", "evader": "flee"})
        ENDPOINTS["/api/partition"]({})


def make_server(host: str = "127.0.0.1", port: int = 8050, *,
                verbose: bool = False) -> ExplorerServer:
    """A bound explorer server (not yet serving: call ``serve_forever``).

    Raises
    ------
    OSError
        If the address cannot be bound (the port is in use, the host unknown).
    """
    return ExplorerServer((host, port), verbose=verbose)


def serve_in_thread(
    host: str = "127.0.0.1", port: int = 0
) -> tuple[ExplorerServer, threading.Thread]:
    """Start a server in a daemon thread (port 0: a free one).

    Stop it with ``server.shutdown(); server.server_close()``.
    """
    server = make_server(host, port)
    thread = threading.Thread(target=server.serve_forever, name="ddr-escape-explorer",
                              daemon=True)
    thread.start()
    return server, thread

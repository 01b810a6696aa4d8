"""The explorer's HTTP server: the standard library's ``http.server``, with bounded work.

Routes (GET only; every other method answers 405 with a JSON body):

* ``/`` — the page (``static/index.html``), whatever its query string: the page
  reads the state and the parameters from it;
* ``/static/NAME`` — the page's scripts, style sheet and icon, read from the
  package data (:data:`STATIC_FILES`; any other name answers 404);
* ``/api/...`` — the JSON API of :mod:`ddr_escape.web._api`.

Bad input answers 4xx with a JSON body ``{"error": message, "parameter": name,
"status": code}``, and so do the standard library's own refusals (a malformed
request line, too many headers); an unexpected failure answers 500 with one
line, never a traceback. Every answer says ``Cache-Control: no-store``,
``X-Content-Type-Options: nosniff`` and carries a Content-Security-Policy that
lets the page load nothing from outside the server. API answers carry
``Server-Timing: app;dur=MS``, the time spent computing them.

A request whose ``Host`` (or ``Origin``, when the browser sends one) is not the
server's own address — ``localhost``, ``127.0.0.1`` or ``[::1]`` with the served
port, the host the server was bound to, or the address the client connected to —
answers 403: a page from elsewhere that points its own name at this machine (DNS
rebinding) cannot use the server.

Connections, lanes and limits are :mod:`ddr_escape.web._connections`'s: one I/O
thread, a fixed number of workers in lanes (:data:`LANE_OF_PATH`), 503 with
``Retry-After`` when a lane is full.
"""

from __future__ import annotations

import io
import json
import socket
import socketserver
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler
from importlib import resources
from typing import Any
from urllib.parse import parse_qs, urlsplit

from ._api import ENDPOINTS
from ._compute import Computer, compute, fine_switching
from ._connections import ConnectionLoop
from ._guard import SECURITY_HEADERS, allowed_hosts, bracket, host_refusal
from ._query import MAX_QUERY_LENGTH, ApiError

__all__ = ["LANE_OF_PATH", "STATIC_FILES", "ExplorerHandler", "ExplorerServer", "lane_of",
           "make_server", "serve_in_thread"]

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

LANE_OF_PATH: dict[str, str] = {
    "/api/solve": "solve",
    "/api/play": "work",
    "/api/heatmap": "work",
    "/api/partition": "work",
}
"""The lane (:data:`~ddr_escape.model._policy.SERVER_LANES`) of each path that computes;
every other request (the page, its files, ``/api/config``, refusals) is ``fast``."""


def _route_path(target: str) -> str:
    """The path the handler routes on, from a request's target (as ``http.server`` reads it)."""
    if target.startswith("//"):
        target = "/" + target.lstrip("/")
    return urlsplit(target).path


def lane_of(request_line: bytes) -> str:
    """The lane of a request, from its first line: the one its handler will route it to."""
    words = str(request_line, "iso-8859-1").rstrip("\r\n").split()
    if 2 <= len(words) <= 3 and words[0] == "GET":
        return LANE_OF_PATH.get(_route_path(words[1]), "fast")
    return "fast"


def _read_static(name: str) -> bytes:
    return resources.files(__package__).joinpath("static", name).read_bytes()


class ExplorerHandler(BaseHTTPRequestHandler):
    """Answers one request: the page, its static files or the JSON API.

    It runs on a worker of the server's lanes and never touches the socket: its
    ``request`` is the pair (the request's line and headers, the address the client
    connected to), and the answer is left in ``wfile`` (a buffer) for the I/O thread.
    """

    server: ExplorerServer
    server_version = "ddr-escape-explorer"
    default_request_version = "HTTP/1.0"  # the version of answers to unparsable requests

    def setup(self) -> None:
        """Read from the request's bytes, write to a buffer."""
        head, self.local_address = self.request
        self.rfile = io.BytesIO(head)
        self.wfile = io.BytesIO()

    def handle(self) -> None:
        """Answer the one request of the connection."""
        self.close_connection = True
        self.handle_one_request()

    def finish(self) -> None:
        """Keep the buffer: the I/O thread sends it."""

    def parse_request(self) -> bool:
        """The standard parse, refusing HTTP/0.9 (its answers have no headers)."""
        if not super().parse_request():
            return False
        if len(self.requestline.split()) == 2:
            self.send_error(HTTPStatus.BAD_REQUEST, "HTTP/0.9 requests are not served; "
                            "give the version, e.g. GET / HTTP/1.1")
            return False
        return True

    # ------------------------------------------------------------------ responses
    def _send(self, status: int, body: bytes, content_type: str,
              extra: dict[str, str] | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Connection", "close")
        for key, value in {**SECURITY_HEADERS, **(extra or {})}.items():
            self.send_header(key, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, payload: Any, extra: dict[str, str] | None = None) -> None:
        body = json.dumps(payload, allow_nan=False, separators=(",", ":")).encode("utf-8")
        self._send(status, body, "application/json; charset=utf-8", extra)

    def _error(self, error: ApiError) -> None:
        self._json(error.status, error.to_dict())

    def send_error(self, code: int, message: str | None = None,
                   explain: str | None = None) -> None:
        """The standard library's refusals, as JSON with this server's headers.

        A method without a ``do_`` function (the library's 501) answers 405.
        """
        if code == HTTPStatus.NOT_IMPLEMENTED and self.command:
            self._not_allowed()
            return
        self.log_error("code %d, message %s", code, message)
        self.close_connection = True
        text = message or HTTPStatus(code).phrase
        self._json(int(code), {"error": text if explain is None else f"{text}: {explain}",
                               "parameter": None, "status": int(code)})

    # ------------------------------------------------------------------ methods
    def _refusal(self) -> ApiError | None:
        """A 400 or 403 if the request's Host or Origin is not this server's address."""
        return host_refusal(self.headers, self.server.allowed_hosts(self.local_address),
                            self.server.url)

    def do_GET(self) -> None:  # noqa: N802 (the name http.server calls)
        """Route a GET request."""
        try:
            refusal = self._refusal()
            if refusal is not None:
                raise refusal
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
        except Exception as exc:  # never a traceback to the client
            self.server.failed(exc)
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
        lane = LANE_OF_PATH.get(path)
        try:
            body, ms = (compute(path, query) if lane is None
                        else self.server.computers[lane].call(path, query))
        except ApiError:
            raise
        except ValueError as exc:  # the library's validation, naming the parameter
            head = str(exc).split(" ", 1)[0]
            raise ApiError(str(exc), head if head in query else None) from None
        self._send(200, body, "application/json; charset=utf-8",
                   {"Server-Timing": f"app;dur={ms:.3f}"})

    def _not_allowed(self) -> None:
        refusal = self._refusal() if getattr(self, "headers", None) is not None else None
        if refusal is not None:
            self._error(refusal)
            return
        self._json(405, {"error": f"method {self.command} is not allowed; use GET",
                         "parameter": None, "status": 405}, {"Allow": "GET"})

    do_POST = do_PUT = do_DELETE = do_PATCH = do_OPTIONS = do_HEAD = _not_allowed

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 (the base's name)
        """Log requests only when the server is verbose."""
        if self.server.verbose:
            super().log_message(format, *args)


class ExplorerServer(socketserver.TCPServer):
    """The explorer's server: one I/O thread, bounded lanes of workers, the files read once.

    Parameters
    ----------
    address : (str, int)
        Host and port to bind; port 0 picks a free one (see :attr:`url`).
    verbose : bool
        Log every request on stderr.
    processes : bool
        Compute in worker processes, one per computing worker
        (:class:`~ddr_escape.web._compute.Computer`), instead of on the lanes' threads.
    **limits
        Limits of :class:`~ddr_escape.web._connections.ConnectionLoop` (``lanes``,
        ``max_connections``, ``head_timeout``, ``evict_after``, ...), by default those of
        :mod:`ddr_escape.model._policy` (``SERVER_*``).
    """

    allow_reuse_address = True
    request_queue_size = 512  # the listen backlog: a burst of clients waits to be accepted

    def __init__(self, address: tuple[str, int], verbose: bool = False, *,
                 processes: bool = False, **limits: Any) -> None:
        self.verbose = verbose
        self.failures = 0
        self._lock = threading.Lock()
        self.host = str(address[0]).lower()
        self._static: dict[str, bytes] = {name: _read_static(name) for name in STATIC_FILES}
        if ":" in self.host:
            self.address_family = socket.AF_INET6  # an IPv6 host such as ::1
        super().__init__(address, ExplorerHandler)
        try:
            self.loop = ConnectionLoop(self.socket, self._answer, lane_of,
                                       on_failure=self.failed, **limits)
        except BaseException:
            super().server_close()
            raise
        self.computers = {lane: Computer(processes, threads)
                          for lane, (threads, _) in self.loop.lanes.items()
                          if lane in LANE_OF_PATH.values()}

    def _answer(self, head: bytes, client: tuple[Any, ...], local: tuple[Any, ...]) -> bytes:
        handler = ExplorerHandler((head, local), client, self)
        return handler.wfile.getvalue()

    def failed(self, exc: BaseException) -> None:
        """Count a request that ended in an internal error (500)."""
        with self._lock:
            self.failures += 1

    def serve_forever(self, poll_interval: float = 0.5) -> None:
        """Serve until :meth:`shutdown` (or Ctrl-C in the thread that runs it).

        While it serves, the interpreter's switch interval is
        :data:`~ddr_escape.model._policy.SERVER_SWITCH_INTERVAL` (restored when the last
        server of the process stops): the I/O thread gets the GIL back quickly from a
        computing worker.
        """
        fine_switching(True)
        try:
            self.loop.serve_forever(poll_interval)
        finally:
            fine_switching(False)

    def shutdown(self) -> None:
        """Stop :meth:`serve_forever` and wait until it has returned."""
        self.loop.shutdown()

    def server_close(self) -> None:
        """Stop serving, stop the workers and close the listening socket."""
        loop = getattr(self, "loop", None)  # None when binding failed (TCPServer closes then)
        if loop is not None:
            loop.shutdown()
            loop.close()
            for computer in self.computers.values():
                computer.close()
        super().server_close()

    def static(self, name: str) -> bytes:
        """The bytes of a file of :data:`STATIC_FILES`."""
        return self._static[name]

    @property
    def url(self) -> str:
        """The page's address, e.g. ``http://127.0.0.1:8050/``."""
        host, port = self.server_address[:2]
        return f"http://{bracket(str(host))}:{port}/"

    def allowed_hosts(self, local: tuple[Any, ...] = ()) -> set[str]:
        """The ``Host`` values of this server (:func:`~ddr_escape.web._guard.allowed_hosts`)."""
        return allowed_hosts(self.host, self.server_address[1], local)

    def warm_up(self) -> None:
        """Solve and play once, so that the first click does not pay for imports.

        With worker processes, starts them and warms them up. It gives up quietly if the
        server closes meanwhile (``ddr-escape explore`` warms up in the background).
        """
        try:
            for query in ({"x": "1.0", "y": "0.5"},
                          {"x": "1.0", "y": "0.5", "evader": "flee"}):
                self._computer("/api/play").call("/api/play", query)
            self._computer("/api/partition").call("/api/partition", {})
            self._computer("/api/solve").call("/api/solve", {"x": "1.0", "y": "0.5"})
        except Exception:  # noqa: BLE001 (closed while warming up: nothing to warm)
            if not any(c.closed for c in self.computers.values()):
                raise

    def _computer(self, path: str) -> Computer:
        return self.computers.get(LANE_OF_PATH[path]) or Computer()


def make_server(host: str = "127.0.0.1", port: int = 8050, *,
                verbose: bool = False, processes: bool = True) -> ExplorerServer:
    """A bound explorer server (not yet serving: call ``serve_forever``).

    It computes in worker processes unless ``processes=False``
    (:class:`ExplorerServer`); :func:`serve_in_thread` computes on its own threads.

    Raises
    ------
    OSError
        If the address cannot be bound (the port is in use, the host unknown).
    """
    return ExplorerServer((host, port), verbose=verbose, processes=processes)


def serve_in_thread(
    host: str = "127.0.0.1", port: int = 0, *, processes: bool = False
) -> tuple[ExplorerServer, threading.Thread]:
    """Start a server in a daemon thread (port 0: a free one).

    It computes on its lanes' threads, in this process, unless ``processes=True``.
    Stop it with ``server.shutdown(); server.server_close()``.
    """
    server = make_server(host, port, processes=processes)
    thread = threading.Thread(target=server.serve_forever, name="ddr-escape-explorer",
                              daemon=True)
    thread.start()
    return server, thread

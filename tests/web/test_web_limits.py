"""The explorer server's limits, on real servers on free loopback ports, with raw sockets.

Issue 23, item 3: bounded lanes of workers (503 with ``Retry-After`` when one is
full, cheap requests never behind expensive ones), a cap on open connections that
holds the threads bounded (slowloris), ``Host`` and ``Origin`` checked (403: DNS
rebinding), 405 JSON for every other method, and the security headers on every
answer, the standard library's refusals included.

A request is made to wait, where a test needs it, by an endpoint that blocks on an
event the test sets: no test depends on the machine's speed.
"""

from __future__ import annotations

import http.client
import json
import socket
import sys
import threading
import time
from contextlib import contextmanager

import pytest

from ddr_escape.model import _policy as policy
from ddr_escape.web import _api as web_api
from ddr_escape.web._guard import allowed_hosts
from ddr_escape.web._server import LANE_OF_PATH, ExplorerServer, lane_of

SECURITY = {"cache-control": "no-store", "x-content-type-options": "nosniff"}


@contextmanager
def running(**limits):
    """A server on a free loopback port, serving in a thread, with the given limits."""
    srv = ExplorerServer(("127.0.0.1", 0), **limits)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        yield srv
    finally:
        srv.shutdown()
        srv.server_close()
        thread.join(timeout=10)
    assert not thread.is_alive()


@pytest.fixture(scope="module")
def server():
    with running() as srv:
        yield srv
    assert srv.failures == 0


def connect(srv, rcvbuf: int | None = None) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    if rcvbuf is not None:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    sock.settimeout(60)
    sock.connect(srv.server_address[:2])
    return sock


def host_of(srv) -> str:
    return f"127.0.0.1:{srv.server_address[1]}"


def get(path: str, host: str, extra: str = "") -> bytes:
    return f"GET {path} HTTP/1.1\r\nHost: {host}\r\n{extra}\r\n".encode("latin-1")


def answer(sock: socket.socket, method: str = "GET"):
    """(status, lower-case headers, body: JSON or bytes) of the answer on ``sock``."""
    resp = http.client.HTTPResponse(sock, method=method)
    resp.begin()
    body = resp.read()
    sock.close()
    headers = {k.lower(): v for k, v in resp.getheaders()}
    if headers.get("content-type", "").startswith("application/json") and method != "HEAD":
        return resp.status, headers, json.loads(body)
    return resp.status, headers, body


def raw(srv, data: bytes):
    sock = connect(srv)
    sock.sendall(data)
    return answer(sock, data.split(b" ", 1)[0].decode("latin-1"))


def secure(headers: dict[str, str]) -> bool:
    return (all(headers.get(k) == v for k, v in SECURITY.items())
            and "default-src 'none'" in headers.get("content-security-policy", ""))


@contextmanager
def blocking_endpoint(path: str):
    """``path`` answers only once the test sets ``release``; ``started`` is set on entry."""
    started, release = threading.Event(), threading.Event()
    original = web_api.ENDPOINTS[path]

    def wait(query):
        started.set()
        assert release.wait(120)
        return {"waited": True}

    web_api.ENDPOINTS[path] = wait
    try:
        yield started, release
    finally:
        release.set()
        web_api.ENDPOINTS[path] = original


def wait_until(condition, what: str) -> None:
    """Wait for the server to reach a state (a generous deadline: a hang fails, not a slow run)."""
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.005)
    raise AssertionError(f"never: {what}")


# ---------------------------------------------------------------------- headers, methods
def test_every_answer_carries_the_security_headers(server):
    h = host_of(server)
    cases = {
        get("/", h): 200,
        get("/static/app.js", h): 200,
        get("/api/config", h): 200,
        get("/api/solve?x=9&y=0", h): 400,
        get("/nothing", h): 404,
        b"POST /api/solve HTTP/1.1\r\nHost: " + h.encode() + b"\r\n\r\n": 405,
        b"BREW /pot HTTP/1.1\r\nHost: " + h.encode() + b"\r\n\r\n": 405,  # library's 501
        b"GET / HTTP/9.0\r\n\r\n": 505,  # the library's own refusals, as JSON
        b"NONSENSE\r\n\r\n": 400,
        b"GET /\r\n\r\n": 400,  # HTTP/0.9: its answers would have no headers at all
        get("/", h, "".join(f"X-{k}: 1\r\n" for k in range(120))): 431,
        get("/?" + "a" * 20_000, h): 431,
        get("/", "evil.example"): 403,
    }
    for request, status in cases.items():
        got, headers, data = raw(server, request)
        assert got == status, (request[:60], got, data)
        assert secure(headers), (request[:60], headers)
        if status >= 400:
            assert headers["content-type"].startswith("application/json"), request[:60]
            assert data["status"] == status and data["error"], data
            assert "<html" not in json.dumps(data).lower()


@pytest.mark.parametrize("method", ["POST", "PUT", "DELETE", "PATCH", "OPTIONS", "HEAD",
                                    "TRACE", "CONNECT", "BREW"])
def test_every_other_method_is_a_405_in_json(server, method):
    status, headers, data = raw(server, f"{method} /api/solve?x=1&y=0 HTTP/1.1\r\n"
                                        f"Host: {host_of(server)}\r\n\r\n".encode())
    assert status == 405 and headers["allow"] == "GET"
    if method != "HEAD":  # a HEAD answer has no body
        assert data == {"error": f"method {method} is not allowed; use GET",
                        "parameter": None, "status": 405}


def test_a_refused_body_does_not_reset_the_answer(server):
    """The server does not read a body it did not ask for, yet the client gets the 405."""
    body = b"x" * 300_000
    sock = connect(server)
    sock.sendall(f"POST /api/play HTTP/1.1\r\nHost: {host_of(server)}\r\n"
                 f"Content-Length: {len(body)}\r\n\r\n".encode() + body)
    status, _, data = answer(sock)
    assert status == 405 and data["status"] == 405


# ---------------------------------------------------------------------- Host and Origin
def test_host_and_origin_must_be_the_servers_address(server):
    port = server.server_address[1]
    for host in (f"127.0.0.1:{port}", f"localhost:{port}", f"LOCALHOST:{port}",
                 f"[::1]:{port}"):
        status, _, data = raw(server, get("/api/config", host))
        assert status == 200, (host, data)
    for host in ("evil.example", f"evil.example:{port}", "127.0.0.1", f"127.0.0.1:{port + 1}",
                 f"localhost.evil.example:{port}", f"127.0.0.1:{port}@evil.example"):
        status, _, data = raw(server, get("/api/config", host))
        assert status == 403 and "DNS rebinding" in data["error"], (host, data)
    status, _, data = raw(server, get("/api/config", f"localhost:{port}",
                                      f"Origin: http://localhost:{port}\r\n"))
    assert status == 200
    for origin in ("http://evil.example", f"http://evil.example:{port}", "null",
                   f"https://localhost:{port}"):
        status, _, data = raw(server, get("/api/config", f"localhost:{port}",
                                          f"Origin: {origin}\r\n"))
        assert status == 403 and "Origin" in data["error"], (origin, data)
    # the page's own API calls (a browser sends its Host; the play costs a worker)
    status, _, data = raw(server, get("/api/play?x=1&y=0.5", "evil.example:80"))
    assert status == 403


def test_the_hosts_of_a_server_bound_to_every_interface():
    hosts = allowed_hosts("0.0.0.0", 8050, ("192.168.1.5", 8050))
    assert {"localhost:8050", "127.0.0.1:8050", "[::1]:8050", "192.168.1.5:8050"} <= hosts
    assert "192.168.1.6:8050" not in hosts and "localhost" not in hosts
    hosts = allowed_hosts("::", 8050, ("::ffff:192.168.1.5", 8050, 0, 0))
    assert {"192.168.1.5:8050", "[::ffff:192.168.1.5]:8050"} <= hosts
    assert {"localhost", "localhost:80"} <= allowed_hosts("127.0.0.1", 80)  # the default port
    assert allowed_hosts("MyHost.Local", 9000) >= {"myhost.local:9000"}


def test_a_missing_or_doubled_host_is_a_400(server):
    status, _, data = raw(server, b"GET /api/config HTTP/1.0\r\n\r\n")
    assert status == 400 and "Host" in data["error"]
    h = host_of(server)
    status, _, data = raw(server, get("/api/config", h, f"Host: {h}\r\n"))
    assert status == 400 and "one Host" in data["error"]


def test_the_bound_host_and_an_ipv6_loopback_are_accepted():
    if not socket.has_ipv6:
        pytest.skip("no IPv6 on this machine")
    try:
        srv = ExplorerServer(("::1", 0))
    except OSError:
        pytest.skip("::1 cannot be bound here")
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        port = srv.server_address[1]
        assert srv.url == f"http://[::1]:{port}/"
        for host, status in ((f"[::1]:{port}", 200), (f"localhost:{port}", 200),
                             (f"[::2]:{port}", 403)):
            conn = http.client.HTTPConnection("::1", port, timeout=60)
            conn.putrequest("GET", "/api/config", skip_host=True)
            conn.putheader("Host", host)
            conn.endheaders()
            assert conn.getresponse().status == status, host
            conn.close()
    finally:
        srv.shutdown()
        srv.server_close()


# ---------------------------------------------------------------------- lanes
def test_lanes_route_as_the_handler_does():
    # every endpoint that computes has a computing lane: only the config is "fast"
    assert set(web_api.ENDPOINTS) - set(LANE_OF_PATH) == {"/api/config"}
    assert lane_of(b"GET /api/play?x=1&y=0 HTTP/1.1\r") == "work"
    assert lane_of(b"GET //api/heatmap?n=3 HTTP/1.1") == "work"  # the handler's "//" -> "/"
    assert lane_of(b"GET http://localhost:8050/api/partition HTTP/1.1") == "work"
    assert lane_of(b"GET /api/solve?x=1&y=0 HTTP/1.0") == "solve"
    for line in (b"GET /api/config HTTP/1.1", b"GET / HTTP/1.1", b"GET /static/app.js HTTP/1.1",
                 b"POST /api/play HTTP/1.1", b"GET /api/play x HTTP/1.1", b"", b"\xff\xfe"):
        assert lane_of(line) == "fast", line


def test_a_full_lane_is_a_503_and_cheap_requests_do_not_wait():
    with running(lanes={"fast": (1, 8), "solve": (1, 8), "work": (1, 1)}) as srv, \
            blocking_endpoint("/api/play") as (started, release):
        h = host_of(srv)
        first = connect(srv)
        first.sendall(get("/api/play?x=1&y=0", h))
        assert started.wait(120)  # the work lane's one worker is busy...
        second = connect(srv)
        second.sendall(get("/api/play?x=1&y=0", h))
        wait_until(lambda: srv.loop.queues["work"].qsize() == 1, "the second play queued")
        status, headers, data = raw(srv, get("/api/heatmap?n=4", h))  # ...and its queue full
        assert status == 503 and headers["retry-after"] == "1" and secure(headers)
        assert data["status"] == 503 and "busy" in data["error"]
        # while every play waits, the page, its files, the config and one state are served
        for path in ("/", "/static/api.js", "/api/config", "/api/solve?x=1&y=0"):
            assert raw(srv, get(path, h))[0] == 200, path
        release.set()
        for sock in (first, second):
            status, _, data = answer(sock)
            assert status == 200 and data == {"waited": True}
        assert raw(srv, get("/api/heatmap?n=4", h))[0] == 200  # the lane is free again
        assert srv.loop.counts["busy"] == 1


def test_a_client_that_does_not_read_holds_no_worker():
    """The I/O thread writes the answers: a worker is free once its answer is computed."""
    with running(lanes={"fast": (1, 8), "solve": (1, 8), "work": (1, 1)}) as srv:
        # small socket buffers (accepted sockets inherit the listener's), so that the
        # kernel cannot take a whole answer: it waits in the server for the client to read
        srv.socket.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 4096)
        h = host_of(srv)
        idle = []
        for k in range(3):  # three 400 x 400 heat maps (850 kB each) nobody reads
            sock = connect(srv, rcvbuf=4096)
            sock.sendall(get(f"/api/heatmap?n=400&rho_v=0.{k + 1}", h))
            idle.append(sock)
            wait_until(lambda: srv.loop.queues["work"].qsize() == 0
                       and sum(r.state == "writing" for r in srv.loop._open.values()) == k + 1,  # noqa: B023
                       "the heat map computed, its answer waiting to be read")
        status, _, data = raw(srv, get("/api/heatmap?n=10", h))
        assert status == 200 and data["n"] == 10
        status, _, data = answer(idle[0])  # and the slow reader gets all of it
        assert status == 200 and data["n"] == 400
        for sock in idle[1:]:
            sock.close()


# ---------------------------------------------------------------------- connections
def test_idle_connections_hold_no_thread_and_the_oldest_is_dropped():
    """Slowloris: 60 silent sockets on a server capped at 16; a real request is served."""
    with running(max_connections=16, evict_after=0.0) as srv:
        threads = threading.active_count()
        silent = [connect(srv) for _ in range(60)]
        for sock in silent[:30]:
            sock.sendall(b"GET / HTTP/1.1\r\nHost: ")  # a head that never ends
        status, _, data = raw(srv, get("/api/config", host_of(srv)))
        assert status == 200 and "game" in data
        assert threading.active_count() == threads  # no thread per connection
        assert srv.loop.open_connections <= 16
        wait_until(lambda: srv.loop.counts["evicted"] >= 45, "the oldest silent ones dropped")
        for sock in silent[:40]:  # dropped: the server closed them
            sock.settimeout(60)
            try:
                assert sock.recv(100) == b""
            except ConnectionResetError:
                pass
        for sock in silent:
            sock.close()


def test_young_connections_are_not_dropped_for_new_ones():
    """At the cap, a connection younger than evict_after stays; the new one is a 503."""
    with running(max_connections=4, evict_after=60.0) as srv:
        silent = [connect(srv) for _ in range(4)]
        wait_until(lambda: srv.loop.open_connections == 4, "four accepted")
        for _ in range(3):
            status, headers, data = raw(srv, get("/api/config", host_of(srv)))
            assert status == 503 and headers["retry-after"] == "1" and secure(headers)
            assert "4 open connections" in data["error"]
        assert srv.loop.counts["evicted"] == 0 and srv.loop.counts["refused"] == 3
        silent[0].sendall(get("/api/config", host_of(srv)))  # still open, still served
        assert answer(silent[0])[0] == 200
        wait_until(lambda: srv.loop.open_connections <= 3, "the answered one closed")
        assert raw(srv, get("/api/config", host_of(srv)))[0] == 200
        for sock in silent[1:]:
            sock.close()


def test_when_every_connection_is_being_answered_a_new_one_is_a_503():
    with running(max_connections=2, lanes={"fast": (1, 4), "solve": (1, 4),
                                           "work": (1, 1)}) as srv, \
            blocking_endpoint("/api/partition") as (started, release):
        h = host_of(srv)
        first, second = connect(srv), connect(srv)
        first.sendall(get("/api/partition", h))
        assert started.wait(120)
        second.sendall(get("/api/partition", h))
        wait_until(lambda: srv.loop.queues["work"].qsize() == 1, "the second one queued")
        status, headers, data = raw(srv, get("/api/config", h))
        assert status == 503 and headers["retry-after"] == "1" and secure(headers)
        assert "2 open connections" in data["error"]
        release.set()
        assert answer(first)[0] == 200 and answer(second)[0] == 200
        wait_until(lambda: srv.loop.open_connections == 0, "both closed")
        assert raw(srv, get("/api/config", h))[0] == 200


def test_a_head_that_never_ends_is_a_408():
    with running(head_timeout=0.3) as srv:
        sock = connect(srv)
        sock.sendall(b"GET /api/config HTTP/1.1\r\nHost: ")
        status, headers, data = answer(sock)  # the I/O timeout, not a limit on results
        assert status == 408 and secure(headers) and "0.3 s" in data["error"]
        assert srv.loop.counts["timed_out"] == 1


def test_the_switch_interval_is_fine_only_while_serving():
    before = sys.getswitchinterval()
    with running() as first:
        wait_until(lambda: sys.getswitchinterval() == policy.SERVER_SWITCH_INTERVAL, "set")
        with running():
            assert raw(first, get("/api/config", host_of(first)))[0] == 200
        assert sys.getswitchinterval() == policy.SERVER_SWITCH_INTERVAL  # one still serves
    assert sys.getswitchinterval() == before

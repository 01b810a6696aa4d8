"""The explorer server's connections: one I/O thread, and lanes of worker threads.

One thread (the one that runs :meth:`ConnectionLoop.serve_forever`) owns every
socket. It accepts connections, reads each request's line and headers without
blocking, hands the request to its lane, and writes the answer back without
blocking. Worker threads never touch a socket: they turn the bytes of a request
into the bytes of its answer. So a slow or silent client costs a file descriptor
and a buffer, never a thread, and the number of threads is fixed when the server
starts: one for I/O plus the lanes' workers.

* **Lanes.** Each lane (:data:`~ddr_escape.model._policy.SERVER_LANES`) has a fixed
  number of workers and a bounded queue; a request whose lane's queue is full is
  answered ``503`` with ``Retry-After`` at once. Cheap requests have their own lane,
  so they never wait behind expensive ones.
* **Connections.** At most :data:`~ddr_escape.model._policy.SERVER_MAX_CONNECTIONS`
  are open. A new one beyond drops the connection that has waited longest for its
  request (a "slowloris" socket); if every open connection is being answered, the
  new one is answered ``503``.
* **I/O limits.** A request line and headers longer than
  :data:`~ddr_escape.model._policy.SERVER_MAX_HEAD` bytes are answered ``431``; a
  connection that has not sent them within
  :data:`~ddr_escape.model._policy.SERVER_HEAD_TIMEOUT` seconds is answered ``408``
  and closed, and one that does not read its answer within
  :data:`~ddr_escape.model._policy.SERVER_WRITE_TIMEOUT` seconds is closed. These
  are limits on I/O: no answer's content depends on a clock.

Every connection carries one request (HTTP/1.0: ``Connection: close``); after the
answer the server shuts its side and reads what the client still sends for a
moment (a body it did not ask for), so that the client gets the answer rather
than a reset.
"""

from __future__ import annotations

import queue
import selectors
import socket
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..model import _policy as policy
from ._guard import canned

__all__ = ["ConnectionLoop", "Request"]

_LINGER = 2.0  # s: how long the server reads (and drops) what a client sends after its answer
_LINGER_BYTES = 1 << 20  # and at most this much of it
_READ = 65_536


@dataclass(eq=False)
class Request:
    """One connection and its request: what a worker is given."""

    sock: socket.socket
    client: tuple[Any, ...]
    local: tuple[Any, ...]
    deadline: float
    head: bytearray = field(default_factory=bytearray)
    state: str = "head"  # head -> queued -> writing -> lingering
    out: memoryview | None = None
    drained: int = 0
    arrived: float = 0.0
    refusal: bool = False


class ConnectionLoop:
    """The I/O loop and the lanes of one listening socket.

    Parameters
    ----------
    listener : socket.socket
        A bound, listening socket.
    answer : callable
        ``answer(head, client, local) -> bytes``: the whole answer to a request
        whose line and headers are ``head``; runs on a worker of the request's lane.
    lane_of : callable
        ``lane_of(request_line) -> str``: the lane (a key of ``lanes``) of a request.
    lanes : mapping
        Lane name to (worker threads, most queued requests).
    on_failure : callable
        Called (on the worker) when ``answer`` raises; the client gets a 500.
    """

    def __init__(self, listener: socket.socket, answer: Callable[[bytes, tuple, tuple], bytes],
                 lane_of: Callable[[bytes], str], *,
                 lanes: Mapping[str, tuple[int, int]] | None = None,
                 max_connections: int = policy.SERVER_MAX_CONNECTIONS,
                 max_head: int = policy.SERVER_MAX_HEAD,
                 head_timeout: float = policy.SERVER_HEAD_TIMEOUT,
                 write_timeout: float = policy.SERVER_WRITE_TIMEOUT,
                 retry_after: int = policy.SERVER_RETRY_AFTER,
                 evict_after: float = policy.SERVER_EVICT_AFTER,
                 on_failure: Callable[[BaseException], None] | None = None) -> None:
        self.listener = listener
        self.answer = answer
        self.lane_of = lane_of
        self.max_connections = max_connections
        self.max_head = max_head
        self.head_timeout = head_timeout
        self.write_timeout = write_timeout
        self.retry_after = retry_after
        self.evict_after = evict_after
        self._refusals = 0  # connections open only to be answered 503
        self.on_failure = on_failure
        self.counts: dict[str, int] = {"accepted": 0, "evicted": 0, "refused": 0,
                                       "busy": 0, "timed_out": 0}
        self._open: dict[socket.socket, Request] = {}  # in order of arrival
        self._done: queue.SimpleQueue[tuple[Request, bytes]] = queue.SimpleQueue()
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._stop = threading.Event()
        self._stopped = threading.Event()
        self._stopped.set()
        self.queues: dict[str, queue.Queue[Request | None]] = {}
        self.workers: list[threading.Thread] = []
        self.lanes = dict(lanes or policy.SERVER_LANES)
        for name, (threads, size) in self.lanes.items():
            q: queue.Queue[Request | None] = queue.Queue(maxsize=size)
            self.queues[name] = q
            for k in range(threads):
                t = threading.Thread(target=self._work, args=(q,), daemon=True,
                                     name=f"ddr-escape-explorer-{name}-{k}")
                t.start()
                self.workers.append(t)

    # ------------------------------------------------------------------ workers
    def _work(self, lane: queue.Queue[Request | None]) -> None:
        while (req := lane.get()) is not None:
            try:
                out = self.answer(bytes(req.head), req.client, req.local)
            except BaseException as exc:  # noqa: BLE001 (never a traceback to the client)
                if self.on_failure is not None:
                    self.on_failure(exc)
                out = canned(500, f"internal error: {type(exc).__name__}")
            self._done.put((req, out))
            self._wake()

    def _wake(self) -> None:
        try:
            self._wake_w.send(b"\0")
        except OSError:  # full (the loop is awake already) or closed
            pass

    # ------------------------------------------------------------------ the loop
    def serve_forever(self, poll_interval: float = 0.5) -> None:
        """Serve until :meth:`shutdown`."""
        self._stop.clear()
        self._stopped.clear()
        self.listener.setblocking(False)
        sel = selectors.DefaultSelector()
        sel.register(self.listener, selectors.EVENT_READ, "accept")
        sel.register(self._wake_r, selectors.EVENT_READ, "wake")
        self._sel = sel
        next_sweep = 0.0
        try:
            while not self._stop.is_set():
                for key, _events in sel.select(poll_interval):
                    if key.data == "accept":
                        self._accept()
                    elif key.data == "wake":
                        self._drain_wake()
                    elif key.data.state in ("head", "lingering"):
                        self._read(key.data)
                    elif key.data.state == "writing":
                        self._write(key.data)
                self._collect()
                now = time.monotonic()
                if now >= next_sweep:
                    self._sweep(now)
                    next_sweep = now + 0.25
        finally:
            for req in list(self._open.values()):
                self._close(req)
            sel.close()
            self._stopped.set()

    def shutdown(self) -> None:
        """Stop :meth:`serve_forever` and wait until it has returned."""
        self._stop.set()
        self._wake()
        self._stopped.wait()

    def close(self) -> None:
        """Stop the workers and close the loop's own sockets (after :meth:`shutdown`)."""
        for name, q in self.queues.items():
            while True:  # their connections are closed: drop what was queued
                try:
                    q.get_nowait()
                except queue.Empty:
                    break
            for _ in range(self.lanes[name][0]):
                q.put(None)
        for t in self.workers:
            t.join(timeout=5)
        self._wake_r.close()
        self._wake_w.close()

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(4096):
                pass
        except OSError:
            pass

    @property
    def open_connections(self) -> int:
        """How many connections are open now."""
        return len(self._open)

    # ------------------------------------------------------------------ events
    def _accept(self) -> None:
        for _ in range(64):
            try:
                sock, client = self.listener.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError:  # out of file descriptors, or the client is gone already
                return
            sock.setblocking(False)
            self.counts["accepted"] += 1
            full = len(self._open) - self._refusals >= self.max_connections
            refuse = full and not self._make_room()
            message = (f"the server is at its limit of {self.max_connections} open "
                       "connections; retry later")
            if refuse:
                self.counts["refused"] += 1
                if self._refusals >= max(16, self.max_connections // 4):
                    self._refuse_now(sock, 503, message)  # too many refusals in flight
                    continue
            try:
                local = sock.getsockname()
            except OSError:
                sock.close()
                continue
            now = time.monotonic()
            req = Request(sock, client, local, now + self.head_timeout, arrived=now)
            self._open[sock] = req
            self._sel.register(sock, selectors.EVENT_READ, req)
            if refuse:  # answered like any other (its request read and dropped), not reset
                req.refusal = True
                self._refusals += 1
                self._reply(req, canned(503, message, self._retry()), timeout=_LINGER)

    def _make_room(self) -> bool:
        """Close a connection to make room for a new one: True if one was closed.

        First the oldest that has its whole answer (it is only waiting for the client to
        close), then the oldest that has not sent its request within SERVER_EVICT_AFTER
        seconds of connecting (a slowloris socket). A young connection is never dropped:
        the new one is answered 503 instead.
        """
        lingering = next((r for r in self._open.values()
                          if r.state == "lingering" and not r.refusal), None)
        if lingering is None:
            limit = time.monotonic() - self.evict_after
            lingering = next((r for r in self._open.values()
                              if r.state == "head" and r.arrived < limit), None)
            if lingering is None:
                return False
            self.counts["evicted"] += 1
        self._close(lingering)
        return True

    def _retry(self) -> dict[str, str]:
        return {"Retry-After": str(self.retry_after)}

    def _refuse_now(self, sock: socket.socket, status: int, message: str) -> None:
        """Answer without registering the connection (it fits the socket's buffer) and close."""
        try:
            sock.send(canned(status, message, self._retry()))
            sock.shutdown(socket.SHUT_WR)
        except OSError:
            pass
        sock.close()

    def _read(self, req: Request) -> None:
        try:
            data = req.sock.recv(_READ)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            data = b""
        if not data:
            self._close(req)
            return
        if req.state == "lingering":
            req.drained += len(data)
            if req.drained > _LINGER_BYTES:
                self._close(req)
            return
        start = max(0, len(req.head) - 3)
        req.head += data
        end = _end_of_head(req.head, start)
        if end is None:
            if len(req.head) > self.max_head:
                self._reply(req, canned(431, "the request line and headers must be at most "
                                        f"{self.max_head} bytes long"))
            return
        if end > self.max_head:
            self._reply(req, canned(431, "the request line and headers must be at most "
                                    f"{self.max_head} bytes long"))
            return
        del req.head[end:]  # a body (no endpoint takes one) is not read
        line = bytes(req.head[: req.head.find(b"\n")])
        req.state = "queued"
        try:
            self.queues[self.lane_of(line)].put_nowait(req)
        except queue.Full:
            self.counts["busy"] += 1
            self._reply(req, canned(503, "the server is busy; retry later", self._retry()))
            return
        self._sel.unregister(req.sock)  # until its answer is ready

    def _collect(self) -> None:
        while True:
            try:
                req, out = self._done.get_nowait()
            except queue.Empty:
                return
            if req.sock in self._open:
                self._sel.register(req.sock, selectors.EVENT_WRITE, req)
                self._reply(req, out)

    def _reply(self, req: Request, out: bytes, timeout: float | None = None) -> None:
        """Start writing ``out``; the connection is registered with the selector."""
        req.state = "writing"
        req.out = memoryview(out)
        req.deadline = time.monotonic() + (self.write_timeout if timeout is None else timeout)
        self._sel.modify(req.sock, selectors.EVENT_WRITE, req)
        self._write(req)

    def _write(self, req: Request) -> None:
        assert req.out is not None
        try:
            sent = req.sock.send(req.out)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:
            self._close(req)
            return
        req.out = req.out[sent:]
        if len(req.out) == 0:
            req.out = None
            try:
                req.sock.shutdown(socket.SHUT_WR)
            except OSError:
                self._close(req)
                return
            req.state = "lingering"
            req.deadline = time.monotonic() + _LINGER
            self._sel.modify(req.sock, selectors.EVENT_READ, req)

    def _sweep(self, now: float) -> None:
        for req in [r for r in self._open.values() if r.state != "queued" and r.deadline < now]:
            if req.state == "head":
                self.counts["timed_out"] += 1
                self._reply(req, canned(408, "the request line and headers must arrive within "
                                        f"{self.head_timeout:g} s"), timeout=1.0)
            else:
                self._close(req)

    def _close(self, req: Request) -> None:
        if self._open.pop(req.sock, None) is None:
            return
        if req.refusal:
            self._refusals -= 1
        if req.state != "queued":
            try:
                self._sel.unregister(req.sock)
            except (KeyError, ValueError):
                pass
        req.sock.close()
        req.state = "closed"


def _end_of_head(buf: bytearray, start: int) -> int | None:
    """The offset just past the blank line that ends a request's head, or None."""
    ends = [i + len(sep) for sep in (b"\r\n\r\n", b"\n\n", b"\n\r\n")
            if (i := buf.find(sep, start)) >= 0]
    return min(ends) if ends else None

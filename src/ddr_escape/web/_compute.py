"""The explorer's computations, in the server's process or in worker processes of their own.

A computing lane's worker (:mod:`ddr_escape.web._connections`) calls
:meth:`Computer.call`, which answers an API request: the JSON body and the time
it took. In-process (``processes=False``), the endpoint runs on the lane's thread.
With ``processes=True`` it runs in a process of the lane's own (started with
``spawn``, never ``fork``: nothing of the server's threads is copied), and the
lane's thread waits for it without holding the GIL: then a computation never
holds the interpreter lock of the process that reads, routes and writes, and a
cheap request is not delayed by one, however loaded the machine. Answers are the
same bits either way (the same functions on the same strings). While a server
serves, :func:`fine_switching` shortens the interpreter's switch interval, for the
case where a computing thread does share the GIL with the I/O thread.
"""

from __future__ import annotations

import json
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
import time
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from ..model import _policy as policy
from ._api import ENDPOINTS

__all__ = ["Computer", "compute", "fine_switching"]


def compute(path: str, query: Mapping[str, str]) -> tuple[bytes, float]:
    """The JSON body of the endpoint ``path`` for ``query`` and the time it took (ms).

    Raises what the endpoint raises (:class:`~ddr_escape.web.ApiError`,
    the library's ``ValueError``).
    """
    start = time.perf_counter()
    payload: Any = ENDPOINTS[path](dict(query))
    body = json.dumps(payload, allow_nan=False, separators=(",", ":")).encode("utf-8")
    return body, (time.perf_counter() - start) * 1e3


def _worker_init() -> None:
    """In a worker process: Ctrl-C is the server's to handle; exit when the server is gone.

    (A pool's workers share its queues' both ends, so the server's death alone, by
    SIGTERM or SIGKILL, would leave them waiting forever.)
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = multiprocessing.parent_process()
    if parent is not None:
        def watch() -> None:
            multiprocessing.connection.wait([parent.sentinel])
            os._exit(0)

        threading.Thread(target=watch, name="ddr-escape-explorer-parent", daemon=True).start()


class Computer:
    """Where a lane computes: on the calling thread, or in ``workers`` processes of its own.

    Parameters
    ----------
    processes : bool
        Compute in worker processes (started on the first call or by :meth:`start`).
    workers : int
        Processes, when ``processes``: as many as the lane has threads.
    """

    def __init__(self, processes: bool = False, workers: int = 1) -> None:
        self.processes = processes
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None
        self._lock = threading.Lock()
        self._closed = False

    def _executor(self) -> ProcessPoolExecutor:
        with self._lock:
            if self._closed:
                raise RuntimeError("the server is closing")
            if self._pool is None:
                self._pool = ProcessPoolExecutor(
                    self.workers, mp_context=multiprocessing.get_context("spawn"),
                    initializer=_worker_init)
            return self._pool

    def call(self, path: str, query: Mapping[str, str]) -> tuple[bytes, float]:
        """:func:`compute`, here or in a worker process."""
        if not self.processes:
            return compute(path, query)
        pool = self._executor()
        try:
            return pool.submit(compute, path, dict(query)).result()
        except BrokenProcessPool:  # a worker died (killed): the next call starts others
            with self._lock:
                if self._pool is pool:
                    self._pool = None
            raise RuntimeError("the worker process computing the answer died") from None

    def start(self) -> None:
        """Start the worker processes and import the library in each (a warm-up)."""
        if self.processes:
            pool = self._executor()
            for future in [pool.submit(compute, "/api/config", {})
                           for _ in range(self.workers)]:
                future.result()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def close(self) -> None:
        """Stop the worker processes at once.

        A computation under way is abandoned, not waited for (its caller gets the
        ``RuntimeError`` of a died worker): Ctrl-C stops the server in about the time
        it takes to end a process, however long the computation or the workers' start
        would have taken on a loaded machine.
        """
        with self._lock:
            self._closed = True
            pool, self._pool = self._pool, None
        if pool is not None:
            # the executor's own record of its workers (a dict pid -> Process; None once shut)
            # and its thread (shutdown forgets both)
            workers = list((getattr(pool, "_processes", None) or {}).values())
            thread = getattr(pool, "_executor_manager_thread", None)
            pool.shutdown(wait=False, cancel_futures=True)
            for process in workers:
                process.terminate()
            for process in workers:
                process.join()
            # the thread sees its workers gone, closes its queues and ends: waited for, so
            # that the process does not exit while it runs (its queues' semaphores would be
            # reported leaked by multiprocessing's resource tracker, and the interpreter's
            # exit hook can race it for its wake-up pipe: both print to stderr). The bound
            # is a safety net for a shutdown, not a limit on any result.
            if thread is not None:
                thread.join(timeout=policy.SERVER_POOL_CLOSE_WAIT)


_SWITCHING = threading.Lock()
_serving: list[Any] = [0, None]  # servers serving in this process, the switch interval before


def fine_switching(on: bool) -> None:
    """Set :data:`~ddr_escape.model._policy.SERVER_SWITCH_INTERVAL` while any server serves."""
    with _SWITCHING:
        if on:
            if _serving[0] == 0:
                _serving[1] = sys.getswitchinterval()
                sys.setswitchinterval(min(_serving[1], policy.SERVER_SWITCH_INTERVAL))
            _serving[0] += 1
        else:
            _serving[0] -= 1
            if _serving[0] == 0:
                sys.setswitchinterval(_serving[1])

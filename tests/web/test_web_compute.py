"""The explorer server computing in worker processes (``make_server``'s and the CLI's way).

The answers must be the same bytes as those computed in the server's process, the
refusals the same (an :class:`~ddr_escape.web.ApiError` crosses the process
boundary whole, parameter and status included), a full lane still a 503, and the
workers must not outlive the server, even one killed with SIGKILL.
"""

from __future__ import annotations

import json
import os
import pickle
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from ddr_escape.web import serve_in_thread
from ddr_escape.web._compute import Computer, compute
from ddr_escape.web._query import ApiError

SRC = Path(__file__).resolve().parents[2] / "src"
PATHS = [
    "/api/solve?x=1.7&y=0.3", "/api/solve?x=0.3&y=-1.1&rho_v=0.9&rho_l=30",
    "/api/play?x=1&y=0.5", "/api/play?x=1&y=-0.5&evader=flee&pursuer=chase",
    "/api/heatmap?n=40&rho_v=0.3", "/api/partition?rho_l=5",
]
BAD = [
    ("/api/solve?x=9&y=0", 400, "x"),
    ("/api/heatmap?n=1_0", 400, "n"),
    ("/api/play?x=0.6&y=0.4&rho_v=0.9999999", 422, "rho_v"),
]


@pytest.fixture(scope="module")
def servers():
    """A server computing in worker processes and one computing on its threads."""
    pair = [serve_in_thread("127.0.0.1", 0, processes=p) for p in (True, False)]
    for computer in pair[0][0].computers.values():
        computer.start()  # the workers, with the library imported
    yield pair[0][0], pair[1][0]
    for srv, thread in pair:
        srv.shutdown()
        srv.server_close()
        thread.join(timeout=30)


def fetch(srv, path: str) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(srv.url.rstrip("/") + path, timeout=120) as resp:
            return resp.status, resp.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read()


def test_an_api_error_pickles_whole():
    error = pickle.loads(pickle.dumps(ApiError("n must be ...", "n", 422)))
    assert (error.message, error.parameter, error.status) == ("n must be ...", "n", 422)


def test_workers_answer_the_same_bytes_as_the_server_itself(servers):
    procs, threads = servers
    assert all(c.processes for c in procs.computers.values())
    assert not any(c.processes for c in threads.computers.values())
    for path in PATHS:
        a, b = fetch(procs, path), fetch(threads, path)
        assert a[0] == 200 and a == b, path
    for path, status, parameter in BAD:
        a, b = fetch(procs, path), fetch(threads, path)
        assert a == b, path
        assert a[0] == status and json.loads(a[1])["parameter"] == parameter, a


def test_a_computer_in_this_process_is_the_endpoint():
    body, ms = Computer().call("/api/solve", {"x": "1.7", "y": "0.3"})
    assert body == compute("/api/solve", {"x": "1.7", "y": "0.3"})[0] and ms >= 0


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as f:
                    stat = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(stat[1]) == pid and stat[0] != "Z":
                out.append(int(entry))
    return out


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_the_workers_do_not_outlive_a_killed_server():
    code = ("from ddr_escape.web import make_server\n"
            "server = make_server('127.0.0.1', 0)\n"
            "for computer in server.computers.values():\n"
            "    computer.start()\n"
            "print(server.server_address[1], flush=True)\n"
            "server.serve_forever()\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True,
                            env=dict(os.environ, PYTHONPATH=str(SRC)))
    try:
        assert int(proc.stdout.readline()) > 0  # serving, its workers started
        workers = _children(proc.pid)
        assert len(workers) >= 2  # one per computing lane (and the resource tracker)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    deadline = time.monotonic() + 60.0
    while any(_running(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    left = [w for w in workers if _running(w)]
    for w in left:  # (a failure must not leave them behind either)
        os.kill(w, signal.SIGKILL)
    assert left == []


def _cpu_ticks(pid: int) -> int:
    with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as f:
        stat = f.read().rsplit(")", 1)[1].split()
    return int(stat[11]) + int(stat[12])  # utime + stime, in clock ticks


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_closing_abandons_a_computation_under_way():
    """Ctrl-C stops the server at once: close() ends the workers, not waiting for a play
    (which, on a loaded machine, could take many times its CPU time)."""
    import threading

    computer = Computer(processes=True, workers=1)
    computer.start()  # the worker is up, the library imported
    (worker,) = computer._pool._processes  # the executor's record: pid -> process
    idle = _cpu_ticks(worker)
    outcome: list[object] = []

    def play() -> None:  # about 0.7 s of CPU (flee against chase from (1, 0.5))
        try:
            outcome.append(computer.call("/api/play", {"x": "1", "y": "0.5", "evader": "flee",
                                                       "pursuer": "chase"}))
        except RuntimeError as exc:
            outcome.append(exc)

    caller = threading.Thread(target=play)
    caller.start()
    while _cpu_ticks(worker) < idle + 2:  # the worker is computing the play
        time.sleep(0.005)
    computer.close()
    caller.join(timeout=60)
    assert len(outcome) == 1 and isinstance(outcome[0], RuntimeError), outcome
    assert not _running(worker)

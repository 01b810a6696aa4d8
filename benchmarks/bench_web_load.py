"""Load test of the explorer's server: many concurrent clients with a mix of requests.

Starts the server in a process of its own (as ``ddr-escape explore`` does, warmed
up), then ``--clients`` client threads that start together, each making
``--requests`` requests one after the other (a new connection each: the server
answers HTTP/1.0), drawn from :data:`MIX`:

* ``config``: ``/api/config``; ``page``: ``/`` or one of its static files;
* ``solve``: ``/api/solve`` at a random state of the Section VII game (the answer is
  checked against ``Game.value``);
* ``play``: ``/api/play``, optimal against optimal, from a random state;
* ``play flee/chase``: ``/api/play?evader=flee&pursuer=chase`` (the continuous method);
* ``heatmap``: ``/api/heatmap?n=240`` (what the page asks) of a random game (ρ_v drawn from
  900 values: the server's cache of 16 rarely helps);
* ``partition``: ``/api/partition`` of a random game.

Prints, per kind of request, how many were made, answered 200 and 503, and
otherwise (a status or an exception), with the latency the client saw (p50, p95,
max, over every answer); then the answers by status, the wrong values, and the
server's memory (resident set before the load, its peak (``VmHWM``) and after) and
its most threads during the load.

Usage::

    python benchmarks/bench_web_load.py [--clients 200] [--requests 5] [--seed 0] [--processes 4]
        [--slowloris 0]

The clients run in ``--processes`` processes (threads of one Python process share its
GIL, and would measure the client more than the server).
"""

from __future__ import annotations

import argparse
import http.client
import json
import math
import multiprocessing
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

MIX: tuple[tuple[str, float], ...] = (
    ("config", 0.25), ("page", 0.10), ("solve", 0.25), ("play", 0.15),
    ("play flee/chase", 0.05), ("heatmap", 0.10), ("partition", 0.10),
)
"""The kinds of request and their shares of the load."""

STATIC = ("app.js", "api.js", "explorer.css", "view.js", "favicon.svg")

SERVER = (
    "import sys\n"
    "from ddr_escape.web import make_server\n"
    "server = make_server('127.0.0.1', 0, processes=sys.argv[1] == 'processes')\n"
    "server.warm_up()\n"
    "print(server.server_address[1], flush=True)\n"
    "try:\n"
    "    server.serve_forever()\n"
    "except KeyboardInterrupt:\n"
    "    server.server_close()\n"
)


@dataclass
class Record:
    """One request: its kind, the answer's status (or the exception's name), latency (s)."""

    kind: str
    status: int | str
    latency: float
    retry_after: bool
    wrong: bool = False


def _state(rng: np.random.Generator, r_d: float = 2.0) -> tuple[float, float]:
    r = r_d * math.sqrt(rng.uniform(0.0, 0.98))
    a = rng.uniform(0.0, 2.0 * math.pi)
    return r * math.sin(a), r * math.cos(a)


def build(kind: str, rng: np.random.Generator) -> tuple[str, tuple[float, float] | None]:
    """The path of one request of ``kind`` (and its state, for a solve)."""
    if kind == "config":
        return "/api/config", None
    if kind == "page":
        k = int(rng.integers(len(STATIC) + 1))
        return ("/" if k == len(STATIC) else f"/static/{STATIC[k]}"), None
    x, y = _state(rng)
    if kind == "solve":
        return f"/api/solve?x={x!r}&y={y!r}", (x, y)
    if kind == "play":
        return f"/api/play?x={x!r}&y={y!r}", None
    if kind == "play flee/chase":
        return f"/api/play?x={x!r}&y={y!r}&evader=flee&pursuer=chase", None
    rho_v = f"{rng.integers(50, 950) / 1000:g}"
    if kind == "heatmap":
        return f"/api/heatmap?n=240&rho_v={rho_v}", None
    return f"/api/partition?rho_v={rho_v}&rho_l={rng.integers(12, 100) / 10:g}", None


def one(host: str, port: int, kind: str, path: str, state, timeout: float) -> Record:
    """Make one request and time it."""
    t0 = time.perf_counter()
    conn = http.client.HTTPConnection(host, port, timeout=timeout)
    try:
        conn.request("GET", path)
        resp = conn.getresponse()
        body = resp.read()
        latency = time.perf_counter() - t0
        wrong = False
        if state is not None and resp.status == 200:
            from ddr_escape import Game

            exact = float(Game.paper().value(*state))
            wrong = not math.isclose(json.loads(body)["value"], exact, rel_tol=1e-12,
                                     abs_tol=1e-12)
        return Record(kind, resp.status, latency, resp.getheader("Retry-After") is not None,
                      wrong)
    except (OSError, http.client.HTTPException) as exc:
        return Record(kind, type(exc).__name__, time.perf_counter() - t0, False)
    finally:
        conn.close()


def run_load(host: str, port: int, clients: int, requests: int, seed: int = 0,
             timeout: float = 120.0, first: int = 0,
             start_at: float | None = None) -> tuple[list[Record], float]:
    """``clients`` threads, started together, each making ``requests`` requests of the mix.

    Client ``first + c`` draws its requests from the seed ``[seed, first + c]``; with
    ``start_at`` (``time.time()``), they start then. Returns the records and the wall time (s).
    """
    kinds = [k for k, _ in MIX]
    weights = np.array([w for _, w in MIX])
    records: list[list[Record]] = [[] for _ in range(clients)]
    barrier = threading.Barrier(clients + 1)

    def client(c: int) -> None:
        rng = np.random.default_rng([seed, first + c])
        draws = rng.choice(len(kinds), size=requests, p=weights / weights.sum())
        plan = [(kinds[int(k)], *build(kinds[int(k)], rng)) for k in draws]
        barrier.wait()
        for kind, path, state in plan:
            records[c].append(one(host, port, kind, path, state, timeout))

    threads = [threading.Thread(target=client, args=(c,), daemon=True) for c in range(clients)]
    for t in threads:
        t.start()
    if start_at is not None:
        time.sleep(max(0.0, start_at - time.time()))
    barrier.wait()
    t0 = time.perf_counter()
    for t in threads:
        t.join()
    return [r for rs in records for r in rs], time.perf_counter() - t0


def load_in_processes(port: int, clients: int, requests: int, seed: int,
                      processes: int) -> tuple[list[Record], float]:
    """:func:`run_load` split over client processes (a client's threads share its GIL)."""
    if processes <= 1:
        return run_load("127.0.0.1", port, clients, requests, seed)
    shares = [clients // processes + (k < clients % processes) for k in range(processes)]
    firsts = np.concatenate([[0], np.cumsum(shares)[:-1]]).astype(int).tolist()
    start_at = time.time() + 5.0  # once every process has imported and built its plan
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(processes, mp_context=ctx) as pool:
        futures = [pool.submit(run_load, "127.0.0.1", port, n, requests, seed, 120.0, f,
                               start_at) for n, f in zip(shares, firsts, strict=True)]
        parts = [f.result() for f in futures]
    return [r for rs, _ in parts for r in rs], max(w for _, w in parts)


def table(records: list[Record]) -> list[str]:
    """The per-kind table, as Markdown lines."""
    lines = ["| request | n | 200 | 503 | other | p50 (ms) | p95 (ms) | max (ms) |",
             "|---|---|---|---|---|---|---|---|"]
    for kind, _ in MIX:
        rs = [r for r in records if r.kind == kind]
        if not rs:
            continue
        lat = np.array([r.latency for r in rs]) * 1e3
        ok = sum(r.status == 200 for r in rs)
        busy = sum(r.status == 503 for r in rs)
        lines.append(f"| {kind} | {len(rs)} | {ok} | {busy} | {len(rs) - ok - busy} | "
                     f"{np.percentile(lat, 50):.0f} | {np.percentile(lat, 95):.0f} | "
                     f"{lat.max():.0f} |")
    return lines


def _tree(pid: int) -> list[int]:
    """``pid`` and its child processes (the server's worker processes)."""
    out = [pid]
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[1]) == pid:
                        out.append(int(entry))
            except OSError:
                pass
    return out


def _status(pid: int) -> dict[str, float]:
    """Resident memory now and its peak (MB), threads and CPU time (s), summed over
    the server's process and its worker processes."""
    total = {"VmRSS": 0.0, "VmHWM": 0.0, "Threads": 0.0, "cpu": 0.0, "processes": 0.0}
    for p in _tree(pid):
        try:
            with open(f"/proc/{p}/status", encoding="ascii") as f:
                fields = dict(line.split(":", 1) for line in f if ":" in line)
            with open(f"/proc/{p}/stat", encoding="ascii") as f:
                stat = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total["VmRSS"] += int(fields["VmRSS"].split()[0]) / 1024
        total["VmHWM"] += int(fields["VmHWM"].split()[0]) / 1024
        total["Threads"] += int(fields["Threads"])
        total["cpu"] += (int(stat[11]) + int(stat[12])) / os.sysconf("SC_CLK_TCK")
        total["processes"] += 1
    return total


def open_slowloris(port: int, n: int) -> list[socket.socket]:
    """``n`` connections that send the start of a request's headers, then nothing."""
    out = []
    for _ in range(n):
        sock = socket.create_connection(("127.0.0.1", port), timeout=10)
        try:
            sock.sendall(b"GET / HTTP/1.1\r\nHost: ")
        except OSError:  # already answered (503) and closed
            pass
        out.append(sock)
    return out


def _closed(sock: socket.socket) -> bool:
    """Whether the server has closed (or answered and closed) a connection."""
    sock.setblocking(False)
    try:
        sock.recv(1 << 16)  # an answer (503, 408) or the end: the server let go
        closed = True
    except BlockingIOError:
        closed = False
    except OSError:
        closed = True
    sock.close()
    return closed


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clients", type=int, default=200)
    p.add_argument("--requests", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--processes", type=int, default=4,
                   help="client processes the clients are split over (default 4)")
    p.add_argument("--slowloris", type=int, default=0,
                   help="sockets opened first that send part of a request and then nothing")
    p.add_argument("--in-process", action="store_true",
                   help="the server computes on its threads (default: in worker processes, "
                        "as make_server and ddr-escape explore do)")
    args = p.parse_args(argv)
    mode = "threads" if args.in_process else "processes"
    proc = subprocess.Popen([sys.executable, "-c", SERVER, mode], stdout=subprocess.PIPE,
                            text=True)
    try:
        port = int(proc.stdout.readline())
        before = _status(proc.pid)
        peak_threads = [before["Threads"]]
        done = threading.Event()

        def sample() -> None:
            while not done.wait(0.05):
                peak_threads.append(_status(proc.pid)["Threads"])

        sampler = threading.Thread(target=sample, daemon=True)
        sampler.start()
        silent = open_slowloris(port, args.slowloris)
        load = os.getloadavg()[0]
        cpu0 = _status(proc.pid)["cpu"]
        records, wall = load_in_processes(port, args.clients, args.requests, args.seed,
                                          args.processes)
        done.set()
        sampler.join()
        after = _status(proc.pid)
        cpu = after["cpu"] - cpu0
        dropped = sum(_closed(sock) for sock in silent)
    finally:
        proc.send_signal(signal.SIGINT)  # the server closes (its workers too)
        proc.wait(timeout=60)
    print(f"server computing in {mode}: {after['processes']:.0f} processes")
    print(f"{args.clients} clients x {args.requests} requests (seed {args.seed}; "
          f"{args.processes} client processes) on "
          f"{os.cpu_count()} cores, load average {load:.1f} before; {len(records)} requests "
          f"in {wall:.1f} s ({len(records) / wall:.0f} per s)")
    print()
    print("\n".join(table(records)))
    print()
    statuses = Counter(r.status for r in records)
    print("answers by status:", ", ".join(f"{k}: {v}" for k, v in sorted(
        statuses.items(), key=lambda kv: str(kv[0]))))
    busy = [r for r in records if r.status == 503]
    print(f"503 with Retry-After: {sum(r.retry_after for r in busy)} of {len(busy)}; "
          f"wrong values: {sum(r.wrong for r in records)}")
    print(f"server: resident {before['VmRSS']:.0f} MB before, peak "
          f"{after['VmHWM']:.0f} MB, {after['VmRSS']:.0f} MB after; threads "
          f"{before['Threads']:.0f} before, at most {max(peak_threads):.0f} during the load; "
          f"CPU {cpu:.1f} s in {wall:.1f} s")
    if args.slowloris:
        print(f"slowloris: {args.slowloris} silent sockets opened before the load, {dropped} "
              "of them closed by the server by its end")


if __name__ == "__main__":
    main()

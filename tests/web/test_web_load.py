"""The explorer server under load: the short version of ``benchmarks/bench_web_load.py``.

Fifty concurrent clients with the benchmark's mix of requests (the page, its
files, the config, one-state solves, plays, heat maps and partitions of random
games) against a real server on a free loopback port. Asserted are properties,
not latencies: every answer is a 200 or a 503 with ``Retry-After`` (no reset, no
timeout, no 500), every ``/api/config`` is answered 200 (its lane never waits
behind a computation), every solved value is ``Game.value``, and the server's
threads stay the fixed set it started with.
"""

from __future__ import annotations

import importlib.util
import sys
import threading
from collections import Counter
from pathlib import Path

import pytest

from ddr_escape.model import _policy as policy
from ddr_escape.web import ExplorerServer

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_web_load.py"
LANES = {**policy.SERVER_LANES, "work": (2, 4)}  # the benchmark's lanes, fewer plays queued


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_web_load", BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_web_load"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    yield module
    sys.modules.pop("bench_web_load", None)


def explorer_threads() -> list[str]:
    return sorted(t.name for t in threading.enumerate()
                  if t.name.startswith("ddr-escape-explorer"))


def test_fifty_concurrent_clients_get_answers_or_503(bench):
    srv = ExplorerServer(("127.0.0.1", 0), lanes=LANES)
    thread = threading.Thread(target=srv.serve_forever, name="ddr-escape-explorer", daemon=True)
    thread.start()
    try:
        started = explorer_threads()
        assert len(started) == 1 + sum(n for n, _ in LANES.values())
        peak = [len(started)]
        done = threading.Event()

        def watch() -> None:
            while not done.wait(0.02):
                peak.append(len(explorer_threads()))

        watcher = threading.Thread(target=watch, daemon=True)
        watcher.start()
        records, _ = bench.run_load("127.0.0.1", srv.server_address[1], clients=50,
                                    requests=3, seed=1, timeout=120.0)
        done.set()
        watcher.join()
        statuses = Counter(r.status for r in records)
        assert set(statuses) <= {200, 503}, statuses
        assert all(r.retry_after for r in records if r.status == 503)
        config = [r for r in records if r.kind == "config"]
        assert config and all(r.status == 200 for r in config)
        assert all(r.status == 200 for r in records if r.kind in ("page", "solve"))
        assert not any(r.wrong for r in records)
        assert {r.kind for r in records} == {k for k, _ in bench.MIX}  # the whole mix ran
        assert max(peak) == len(started)  # no thread per client
        assert srv.loop.open_connections <= policy.SERVER_MAX_CONNECTIONS
        assert srv.failures == 0
    finally:
        srv.shutdown()
        srv.server_close()
        thread.join(timeout=10)
    assert explorer_threads() == []

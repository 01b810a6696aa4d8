"""Benchmark of the explorer's server: server time per click and per heat map, and a load test.

Prints a table of:

* the server time of a click: ``/api/solve`` plus ``/api/play`` (optimal against
  optimal), computed and encoded as JSON in-process, over random states of the
  Section VII game (the budget is 100 ms);
* the same for a play of ``flee`` against ``chase`` (the ODE path, or its
  sampled-data fallback);
* the server time of a 400 x 400 heat map and of the partition, uncached (the budget
  for the heat map is 300 ms);
* a load test on the loopback address: ``--clients`` concurrent ``/api/solve``
  requests from a local client (one thread each), their latency p50 / p99 / max as
  the client sees it, and whether every answer equals ``Game.value``.

Usage::

    python benchmarks/bench_web.py [--clicks 50] [--clients 200] [--seed 0]
"""

from __future__ import annotations

import argparse
import http.client
import json
import math
import threading
import time

import numpy as np

from ddr_escape import Game
from ddr_escape.web import _api as api
from ddr_escape.web import serve_in_thread


def random_states(game: Game, n: int, rng: np.random.Generator) -> list[tuple[float, float]]:
    r = game.detection_radius * np.sqrt(rng.uniform(0.0, 0.98, n))
    a = rng.uniform(0.0, 2 * np.pi, n)
    return [(float(x), float(y)) for x, y in zip(r * np.sin(a), r * np.cos(a), strict=True)]


def ms(values: list[float]) -> str:
    v = np.asarray(values) * 1e3
    return (f"median {np.median(v):.1f} ms, p99 {np.percentile(v, 99):.1f} ms, "
            f"max {v.max():.1f} ms")


def click_times(states, evader: str, pursuer: str) -> list[float]:
    out = []
    for x, y in states:
        q = {"x": repr(x), "y": repr(y)}
        t0 = time.perf_counter()
        json.dumps(api.solve_state(q))
        json.dumps(api.play({**q, "evader": evader, "pursuer": pursuer}))
        out.append(time.perf_counter() - t0)
    return out


def uncached(fn, *args, repeats: int = 5) -> list[float]:
    out = []
    for _ in range(repeats):
        fn.cache_clear()
        t0 = time.perf_counter()
        fn(*args)
        out.append(time.perf_counter() - t0)
    return out


def load_test(game: Game, states, clients: int) -> tuple[list[float], int, float]:
    server, thread = serve_in_thread("127.0.0.1", 0)
    host, port = server.server_address[:2]
    latencies = [0.0] * clients
    wrong = [0]
    barrier = threading.Barrier(clients)

    def one(k: int) -> None:
        x, y = states[k]
        conn = http.client.HTTPConnection(host, port, timeout=60)
        barrier.wait()
        t0 = time.perf_counter()
        conn.request("GET", f"/api/solve?x={x!r}&y={y!r}")
        resp = conn.getresponse()
        body = json.loads(resp.read())
        latencies[k] = time.perf_counter() - t0
        conn.close()
        exact = float(game.value(x, y))
        if resp.status != 200 or not math.isclose(body["value"], exact, rel_tol=1e-12,
                                                  abs_tol=1e-12):
            wrong[0] += 1

    threads = [threading.Thread(target=one, args=(k,)) for k in range(clients)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.perf_counter() - t0
    server.shutdown()
    server.server_close()
    thread.join()
    return latencies, wrong[0], wall


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clicks", type=int, default=50)
    p.add_argument("--clients", type=int, default=200)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    game = Game.paper()
    rng = np.random.default_rng(args.seed)
    states = random_states(game, max(args.clicks, args.clients), rng)
    api.play({"x": "1.0", "y": "0.5"})  # imports and caches: the server warms up at start
    api.play({"x": "1.0", "y": "0.5", "evader": "flee", "pursuer": "chase"})

    rows = [
        (f"click, optimal play ({args.clicks} states)",
         ms(click_times(states[: args.clicks], "optimal", "optimal"))),
        (f"click, flee vs chase ({min(args.clicks, 20)} states)",
         ms(click_times(states[: min(args.clicks, 20)], "flee", "chase"))),
        ("heat map 400 x 400, uncached", ms(uncached(api._heatmap, game, 400))),
        ("heat map 240 x 240 (the page's), uncached", ms(uncached(api._heatmap, game, 240))),
        ("partition, uncached", ms(uncached(api._partition, game))),
    ]
    latencies, wrong, wall = load_test(game, states, args.clients)
    lat = np.asarray(latencies) * 1e3
    rows.append((f"{args.clients} concurrent /api/solve on loopback",
                 f"p50 {np.percentile(lat, 50):.1f} ms, p99 {np.percentile(lat, 99):.1f} ms, "
                 f"max {lat.max():.1f} ms, all in {wall:.2f} s; {args.clients - wrong}/"
                 f"{args.clients} equal to Game.value"))
    width = max(len(r[0]) for r in rows)
    print(f"{'quantity'.ljust(width)}  measured")
    for name, value in rows:
        print(f"{name.ljust(width)}  {value}")


if __name__ == "__main__":
    main()

"""Speed of the several-regions plays (ddr_escape.multi.play): CPU time per play and per segment.

The standard plays: the games N = 2 and N = 3 of bench_multi.py, 8 seeded reduced starts
(every centre uniform in [-1.5, 1.5]^2 m), the built-in evaders (plan, straight) against the
built-in regions (independent, guard, chase, stationary), control period 0.05 s, default
horizon. "engine" is the play's own CPU time, the strategies' calls left out (they are timed
apart): motion, clipping and the union escape. Best of --repeats runs.

``--trees A B ...`` runs the same plays on several source trees (each a directory holding
``ddr_escape``, e.g. an old checkout's src), alternating them within every repeat so that
both see the same load, and prints one table with a column per tree.

Usage::

    .venv/bin/python benchmarks/bench_multi_play.py [--repeats 3]
    .venv/bin/python benchmarks/bench_multi_play.py --trees /tmp/old/src src
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

GAMES = {
    "N=2": [(0.6, 2.0), (0.4, 2.5)],
    "N=3": [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)],
}
EVADERS = ("plan", "straight")
PURSUERS = ("independent", "guard", "chase", "stationary")
STARTS = 8


class Timed:
    """A strategy whose calls add their CPU time to ``clock[0]``."""

    def __init__(self, fn, clock):
        self.fn, self.clock = fn, clock
        self.name = getattr(fn, "name", type(fn).__name__)

    def __call__(self, *args):
        c0 = time.process_time()
        try:
            return self.fn(*args)
        finally:
            self.clock[0] += time.process_time() - c0


def measure() -> dict[str, dict[str, float]]:
    """{row: {"play": CPU s per play, "engine": CPU s per segment, "escape": mean}}."""
    from ddr_escape.multi import MultiGame, play
    from ddr_escape.multi._strategies import evader_strategy, pursuer_strategy

    rows = {}
    for gname, regions in GAMES.items():
        mg = MultiGame(1.0, 1.0, regions)
        starts = np.random.default_rng(0).uniform(-1.5, 1.5, (STARTS, len(regions), 2))
        for ev in EVADERS:
            for pu in PURSUERS:
                total = engine = 0.0
                segments = 0
                escapes = []
                for c in starts:
                    clock = [0.0]
                    e = Timed(evader_strategy(mg, ev), clock)
                    p = Timed(pursuer_strategy(mg, pu), clock)
                    c0 = time.process_time()
                    r = play(mg, c, evader=e, pursuers=p, control_period=0.05)
                    spent = time.process_time() - c0
                    total += spent
                    engine += spent - clock[0]
                    segments += r.extra["segments"]
                    escapes.append(r.escape_time)
                rows[f"{gname} {ev} vs {pu}"] = {
                    "play": total / STARTS, "engine": engine / segments,
                    "escape": float(np.nanmean(escapes)),
                }
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--trees", nargs="*", default=None)
    parser.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.json:
        print(json.dumps(measure()))
        return
    trees = args.trees or [None]
    best: dict = {}
    for _ in range(args.repeats):
        for tree in trees:
            env = dict(os.environ)
            if tree is not None:
                env["PYTHONPATH"] = os.path.abspath(tree)
            out = subprocess.run([sys.executable, __file__, "--json"], env=env, check=True,
                                 capture_output=True, text=True).stdout
            for row, m in json.loads(out).items():
                b = best.setdefault((tree, row), dict(m))
                b["play"] = min(b["play"], m["play"])
                b["engine"] = min(b["engine"], m["engine"])
    from ddr_escape.analysis._tables import format_table

    table = []
    for row in dict.fromkeys(r for _, r in best):
        line = {"plays (8 starts)": row}
        for k, tree in enumerate(trees):
            tag = "" if len(trees) == 1 else f" [{k + 1}]"
            m = best[(tree, row)]
            line[f"mean escape, s{tag}"] = f"{m['escape']:.6f}"
            line[f"CPU ms/play{tag}"] = f"{1e3 * m['play']:.1f}"
            line[f"engine µs/segment{tag}"] = f"{1e6 * m['engine']:.0f}"
        table.append(line)
    print(format_table(table, markdown=True))
    if len(trees) > 1:
        for k, tree in enumerate(trees):
            print(f"[{k + 1}] {tree}")


if __name__ == "__main__":
    main()

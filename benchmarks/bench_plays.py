"""Benchmark of the play engine: every pair of built-in strategies, one play and many.

For each game (the paper's, ρ_v = 0.95, ρ_l = 100) and each pair of built-in strategies
(evaders optimal, flee, straight; pursuers optimal, chase, stationary), the same
``--starts`` seeded starts (reduced states uniform in the disk, any heading) are played
in continuous time (no control period) to the escape or to the default horizon:

* through ``simulate`` one at a time: the worst and the mean CPU time per play
  (``time.process_time``, this process, one thread) and how many escaped;
* through ``simulate_many`` all at once, on ``--many`` seeded starts (the first
  ``--starts`` of them are the same): plays per CPU-second, after a warm-up call on two
  starts (numba's cache loaded, or the compiled loop built, outside the timing).

``--many-only`` skips the ``simulate`` part (its columns are left empty); ``--pairs``
(e.g. ``flee/chase,straight/optimal``) keeps only some pairs. The header gives the
kernel and the load average.

With ``--compare DIR`` (the ``src`` folder of an older checkout, e.g. made by
``git worktree add /tmp/old <commit>``) the same plays also run through that version's
``simulate``, each in a child process limited to ``--old-cap`` CPU-seconds
(``RLIMIT_CPU``); a play over the cap is shown as "> cap". Only the first
``--old-starts`` starts are played by the old version.

Usage::

    python benchmarks/bench_plays.py [--starts 20] [--many 1024] [--compare /tmp/old/src]
        [--old-starts 3] [--old-cap 5] [--kernel auto|numpy|compiled] [--games "paper,ρ_l 100"]
        [--many-only] [--pairs flee/chase,straight/optimal]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import numpy as np

GAMES = {"paper": (1.0, 0.6, 1.0, 2.0), "ρ_v 0.95": (1.0, 0.95, 1.0, 2.0),
         "ρ_l 100": (1.0, 0.6, 1.0, 100.0)}
EVADERS = ("optimal", "flee", "straight")
PURSUERS = ("optimal", "chase", "stationary")

_CHILD = """
import json, resource, sys, time
sys.path.insert(0, sys.argv[1])
resource.setrlimit(resource.RLIMIT_CPU, (int(sys.argv[2]), int(sys.argv[2]) + 1))
from ddr_escape import Game
from ddr_escape.sim._simulator import simulate
game = Game(*json.loads(sys.argv[3]))
t0 = time.process_time()
res = simulate(game, json.loads(sys.argv[4]), sys.argv[5], sys.argv[6], samples=2)
print(json.dumps([time.process_time() - t0, res.escape_time]))
"""


def starts(game, n: int, seed: int = 7) -> np.ndarray:
    """n seeded realistic starts: reduced states uniform in the disk, any heading."""
    from ddr_escape.model._frames import reduced_to_realistic

    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    a = rng.uniform(0.0, 2 * np.pi, n)
    th = rng.uniform(0.0, 2 * np.pi, n)
    xp, yp = reduced_to_realistic(r * np.sin(a), r * np.cos(a), 0.0, 0.0, th)
    return np.column_stack([xp, yp, np.zeros(n), np.zeros(n), th])


def old_play(src: str, cap: int, params, state, ev: str, pu: str) -> tuple[float, float | None]:
    """CPU time (s) and escape time of the older version's simulate, or (inf, None) over cap."""
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, src, str(cap), json.dumps(params),
         json.dumps([float(v) for v in state]), ev, pu],
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": src})
    if out.returncode != 0:
        return float("inf"), None
    cpu, esc = json.loads(out.stdout.strip().splitlines()[-1])
    return cpu, esc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=20)
    ap.add_argument("--compare", default=None, metavar="DIR")
    ap.add_argument("--many", type=int, default=1024)
    ap.add_argument("--games", default=",".join(GAMES),
                    help="comma-separated games of " + ", ".join(GAMES))
    ap.add_argument("--old-starts", type=int, default=3)
    ap.add_argument("--old-cap", type=int, default=5)
    ap.add_argument("--kernel", choices=("auto", "numpy", "compiled"), default=None)
    ap.add_argument("--many-only", action="store_true",
                    help="only the simulate_many column (no one-by-one plays)")
    ap.add_argument("--pairs", default=None,
                    help="comma-separated evader/pursuer pairs (default: all nine)")
    args = ap.parse_args()
    pairs = ([tuple(p.split("/")) for p in args.pairs.split(",")] if args.pairs
             else [(ev, pu) for ev in EVADERS for pu in PURSUERS])
    if args.kernel:
        os.environ["DDR_ESCAPE_KERNEL"] = args.kernel
    from ddr_escape import Game, simulate, simulate_many
    from ddr_escape.solution import _compiled as compiled

    kernel = compiled.status(decide=True)["active"]
    load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    print(f"# {args.starts} seeded starts per pair; continuous time; kernel {kernel}; "
          f"CPU s per play (process_time); load average {load}; "
          f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC")
    head = ("| game | evader | pursuer | simulate worst s | mean s | escaped "
            "| simulate_many plays/s |")
    if args.compare:
        head += f" old worst s (first {args.old_starts}, cap {args.old_cap} s) |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for gname in args.games.split(","):
        params = GAMES[gname]
        game = Game(*params)
        s0 = starts(game, args.starts)
        for ev, pu in pairs:
            if args.many_only:
                row = f"| {gname} | {ev} | {pu} | | | |"
            else:
                simulate(game, s0[0], ev, pu, samples=2)  # warm the game's caches
                times, escaped = [], 0
                for s in s0:
                    t0 = time.process_time()
                    res = simulate(game, s, ev, pu, samples=2)
                    times.append(time.process_time() - t0)
                    escaped += res.escape_time is not None
                row = (f"| {gname} | {ev} | {pu} | {max(times):.3f} | {np.mean(times):.3f} | "
                       f"{escaped}/{len(s0)} |")
            batch = starts(game, args.many)
            simulate_many(game, batch[:2], ev, pu)  # warm: numba's cache, the game's tables
            t0 = time.process_time()
            simulate_many(game, batch, ev, pu)
            rate = len(batch) / max(time.process_time() - t0, 1e-9)
            row += f" {rate:,.0f} |"
            if args.compare:
                old = [old_play(args.compare, args.old_cap, params, s, ev, pu)[0]
                       for s in s0[:args.old_starts]]
                worst = max(old)
                row += (f" > {args.old_cap} |" if not np.isfinite(worst)
                        else f" {worst:.3f} |")
            print(row, flush=True)


if __name__ == "__main__":
    main()

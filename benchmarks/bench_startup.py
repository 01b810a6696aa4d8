"""Start-up cost: ``import ddr_escape`` and ``ddr-escape value 1.7 0.3``, best of several runs.

Each measurement runs a fresh interpreter, with the default kernel choice (``auto``) and
with ``DDR_ESCAPE_KERNEL=numpy``. With ``--compare SRC`` the same commands run with another
checkout's ``src`` first on ``PYTHONPATH`` (for example the 0.1 layout), in the same run,
alternating, so that all see the same machine load.

Usage::

    .venv/bin/python benchmarks/bench_startup.py [--repeats 15] [--compare /path/to/old/src]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

from ddr_escape.analysis._tables import format_table

COMMANDS = {
    "import ddr_escape": [sys.executable, "-c", "import ddr_escape"],
    "ddr-escape value 1.7 0.3": [sys.executable, "-m", "ddr_escape", "value", "1.7", "0.3"],
    "python (nothing)": [sys.executable, "-c", "pass"],
    "a script: Game.value on 4 x 2·10^6 states": [sys.executable, "-c", (
        "import numpy as np; from ddr_escape import Game; g = Game(1, 0.6, 1, 2); "
        "x, y = np.random.default_rng(0).uniform(-2, 2, (2, 2_000_000)); "
        "[g.value(x, y) for _ in range(4)]")],
}


def wall_time(cmd: list[str], src: str | None, kernel: str | None = None) -> float:
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    if kernel:
        env["DDR_ESCAPE_KERNEL"] = kernel
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def heavy_modules(src: str | None) -> str:
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
    code = (
        "import sys, ddr_escape; print(','.join(sorted({m.split('.')[0] for m in sys.modules} "
        "& {'scipy', 'matplotlib', 'jax', 'dask', 'tqdm'})) or 'none')"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, env=env, capture_output=True)
    return out.stdout.decode().strip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--compare", metavar="SRC", help="another checkout's src directory")
    args = parser.parse_args()
    layouts = {"this checkout": (None, None),
               "this checkout, DDR_ESCAPE_KERNEL=numpy": (None, "numpy")}
    if args.compare:
        layouts["compared"] = (args.compare, None)
    best = {(lay, name): float("inf") for lay in layouts for name in COMMANDS}
    for _ in range(args.repeats):
        for lay, (src, kernel) in layouts.items():
            for name, cmd in COMMANDS.items():
                best[lay, name] = min(best[lay, name], wall_time(cmd, src, kernel))
    rows = []
    for name in COMMANDS:
        row: dict[str, object] = {"command": name}
        for lay in layouts:
            row[f"{lay} (ms)"] = f"{1000 * best[lay, name]:.0f}"
        rows.append(row)
    rows.append({"command": "heavy modules after import"}
                | {f"{lay} (ms)": heavy_modules(src) for lay, (src, _) in layouts.items()})
    print(f"best of {args.repeats} runs, wall time")
    print(format_table(rows, markdown=True))


if __name__ == "__main__":
    main()

"""Time ``ddr-escape value --input`` end to end on N random states and print a table.

    PYTHONPATH=src python benchmarks/bench_batch.py [--n-states N]

Columns: states, seconds to read the CSV, solve and write a CSV / an NPZ, and
microseconds per state.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from ddr_escape.cli import main


def main_() -> None:
    """Write N random reduced states, then time the batch command for both outputs."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n-states", type=int, default=100_000)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    states = rng.uniform(-2.0, 2.0, (args.n_states, 2))
    print(f"{'states':>8} {'output':>7} {'seconds':>8} {'us/state':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "states.csv"
        np.savetxt(src, states, delimiter=",", fmt="%.17g", header="x,y", comments="")
        for suffix in ("csv", "npz"):
            out = Path(tmp) / f"values.{suffix}"
            start = time.perf_counter()
            code = main(["value", "--input", str(src), "--output", str(out)])
            seconds = time.perf_counter() - start
            assert code == 0
            print(f"{args.n_states:8d} {suffix:>7} {seconds:8.2f} "
                  f"{1e6 * seconds / args.n_states:9.2f}")


if __name__ == "__main__":
    main_()

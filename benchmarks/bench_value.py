"""Benchmark: the exact value on many states and the feedback latency for one state.

Run: ``.venv/bin/python benchmarks/bench_value.py [--states N]``. Prints a Markdown
table; the results are recorded in docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import os
import platform

from ddr_escape.analysis.benchmarking import format_table, run_benchmarks


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=1_000_000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(format_table(run_benchmarks(n_states=args.states, repeats=args.repeats)))


if __name__ == "__main__":
    main()

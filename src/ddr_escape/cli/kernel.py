"""``ddr-escape kernel``: which value kernel runs here, and building the compiled one."""

from __future__ import annotations

import argparse
import time

from ..solution import compiled
from .args import CLIError

__all__ = ["run_kernel"]


def run_kernel(args: argparse.Namespace) -> int:
    """Print the kernel status; with ``--build``, build the compiled kernel first."""
    took = None
    if args.build:
        t0 = time.perf_counter()
        try:
            compiled.build()
        except ValueError as exc:
            raise CLIError(str(exc)) from None
        took = time.perf_counter() - t0
    status = compiled.status()
    print(f"kernel asked for (DDR_ESCAPE_KERNEL): {status['choice']}")
    print(f"kernel running now: {status['active']}")
    print(f"numba installed (extra fast): {'yes' if status['numba_installed'] else 'no'}")
    if took is not None:
        print(f"compiled kernel built or loaded from numba's cache in {took:.2f} s")
    return 0

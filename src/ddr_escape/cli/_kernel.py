"""``ddr-escape kernel``: which value kernel runs here, and building the compiled one.

:func:`add_kernel` adds the subcommand's parser; :func:`run_kernel` runs it. numba is
imported only to build the kernel (:func:`ddr_escape.solution._compiled.build`).
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from typing import Any

from ..model._parameters import GameParameters
from ..multi._game import MultiGame
from ..sim import _flow_kernels as flow_kernels
from ..sim._many import simulate_many
from ..solution import _compiled as compiled
from ._args import CLIError, add_subcommand

__all__ = ["add_kernel", "run_kernel"]


def add_kernel(subparsers: Any) -> argparse.ArgumentParser:
    """Add ``ddr-escape kernel`` to ``subparsers`` and return its parser."""
    p = add_subcommand(
        subparsers,
        "kernel",
        "say which value kernel runs; build the compiled one",
        "Say which kernel computes the value: numpy, or the compiled one of the fast\n"
        "extra (numba), as DDR_ESCAPE_KERNEL=auto|numpy|compiled chooses. With --build,\n"
        "build the compiled kernel now and fill numba's cache, so that later processes\n"
        "load it instead of compiling it.",
        "  ddr-escape kernel\n  ddr-escape kernel --build\n",
    )
    p.add_argument("--build", action="store_true",
                   help="build the compiled kernel (needs the fast extra)")
    return p


def run_kernel(args: argparse.Namespace) -> int:
    """Print the kernel status; with ``--build``, build the compiled kernel first."""
    took = None
    if args.build:
        t0 = time.perf_counter()
        try:
            compiled.build()
        except ValueError as exc:
            raise CLIError(str(exc)) from None
        if importlib.util.find_spec("gymnasium") is not None:  # the rl extra: its kernels too
            from ..envs import _fused as fused  # deferred: gymnasium, only to build them

            # deferred: gymnasium, only to build them
            from ..envs import _period_reply as period_reply

            period_reply.build()
            fused.build()
        _build_multi()
        _build_flow()
        took = time.perf_counter() - t0
    status = compiled.status(decide=True)
    print(f"kernel asked for (DDR_ESCAPE_KERNEL): {status['choice']}")
    print(f"kernel running now: {status['active']}")
    print(f"numba installed (extra fast): {'yes' if status['numba_installed'] else 'no'}")
    if took is not None:
        print(f"compiled kernel built or loaded from numba's cache in {took:.2f} s")
    return 0


def _build_multi() -> None:
    """Compile the several-regions bounds' loops (:mod:`ddr_escape.multi._kernels`) into
    numba's cache: numba compiles on a first call, so this makes one small bounds call."""
    game = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5), (0.4, 2.0)])
    game.bounds([[[0.5, 0.0], [-0.5, 0.3], [0.2, -0.4]]])


def _build_flow() -> None:
    """Compile the continuous-time loop of the built-in strategies
    (:mod:`ddr_escape.sim._flow_kernels`) into numba's cache: two short plays."""
    if flow_kernels.compiled_advance() is not None:
        simulate_many(GameParameters.paper(), [(1.0, 0.5, 0.0, 0.0, 1.2),
                                               (0.3, -1.0, 0.0, 0.0, 0.0)],
                      "flee", "optimal", max_time=0.5)

"""Child processes after the persistent thread pool has started (issue 23, item 1).

A forked child inherits the pool of :mod:`ddr_escape.solution._value` without its threads;
until 0.3 work handed to it waited forever, so ``multiprocessing.Pool`` (whose default start
method on Linux is fork) and a bare ``os.fork()`` hung. Every child here must answer, with
the values the parent computes, within a deadline (a hang fails instead of blocking).
"""

from __future__ import annotations

import multiprocessing
import os
import time

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.solution import _compiled as compiled
from ddr_escape.solution import _value as value_module

# more than two chunks (value.run_chunks): the child's call goes to the pool
CHILD_STATES = 3 * (1 << 16) + 17
DEADLINE = 60.0  # s: a child that answers at all answers in a few seconds


def _child_states(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.uniform(-2, 2, CHILD_STATES), rng.uniform(-2, 2, CHILD_STATES)


def child_value(seed: int) -> np.ndarray:
    """What the children compute: Game.paper().value on an array that goes to the pool."""
    return Game.paper().value(*_child_states(seed))


@pytest.fixture
def started_pool(monkeypatch):
    """The parent has used its pool (on 300,000 states), with at least two workers."""
    if value_module._WORKERS < 2:  # one core: force the pool, as on the audit's machine
        monkeypatch.setattr(value_module, "_WORKERS", 2)
    x = np.linspace(-1, 1, 300_000)
    Game.paper().value(x, 0 * x)
    assert value_module._pool is not None
    return value_module._pool


def _kernels() -> list[str]:
    try:
        import numba  # noqa: F401
    except ImportError:
        return ["numpy"]
    return ["numpy", "compiled"]


@pytest.mark.parametrize("method", ["fork", "forkserver", "spawn"])
def test_a_multiprocessing_pool_answers_after_the_thread_pool_started(method, started_pool):
    expected = [child_value(seed) for seed in (1, 2)]
    with multiprocessing.get_context(method).Pool(2) as pool:
        got = pool.map_async(child_value, [1, 2]).get(timeout=DEADLINE)
    for a, b in zip(got, expected, strict=True):
        if method == "fork":  # the parent's copy: its kernel too, bit for bit
            assert np.array_equal(a, b, equal_nan=True)
        else:  # a fresh interpreter makes its own choice of kernel (numba hidden or not)
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kernel", _kernels())
def test_a_bare_fork_child_answers_with_both_kernels(kernel, started_pool):
    with compiled.use(kernel):
        expected = child_value(3)
        pid = os.fork()
        if pid == 0:  # the child: compute, compare, and leave without running pytest's exit
            ok = False
            try:
                ok = np.array_equal(child_value(3), expected, equal_nan=True)
            finally:
                os._exit(0 if ok else 1)
    end = time.monotonic() + DEADLINE
    while time.monotonic() < end:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            assert os.waitstatus_to_exitcode(status) == 0
            return
        time.sleep(0.02)
    os.kill(pid, 9)
    os.waitpid(pid, 0)
    pytest.fail(f"the forked child did not answer within {DEADLINE} s")

"""``_compiled.borrowed``: the array itself in Python, a view without reference counts when
compiled, read exactly as the array (values, shape, strides). Its use in the compiled loop
of the play engine is held to the numpy loop by tests/sim/test_flow_kernels.py."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.solution import _compiled as compiled
from ddr_escape.solution._borrowed import borrowed
from ddr_escape.solution._guess import guess_table

pytest.importorskip("numba")  # the fast extra; make test installs it


def _weighted(table, row: int) -> float:
    acc = 0.0
    for c in range(table.shape[1]):
        acc += (c + 1.0) * table[row, c]
    return acc


def _reads(table, out) -> None:
    view = borrowed(table)
    for r in range(view.shape[0]):
        acc = 0.0
        for c in range(view.shape[1]):
            acc += (c + 1.0) * view[r, c]
        out[r] = acc + view[r, 0] * view.strides[0]


def test_in_python_it_is_the_array_itself():
    a = np.arange(6.0).reshape(2, 3)
    assert borrowed(a) is a


def test_compiled_the_view_reads_as_the_array():
    with compiled.use("compiled"):
        fn = compiled.function(_reads)
    assert fn is not None
    for table in (guess_table(Game(1.0, 0.6, 1.0, 2.0)),
                  np.random.default_rng(3).normal(size=(40, 7))):
        out = np.empty(table.shape[0])
        fn(table, out)
        want = np.array([_weighted(table, r) + table[r, 0] * table.strides[0]
                         for r in range(table.shape[0])])
        np.testing.assert_array_equal(out, want)

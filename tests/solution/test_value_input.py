"""Bad and unusual state input to the value and the feedback: one ValueError naming the
parameter, NaN for non-finite states, every array kind and shape."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape import Region
from ddr_escape.solution._feedback import feedback

from parameter_sets import GAMES
from robustness_helpers import (
    strict_numerics,
)

# ---------------------------------------------------------------------------- 5. input


PAPER = GAMES["paper"]


@pytest.mark.parametrize(
    ("bad", "kind"),
    [
        (1j, "complex"),
        (np.array([1 + 2j]), "complex"),
        (np.array([1.0, None], dtype=object), "object"),
        (np.array([1.0], dtype=object), "object"),
        ("1.0", "string"),
        (np.array(["a"]), "string"),
        (b"1", "bytes"),
        ([[1.0, 2.0], [3.0]], ""),
        (None, "object"),
        ({"x": 1}, "object"),
    ],
)
@pytest.mark.parametrize("which", ["x", "y"])
def test_bad_state_input_raises_value_error_naming_the_parameter(bad, kind, which):
    args = {"x": 0.5, "y": 0.5, which: bad}
    for fn in (PAPER.value, PAPER.solve, PAPER.region, PAPER.value_and_gradient,
               lambda x, y: feedback(PAPER, x, y)):
        with pytest.raises(ValueError, match=rf"\b{which}\b.*{kind}"):
            fn(args["x"], args["y"])


def test_shape_mismatch_names_both_parameters():
    for fn in (PAPER.value, PAPER.solve, lambda x, y: feedback(PAPER, x, y)):
        with pytest.raises(ValueError, match=r"x \(3,\), y \(2,\)"):
            fn(np.zeros(3), np.zeros(2))
        with pytest.raises(ValueError, match="broadcast"):
            fn(np.zeros((0, 3)), np.zeros(2))


def test_non_finite_states_give_nan():
    x = np.array([np.nan, np.inf, -np.inf, 0.0, 0.0, 0.0, np.nan])
    y = np.array([0.0, 0.0, 0.0, np.nan, np.inf, -np.inf, np.inf])
    with strict_numerics():
        v = PAPER.value(x, y)
        sol = PAPER.solve(x, y)
        fb = feedback(PAPER, x, y)
    assert np.all(np.isnan(v)) and np.all(np.isnan(sol.value))
    assert np.all(sol.region == Region.INVALID)
    assert np.all(np.isnan(sol.gradient_x)) and np.all(np.isnan(sol.gradient_y))
    for arr in fb:
        assert np.all(np.isnan(arr))
    for a, b in zip(x, y, strict=True):
        with strict_numerics():
            assert np.all(np.isnan(feedback(PAPER, float(a), float(b))))
            assert np.isnan(PAPER.value(float(a), float(b)))


def test_accepted_array_kinds_and_shapes():
    ref = PAPER.value(np.array([0.0, 1.0, 0.5]), np.array([1.0, 0.0, 0.5]))
    # lists, tuples, integer and boolean arrays, numpy scalars, 0-d arrays
    assert np.array_equal(PAPER.value([0, 1, 0.5], (1, 0, 0.5)), ref)
    assert np.array_equal(PAPER.value(np.array([0, 1]), np.array([1, 0])), ref[:2])
    assert np.array_equal(PAPER.value(np.array([0, 1], np.int8), np.array([1, 0], np.uint64)),
                          ref[:2])
    assert np.array_equal(PAPER.value(np.array([False, True]), np.array([True, False])),
                          ref[:2])
    assert np.array_equal(PAPER.value(np.float32(0.5), np.float32(0.5)), ref[2])
    v = PAPER.value(np.array(0.5), np.array(0.5))
    assert v.shape == () and v == ref[2]
    assert PAPER.value(0.5, 0.5).shape == ()
    # empty inputs keep their shapes
    for shape in [(0,), (0, 3), (3, 0), (2, 0, 4)]:
        z = np.zeros(shape)
        assert PAPER.value(z, z).shape == shape
        sol = PAPER.solve(z, 0.0)
        assert sol.value.shape == shape and sol.region.shape == shape
        assert all(a.shape == shape for a in feedback(PAPER, z, z))
    assert PAPER.value(np.zeros((0, 3)), np.zeros(3)).shape == (0, 3)
    # broadcasting
    assert PAPER.value(np.zeros((3, 1)), np.zeros((1, 4))).shape == (3, 4)
    # non-contiguous and read-only views
    big = np.linspace(-1, 1, 40).reshape(4, 10)
    big.setflags(write=False)
    assert np.array_equal(PAPER.value(big[:, ::3], big[:, ::3].T.T),
                          PAPER.value(big[:, ::3].copy(), big[:, ::3].copy()))
    # scalar feedback: Python and numpy scalars and ints take the fast path, bools do not
    for a, b in ((0.5, 0.5), (np.float64(0.5), np.float32(0.5)), (1, 0), (np.int64(1), 0)):
        out = feedback(PAPER, a, b)
        ref_out = feedback(PAPER, np.array([float(a)]), np.array([float(b)]))
        assert all(o.shape == () for o in out)
        assert [float(o) for o in out[:3]] == [float(r[0]) for r in ref_out[:3]]
    assert all(np.shape(o) == () for o in feedback(PAPER, True, False))


def test_state_is_not_modified():
    x = np.array([0.5, -1.5, 2.5, np.nan])
    y = np.array([-0.2, 0.0, 0.1, 0.0])
    x0, y0 = x.copy(), y.copy()
    PAPER.value(x, y)
    PAPER.solve(x, y)
    feedback(PAPER, x, y)
    assert np.array_equal(x, x0, equal_nan=True) and np.array_equal(y, y0)

"""One rule for bad numbers (issue 17, defect 6): the scalar and array forms agree.

NaN in, NaN out, or the same ``ValueError``; never an ``OverflowError``, a math domain
error, or a ``RuntimeWarning`` that escapes.
"""

from __future__ import annotations

import inspect
import math
import warnings
from fractions import Fraction

import numpy as np
import pytest

from ddr_escape import Game, feedback, realistic_feedback, realistic_to_reduced, simulate
from ddr_escape.model import _terminal as terminal
from ddr_escape.solution import _construction as construction

PAPER = Game.paper()
EXTREME = [1.7e308, -1.7e308, math.inf, -math.inf, math.nan, 5e-324, 1e300]


@pytest.mark.parametrize("bad", [10**400, -(10**400)])
def test_huge_integers_are_a_value_error_in_both_forms(bad):
    with pytest.raises(ValueError, match="x must be within the float range"):
        feedback(PAPER, bad, 0)
    with pytest.raises(ValueError, match="x must be within the float range"):
        feedback(PAPER, np.array([bad], dtype=object), np.array([0.0]))
    with pytest.raises(ValueError, match="xp must be within the float range"):
        realistic_feedback(PAPER, bad, 0, 0, 0, 0)
    with pytest.raises(ValueError, match="evader_speed"):
        Game(Fraction(10**400), 0.5, 1, 2)


@pytest.mark.parametrize("theta", [math.inf, -math.inf, math.nan])
def test_a_non_finite_heading_gives_nan_in_both_forms(theta):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scalar = realistic_feedback(PAPER, 1.0, 0.5, 0.0, 0.0, theta)
        array = realistic_feedback(PAPER, np.array([1.0]), 0.5, 0.0, 0.0, theta)
    assert all(math.isnan(float(v)) for v in scalar)
    assert all(np.isnan(v).all() for v in array)


def test_no_warning_escapes_on_extreme_states():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for x in EXTREME:
            for y in (0.0, 1.0, x):
                PAPER.value(x, y)
                PAPER.solve(np.array([x]), np.array([y]))
                sca = feedback(PAPER, x, y)
                vec = feedback(PAPER, np.array([x]), np.array([y]))
                for a, b in zip(sca, vec, strict=True):
                    assert (math.isnan(a) and np.isnan(b[0])) or a == b[0]
                realistic_feedback(PAPER, x, y, 0.0, 0.0, 0.3)
                realistic_to_reduced(x, y, 0.0, 0.0, x)


def _public_functions(module):
    for name in module.__all__:
        fn = getattr(module, name)
        if inspect.isfunction(fn):
            yield name, fn, len(inspect.signature(fn).parameters) - 1


@pytest.mark.parametrize("module", [construction, terminal])
def test_no_warning_escapes_from_the_closed_forms(module):
    """64 calls of ``construction`` with inf used to warn before raising or returning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name, fn, n_args in _public_functions(module):
            for value in EXTREME:
                try:
                    fn(PAPER, *([value] * n_args))
                except ValueError:
                    pass  # documented: s outside the usable part, or not finite
            assert name


def test_a_huge_initial_state_names_the_state():
    """It used to blame max_time, which was never given."""
    with pytest.raises(ValueError, match="initial_state"):
        simulate(PAPER, (1e308, 0.0, -1e308, 0.0, 0.0))

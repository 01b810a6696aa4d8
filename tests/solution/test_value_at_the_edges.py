"""Accuracy at the edges of the supported range (issue 23, item 8).

Reference values are 50-digit evaluations (mpmath, offline) of the same equations: the
primary quadratic of eq. (18) and the root of the rotation residual G(s)
(:mod:`ddr_escape.solution._kernel`), which agree with the audit's independent 45-digit values.

* Next to the transition surface at large ρ_l a rotation shorter than ROTATION_SNAP ulps is
  treated as none by the play; until 0.3 its time was dropped from the value too, an error of
  3.3e-9 of V on the audit's state. The value now keeps it.
* Where the value is ill-conditioned (a state near the transition surface at ρ_l ~ 3e5), the
  error is of the order of V's spread over inputs 2 ulps away (docs/benchmarks.md).
* At ρ_v = 1 − 1e-9 the exact play's escape time matches V to the bound docs/benchmarks.md
  states, not to 1e-13 s.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game, simulate
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.solution import _compiled as compiled
from ddr_escape.solution._value import Region


def _kernels() -> list[str]:
    try:
        import numba  # noqa: F401
    except ImportError:
        return ["numpy"]
    return ["numpy", "compiled"]


AUDIT_GAME = Game(1.0, 0.5, 0.001, 1000.0)
AUDIT_STATE = (167.59973145773122, -985.8522273705657)
AUDIT_EXACT = 0.0058822184178182833212  # the audit's 0.005882218417818283
AUDIT_RANGE = (0.0058822184173, 0.0058822184183)  # V over inputs +-2 ulps away (the audit)


@pytest.mark.parametrize("kernel", _kernels())
def test_a_short_rotation_next_to_the_transition_surface_keeps_its_time(kernel):
    with compiled.use(kernel):
        scalar = float(AUDIT_GAME.value(*AUDIT_STATE))
        array = float(AUDIT_GAME.value(np.array([AUDIT_STATE[0]]), np.array([AUDIT_STATE[1]]))[0])
        sol = AUDIT_GAME.solve(*AUDIT_STATE)
    for v in (scalar, array, float(sol.value)):
        assert AUDIT_RANGE[0] <= v <= AUDIT_RANGE[1]
        assert abs(v - AUDIT_EXACT) <= 1e-10 * AUDIT_EXACT  # was 3.3e-9
    # the play translates at once (the rotation is below rounding), and the phases add up
    assert int(sol.region) == Region.TRANSITION and float(sol.rotation_time) == 0.0
    assert float(sol.translation_time) == float(sol.value)


@pytest.mark.parametrize("kernel", _kernels())
def test_an_ill_conditioned_state_is_within_its_input_rounding(kernel):
    g = Game(0.4488979075517677, 0.1886718627707294, 0.0019465890313236356, 535.4316234241412)
    exact = 0.0023180661445398424122
    spread = (0.0023180661390042551, 0.0023180661500754297)  # V at inputs +-2 ulps away
    with compiled.use(kernel):
        v = float(g.value(-472.19893587348406, 252.41856379221764))
    half_width = 0.5 * (spread[1] - spread[0])
    assert abs(v - exact) <= 1.5 * half_width  # measured 1.2 (2.9e-9 of V)


def _play_error(rho_l: float, seed: int) -> float:
    g = Game.from_ratios(1 - 1e-9, rho_l)
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(4):
        r = g.detection_radius * math.sqrt(rng.uniform())
        th = rng.uniform(0, 2 * math.pi)
        x, y = r * math.sin(th), r * math.cos(th)
        xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, math.pi / 2)
        res = simulate(g, (float(xp), float(yp), 0.0, 0.0, math.pi / 2))
        v = float(g.value(x, y))
        assert res.method == "exact" and res.escape_time is not None
        worst = max(worst, abs(res.escape_time - v) / v)
    return worst


@pytest.mark.parametrize("rho_l, bound", [(2.0, 5e-9), (1e6, 5e-7)])
def test_the_exact_play_at_rho_v_near_1_meets_the_stated_bound(rho_l, bound):
    """docs/benchmarks.md, "Accuracy at the edges": measured 1.0e-9 and 8e-8 (the audit 1.8e-7)."""
    assert _play_error(rho_l, seed=1) <= bound

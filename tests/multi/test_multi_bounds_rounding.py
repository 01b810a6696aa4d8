"""The several-regions bounds are rounded outward: lower <= upper always (issue 23, item 8).

Where the best plan is a region's own optimum, the lower bound max_i V_i and the plan's time
are the same number computed two ways; until 0.3 the "certified" upper bound came out below
the lower one by up to 13 ulps on 99 of 100 random configurations (and, in the audit's case,
below the exact value, 0.018580955209011697 s in 45-digit arithmetic).
"""

from __future__ import annotations

import numpy as np

from ddr_escape.model import _policy as policy
from ddr_escape.multi._game import MultiGame


def test_the_audit_s_case_brackets_the_exact_value():
    mg = MultiGame(0.6902365248231727, 0.218091597096531,
                   regions=[(0.07556407737502795, 0.5057985965243971)])
    lo, up = mg.bounds([[-0.4483491744106251, -0.22431931213271972]])
    exact = 0.018580955209011697  # mpmath, 45 digits (the audit)
    assert lo <= exact <= up
    unit = mg.half_axle / mg.evader_speed
    margin = getattr(policy, "BOUND_ULPS", 64) * policy.EPS * unit
    assert up - lo <= 2.5 * margin  # the margin, and no more


def test_lower_never_exceeds_upper_on_random_configurations():
    rng = np.random.default_rng(0)
    for _ in range(60):
        vr, b = rng.uniform(0.3, 2.0), rng.uniform(0.1, 1.0)
        regions = [(rng.uniform(0.05, 0.9) * vr, b * rng.uniform(1.2, 5.0))
                   for _ in range(int(rng.integers(1, 3)))]
        mg = MultiGame(vr, b, regions)
        c = np.stack([0.7 * r * rng.uniform(-1, 1, (30, 2)) for _, r in regions], axis=1)
        lo, up = mg.bounds(c)
        assert np.all(lo <= up), (vr, b, regions)
        assert np.all(lo >= 0)


def test_outside_every_region_both_bounds_stay_0():
    mg = MultiGame(1.0, 1.0, [(0.5, 2.0)])
    lo, up = mg.bounds([[5.0, 0.0]])
    assert lo == 0.0 and up == 0.0

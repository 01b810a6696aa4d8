"""The upper bound's search on symmetric and boundary states (ddr_escape.multi._turn, .roots).

Two identical regions placed symmetrically about the robot (mirror images across its
heading axis, across its side axis, or through it), with the robot on both circles, make
the resultant of the two regions' quadratics vanish to third order at m = 0; the root
isolation then halved ever more cells and ``MultiGame(1, 1, [(0.5, 2)] * 2).bounds([[-2, 0],
[2, 0]])`` exhausted the memory. Here, for random regions (identical or not) and symmetric
placements on, inside and just outside the circles:

* no root-isolation problem ever holds more than ``policy.MAX_ROOT_CELLS`` cells (checked
  at every evaluation, so a regression fails before it allocates much);
* the bound is never worse than the best of a dense grid of turns, and never better than
  the lower bound (no bound is raised to meet a wrong one).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ddr_escape.model._policy import MAX_ROOT_CELLS
from ddr_escape.multi import MultiGame
from ddr_escape.multi import _roots as R
from ddr_escape.multi import _turn as T
from ddr_escape.multi._bounds import plan_times

DENSE = np.linspace(-np.pi / 2, np.pi / 2, 4001)[None, :]


@pytest.fixture
def counted(monkeypatch):
    """isolate_roots whose function fails as soon as one problem holds too many cells."""
    seen = {"max": 0}
    isolate = R.isolate_roots

    def checked(fn, majorants, *args, **kwargs):
        n = majorants[2].shape[0]

        def fn_checked(rows, m):
            most = int(np.bincount(rows, minlength=n).max()) if rows.size else 0
            seen["max"] = max(seen["max"], most)
            assert most <= MAX_ROOT_CELLS, f"{most} cells in one problem"
            return fn(rows, m)

        return isolate(fn_checked, majorants, *args, **kwargs)

    monkeypatch.setattr(T, "isolate_roots", checked)
    return seen


def dense_best(mg, P):
    """The best of 4001 turns per direction, shape (S,)."""
    return np.min([plan_times(mg, P, np.broadcast_to(DENSE, (len(P), DENSE.shape[1])), d)
                   .min(axis=1) for d in (1.0, -1.0)], axis=0)


speed = st.sampled_from([0.0, 0.5]) | st.floats(0.0, 0.9)
radius = st.sampled_from([2.0]) | st.floats(1.05, 4.0)


# the fixture's patch holds for every example; its count is a running maximum
@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    v1=speed, r1=radius, other=st.one_of(st.none(), st.tuples(speed, radius)),
    half_axle=st.sampled_from([1.0]) | st.floats(0.2, 1.0),
    angle=st.sampled_from([0.0, np.pi / 2, np.pi / 4]) | st.floats(0.0, 2 * np.pi),
    scale=st.sampled_from([1.0, 1.0 - 2 ** -52, 1.0 + 2 ** -52]) | st.floats(0.3, 1.3),
    symmetry=st.sampled_from(["mirror-x", "mirror-y", "point"]),
)
def test_symmetric_states_stay_within_the_work_limit_and_beat_a_dense_search(
    counted, v1, r1, other, half_axle, angle, scale, symmetry
):
    regions = [(v1, r1), other if other is not None else (v1, r1)]  # None: identical
    mg = MultiGame(1.0, half_axle, regions)
    d = r1 * scale
    x, y = d * np.sin(angle), d * np.cos(angle)
    twin = {"mirror-x": (-x, y), "mirror-y": (x, -y), "point": (-x, -y)}[symmetry]
    P = np.array([[[x, y], twin]])
    lo, up = mg.bounds(P)
    assert np.isfinite(lo).all() and np.isfinite(up).all()
    assert counted["max"] <= MAX_ROOT_CELLS
    best = dense_best(mg, P)
    unit = half_axle / mg.evader_speed
    # exact optimiser: never worse than the grid (1e-12 relative, plus the outward rounding)
    assert up[0] <= best[0] + 1e-12 * max(best[0], unit) + 1e-13 * max(up[0], unit)
    assert lo[0] <= up[0]


def test_the_reported_state_and_a_batch_of_its_copies(counted):
    """The state of the report, alone and 2000 times over (one chunk of problems)."""
    mg = MultiGame(1, 1, [(0.5, 2)] * 2)
    lo, up = mg.bounds([[-2, 0], [2, 0]])
    # straight ahead (the grid's best, too) leaves both reachable discs (radius 2 + t/2,
    # centres 2 m to either side) when 4 + t² > (2 + t/2)², i.e. 3 t²/4 > 2 t: t = 8/3
    assert up == pytest.approx(8.0 / 3.0, rel=1e-12)
    assert 0 < lo <= up
    many = mg.bounds(np.broadcast_to([[-2.0, 0.0], [2.0, 0.0]], (2000, 2, 2)))
    assert np.all(many[1] == up) and np.all(many[0] == lo)
    assert counted["max"] <= MAX_ROOT_CELLS


def test_a_robot_just_outside_every_region_has_both_bounds_zero():
    """1 ulp outside both circles: escaped, both bounds 0 (the lower bound was 0.51 s)."""
    mg = MultiGame(1.0, 0.444, [(0.662, 3.95)] * 2)
    p = np.array([-3.094674143634687, -2.456878221609241])
    p = p * np.nextafter(3.95, 4.0) / np.hypot(*p)
    p = np.where(np.hypot(*p) > 3.95, p, p * (1 + 2 ** -52))
    assert np.hypot(*p) > 3.95
    lo, up = mg.bounds([p, -p])
    assert lo == 0.0 and up == 0.0


def test_the_work_arrays_stay_within_their_limit(monkeypatch):
    """No plan evaluation holds more than the work limit's numbers of centres.

    The candidate plans of all pairs were evaluated at once, a list that grows like N²: with
    N = 60, 2000 states asked for 52 GB. The limit is lowered here to 2^14 numbers (from
    MULTI_WORK_NUMBERS), so that a small game shows it: chunks of 42 states, blocks of 1024
    plans (the least block).
    """
    from ddr_escape.multi import _bounds as B

    limit = 2 ** 14
    monkeypatch.setattr(B, "MULTI_WORK_NUMBERS", limit, raising=False)
    monkeypatch.setattr(T, "MULTI_WORK_NUMBERS", limit, raising=False)
    most = {"numbers": 0}
    times = B.plan_times

    def counted(game, centres, turn, direction):
        plans = np.broadcast_shapes(np.shape(turn), (centres.shape[0], 1))
        most["numbers"] = max(most["numbers"], plans[0] * plans[1] * centres.shape[1] * 2)
        return times(game, centres, turn, direction)

    monkeypatch.setattr(B, "plan_times", counted)
    rng = np.random.default_rng(11)
    regions = [(float(v), float(r)) for v, r in zip(rng.uniform(0.1, 0.7, 6),
                                                    rng.uniform(1.5, 2.5, 6), strict=True)]
    mg = MultiGame(1.0, 1.0, regions)
    P = rng.uniform(-2.5, 2.5, (100, 6, 2))
    lo, up = mg.bounds(P)
    # a chunk's grid: 42 states x 20 plans; a block: 1024 plans
    assert most["numbers"] <= max(limit // (4 * 6 * 16) * 20, 1024) * 6 * 2, most
    assert np.all(lo <= up)
    held = (np.linalg.norm(P, axis=-1) <= mg.radii).any(axis=-1)
    assert np.all(up[held] > 0) and np.all(up[~held] == 0)
    unpatched = MultiGame(1.0, 1.0, regions)
    monkeypatch.undo()
    lo2, up2 = unpatched.bounds(P)  # the limit changes the work, never the bounds
    np.testing.assert_array_equal(lo2, lo)
    np.testing.assert_allclose(up2, up, rtol=1e-14)

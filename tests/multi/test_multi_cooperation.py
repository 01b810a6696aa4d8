"""Cooperative region strategies read off the numerical value (ddr_escape.multi._cooperation).

The claims of docs/multi.md, "Cooperation that pays": the one-step max-min is the scheme's
own step; on an affine value the regions move along its gradient; where the bounds agree
they play independently; the leader strategy keeps independent play's guarantee (the lower
bound, up to the sample-and-hold loss) against any robot; and on the starts of the table
the max-min regions hold the robots longer than independent play.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape.multi import MultiGame, play
from ddr_escape.multi._cooperation import (
    LeaderPolicyPursuers,
    SchemePolicyPursuers,
    one_step_values,
)
from ddr_escape.multi._numerical import NumericalValue, grid_bounds, numerical_value
from ddr_escape.multi._strategies import IndependentPursuers, reduced_centres

MG = MultiGame(1.0, 1.0, [(0.5, 2.0), (0.3, 2.5)])


class RandomEvader:
    """Random wheel speeds held for random times (seeded)."""

    name = "random"

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)

    def __call__(self, t, robot, centres):
        u1, u2 = self.rng.uniform(-1.0, 1.0, 2)
        return u1, u2, float(self.rng.uniform(0.05, 0.5))


_CACHE: dict[int, NumericalValue] = {}


def solved(n: int) -> NumericalValue:
    if n not in _CACHE:
        axis = np.linspace(-2.625, 2.625, n)
        _CACHE[n] = numerical_value(MG, n, bounds=grid_bounds(MG, axis))
    return _CACHE[n]


def affine(coef: np.ndarray, n: int = 9) -> NumericalValue:
    axis = np.linspace(-2.625, 2.625, n)
    grids = np.meshgrid(*([axis] * 4), indexing="ij")
    P = np.stack(grids, axis=-1).reshape((n,) * 4 + (2, 2))
    field = np.einsum("...ij,ij->...", P, coef) + 3.0
    zero = np.zeros_like(field)
    return NumericalValue(MG, axis, field, zero, zero + 10.0, 0.05)


def test_the_one_step_value_is_the_robots_best_answer():
    """On an affine T the max-min is τ + T(p + τ d) + min over the four vertex moves of the
    change, computed by hand."""
    coef = np.array([[0.3, -0.2], [0.5, 0.1]])
    nv = affine(coef)
    p = np.array([[0.5, 0.4], [-0.3, 0.8]])
    moves = np.array([[[0.5, 0.0], [0.0, 0.3]], [[0.0, -0.5], [-0.3, 0.0]]])
    tau = 0.1
    got = one_step_values(MG, nv, p, moves, tau)
    for m, g in zip(moves, got, strict=True):
        q = p + tau * m
        cands = [q - [0, tau], q + [0, tau]]
        for th in (tau, -tau):  # b = V_r = 1
            c, s = math.cos(th), math.sin(th)
            cands.append(np.stack([q[:, 0] * c + q[:, 1] * s, -q[:, 0] * s + q[:, 1] * c], -1))
        want = tau + min(float(np.sum(x * coef)) + 3.0 for x in cands)
        assert g == pytest.approx(want, abs=1e-12)


def test_on_an_affine_value_every_region_moves_along_its_gradient():
    """max over headings of ∇_i T · d_i is the gradient's direction (to half a heading step,
    with a short look-ahead: over a long one the robot's turn rotates the regions' moves)."""
    coef = np.array([[0.3, -0.2], [-0.1, 0.5]])
    nv = affine(coef)
    strat = SchemePolicyPursuers(MG, nv, headings=64, margin=0.0, lookahead=1e-4)
    strat._known = lambda p: False  # the field is not a value: never fall back
    robot = np.array([0.2, -0.1, 0.7])
    centres = np.array([[0.9, 0.3], [-0.5, 1.1]])
    out = strat(0.0, robot, centres)
    for i in range(2):
        # the world velocity's reduced direction against the gradient
        step = out[i, 0] * np.array([math.cos(out[i, 1]), math.sin(out[i, 1])]) * 1e-3
        before = reduced_centres(robot, centres)
        after = reduced_centres(robot, centres + np.eye(2)[i][:, None] * step)
        d = (after - before)[i]
        cosine = d @ coef[i] / (np.linalg.norm(d) * np.linalg.norm(coef[i]))
        assert cosine > math.cos(math.pi / 64 + 1e-3)
        assert out[i, 0] == pytest.approx(MG.speeds[i])


def test_where_the_bounds_agree_the_regions_play_independently():
    from ddr_escape.multi._study import random_starts

    nv = solved(9)
    robot = np.array([0.0, 0.0, math.pi / 2])  # reduced = world
    pool = random_starts(MG, 40, 1)
    lo, up = MG.bounds(pool)
    agree = pool[up - lo <= 1e-12][:3]
    assert len(agree) == 3
    for centres in agree:
        ind = IndependentPursuers(MG)(0.0, robot, centres)
        for s in (SchemePolicyPursuers(MG, nv), LeaderPolicyPursuers(MG, nv)):
            np.testing.assert_array_equal(s(0.0, robot, centres), ind)


@pytest.mark.parametrize("seed", range(4))
def test_the_leader_strategy_keeps_the_lower_bound_against_any_robot(seed):
    """LeaderPolicyPursuers holds every robot (random, plan, straight) until the lower bound
    minus two control periods (the sample-and-hold loss, as for independent play)."""
    nv = solved(9)
    rng = np.random.default_rng(seed)
    c = rng.uniform(-1.2, 1.2, (2, 2)) * MG.radii[:, None]
    while not (np.linalg.norm(c, axis=-1) < MG.radii).any():
        c = rng.uniform(-1.2, 1.2, (2, 2)) * MG.radii[:, None]
    lo = float(MG.lower_bound(c))
    period = 0.05
    for robot in (RandomEvader(seed), "plan", "straight"):
        r = play(MG, c, evader=robot, pursuers=LeaderPolicyPursuers(MG, nv),
                 control_period=period)
        assert not r.escape_time < lo - 2 * period  # NaN: no escape by the horizon


def test_bad_arguments():
    nv = solved(9)
    with pytest.raises(ValueError, match="2 regions"):
        SchemePolicyPursuers(MultiGame(1.0, 1.0, [(0.5, 2.0)]), nv)
    for kw, name in (({"headings": 2}, "headings"), ({"lookahead": 0.0}, "lookahead"),
                     ({"margin": -1.0}, "margin")):
        with pytest.raises(ValueError, match=name):
            LeaderPolicyPursuers(MG, nv, **kw)


@pytest.mark.slow
def test_cooperation_pays_against_the_straight_robot_on_gap_starts():
    """On two seeded starts of the table where the bounds differ (study.random_starts, seed 0),
    the max-min regions on a 17^4 solution hold the `straight` robot longer than independent
    play (docs/multi.md measures it on 65^4 over 24 starts)."""
    from ddr_escape.multi._study import random_starts

    nv = solved(17)
    pool = random_starts(MG, 320, 0)
    lo, up = MG.bounds(pool)
    gains = []
    for j in np.nonzero(up - lo > 0.05)[0][:2]:
        a = play(MG, pool[j], evader="straight", pursuers="independent", control_period=0.05)
        b = play(MG, pool[j], evader="straight", pursuers=SchemePolicyPursuers(MG, nv),
                 control_period=0.05)
        gains.append(b.escape_time - a.escape_time)
    assert min(gains) > 0.05

"""Simulations that start on the singular sets: no chattering, and agreement with the value
on the terminal circle."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from ddr_escape import Game, Region

from parameter_sets import GAMES
from robustness_helpers import (
    SINGULAR_GAMES,
    _evader_switches,
    mu_of,
    singular_states,
)

SIMULATION_GAMES = ["paper", "stationary", "fast_region", "large_l", "rho_v=0.999",
                    "rho_l=1.001", "rho_l=1000"]


def _simulate_from(game: Game, x: float, y: float):
    """Optimal vs optimal from reduced (x, y), exactly: the evader at the origin heading
    along world +x (θ_e = 0) gives x = −(y_p − y_e), y = x_p − x_e with no rounding."""
    from ddr_escape.sim._simulator import simulate

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return simulate(game, (float(y), -float(x), 0.0, 0.0, 0.0), samples=50)


@pytest.mark.parametrize("name", SIMULATION_GAMES)
def test_simulations_from_the_singular_sets_do_not_chatter(name):
    """Optimal vs optimal from singular states: at most one evader control switch.

    Optimal play is a rotation in place followed by a full-speed translation (the
    second switch the switching functions would call for never comes before the end
    of validity, docs/paper-notes.md gap 3), so the evader's (u1, u2) changes at most
    once between consecutive samples of ``result.controls``. On the dispersal surface
    the documented choice (upper arc) is one of the two optimal plays, so the same
    bound holds: the state leaves the surface at once and the choice is not revisited.
    From states strictly inside the disk the escape time equals V to 1e-9 (1 + V) s
    plus 1e-6 r_d μ(s) (the conditioning near the BUP). A crash counts as a failure.
    """
    game = SINGULAR_GAMES[name]
    x, y, labels = singular_states(game)
    sol = game.solve(x, y)
    live = np.nonzero(sol.region != Region.ESCAPED)[0]
    live = np.random.default_rng(0).choice(live, size=min(live.size, 60), replace=False)
    crashes, chatter, late = [], [], []
    for i in live:
        where = (labels[i], float(x[i]), float(y[i]))
        try:
            res = _simulate_from(game, x[i], y[i])
        except Exception as exc:  # noqa: BLE001 - collect them all, report below
            crashes.append((*where, repr(exc)))
            continue
        n = _evader_switches(res.controls)
        if n > 1:
            chatter.append((*where, n))
        if math.hypot(x[i], y[i]) < game.detection_radius * (1 - 1e-9):
            mu = float(mu_of(game, sol.terminal_angle[i]))
            tol = 1e-9 * (1 + float(sol.value[i])) + 1e-6 * mu * game.detection_radius
            if not res.escaped or abs(res.escape_time - float(sol.value[i])) > tol:
                late.append((*where, res.escape_time, float(sol.value[i])))
    assert not (crashes or chatter or late), (crashes[:3], chatter[:3], late[:3])


def test_simulation_and_value_agree_on_the_terminal_circle():
    """value() counts states within 4 ulp outside the circle as on it (V > 0 on the
    non-usable arc); simulate() uses the same rule for a game that is over at t = 0.

    This state is r_d (sin 120°, cos 120°) rounded: the boundary of the usable part
    of this game (|cos s| = ρ_v), where |∇V| = μ is unbounded, so V is ~1e-7 s of
    pure rounding and the two may differ by that much."""
    game = GAMES["large_l"]
    x, y = 17.320508075688775, -9.999999999999996  # r_d (sin 120°, cos 120°), rounded
    v = float(game.value(x, y))
    assert v > 0  # on the non-usable arc: the limit from inside
    res = _simulate_from(game, x, y)
    assert res.escape_time == pytest.approx(v, abs=1e-6)


@pytest.mark.parametrize("name", ["paper", "fast_region", "large_l"])
@pytest.mark.parametrize("s", [math.pi / 2, 1.4, 2.0])
def test_leaving_from_just_outside_the_non_usable_arc_escapes_at_once(name, s):
    """A start within rounding outside the non-usable arc is still in play (V > 0 there), and
    a robot that drives away from a stationary region has escaped at t = 0 in every mode.

    Before 0.2.0 simulate never counted it (the closed-form exit, the arc search and the ODE
    all looked only for a crossing from inside) and reported no escape at all."""
    from ddr_escape import simulate, simulate_many
    from ddr_escape.sim._escape import escaped_at_start

    game = GAMES[name]
    k = game.detection_radius * (1 + 2.3e-16)
    state = (k * math.sin(s), k * math.cos(s), 0.0, 0.0, math.pi / 2)
    assert state[0] ** 2 + state[1] ** 2 > game.detection_radius ** 2  # outside, by rounding
    assert not escaped_at_start(game, np.array(state))
    horizon = 20 * game.detection_radius / game.evader_speed
    exact = simulate(game, state, evader="straight", pursuer="stationary", max_time=horizon)
    held = simulate(game, state, evader="straight", pursuer="stationary", max_time=horizon,
                    control_period=0.05)
    many = simulate_many(game, np.array([state]), "straight", "stationary", max_time=horizon,
                         control_period=0.05)
    assert exact.escape_time == 0.0
    assert held.escape_time == 0.0
    assert many.escape_time[0] == 0.0
    # the optimal pursuer keeps it in play: the optimal play lasts V, as from inside
    optimal = simulate(game, state)
    assert optimal.escape_time == pytest.approx(float(game.value(*state[:2])), rel=1e-9)

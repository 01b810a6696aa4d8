"""The play engine held to independent references (issue 21, item 3).

References (tests/play_reference.py, no code of ddr_escape.sim in them): ``solve_ivp``
(DOP853, rtol 1e-12, atol 1e-13 b) on the closed loop with a terminal event on
|p - e|² - r_d² crossing upward, and a zero-order-hold player with its own closed-form
arcs. The strategies are black boxes, clipped as the simulator documents.

1. Smooth pairs (controls continuous, piecewise smooth along the play; checked on the
   reference's play by bisecting every jump): ``simulate`` in continuous time gives the
   reference's escape time to 1e-8 relative, in the paper's game, at rho_v = 0.95 and at
   rho_l = 100. The reference is converged: rtol 1e-12 and 1e-13 agree to <= 2.4e-11
   relative on all 84 cases (<= 7e-13 without the flee evader). With the flee evader the
   reference caps its step at 0.05 b/V_r: uncapped, DOP853 sometimes stepped over the
   0.01 rad steering band (no stage inside it) and was O(1) wrong (0.59 relative once at
   rtol 1e-13, 0.65 once at 1e-11), which ``defect`` flags (it is < 1e-4 on sound runs).
2. Discontinuous pairs: sampled plays converge to the continuous-time play at first
   order as the control period T -> 0 (observed orders in test_sampled_limit_*).
3. Flee. WHAT WAS WRONG IS THE NAMING: two different strategies are both called "flee".
   ``analysis._baselines.flee_time`` is right for what it computes: the OPEN-LOOP path
   (turn in place by alpha = pi - |beta|, then drive) against that path's best response;
   built as a PiecewiseConstantEvader it escapes at flee_time against the best response
   (to 1e-12) and no later against the stationary, chasing and optimal pursuers. The
   simulator's "flee" is a FEEDBACK (it re-aims at the centre all the time), and it is
   also simulated right: it is a different, weaker strategy.
   (a) Against "chase" it escapes when the centre does not reach the robot during the
       turn (r > V_d alpha b / V_r): the bearing is frozen while the robot turns, and the
       time is flee_time - O(band²) (0.01 rad band: 3.8e-4 s less at (0.909, -0.416),
       flee_time 5.3548 s). If the centre reaches the robot (at t_c = r / V_d, e.g.
       (0.1, 0.28): t_c = 0.495 s), both feedbacks are undefined at the contact; the
       Filippov inclusion there holds both "stay together for ever" and "leave along the
       current heading at any time", so the continuous-time play is not unique. Sampled
       plays take the first: the centre stays within V_d T of the robot and the robot
       dithers for ever (T = 0.01 and 0.001, bands 0.01 and 0.5). A Lipschitz chase
       (speed V_d min(1, r/delta)) never reaches the robot, and the flee then escapes,
       near t_r + r_d/(V_r - V_d) (7.6 s at (0.1, 0.28); flee_time says 11.25 s).
   (b) Against the optimal pursuer the flee feedback truly never escapes from many
       starts (8 of 14 seeded starts of the paper's game, e.g. (1.065, -0.342),
       (-0.62, -0.288), (0.3, 0.684), flee_time 5.35, 6.13, 9.95 s): the robot turns in
       place with the centre beside it (on the dispersal surface y = 0), and for
       |x| < 0.5956 m (about rho_v b = 0.6 m) the optimal pursuer's two choices there
       both push the state back onto y = 0 while it closes in: an attracting sliding
       mode, the robot turning for ever. A smooth pursuer that just circles the robot at
       its turn rate (speed V_r r / b <= V_d when r <= rho_v b) holds it as well. Every
       escaping start seen (12) escaped later than flee_time, by 0.0045 to 1.35 s (e.g.
       (0.235, -0.702): 4.0667 s, flee_time 3.9569 s). The open-loop path cannot be held:
       it stops turning at t_r whatever the centre does.
   So time_saved(...)["flee"] and the sweep's "saved over flee" are about the open-loop
   path, not about simulate(..., evader="flee"). Separately, sampled plays of the flee
   feedback chatter for T >= 0.02 b/V_r: its band is a loop of gain V_r/(b band) = 100/s,
   unstable under such a hold (the "never escapes at T = 0.05" of docs/benchmarks.md).

Tests that run ``simulate`` in continuous time on the flee evader (flee vs stationary,
chase or constant; flee vs optimal) take seconds to minutes with today's engine; they are
written for the new one and named ``*_needs_new_engine`` where all of them do.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.analysis._baselines import flee_time
from ddr_escape.model._frames import realistic_to_reduced, reduced_to_realistic
from ddr_escape.sim._simulator import simulate
from ddr_escape.sim._strategies import (
    ConstantPursuer,
    FleeEvader,
    PiecewiseConstantEvader,
    PiecewiseConstantPursuer,
    evader_strategy,
    pursuer_strategy,
)
from play_reference import (
    clipped_controls,
    continuous_along,
    defect,
    reference_play,
    reference_sampled,
)

PAPER = Game.paper()
GAMES = {
    "paper": PAPER,
    "rho_v_0.95": Game(1.0, 0.95, 1.0, 2.0),
    "rho_l_100": Game(1.0, 0.6, 1.0, 100.0),
}
REL = 1e-8  # continuous-time simulate vs the reference, relative
DEFECT = 1e-3  # the reference's own residual (sound runs: up to 1.4e-4; a skipped band: > 1)


def world(game, x, y, xe=0.0, ye=0.0, th=0.4):
    """The realistic state with the centre at reduced (x, y) from the robot's pose."""
    xp, yp = reduced_to_realistic(x, y, xe, ye, th)
    return np.array([float(xp), float(yp), xe, ye, th])


def turn_angle(x, y):
    """alpha = pi - |beta|: the open-loop flee's turn, rad (baselines.flee_time)."""
    return math.pi - abs(math.atan2(x, y))


# ---------------------------------------------------------------- user-written strategies
class Curvature:
    """Constant wheel speeds: a circle of constant curvature."""

    name = "curvature"

    def __init__(self, u1, u2):
        self.wheels = (u1, u2)

    def __call__(self, t, s):
        return self.wheels


class SteerAway:
    """omega = k sin(bearing - theta) away from the centre; wheels V_r -/+ b omega, clipped."""

    name = "steer-away"

    def __init__(self, game, gain):
        self.game, self.gain = game, gain

    def __call__(self, t, s):
        xp, yp, xe, ye, th = (float(v) for v in s)
        w = self.gain * math.sin(math.atan2(ye - yp, xe - xp) - th)
        vr, b = self.game.evader_speed, self.game.half_axle
        return vr - b * w, vr + b * w


class SoftChase:
    """Pure pursuit slowed near the robot: speed V_d min(1, r / delta), Lipschitz in the state."""

    name = "soft-chase"

    def __init__(self, game, delta):
        self.game, self.delta = game, delta

    def __call__(self, t, s):
        xp, yp, xe, ye, _ = (float(v) for v in s)
        dx, dy = xe - xp, ye - yp
        speed = self.game.pursuer_speed * min(1.0, math.hypot(dx, dy) / self.delta)
        return speed, math.atan2(dy, dx)


class Orbiter:
    """Moves the centre about the robot at the robot's own turn rate: omega x (p - e).

    It reads the evader's feedback (a pursuer may know it). While the robot turns in place
    the centre then keeps its bearing from the robot's heading; that needs speed
    |omega| r, within V_d when r <= rho_v b.
    """

    name = "orbiter"

    def __init__(self, game, evader):
        self.game, self.evader = game, evader

    def __call__(self, t, s):
        xp, yp, xe, ye, _ = (float(v) for v in s)
        u1, u2 = self.evader(t, s)
        w = (u2 - u1) / (2.0 * self.game.half_axle)
        vx, vy = -w * (yp - ye), w * (xp - xe)
        return math.hypot(vx, vy), math.atan2(vy, vx)


# ---------------------------------------------------------------- 1. smooth pairs
SMOOTH_PAIRS = [
    ("flee", "stationary"), ("flee", "chase"), ("flee", "constant"),
    ("straight", "stationary"), ("straight", "chase"), ("straight", "optimal"),
    ("curvature", "constant"), ("steer", "constant"), ("steer", "chase"),
    ("curvature", "chase"),  # paper only: at rho_v 0.95 / rho_l 100 it never escapes
]
FLEE_CONTINUOUS = {("flee", "stationary"), ("flee", "chase"), ("flee", "constant")}


def smooth_starts(gname, pair, n=3):
    """n seeded starts of ``pair`` in game ``gname``: (state, heading of a constant pursuer).

    Chosen so that the pair stays smooth and the play is short: a chasing centre must not
    reach the flee robot during its turn (r > 1.25 V_d alpha b / V_r, see test 3a); a
    constant pursuer heads away from the robot, within 1 rad, so the exit is transversal;
    in the large game the flee robot starts with the centre within 1 rad of behind it.
    """
    game = GAMES[gname]
    rd, vd = game.detection_radius, game.pursuer_speed
    big = rd > 10
    rlo, rhi = (0.8, 0.95) if big else (0.2, 0.9)
    rng = np.random.default_rng(1000 * list(GAMES).index(gname) + SMOOTH_PAIRS.index(pair))
    out = []
    while len(out) < n:
        r = rd * math.sqrt(rng.uniform(rlo**2, rhi**2))
        a = rng.uniform(-math.pi, math.pi)
        x, y = r * math.sin(a), r * math.cos(a)
        pose = rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-math.pi, math.pi)
        s0 = world(game, x, y, *pose)
        alpha = turn_angle(x, y)
        if pair[0] == "flee" and big and alpha > 1.0:
            continue
        contact = r <= 1.25 * vd * alpha * game.half_axle / game.evader_speed
        if pair == ("flee", "chase") and contact:
            continue
        away = math.atan2(s0[1] - s0[3], s0[0] - s0[2])
        heading = away + rng.uniform(-1.0, 1.0) if pair[1] == "constant" else None
        out.append((s0, heading))
    return out


def make_pair(game, pair, heading):
    en, pn = pair
    ev = {"flee": lambda: evader_strategy(game, "flee"),
          "straight": lambda: evader_strategy(game, "straight"),
          "curvature": lambda: Curvature(0.7, 1.0),
          "steer": lambda: SteerAway(game, 0.3)}[en]()
    if pn == "constant":
        return ev, ConstantPursuer(game.pursuer_speed, heading)
    pu = pursuer_strategy(game, pn)
    return ev, pu


def smooth_params():
    params = []
    for gname in GAMES:
        for pair in SMOOTH_PAIRS:
            if pair == ("curvature", "chase") and gname != "paper":
                continue
            for k in range(3):
                quick = gname == "paper" and k == 0
                marks = [] if quick else [pytest.mark.slow]
                engine = "-needs_new_engine" if pair in FLEE_CONTINUOUS else ""
                params.append(pytest.param(gname, pair, k, marks=marks,
                                           id=f"{gname}-{pair[0]}-{pair[1]}-{k}{engine}"))
    return params


def max_step_of(pair):
    """The reference's step cap, time units: 0.05 with the flee evader (its steering band)."""
    return 0.05 if pair[0] == "flee" else math.inf


def t_max_of(game):
    return 20.0 * game.detection_radius / (game.evader_speed - game.pursuer_speed)


@pytest.mark.parametrize(("gname", "pair", "k"), smooth_params())
def test_continuous_play_matches_reference(gname, pair, k):
    """Smooth pair: simulate(control_period=None) escapes when the reference does, to 1e-8."""
    game = GAMES[gname]
    s0, heading = smooth_starts(gname, pair)[k]
    ev, pu = make_pair(game, pair, heading)
    ref = reference_play(game, s0, ev, pu, t_max_of(game), max_step=max_step_of(pair))
    assert ref.escape_time is not None
    assert defect(game, ev, pu, ref) < DEFECT  # the reference solved eq. (1) ...
    assert continuous_along(game, ev, pu, ref)  # ... and the pair is smooth along the play
    res = simulate(game, s0, ev, pu, max_time=t_max_of(game), samples=10)
    assert res.escape_time == pytest.approx(ref.escape_time, rel=REL, abs=0.0)


def converged_params():
    params = []
    for gname in GAMES:
        for pair in SMOOTH_PAIRS:
            if pair == ("curvature", "chase") and gname != "paper":
                continue
            for k in range(3):
                marks = [] if gname == "paper" and k == 0 else [pytest.mark.slow]
                params.append(pytest.param(gname, pair, k, marks=marks,
                                           id=f"{gname}-{pair[0]}-{pair[1]}-{k}"))
    return params


@pytest.mark.parametrize(("gname", "pair", "k"), converged_params())
def test_reference_is_converged(gname, pair, k):
    """The reference at rtol 1e-12 and at rtol 1e-13 are both sound and agree to 1e-10.

    Recorded (all 84 cases): at most 2.4e-11 relative with the flee evader (max_step
    0.05), at most 7e-13 for the other pairs. Without the step cap the flee runs were
    sometimes wrong by O(1) (a step over the band: paper-flee-stationary-1 at 1e-13,
    paper-flee-stationary-0 at 1e-11), which ``defect`` flags.
    """
    game = GAMES[gname]
    s0, heading = smooth_starts(gname, pair)[k]
    ev, pu = make_pair(game, pair, heading)
    cap = max_step_of(pair)
    fine = reference_play(game, s0, ev, pu, t_max_of(game), max_step=cap)
    finer = reference_play(game, s0, ev, pu, t_max_of(game), rtol=1e-13, atol=1e-14, max_step=cap)
    assert defect(game, ev, pu, fine) < DEFECT
    assert defect(game, ev, pu, finer) < DEFECT
    assert finer.escape_time == pytest.approx(fine.escape_time, rel=1e-10, abs=0.0)


# ---------------------------------------------------------------- 2. discontinuous pairs: T -> 0
PERIODS = np.array([0.02, 0.01, 0.005, 0.0025])  # s; b/V_r = 1 s in the paper's game
# The flee's steering band is a proportional loop of gain V_r/(b band) = 100/s: a hold of
# 0.02 s is at its stability limit (the play chatters: 1.85 s late from (0.235, -0.702))
# and 0.01 s makes it deadbeat (an error far below the trend), so the flee pairs are
# sampled at shorter periods.
FLEE_PERIODS = np.array([0.008, 0.004, 0.002, 0.001])
# flee vs optimal pursuer: seeded starts (numpy default_rng(2024), reduced (x, y), m,
# rounded) from which the flee feedback escapes; from 8 of the 14 draws it never does
# (see test 3b).
FLEE_ESCAPES = [(-1.541, -0.351), (-1.476, -1.186), (1.786, -0.573), (0.757, -0.757),
                (-1.044, -0.577), (-1.705, 0.198)]


def rotation_starts(seed, n):
    """n seeded reduced starts in the paper game's rotation region (region code 2)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        r = PAPER.detection_radius * math.sqrt(rng.uniform(0.05, 0.9))
        a = rng.uniform(-math.pi, math.pi)
        x, y = r * math.sin(a), r * math.cos(a)
        if int(PAPER.solve(x, y).region) == 2:
            out.append((x, y))
    return out


SAMPLED_CASES = {
    "flee-optimal": ("flee", "optimal", FLEE_PERIODS, FLEE_ESCAPES[:4], False),
    "optimal-chase": ("optimal", "chase", PERIODS, rotation_starts(11, 6), True),
    "optimal-stationary": ("optimal", "stationary", PERIODS, rotation_starts(12, 6), True),
    "straight-optimal": ("straight", "optimal", PERIODS, rotation_starts(13, 4), False),
}


def observed_order(periods, errors):
    """Slope of log(error) against log(T)."""
    return float(np.polyfit(np.log(periods), np.log(errors), 1)[0])


def check_sampled_limit(periods, sampled, cont, pooled):
    """|t_T - t_cont| -> 0 at first order; returns the observed order(s).

    ``sampled``: escape times (starts x periods), ``cont``: continuous-time ones. A start
    whose sampled plays are all within 1e-9 relative is converged already. Each other
    start has an error below 2 T (first order, T in time units), and the order fitted to
    log error vs log T is at least 0.8: per start, or, with ``pooled``, of the mean error
    over the starts. Pooling is for the optimal evader: its sampled switch from turning to
    driving lands on the first sample after the continuous one, so one start's error is a
    sawtooth in T (per-start orders from -0.03 to 3.4 were seen) whose mean over starts
    is first order.
    """
    sampled = np.asarray(sampled, dtype=float)
    cont = np.asarray(cont, dtype=float)
    assert np.all(np.isfinite(sampled)), "a sampled play did not escape"
    err = np.abs(sampled - cont[:, None])
    done = err.max(axis=1) <= 1e-9 * cont
    live = err[~done]
    assert np.all(live <= 2.0 * periods), (err, periods)
    if live.size == 0:
        return []
    orders = [observed_order(periods, live.mean(axis=0))] if pooled else [
        observed_order(periods, row) for row in live]
    assert min(orders) >= 0.8, orders
    return orders


def sampled_times(ev, pu, starts, periods, t_max):
    return [[simulate(PAPER, world(PAPER, x, y), ev, pu, max_time=t_max, control_period=float(T),
                      samples=2).escape_time or math.nan for T in periods] for x, y in starts]


def t_max_paper(x, y):
    return 3.0 * float(PAPER.value(x, y)) + 15.0


@pytest.mark.parametrize("name", [
    pytest.param("flee-optimal", marks=pytest.mark.slow, id="flee-optimal-needs_new_engine"),
    pytest.param("optimal-chase", marks=pytest.mark.slow),
    pytest.param("optimal-stationary", marks=pytest.mark.slow),
    pytest.param("straight-optimal", marks=pytest.mark.slow)])
def test_sampled_limit_is_the_continuous_play(name):
    """Sampled plays converge to simulate(control_period=None) at first order.

    Observed with today's sampled engine (orders of log error vs log T): flee-optimal
    1.00 on every start (errors up to 0.79 T), optimal-chase 0.87 pooled (per start 0.02
    to 1.19), optimal-stationary 1.13 pooled (per start 0.46 to 1.79), straight-optimal
    1.00-1.01 on every start (in fact a smooth pair along these plays, see part 1). The
    continuous time is also held to the reference integrated through the jumps (good to
    about its tolerance there: 1e-7 relative).
    """
    en, pn, periods, starts, pooled = SAMPLED_CASES[name]
    ev, pu = evader_strategy(PAPER, en), pursuer_strategy(PAPER, pn)
    cont, refs = [], []
    for x, y in starts:
        t_max = t_max_paper(x, y)
        s0 = world(PAPER, x, y)
        cont.append(simulate(PAPER, s0, ev, pu, max_time=t_max, samples=2).escape_time)
        refs.append(reference_play(PAPER, s0, ev, pu, t_max, max_step=0.05).escape_time)
    assert None not in cont and None not in refs
    np.testing.assert_allclose(cont, refs, rtol=1e-7, atol=0.0)
    sampled = sampled_times(ev, pu, starts, periods, max(t_max_paper(x, y) for x, y in starts))
    check_sampled_limit(periods, sampled, cont, pooled)


@pytest.mark.slow
def test_sampled_flee_limit_is_the_reference():
    """The reference side of flee-optimal (runs today): sampled plays -> the reference.

    The reference here integrates straight through the optimal pursuer's jumps; rtol 1e-11
    and 1e-12 agree to 1e-8, far below the sampled errors (4e-4 s and up).
    """
    en, pn, periods, starts, pooled = SAMPLED_CASES["flee-optimal"]
    ev, pu = evader_strategy(PAPER, en), pursuer_strategy(PAPER, pn)
    refs = []
    for x, y in starts:
        fine = reference_play(PAPER, world(PAPER, x, y), ev, pu, t_max_paper(x, y), max_step=0.05)
        coarse = reference_play(PAPER, world(PAPER, x, y), ev, pu, t_max_paper(x, y),
                                rtol=1e-11, atol=1e-12, max_step=0.05)
        assert coarse.escape_time == pytest.approx(fine.escape_time, rel=1e-7)
        refs.append(fine.escape_time)
    sampled = sampled_times(ev, pu, starts, periods, max(t_max_paper(x, y) for x, y in starts))
    check_sampled_limit(periods, sampled, refs, pooled)


@pytest.mark.parametrize("name", list(SAMPLED_CASES))
def test_sampled_engine_is_an_exact_zero_order_hold(name):
    """simulate(control_period=T) is the zero-order hold written apart in play_reference.

    Same semantics (controls read at t = kT, held, exact arcs in between), separate
    code: the escape times agree to 1e-10 relative (seen: 1e-15).
    """
    en, pn, periods, starts, _ = SAMPLED_CASES[name]
    ev, pu = evader_strategy(PAPER, en), pursuer_strategy(PAPER, pn)
    for x, y in starts[:1]:
        period = periods[1]
        t_max = t_max_paper(x, y)
        s0 = world(PAPER, x, y)
        res = simulate(PAPER, s0, ev, pu, max_time=t_max, control_period=float(period), samples=2)
        ref = reference_sampled(PAPER, s0, ev, pu, float(period), t_max)
        assert ref.escape_time is not None
        assert res.escape_time == pytest.approx(ref.escape_time, rel=1e-10, abs=0.0)


# ---------------------------------------------------------------- 3. flee: feedback vs open loop
def open_loop_flee(game, x, y, period=None):
    """The path flee_time prices, as a PiecewiseConstantEvader: turn in place by alpha the
    shorter way (to the left if the centre is on the right, x > 0), then drive forward.

    With ``period`` the turn lasts n periods exactly (n T as the engines compute it), so
    that a sampled play holds this very path. Returns (evader, t_r, T).
    """
    vr = game.evader_speed
    t_r = turn_angle(x, y) * game.half_axle / vr
    period_used = None
    if period is not None:
        n = max(1, round(t_r / period))
        period_used = t_r / n
        t_r = n * period_used
    side = 1.0 if x > 0 else -1.0
    return PiecewiseConstantEvader([t_r], [(-side * vr, side * vr), (vr, vr)]), t_r, period_used


def best_response(game, s0, t_r):
    """flee_time's best response: full speed along the ray from the centre's start through
    the robot; if that would pass the robot by r_d during the turn, it stops sigma short of
    that until the turn ends. Returns (pursuer, sigma / (V_r - V_d)), the second the time
    by which it falls short of the supremum flee_time.
    """
    vd, rd = game.pursuer_speed, game.detection_radius
    psi = math.atan2(s0[3] - s0[1], s0[2] - s0[0])
    r = math.hypot(s0[2] - s0[0], s0[3] - s0[1])
    if vd * t_r < r + rd:
        return PiecewiseConstantPursuer([], [(vd, psi)]), 0.0
    sigma = 1e-6 * rd
    t_stop = (r + rd - sigma) / vd
    pursuer = PiecewiseConstantPursuer([t_stop, t_r], [(vd, psi), (0.0, psi), (vd, psi)])
    return pursuer, sigma / (game.evader_speed - vd)


@settings(max_examples=10, deadline=None)
@given(gname=st.sampled_from(["paper", "rho_v_0.95"]), r_frac=st.floats(0.02, 0.98),
       beta=st.floats(-3.1, 3.1).filter(lambda b: abs(b) > 1e-3),
       pose=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-math.pi, math.pi)))
@example(gname="rho_v_0.95", r_frac=0.2, beta=0.3, pose=(0.0, 0.0, 0.0))  # it stops
@example(gname="paper", r_frac=0.15, beta=2.5, pose=(1.0, -1.0, 2.0))  # it passes the robot
def test_open_loop_flee_against_its_best_response_is_flee_time(gname, r_frac, beta, pose):
    """(3c) The open-loop flee path against flee_time's best response escapes at flee_time."""
    game = GAMES[gname]
    r = r_frac * game.detection_radius
    x, y = r * math.sin(beta), r * math.cos(beta)
    s0 = world(game, x, y, *pose)
    ev, t_r, _ = open_loop_flee(game, x, y)
    pu, short = best_response(game, s0, t_r)
    expected = float(flee_time(game, x, y))
    ref = reference_play(game, s0, ev, pu, expected + 10.0)
    assert ref.escape_time == pytest.approx(expected - short, rel=1e-9, abs=1e-9)


@pytest.mark.parametrize(("gname", "xy"), [
    ("paper", (0.909, -0.416)), ("paper", (0.1, 0.28)),
    # the best response stops here (V_d t_r > r + r_d)
    pytest.param("rho_v_0.95", (0.12, 0.38), marks=pytest.mark.slow)])
def test_open_loop_flee_best_response_through_simulate(gname, xy):
    """(3c) The same through simulate in continuous time (both players open loop)."""
    game = GAMES[gname]
    s0 = world(game, *xy, 0.7, -0.2, 1.1)
    ev, t_r, _ = open_loop_flee(game, *xy)
    pu, short = best_response(game, s0, t_r)
    expected = float(flee_time(game, *xy))
    res = simulate(game, s0, ev, pu, max_time=expected + 10.0, samples=10)
    assert res.escape_time == pytest.approx(expected - short, rel=1e-9, abs=0.0)


# (reduced start, whether the chasing centre reaches the robot during the turn)
OPEN_LOOP_STARTS = [((0.909, -0.416), False), ((-1.2, 0.9), False), ((-1.53, -0.149), False),
                    ((0.1, 0.28), True), ((-0.645, 0.995), True)]
OPEN_LOOP_QUICK = {0, 3}


@pytest.mark.parametrize(("xy", "contact"), [
    p if k in OPEN_LOOP_QUICK else pytest.param(*p, marks=pytest.mark.slow)
    for k, p in enumerate(OPEN_LOOP_STARTS)])
def test_open_loop_flee_is_no_later_against_other_pursuers(xy, contact):
    """(3c) Against stationary, chasing and optimal pursuers the open-loop path escapes by
    flee_time (a sup over all pursuers), at the closed forms where there are some.

    Stationary: t_r + (r_d - r)/V_r. Chase without contact: it is the best response, so
    flee_time itself. Chase with contact: the centre sits on the robot until the turn ends
    (the robot is still, so that is the only Filippov motion), t_r + r_d/(V_r - V_d).
    Sampled pursuers with the turn a whole number of periods are admissible pursuers
    against the exact path: no later than flee_time, to rounding.
    """
    g = PAPER
    vr, vd, rd = g.evader_speed, g.pursuer_speed, g.detection_radius
    x, y = xy
    r = math.hypot(x, y)
    s0 = world(g, x, y, -0.4, 0.9, 2.0)
    ft = float(flee_time(g, x, y))
    ev, t_r, _ = open_loop_flee(g, x, y)
    assert contact == (vd * t_r > r)
    still = reference_play(g, s0, ev, pursuer_strategy(g, "stationary"), ft + 5.0)
    assert still.escape_time == pytest.approx(t_r + (rd - r) / vr, rel=1e-9)
    if not contact:
        chased = reference_play(g, s0, ev, pursuer_strategy(g, "chase"), ft + 5.0)
        assert chased.escape_time == pytest.approx(ft, rel=1e-9)
    ev_t, t_r_t, period = open_loop_flee(g, x, y, period=0.004)
    for name in ("chase", "optimal"):
        sampled = reference_sampled(g, s0, ev_t, pursuer_strategy(g, name), period, ft + 5.0)
        assert sampled.escape_time is not None
        assert sampled.escape_time <= float(flee_time(g, x, y)) + 1e-9, name
        if name == "chase" and contact:
            stuck = t_r_t + rd / (vr - vd)  # the centre on the robot until the turn ends
            assert sampled.escape_time == pytest.approx(stuck, abs=2 * vd * period / (vr - vd))


@pytest.mark.slow
@pytest.mark.parametrize(("xy", "contact"), OPEN_LOOP_STARTS)
def test_open_loop_flee_is_no_later_than_flee_time_in_simulate(xy, contact):
    """(3c) simulate in continuous time, open-loop flee vs chase and optimal: <= flee_time."""
    s0 = world(PAPER, *xy, -0.4, 0.9, 2.0)
    ev, _, _ = open_loop_flee(PAPER, *xy)
    ft = float(flee_time(PAPER, *xy))
    for name in ("chase", "optimal"):
        res = simulate(PAPER, s0, ev, name, max_time=ft + 5.0, samples=10)
        assert res.escape_time is not None and res.escape_time <= ft * (1 + 1e-9), name


FLEE_CHASE_FREE = [("paper", (0.909, -0.416)),
                   pytest.param("paper", (1.5, 0.3), marks=pytest.mark.slow),
                   pytest.param("paper", (-1.2, -1.0), marks=pytest.mark.slow),
                   pytest.param("rho_v_0.95", (0.3, -1.5), marks=pytest.mark.slow)]


@pytest.mark.parametrize(("gname", "xy"), FLEE_CHASE_FREE)
def test_flee_feedback_vs_chase_is_flee_time_up_to_band_squared(gname, xy):
    """(3a) No contact (r > V_d t_r): the chasing centre moves along the line to the robot,
    the bearing is frozen while the robot turns, and the feedback escapes at flee_time
    less O(band²): the gap to flee_time is positive and quarters when the band halves.

    Seen at (0.909, -0.416), paper: 3.83e-4, 9.74e-5, 2.46e-5 s for bands 0.01, 0.005,
    0.0025 rad (flee_time 5.3548 s).
    """
    game = GAMES[gname]
    x, y = xy
    t_r = turn_angle(x, y) * game.half_axle / game.evader_speed
    assert math.hypot(x, y) > game.pursuer_speed * t_r  # no contact
    s0 = world(game, x, y, 0.3, 0.2, -0.8)
    ft = float(flee_time(game, x, y))
    chase = pursuer_strategy(game, "chase")
    gaps = []
    for band in (0.01, 0.005, 0.0025):
        flee = FleeEvader(game, band=band)
        ref = reference_play(game, s0, flee, chase, ft + 20.0, max_step=0.05)
        assert defect(game, flee, chase, ref) < DEFECT
        gaps.append(ft - ref.escape_time)
    assert min(gaps) > 0
    assert 3.5 < gaps[0] / gaps[1] < 4.5 and 3.5 < gaps[1] / gaps[2] < 4.5, gaps


CONTACT_STARTS = [(0.1, 0.28), (0.3, 0.5)]  # chase reaches the robot at r/V_d < t_r


@pytest.mark.slow
@pytest.mark.parametrize("xy", CONTACT_STARTS)
def test_flee_feedback_vs_chase_after_contact_is_stuck_when_sampled(xy):
    """(3a) Contact: sampled plays never escape; the centre stays within V_d T of the robot.

    At the contact both feedbacks are undefined; the Filippov inclusion holds "together
    for ever" as well as "leave along the heading", and the zero-order hold picks the
    first: the centre overshoots the robot each period, the robot turns back and forth.
    """
    g = PAPER
    s0 = world(g, *xy, 0.5, -0.3, 1.0)
    ft = float(flee_time(g, *xy))
    flee, chase = evader_strategy(g, "flee"), pursuer_strategy(g, "chase")
    for period in (0.004, 0.002):
        ref = reference_sampled(g, s0, flee, chase, period, ft + 5.0)
        assert ref.escape_time is None
        xp, yp, xe, ye, _ = ref.final_state
        assert math.hypot(xp - xe, yp - ye) <= g.pursuer_speed * period * (1 + 1e-9)
    res = simulate(g, s0, flee, chase, max_time=ft + 5.0, control_period=0.004, samples=2)
    assert res.escape_time is None


@pytest.mark.parametrize("xy", CONTACT_STARTS)
def test_flee_feedback_escapes_a_lipschitz_chase(xy):
    """(3a) A chase that slows near the robot (speed V_d min(1, r/delta)) never reaches it:
    the bearing stays frozen, the robot finishes its turn and escapes, at the closed form
    of that chase against the open-loop path less up to 2 band b/V_r (the band ends the
    turn early), well before flee_time.
    """
    g = PAPER
    vr, vd, rd, b = g.evader_speed, g.pursuer_speed, g.detection_radius, g.half_axle
    x, y = xy
    r, t_r, delta = math.hypot(x, y), turn_angle(x, y) * b / vr, 0.2
    # the centre closes to delta at full speed, then exponentially (rate k) till t_r;
    # then the gap grows, at V_r - k gap below delta and at V_r - V_d above it
    k = vd / delta
    t_delta = (r - delta) / vd
    gap_r = delta * math.exp(-k * (t_r - t_delta))
    target = vr / k
    closed = (t_r + math.log((target - gap_r) / (target - delta)) / k
              + (rd - delta) / (vr - vd))
    flee, soft = evader_strategy(g, "flee"), SoftChase(g, delta)
    ref = reference_play(g, world(g, x, y, 0.5, -0.3, 1.0), flee, soft, 40.0, max_step=0.05)
    assert defect(g, flee, soft, ref) < DEFECT
    assert closed - 2 * 0.01 * b / vr <= ref.escape_time <= closed
    assert ref.escape_time < float(flee_time(g, x, y)) - 2.0


def reduced_rate(game, controls, state):
    """Eq. (3): (x', y') of the reduced state under realistic controls (u1, u2, v_p, psi)."""
    u1, u2, vp, psi = controls
    x, y = (float(c) for c in realistic_to_reduced(*state))
    w = (u2 - u1) / (2.0 * game.half_axle)
    v2 = state[4] - psi
    return w * y + vp * math.sin(v2), -w * x - 0.5 * (u1 + u2) + vp * math.cos(v2)


def test_flee_feedback_slides_on_the_dispersal_surface():
    """(3b) Centre beside the robot (y = 0), |x| < ~rho_v b: against the optimal pursuer the
    flee feedback turns in place, and the field points onto y = 0 from both sides, with
    the sliding motion closing in (|x| decreasing): an attracting sliding mode, the
    unique Filippov motion, along which the robot turns for ever. Beyond 0.5956 m
    the pursuer can no longer keep up with the turn and the state leaves the surface.
    """
    flee, opt = evader_strategy(PAPER, "flee"), pursuer_strategy(PAPER, "optimal")
    eps = 1e-7

    def field(x, y):
        s = world(PAPER, x, y, 0.2, -0.1, 0.9)
        c = clipped_controls(PAPER, flee, opt, 0.0, s)
        assert c[0] == -c[1] and abs(c[0]) == PAPER.evader_speed  # turning in place
        return reduced_rate(PAPER, c, s)

    for x in [s * m for m in np.linspace(0.05, 0.55, 11) for s in (1.0, -1.0)]:
        (xa, ya), (xb, yb) = field(x, eps), field(x, -eps)
        assert ya < 0 < yb, x
        lam = yb / (yb - ya)  # the convex combination with y' = 0
        assert (lam * xa + (1 - lam) * xb) * math.copysign(1.0, x) < 0, x
    for x in (0.61, -0.61, 0.8, -0.8):
        (_, ya), (_, yb) = field(x, eps), field(x, -eps)
        assert ya < 0 and yb < 0, x  # no longer attracting from below


@pytest.mark.parametrize(("frac", "escapes"), [
    pytest.param(0.5, False, marks=pytest.mark.slow), (0.9, False), (1.5, True)])
def test_a_circling_pursuer_holds_the_flee_feedback(frac, escapes):
    """(3b) A smooth pursuer that circles the robot at the robot's turn rate (speed
    V_r r / b) keeps the centre's bearing fixed, so the flee feedback turns for ever,
    whenever that speed is admissible, r <= rho_v b; beyond, clipped to V_d, it falls
    behind and the robot escapes. The play is smooth: the plain reference integrates it.
    """
    g = PAPER
    r = frac * g.rho_v * g.half_axle
    flee = evader_strategy(g, "flee")
    orbiter = Orbiter(g, flee)
    s0 = world(g, r * math.sin(1.2), r * math.cos(1.2), 1.0, -0.5, 0.7)
    ref = reference_play(g, s0, flee, orbiter, 20.0, max_step=0.05)
    assert defect(g, flee, orbiter, ref) < DEFECT
    assert (ref.escape_time is not None) == escapes
    if not escapes:
        xp, yp, xe, ye, _ = ref.final_state
        assert math.hypot(xp - xe, yp - ye) == pytest.approx(r, rel=1e-8)


NEVER_ESCAPES = [(1.065, -0.342), (-0.62, -0.288), (0.3, 0.684)]  # default_rng(2024) draws


@pytest.mark.slow
@pytest.mark.parametrize("xy", NEVER_ESCAPES)
def test_flee_feedback_never_escapes_the_optimal_pursuer_sampled(xy):
    """(3b) From these starts sampled plays (T = 0.004, 0.002) do not escape by flee_time
    + 5 s; they end on the dispersal surface, closer than rho_v b and than at the start.
    """
    g = PAPER
    flee, opt = evader_strategy(g, "flee"), pursuer_strategy(g, "optimal")
    ft = float(flee_time(g, *xy))
    for period in (0.004, 0.002):
        ref = reference_sampled(g, world(g, *xy), flee, opt, period, ft + 5.0)
        assert ref.escape_time is None
        x, y = (float(c) for c in realistic_to_reduced(*ref.final_state))
        r = math.hypot(x, y)
        assert abs(y) < 0.01 and r < g.rho_v * g.half_axle and r < math.hypot(*xy)
    assert simulate(g, world(g, *xy), flee, opt, max_time=ft + 5.0, control_period=0.004,
                    samples=2).escape_time is None


@pytest.mark.slow
@pytest.mark.parametrize("xy", NEVER_ESCAPES)
def test_flee_feedback_never_escapes_the_optimal_pursuer_in_continuous_time(xy):
    """(3b) The same in continuous time: simulate follows the sliding mode and reports no
    escape (today's ODE engine: 9-11 s a play)."""
    ft = float(flee_time(PAPER, *xy))
    res = simulate(PAPER, world(PAPER, *xy), "flee", "optimal", max_time=ft + 5.0, samples=10)
    assert res.escape_time is None


@pytest.mark.parametrize("xy", [(0.235, -0.702),
                                pytest.param((-1.541, -0.351), marks=pytest.mark.slow)])
def test_flee_feedback_can_escape_later_than_flee_time(xy):
    """(3b) Where the flee feedback does escape the optimal pursuer it can take longer than
    flee_time (4.0667 s against 3.9569 s from (0.235, -0.702); 5.0012 against 4.4159 s
    from (-1.541, -0.351)): flee_time is not the feedback's escape time. The continuous
    reference (through the pursuer's jumps; 1e-11 vs 1e-12 agree to 1e-7) is the limit of
    the sampled plays (error below T).
    """
    g = PAPER
    flee, opt = evader_strategy(g, "flee"), pursuer_strategy(g, "optimal")
    ft = float(flee_time(g, *xy))
    fine = reference_play(g, world(g, *xy), flee, opt, ft + 10.0, max_step=0.05)
    coarse = reference_play(g, world(g, *xy), flee, opt, ft + 10.0, rtol=1e-11, atol=1e-12,
                            max_step=0.05)
    assert coarse.escape_time == pytest.approx(fine.escape_time, rel=1e-7)
    assert fine.escape_time > ft + 0.1
    sampled = reference_sampled(g, world(g, *xy), flee, opt, 0.004, ft + 10.0)
    assert abs(sampled.escape_time - fine.escape_time) < 0.004

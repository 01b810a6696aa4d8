"""The several-regions play on the engine's rules (ddr_escape.multi._union, .simulator).

* With one region, a play of ``multi.play`` is the engine's sampled play: the same
  strategies at the same period give ``sim.simulate``'s escape time to 1e-11 s.
* The union escape is checked against independent methods: the motion of constant
  controls written in closed form here (not by the engine), and the union depth
  max_i (r_i - |c_i - e|) scanned on a fine grid along the play; on lines, the first
  instant that no disk's interval (roots of a quadratic) covers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape.model._parameters import GameParameters
from ddr_escape.multi import MultiGame
from ddr_escape.multi._simulator import play
from ddr_escape.multi._union import held_controls, region_states, union_exit
from ddr_escape.sim import simulate
from ddr_escape.sim._strategies import (
    ChasePursuer,
    FleeEvader,
    OptimalEvader,
    OptimalPursuer,
    StationaryPursuer,
    StraightEvader,
)

# flee with a band wide enough for its proportional steering to be stable at the period
EVADERS = {"optimal": OptimalEvader, "flee": lambda g: FleeEvader(g, band=0.5),
           "straight": StraightEvader}
PURSUERS = {"optimal": OptimalPursuer, "chase": ChasePursuer,
            "stationary": lambda g: StationaryPursuer()}


class OneRegion:
    """A single-region evader of ``sim`` as a several-regions evader (region 0)."""

    def __init__(self, strategy):
        self.strategy = strategy
        self.name = strategy.name

    def __call__(self, t, robot, centres):
        return self.strategy.one(t, (centres[0, 0], centres[0, 1], *robot))


@pytest.mark.parametrize("evader", sorted(EVADERS))
@pytest.mark.parametrize("pursuer", sorted(PURSUERS))
def test_one_region_plays_are_the_engines_sampled_plays(evader, pursuer):
    game = GameParameters(1.0, 0.6, 1.0, 2.0)
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0)])
    rng = np.random.default_rng(21)
    period, horizon = 0.05, 12.0
    escaped = 0
    for _ in range(4):
        r, s, th = rng.uniform(0.2, 1.9), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi)
        xe, ye = rng.uniform(-3, 3, 2)
        xp, yp = xe + r * math.cos(s), ye + r * math.sin(s)
        sim = simulate(game, (xp, yp, xe, ye, th), evader=EVADERS[evader](game),
                       pursuer=PURSUERS[pursuer](game), control_period=period,
                       max_time=horizon)
        multi = play(mg, [[xp, yp]], robot=(xe, ye, th),
                     evader=OneRegion(EVADERS[evader](game)),
                     pursuers=[PURSUERS[pursuer](game)], control_period=period,
                     max_time=horizon)
        if sim.escape_time is None:
            assert not multi.escaped
            continue
        escaped += 1
        assert multi.escape_time == pytest.approx(sim.escape_time, abs=1e-11)
        np.testing.assert_allclose(multi.robot[-1], sim.states[-1, 2:], atol=1e-9)
        np.testing.assert_allclose(multi.centres[-1, 0], sim.states[-1, :2], atol=1e-9)
    assert escaped > 0  # the comparison is not vacuous


# ---------------------------------------------------------------------------- union escape
class Constant:
    """Constant controls: wheel speeds for the robot, (speed, heading) rows for the regions."""

    name = "constant"

    def __init__(self, value):
        self.value = value

    def __call__(self, t, robot, centres):
        return self.value


def _closed_form(t, pose, u, centres, regions, b):
    """Robot (M, 2) and centres (M, N, 2) at times t (M,) under constant controls."""
    v, w = 0.5 * (u[0] + u[1]), (u[1] - u[0]) / (2 * b)
    th = pose[2]
    if w == 0.0:
        e = pose[:2] + v * t[:, None] * np.array([math.cos(th), math.sin(th)])
    else:
        rad = v / w
        e = pose[:2] + rad * np.stack([np.sin(th + w * t) - math.sin(th),
                                       math.cos(th) - np.cos(th + w * t)], axis=-1)
    heading = np.stack([np.cos(regions[:, 1]), np.sin(regions[:, 1])], axis=-1)
    c = centres + regions[:, 0, None] * t[:, None, None] * heading
    return e, c


def _depths(t, pose, u, centres, regions, game):
    """Each disk's depth r_i - |c_i - e| (M, N), m: > 0 inside disk i."""
    e, c = _closed_form(t, pose, u, centres, regions, game.half_axle)
    return game.radii - np.linalg.norm(c - e[:, None, :], axis=-1)


def _scenario(mg, rng):
    """Constant wheel speeds (mostly a circle of radius 0.5 to 3 m, else any; sometimes a
    line), and the regions' centres near points of the robot's path, moving straight."""
    vr, b = mg.evader_speed, mg.half_axle
    radius = rng.uniform(0.5, 3.0)
    w = rng.choice([-1.0, 1.0]) * vr / (radius + b)
    u = rng.choice([-1.0, 1.0]) * np.array([w * radius - b * w, w * radius + b * w])
    if rng.uniform() < 0.3:
        u = rng.uniform(-vr, vr, 2)
    if rng.uniform() < 0.2:
        u = np.array([u[0], u[0]])  # a straight line
    pose = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
    when = rng.uniform(0.0, 6.0, mg.n_regions)
    when[0] = 0.0
    path, _ = _closed_form(when, pose, u, np.zeros((1, 2)), np.zeros((1, 2)), b)
    centres = path + rng.uniform(-0.8, 0.8, (mg.n_regions, 2)) * mg.radii[:, None]
    regions = np.stack([rng.uniform(0, 1, mg.n_regions) * mg.speeds,
                        rng.uniform(-np.pi, np.pi, mg.n_regions)], axis=-1)
    return pose, u, centres, regions


def _scan_check(regions):
    """Plays of random constant controls against a fine scan; counts of what was seen."""
    mg = MultiGame(1.0, 1.0, regions)
    rng = np.random.default_rng(len(regions))
    h, horizon = 5e-5, 8.0
    seen = {"escaped": 0, "re-entered": 0}
    for k in range(30):
        pose, u, centres, regions_ = _scenario(mg, rng)
        if not np.any(np.linalg.norm(centres - pose[:2], axis=-1) < mg.radii):
            continue
        # short periods, and long ones in which disks come and go inside one segment
        period = 0.05 if k % 2 else 4.0
        result = play(mg, centres, robot=pose, evader=Constant(tuple(u)),
                      pursuers=Constant(regions_), control_period=period, max_time=horizon)
        end = result.escape_time + 4 * h if result.escaped else horizon
        grid = np.arange(0.0, end, h)
        each = _depths(grid, pose, u, centres, regions_, mg)
        depth = each.max(axis=1)  # the union's depth: < 0 outside every disk
        if not result.escaped:
            # never outside every disk (up to rounding) within the horizon
            assert np.all(depth >= -1e-9)
            continue
        seen["escaped"] += 1
        t_esc = result.escape_time
        before = grid < t_esc
        # (a) no earlier instant is outside every disk: the escape was not missed
        assert np.all(depth[before] >= -1e-9)
        # (b) at the escape the robot is on a circle and outside every disk
        d_esc = float(_depths(np.array([t_esc]), pose, u, centres, regions_, mg).max())
        assert abs(d_esc) <= 1e-9
        # (c) the scan's first outside sample follows the escape within a step (the
        #     window after it, when shorter than a step, may be missed by the scan alone)
        out = np.nonzero(depth < 0)[0]
        if float(_depths(np.array([t_esc + 2 * h]), pose, u, centres, regions_, mg).max()) < 0:
            assert out.size and grid[out[0]] - t_esc <= 2 * h + 1e-12
        # a disk that lost the robot and took it back before the escape
        if np.any(np.diff((each[before] > 0).astype(int), axis=0) > 0):
            seen["re-entered"] += 1
    assert seen["escaped"] >= 10
    return seen


def test_the_union_escape_is_the_first_time_a_fine_scan_finds_outside_every_disk():
    """Random constant controls (lines, rotations in place, arcs) and moving regions."""
    seen = [_scan_check(regions) for regions in ([(0.6, 2.0), (0.4, 2.5)],
                                                 [(0.2, 1.5), (0.8, 2.5), (0.4, 2.0)])]
    # the scan saw plays in which a disk took the robot back before the escape
    assert sum(s["re-entered"] for s in seen) >= 5, seen


def test_a_window_between_two_disks_is_an_escape_however_short():
    """The robot drives straight out of disk 0 at t = 2 and into disk 1 a little later."""
    mg = MultiGame(1.0, 0.5, [(0.0, 2.0), (0.0, 1.0)])
    pose = np.array([0.0, 0.0, 0.5 * math.pi])
    forward = Constant((1.0, 1.0))
    still = Constant(np.zeros((2, 2)))
    for gap_ in (1e-3, 1e-7, 1e-11):
        centres = np.array([[0.0, 0.0], [0.0, 3.0 + gap_]])  # disk 1 covers y in [2+gap, 4+gap]
        result = play(mg, centres, robot=pose, evader=forward, pursuers=still,
                      control_period=0.5, max_time=10.0)
        assert result.escape_time == pytest.approx(2.0, abs=1e-12)
        # overlapping: disk 1 takes over at 2 - gap and lets go at 4 - gap
        centres = np.array([[0.0, 0.0], [0.0, 3.0 - gap_]])
        result = play(mg, centres, robot=pose, evader=forward, pursuers=still,
                      control_period=0.5, max_time=10.0)
        assert result.escape_time == pytest.approx(4.0 - gap_, abs=1e-12)


def test_union_exit_of_one_segment_is_the_last_disk_to_let_go():
    games = [GameParameters(1.0, 0.9, 0.5, 1.0), GameParameters(1.0, 0.0, 0.5, 1.0)]
    robot = (0.0, 0.0, 0.5 * math.pi)  # straight up at 1 m/s
    centres = np.array([[0.0, 0.0], [0.0, 1.5]])  # disk 1 holds the robot for t in (0.5, 2.5)
    states = region_states(robot, centres)
    # disk 0 follows at 0.9 m/s: it lets go when t - 0.9 t = 1, at t = 10
    controls = held_controls(games, (1.0, 1.0), np.array([[0.9, 0.5 * math.pi], [0.0, 0.0]]))
    assert union_exit(games, states, controls, 20.0) == pytest.approx(10.0, abs=1e-9)
    assert union_exit(games, states, controls, 9.0) is None
    # disk 0 still: it lets go at 1, disk 1 has the robot until 2.5
    controls = held_controls(games, (1.0, 1.0), np.zeros((2, 2)))
    assert union_exit(games, states, controls, 20.0) == pytest.approx(2.5, abs=1e-12)
    assert union_exit(games, states, controls, 2.4) is None


class UpThenDown:
    """Forward (+y) at 1 m/s until t = 1.5, then backward."""

    name = "up-then-down"

    def __call__(self, t, robot, centres):
        return (1.0, 1.0, 1.5 - t) if t < 1.5 else (-1.0, -1.0)


def test_a_disk_that_takes_the_robot_back_holds_it_until_it_lets_go_again():
    """Disk 0 (r 1 at the origin) lets the robot go at t = 1 (y = 1); disk 1 (r 0.7 at
    y = 1.6) has it from t = 0.9; on the way back disk 0 takes it again at t = 2 (y = 1)
    before disk 1 lets go at 2.1 (y = 0.9), and holds it until y = -1 at t = 4. The first
    exits of the two disks (1 and 2.1) are not the escape: the re-entry is."""
    mg = MultiGame(1.0, 0.5, [(0.0, 1.0), (0.0, 0.7)])
    still = Constant(np.zeros((2, 2)))
    result = play(mg, [[0.0, 0.0], [0.0, 1.6]], robot=(0.0, 0.0, 0.5 * math.pi),
                  evader=UpThenDown(), pursuers=still, control_period=0.35, max_time=10.0)
    assert result.escape_time == pytest.approx(4.0, abs=1e-12)
    # without disk 1 the robot is out at t = 1
    mg1 = MultiGame(1.0, 0.5, [(0.0, 1.0)])
    result = play(mg1, [[0.0, 0.0]], robot=(0.0, 0.0, 0.5 * math.pi), evader=UpThenDown(),
                  pursuers=Constant(np.zeros((1, 2))), control_period=0.25, max_time=10.0)
    assert result.escape_time == pytest.approx(1.0, abs=1e-12)


def _covering_exit(offsets, velocities, radii, duration):
    """The union exit of straight relative motions by interval covering (independent).

    Disk i holds the robot while |o_i + w_i t| < r_i: an open interval between the roots of
    a quadratic. The exit is the first instant of [0, duration] that no interval covers.
    """
    spans = []
    for o, w, r in zip(offsets, velocities, radii, strict=True):
        a, half_b, c = w @ w, o @ w, o @ o - r * r
        disc = half_b * half_b - a * c
        if a > 0 and disc > 0:
            root = math.sqrt(disc)
            spans.append(((-half_b - root) / a, (-half_b + root) / a))
        elif a == 0 and c < 0:
            spans.append((-math.inf, math.inf))
    t = 0.0
    while True:
        covering = [hi for lo, hi in spans if lo < t < hi]
        if not covering:
            return t if t <= duration else None
        t = max(covering)


@settings(max_examples=300, deadline=None)
@given(n=st.integers(1, 4), seed=st.integers(0, 2**32 - 1), rotate=st.booleans(),
       duration=st.floats(0.1, 20.0))
def test_union_exit_on_lines_is_the_first_instant_no_disk_covers(n, seed, rotate, duration):
    """A translation or a rotation in place: the offsets move on lines, the union exit is exact."""
    rng = np.random.default_rng(seed)
    b = 0.5
    radii = rng.uniform(0.6, 2.0, n)
    games = [GameParameters(1.0, 0.9, b, r) for r in radii]
    theta = rng.uniform(-np.pi, np.pi)
    robot = (rng.uniform(-1, 1), rng.uniform(-1, 1), theta)
    centres = np.array(robot[:2]) + rng.uniform(-2.5, 2.5, (n, 2))
    regions = np.stack([rng.uniform(0, 0.9, n), rng.uniform(-np.pi, np.pi, n)], axis=-1)
    u = (1.0, -1.0) if rotate else (rng.choice([-1.0, 1.0]),) * 2
    controls = held_controls(games, u, regions)
    states = region_states(robot, centres)
    got = union_exit(games, states, controls, duration)
    v = 0.0 if rotate else u[0]
    robot_velocity = v * np.array([math.cos(theta), math.sin(theta)])
    velocities = [c[2] * np.array([math.cos(c[3]), math.sin(c[3])]) - robot_velocity
                  for c in controls]
    want = _covering_exit(centres - np.array(robot[:2]), velocities, radii, duration)
    if want is None:
        # no exit in the segment, or one within rounding of its end
        assert got is None or abs(got - duration) <= 1e-9
    else:
        assert got is not None and got == pytest.approx(want, abs=1e-9)
    # the order of the regions changes nothing
    order = rng.permutation(n)
    again = union_exit([games[i] for i in order], [states[i] for i in order],
                       [controls[i] for i in order], duration)
    assert (again is None) == (got is None)
    if got is not None:
        assert again == pytest.approx(got, abs=1e-12)


def test_held_controls_clip_by_the_model_rule_and_refuse_non_finite_ones():
    games = [GameParameters(1.0, 0.6, 1.0, 2.0), GameParameters(1.0, 0.4, 1.0, 2.5)]
    c = held_controls(games, (3.0, -3.0), np.array([[5.0, 7.0], [-1.0, -0.5]]))
    assert c[0] == (1.0, -1.0, 0.6, pytest.approx(7.0 - 2 * math.pi))
    assert c[1][:3] == (1.0, -1.0, 0.0) and 0 <= c[1][3] < 2 * math.pi
    with pytest.raises(ValueError, match="region strategy returned non-finite"):
        held_controls(games, (1.0, 1.0), np.array([[math.nan, 0.0], [0.0, 0.0]]))
    with pytest.raises(ValueError, match="evader strategy returned non-finite"):
        held_controls(games, (math.inf, 1.0), np.zeros((2, 2)))


def test_work_limits_are_value_errors():
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.4, 2.5)])
    with pytest.raises(ValueError, match="MAX_PLAY_STEPS"):
        play(mg, [[0.1, 0.2], [0.3, 0.4]], control_period=1e-300, max_time=1.0)

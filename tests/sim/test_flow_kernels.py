"""The compiled loop of the continuous-time engine (sim._flow_kernels, sim._step_kernels)
against the numpy loop it twins, which stays the reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ddr_escape import Game, simulate, simulate_many
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim import _engine as engine
from ddr_escape.sim import _events as events
from ddr_escape.sim import _flow_kernels as flow_kernels
from ddr_escape.sim import _radau as radau
from ddr_escape.sim import _radau_kernels as radau_kernels
from ddr_escape.sim import _step_kernels as step_kernels
from ddr_escape.sim._continuous import (
    dense_coefficients,
    rate,
    rate_one,
    realistic_rows,
    reduced_coordinates,
    rk_step,
)
from ddr_escape.sim._flow import MAX_MOVE, MAX_TURN, RTOL, SIDE, Flow
from ddr_escape.sim._pair import Pair
from ddr_escape.sim._record import Out
from ddr_escape.sim._strategies import (
    ChasePursuer,
    FleeEvader,
    OptimalEvader,
    StationaryPursuer,
    StraightEvader,
    as_strategy,
)
from ddr_escape.sim._turning import frame_rate
from ddr_escape.solution import _compiled as compiled
from ddr_escape.solution._guess import guess_table

from parameter_sets import GAMES, world_starts

pytest.importorskip("numba")  # the fast extra; make test installs it

PAIRS = [(e, p) for e in ("optimal", "flee", "straight")
         for p in ("optimal", "chase", "stationary") if (e, p) != ("optimal", "optimal")]
PLAY_GAMES = {"paper": GAMES["paper"], "fast_region": GAMES["fast_region"],
              "long": Game(1.0, 0.6, 1.0, 100.0)}
SAME = 1e-12  # the two loops' escape times, relative (each plays the same formulas)
REL = 1e-9  # simulate's promise (tests/sim/test_many.py)
CHATTERING = ("flee", "optimal")  # its plays turn ulps into 1e-10 (see below)


@pytest.fixture(autouse=True)
def _compiled_kernel():
    with compiled.use("compiled"):
        yield


def starts(game: Game, n: int, seed: int) -> np.ndarray:
    """n realistic starts: reduced states uniform in the disk, any pose."""
    return world_starts(game, n, seed, 3.0, seed + 1)


def numpy_loop(monkeypatch, *args, **kwargs):
    """simulate_many with the compiled loop switched off (the value kernel still compiled)."""
    with monkeypatch.context() as m:
        m.setattr(flow_kernels, "stepper", lambda *a: None)
        return simulate_many(*args, **kwargs)


def sensitive(monkeypatch, game, s0, ev, pu, ref, tol) -> np.ndarray:
    """Plays whose escape moves by more than ``tol`` (relative) when the start moves 1e-13
    m: no two implementations can agree on them to ``tol`` (the ulps by which the value's
    kernels differ grow along them; tests/sim/test_many.py has the same exemption)."""
    moved = s0.copy()
    moved[:, 0] += 1e-13
    other = numpy_loop(monkeypatch, game, moved, ev, pu).escape_time
    with np.errstate(invalid="ignore"):
        return ~(np.abs(other - ref) <= tol * np.abs(ref))


def params():
    out = []
    for gname in PLAY_GAMES:
        for pair in PAIRS:
            slow = gname != "paper" or pair[0] == "flee"
            out.append(pytest.param(gname, *pair, marks=[pytest.mark.slow] if slow else [],
                                    id=f"{gname}-{pair[0]}-{pair[1]}"))
    return out


@pytest.mark.parametrize(("gname", "ev", "pu"), params())
def test_the_compiled_loop_plays_as_the_numpy_loop(monkeypatch, gname, ev, pu):
    game = PLAY_GAMES[gname]
    s0 = starts(game, 12, seed=len(gname + ev + pu))
    fast = simulate_many(game, s0, ev, pu)
    ref = numpy_loop(monkeypatch, game, s0, ev, pu)
    assert fast.method == ref.method == "continuous"
    np.testing.assert_array_equal(fast.escaped, ref.escaped)
    assert ref.escaped.sum() >= 3
    # flee against the optimal pursuer chatters on the dispersal surface: most of its
    # plays move by 1e-9 when the start moves 1e-13 m; all of them are compared at
    # simulate's promise (recorded: 1.4e-10 at most). Of the other pairs against the
    # optimal pursuer, a play that slides on it may be sensitive at 1e-12
    # flee's steering band makes its plays stiff once the robot is aligned: both loops apply
    # the same stiffness test and take the same implicit step (the compiled loop its twin,
    # radau_kernels, whose linear algebra rounds otherwise); but the test's ratio is computed
    # in another order, so a play may turn stiff a step apart in the two, and they agree to
    # the error control, not to the ulps. The flee pairs against chase land on the robot and
    # slide on the on-top circle: they multiply a change of their start by up to 1e4 (a
    # 1e-13 m move of the start moves their escape by 1.2e-9 relative), and the loops agree
    # to 2.6e-8 (measured, paper and fast_region). The accuracy of each against solve_ivp is held by
    # tests/sim/test_radau.py and tests/sim/test_play_accuracy.py.
    stiff = ev == "flee"
    tol = SAME
    if (ev, pu) == CHATTERING or stiff:
        tol = 1e-7 if pu == "chase" else REL
    # The numpy loop's frames and rates go through numpy's ufuncs, the compiled loop's
    # through libm: on processors where numpy dispatches arccos, arcsin, arctan2, exp and log
    # to its own SIMD code (AVX-512), 1-10 % of their values differ from libm's in the last
    # ulp (measured on an AMD EPYC with AVX-512; on the machines before it they agreed). A
    # play of the exact optimal feedback may grow such ulps (it slides on y = 0 and on the
    # value's kinks), so against either optimal player a play that is sensitive at 1e-12 is
    # exempt, and the steps are compared only where neither player evaluates the value.
    value_pair = "optimal" in (ev, pu)
    apart = np.zeros(len(s0), dtype=bool)
    if value_pair and tol == SAME:
        apart = sensitive(monkeypatch, game, s0, ev, pu, ref.escape_time, tol)
    # an exemption for some plays, not a loophole: they are still held to simulate's promise
    # (the long game's 100-250 s plays against chase are the most sensitive: 5 of 12 here)
    assert apart.sum() <= len(s0) // 2
    close = ref.escaped & ~apart
    np.testing.assert_allclose(fast.escape_time[close], ref.escape_time[close], rtol=tol,
                               atol=0)
    np.testing.assert_allclose(fast.escape_time[ref.escaped & apart],
                               ref.escape_time[ref.escaped & apart], rtol=REL, atol=0)
    scale = 1.0 + np.abs(ref.final_states).max()
    np.testing.assert_allclose(fast.final_states[close], ref.final_states[close], rtol=0,
                               atol=max(1e-9, 10 * tol) * scale)
    if not value_pair and not stiff:  # the same steps
        np.testing.assert_array_equal(fast.steps, ref.steps)
    if not stiff:
        # the phases to the switches' brackets: the compiled loop ends a switch's bracket on
        # the last switch-free trial's extension, the numpy loop on trial steps: each puts the
        # switch within LOCATE_TOL time units of the instant, so a phase may differ by that
        # much per switch (and, where a player evaluates the value, by what the plays amplify)
        unit = game.half_axle / game.evader_speed
        atol = 10 * events.LOCATE_TOL * unit
        if value_pair:
            atol = max(atol, max(1e-9, 10 * tol) * scale)
        np.testing.assert_allclose(fast.rotation_time[close], ref.rotation_time[close],
                                   rtol=SAME, atol=atol)


def test_the_compiled_loop_gives_simulates_plays():
    game = GAMES["paper"]
    s0 = starts(game, 6, seed=3)
    plays = simulate_many(game, s0, "straight", "chase")
    for i, s in enumerate(s0):
        res = simulate(game, s, "straight", "chase", samples=2)
        assert plays.escape_time[i] == pytest.approx(res.escape_time, rel=1e-9)


# ---------------------------------------------------------------------- the pieces
def flow_of(game: Game, pair: Pair, s0: np.ndarray) -> Flow:
    return Flow(game, pair, s0, np.full(len(s0), 50.0), Out(game, s0, False))


@pytest.mark.parametrize(("ev", "pu"), PAIRS)
def test_a_stage_is_the_numpy_stage(ev, pu):
    """step_kernels.evaluate: Pair.many's clipped controls and continuous.rate, off a
    surface and on each declared one (Filippov's field of sliding.Sliding._filippov)."""
    game = GAMES["paper"]
    pair = Pair(game, ev, pu)
    s0 = starts(game, 40, seed=5)
    z = reduced_coordinates(s0)
    forms = flow_kernels._pair_forms(pair)
    assert forms is not None
    e, pe, p, pp, table, scode, sparam = forms
    evaluate = compiled.function(step_kernels.evaluate)
    flow = flow_of(game, pair, s0)
    eps = 1e-9 * game.detection_radius
    for j in range(-1, len(pair.surfaces)):
        zz = z.copy()
        if j >= 0:  # onto the surface, where a play slides
            sig, gx, gy = pair.surfaces[j](zz[:, 0], zz[:, 1])
            zz[:, 0] -= sig * gx / (gx * gx + gy * gy)
            zz[:, 1] -= sig * gy / (gx * gx + gy * gy)
            want, alpha = flow._filippov(j, np.zeros(len(zz)), zz)
        else:
            want, alpha = pair.many(0.0, realistic_rows(zz)), np.full(len(zz), np.nan)
        got, k = np.empty((len(zz), 4)), np.empty((len(zz), 5))
        weights = [evaluate(j, e, pe, p, pp, table, scode, sparam, game.half_axle, eps, zz[i],
                            got[i], k[i]) for i in range(len(zz))]
        np.testing.assert_allclose(weights, alpha, rtol=1e-12, atol=1e-12)
        gap = np.abs(np.angle(np.exp(1j * (got[:, 3] - want[:, 3]))))
        assert gap.max() <= 1e-12
        np.testing.assert_allclose(got[:, :3], want[:, :3], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(k, rate(game, zz, want), rtol=1e-12, atol=1e-12)


def _same_escape(got, ze, want, want_state, end, unit, rd) -> None:
    """The compiled escape test's answer (``got``, its state ``ze``) is escape_in_step's
    (``want``, ``want_state``): none (NaN, the state left at the step's ``end``), or the same
    instant and state to rounding."""
    if np.isnan(want):
        assert np.isnan(got)
        np.testing.assert_array_equal(ze, end)
    else:
        assert got == pytest.approx(want, rel=1e-12, abs=1e-15 * unit)
        np.testing.assert_allclose(ze, want_state, rtol=0, atol=1e-12 * rd)


@pytest.mark.parametrize("arc", [False, True])
def test_the_escape_twin_is_escape_in_step(arc):
    """step_kernels.escape_poly (on the extension's coefficients) against
    events.escape_in_step on real steps near the circle (straight against chase: no turning
    frame; the robot on an arc, its left wheel at 0.9 V_r, against chase: Lawson's step,
    turning at the start)."""
    game = GAMES["paper"]
    pair = Pair(game, "straight", "chase")

    def controls(zz):
        out = pair.many(0.0, realistic_rows(zz))
        if arc:
            out[:, 0] = 0.9 * out[:, 1]
        return out

    rd = game.detection_radius
    rng = np.random.default_rng(8)
    n = 120
    r = rd * rng.uniform(0.9, 1.0, n)
    a = rng.uniform(0, 2 * np.pi, n)
    x, y = r * np.sin(a), r * np.cos(a)
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, rng.uniform(-np.pi, np.pi, n))
    s0 = np.column_stack([xp, yp, np.zeros(n), np.zeros(n), np.zeros(n)])
    s0[:, 4] = rng.uniform(-np.pi, np.pi, n)
    z = reduced_coordinates(s0)
    f0 = rate(game, z, controls(z))
    h = rng.uniform(0.05, 0.4, n) * game.half_axle / game.evader_speed
    t = rng.uniform(0, 3, n)
    z1, _, _, _, k = rk_step(game, lambda tt, zz: controls(zz), t, z, f0, h)
    w = frame_rate(z, f0)
    assert np.sum(w != 0.0) >= n // 4 if arc else np.all(w == 0.0)
    dt, zesc = events.escape_in_step(game, t, z, z1, dense_coefficients(k), h, w)
    assert np.isfinite(dt).sum() >= 10 and np.isnan(dt).sum() >= 10
    escape = compiled.function(step_kernels.escape_poly)
    coefficients = compiled.function(step_kernels.coefficients_into)
    unit = game.half_axle / game.evader_speed
    for i in range(n):
        ze, zt, ft, q = np.empty(5), np.empty(5), np.empty(5), np.empty((4, 5))
        coefficients(k[i], q)  # as the compiled loop does before the escape test
        got = escape(rd, game.evader_speed + game.pursuer_speed, unit, t[i], z[i], z1[i], q,
                     h[i], w[i], ze, zt, ft)
        _same_escape(got, ze, dt[i], zesc[i], z1[i], unit, rd)


@pytest.mark.parametrize(("ev", "pu"), [("flee", "stationary"), ("flee", "chase"),
                                         ("flee", "optimal")])
def test_the_radau_twin_is_the_numpy_radau_step(ev, pu):
    """radau_kernels.jacobian_into and radau_try against radau.jacobian_one and
    radau_step_one (the one-play step on floats) on flee's stiff states, at steps far
    beyond the explicit step's stability (h |λ| up to 50): the same Jacobian, new point,
    error estimate, stage controls and collocation polynomial, to the rounding of the
    linear algebra."""
    game = GAMES["paper"]
    pair = Pair(game, ev, pu)
    e, pe, p, pp, table, scode, sparam = flow_kernels._pair_forms(pair)
    s0 = starts(game, 12, seed=11)
    s0[:, 4] = np.arctan2(s0[:, 3] - s0[:, 1], s0[:, 2] - s0[:, 0]) + 0.004  # in the band
    z = reduced_coordinates(s0)
    flow = flow_of(game, pair, s0)
    scale = flow.scale
    tol = RTOL * scale
    jac_of = compiled.function(radau_kernels.jacobian_into)
    step = compiled.function(radau_kernels.radau_try)
    eps = SIDE * game.detection_radius
    b = game.half_axle
    converged = 0
    for i in range(len(z)):
        one = flow.controls_one(i)
        c0 = one(0.0, z[i].tolist())
        f0 = rate_one(game, z[i].tolist(), c0)
        want_j = radau.jacobian_one(game, one, 0.0, z[i].tolist(), f0, scale.tolist())
        jac = np.empty((5, 5))
        jac_of(-1, e, pe, p, pp, table, scode, sparam, b, eps, z[i], np.array(f0), scale, jac,
               np.empty(5), np.empty(4), np.empty(5))
        # finite differences (jacobian_one: increments 1e-8 max(|z_j|, scale_j)) of rates
        # that the two evaluate in other orders (the compiled stage in the reduced frame,
        # step_kernels._reduced_at; the numpy one through the world state): the rates agree
        # to a few ulps, so column j to a few ulps of |f| over its increment
        inc = 1e-8 * np.maximum(np.abs(z[i]), scale)
        assert np.all(np.abs(jac - want_j) <= 1e-12 * np.abs(want_j)
                      + 16 * np.finfo(float).eps * (1.0 + np.abs(f0).max()) / inc[None, :])
        for h in (0.02, 0.1, 0.5):
            z1, err, cs, f1, q, (its, eta, theta) = radau.radau_step_one(
                game, one, 0.0, z[i].tolist(), f0, h, want_j, tol, np.inf)
            zs, cs3, zn, er, fn, qq = (np.zeros((3, 5)), np.empty((3, 4)), np.empty(5),
                                       np.empty(5), np.empty(5), np.empty((4, 5)))
            got = step(-1, e, pe, p, pp, table, scode, sparam, b, eps, z[i], np.array(f0), h,
                       want_j, tol, zs, 1.0, cs3, zn, er, fn, qq, np.empty((3, 5)),
                       np.empty((3, 5)), np.empty(4))
            assert got[2] == math.isfinite(err[0])
            if not got[2]:
                continue
            converged += 1
            assert got[0] == its
            assert got[4] == pytest.approx(theta, rel=1e-4, abs=1e-9)  # (the rule for J anew)
            np.testing.assert_allclose(zn, z1, rtol=0, atol=1e-13 * game.detection_radius)
            np.testing.assert_allclose(er / tol, np.array(err) / tol, rtol=1e-6, atol=1e-6)
            np.testing.assert_allclose(fn, f1, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(cs3, np.array(cs), rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(qq * h, q * h, rtol=0, atol=1e-13 * game.detection_radius)
    assert converged >= 12


def test_the_escape_on_a_polynomial_is_escape_in_step():
    """step_kernels.escape_poly against events.escape_in_step on steps given by their
    extension's coefficients (cubics with q[3] = 0, as a Radau step's; quartics too)
    that start near the circle: the same escapes, instants and states."""
    game = GAMES["paper"]
    rd = game.detection_radius
    rng = np.random.default_rng(9)
    n = 80
    r = rd * rng.uniform(0.85, 1.0, n)
    a = rng.uniform(0, 2 * np.pi, n)
    z0 = np.column_stack([r * np.sin(a), r * np.cos(a), rng.uniform(-3, 3, n),
                          rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)])
    h = rng.uniform(0.05, 0.4, n)
    q = rng.normal(0.0, 1.0, (n, 4, 5)) * np.array([1.0, 0.5, 0.3, 0.1])[None, :, None]
    q[: n // 2, 3] = 0.0  # Radau's collocation polynomial is a cubic
    z1 = z0 + h[:, None] * q.sum(axis=1)
    t = rng.uniform(0, 3, n)
    dt, zesc = events.escape_in_step(game, t, z0, z1, q, h)
    assert np.isfinite(dt).sum() >= 10 and np.isnan(dt).sum() >= 10
    escape = compiled.function(step_kernels.escape_poly)
    unit = game.half_axle / game.evader_speed
    for i in range(n):
        ze, zt, ft = np.empty(5), np.empty(5), np.empty(5)
        got = escape(rd, game.evader_speed + game.pursuer_speed, unit, t[i], z0[i], z1[i],
                     q[i], h[i], 0.0, ze, zt, ft)
        _same_escape(got, ze, dt[i], zesc[i], z1[i], unit, rd)


# ---------------------------------------------------------------------- which loop runs
def test_built_ins_have_compiled_twins_and_other_strategies_do_not():
    game = GAMES["paper"]
    for s in (OptimalEvader(game), FleeEvader(game, 0.3), StraightEvader(game),
              ChasePursuer(game), StationaryPursuer(game)):
        assert s.kernel_form() is not None
    assert FleeEvader(game, 0.3).kernel_form()[1][-1] == 0.3

    class Wider(FleeEvader):
        def one(self, t, state):
            return super().one(t, state)[::-1]

        def many(self, t, states):
            return super().many(t, states)[:, ::-1]

    class Labelled(FleeEvader):
        name = "labelled"  # the same calls: still the compiled twin

    assert Wider(game).kernel_form() is None
    assert Labelled(game).kernel_form() is not None
    assert as_strategy(game, lambda t, s: (1.0, 1.0), "evader").kernel_form() is None


def test_a_strategy_without_a_twin_plays_through_its_own_calls():
    """A subclass that changes flee's calls is played by them (the numpy loop), not by
    flee's compiled twin: the plays are simulate's of the subclass."""
    game = GAMES["paper"]

    class Mirror(FleeEvader):
        def one(self, t, state):
            u1, u2 = super().one(t, state)
            return u2, u1

        def many(self, t, states):
            return super().many(t, states)[:, ::-1]

    s0 = starts(game, 4, seed=2)
    plays = simulate_many(game, s0, Mirror(game, 1.0), "stationary", max_time=3.0)
    flee = simulate_many(game, s0, FleeEvader(game, 1.0), "stationary", max_time=3.0)
    assert not np.allclose(plays.final_states, flee.final_states)
    for i, s in enumerate(s0):
        res = simulate(game, s, Mirror(game, 1.0), "stationary", max_time=3.0, samples=2)
        np.testing.assert_allclose(plays.final_states[i], res.states[-1], rtol=0, atol=1e-9)


def test_the_numpy_kernel_choice_and_recorded_plays_run_the_numpy_loop():
    game = GAMES["paper"]
    s0 = starts(game, 3, seed=1)
    pair = Pair(game, "flee", "chase")
    args = (RTOL * np.ones(5), MAX_MOVE, MAX_TURN)
    assert flow_kernels.stepper(flow_of(game, pair, s0), *args) is not None
    with compiled.use("numpy"):
        assert flow_kernels.stepper(flow_of(game, pair, s0), *args) is None
    recorded = Flow(game, pair, s0, np.full(3, 5.0), Out(game, s0, True))
    assert flow_kernels.stepper(recorded, *args) is None
    watched = Flow(game, pair, s0, np.full(3, 5.0), Out(game, s0, False),
                   progress=lambda t, h: None)
    assert flow_kernels.stepper(watched, *args) is None
    with_callable = Pair(game, lambda t, s: (1.0, 1.0), "chase")
    assert flow_kernels.stepper(flow_of(game, with_callable, s0), *args) is None


def test_the_work_limit_holds_in_the_compiled_loop():
    game = GAMES["paper"]
    s0 = starts(game, 3, seed=4)
    pair = Pair(game, "flee", "stationary")
    with pytest.raises(ValueError, match="max_steps: a play needs more than 5 steps"):
        engine.play(game, s0, pair, max_steps=5)


def test_the_guess_table_is_the_optimal_strategys_games():
    game = GAMES["paper"]
    forms = flow_kernels._pair_forms(Pair(game, OptimalEvader(game), "chase"))
    assert forms[4] is guess_table(game)
    other = Game(1.0, 0.5, 1.0, 2.0)  # an optimal player of another game: its own table
    forms = flow_kernels._pair_forms(Pair(game, OptimalEvader(other), "chase"))
    assert forms[4] is guess_table(other) and forms[1][3] == other.detection_radius
    # a pair without an optimal player builds no table
    forms = flow_kernels._pair_forms(Pair(game, "flee", "chase"))
    assert forms[4].shape == (1, 1) and not forms[4].flags.writeable

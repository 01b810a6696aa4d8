"""The value's two kernels: numpy (ddr_escape.solution._folded, .rotation) and compiled
(ddr_escape.solution._kernel built by numba, ddr_escape.solution._compiled), their choice,
and the facts the faster rotation solve relies on (G monotone, the table only a start).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.model._parameters import unit_game
from ddr_escape.solution import _compiled as compiled
from ddr_escape.solution import _folded as folded
from ddr_escape.solution import _guess as guess
from ddr_escape.solution import _kernel as kernel
from ddr_escape.solution import _rotation as rotation
from ddr_escape.solution import _scalar as scalar
from ddr_escape.solution import _value as value_module
from ddr_escape.solution._value import solve, value

from parameter_sets import GAMES, uniform_disk
from robustness_helpers import EXTREME_RATIOS

ALL_GAMES = dict(GAMES)
for rho_v, rho_l in EXTREME_RATIOS + [(0.6, 100.0), (0.3, 1e6), (0.999, 1e6)]:
    ALL_GAMES[f"rho_v={rho_v:g},rho_l={rho_l:g}"] = Game(1.0, rho_v, 1.0, rho_l)
ALL_GAMES["tiny_scale"] = Game(3e-40, 1e-40, 2e-45, 5e-45)
ALL_GAMES["huge_scale"] = Game(3e40, 1e40, 2e45, 5e45)


def _states(game: Game, n: int = 4000, seed: int = 5) -> tuple[np.ndarray, np.ndarray]:
    """Uniform states, plus states on the circle, on both axes, outside and non-finite."""
    x, y = uniform_disk(game, n, seed)
    rd = game.detection_radius
    s = np.linspace(0.0, 2 * np.pi, 97)
    extra_x = np.concatenate([rd * np.sin(s), [0.0, 0.0, rd, 0.5 * rd, np.nan, np.inf, 3 * rd]])
    extra_y = np.concatenate([rd * np.cos(s), [0.5 * rd, -0.5 * rd, 0.0, 0.0, 1.0, 0.0, 0.0]])
    return np.concatenate([x, extra_x]), np.concatenate([y, extra_y])


def _time_scale(game: Game) -> float:
    return game.detection_radius / (game.evader_speed - game.pursuer_speed) + (
        game.half_axle / game.evader_speed)


# ---------------------------------------------------------------------- both kernels agree


@pytest.fixture(scope="module")
def compiled_ready():
    pytest.importorskip("numba")  # the fast extra; make test installs it
    compiled.build()  # and fills numba's cache (auto's choice in the subprocesses below)
    return True


@pytest.mark.parametrize("name", list(ALL_GAMES))
def test_both_kernels_give_the_same_value_to_1e_12(name, compiled_ready):
    game = ALL_GAMES[name]
    x, y = _states(game)
    with compiled.use("numpy"):
        v_np = value(game, x, y)
        sol_np = solve(game, x, y)
    with compiled.use("compiled"):
        v_c = value(game, x, y)
        sol_c = solve(game, x, y)
    tol = 1e-12 * _time_scale(game)
    assert np.array_equal(np.isnan(v_np), np.isnan(v_c))
    assert np.nanmax(np.abs(v_np - v_c)) <= tol
    # the value path and the solve path agree with each other, in each kernel
    assert np.nanmax(np.abs(sol_np.value - v_np)) <= tol
    assert np.nanmax(np.abs(sol_c.value - v_c)) <= tol
    assert np.array_equal(sol_np.region, sol_c.region)
    both = np.isfinite(sol_np.terminal_angle)
    assert np.array_equal(both, np.isfinite(sol_c.terminal_angle))
    d_angle = np.angle(np.exp(1j * (sol_np.terminal_angle[both] - sol_c.terminal_angle[both])))
    assert np.max(np.abs(d_angle), initial=0.0) <= 1e-9


@pytest.mark.parametrize("name", ["paper", "fast_region", "large_l"])
def test_the_one_state_path_agrees_with_the_arrays_in_both_kernels(name, compiled_ready):
    game = ALL_GAMES[name]
    x, y = _states(game, n=300)
    for choice in ("numpy", "compiled"):
        with compiled.use(choice):
            expected = value(game, x, y)
            one = np.array([scalar.play_at(game, float(a), float(b))[0]
                            for a, b in zip(x, y, strict=True)])
        assert np.array_equal(np.isnan(one), np.isnan(expected))
        assert np.nanmax(np.abs(one - expected)) <= 1e-12 * _time_scale(game), choice


def test_the_compiled_kernel_is_the_kernel_module_compiled(compiled_ready):
    """The compiled loop runs kernel.py's code: CPython running it gives the same bits."""
    game = GAMES["paper"]
    x, y = _states(game, n=500)
    rd, rho, s_c, s_d = guess.game_constants(game)
    table = guess.guess_table(game)
    args = (game.half_axle, game.detection_radius, rho, s_c, s_d, table,
            game.half_axle / game.evader_speed)
    out_py, out_c = np.empty(x.size), np.empty(x.size)
    counts_py = kernel.value_many(x, y, *args, out_py)
    counts_c = compiled._built["value_many"](x, y, *args, out_c)
    assert counts_py[0] == counts_c[0] > 0
    assert np.nanmax(np.abs(out_py - out_c)) <= 1e-13 * _time_scale(game)


@pytest.mark.parametrize("name", ["paper", "fast_region", "large_l", "stationary",
                                  "rho_v=0.6,rho_l=100", "huge_scale"])
@pytest.mark.parametrize("upper", [True, False])
def test_the_play_with_the_pursuers_heading_as_a_vector_is_the_play(name, upper):
    """kernel.play_controls_one: play_one's controls (the wheels and the speed the same
    bits), the pursuer's heading v2 as (sin v2, cos v2) to a few ulps of 2π (play_one's v2
    is an angle in [0, 2π), wrapped: its sine is no closer), trig-free in the
    primary region (most states of the paper's game), play_one's own answer elsewhere."""
    game = ALL_GAMES[name]
    x, y = _states(game, n=3000, seed=9)
    x = np.concatenate([x, -x, x[:200], np.full(20, 0.3)])
    y = np.concatenate([y, -y, np.zeros(200), np.zeros(20)])  # and on the dispersal axis
    rd, rho, s_c, s_d = guess.game_constants(game)
    table = guess.guess_table(game)
    args = (game.evader_speed, game.pursuer_speed, game.half_axle, game.detection_radius,
            rho, s_c, s_d, upper, table)
    primary = 0
    for xi, yi in zip(x.tolist(), y.tolist(), strict=True):
        play = kernel.play_one(xi, yi, *args)
        got = kernel.play_controls_one(xi, yi, *args)
        assert (got[0], got[1], got[2]) == (play[2], play[3], play[4]) or (
            math.isnan(play[2]) and all(math.isnan(g) for g in got[:3]))
        if math.isnan(play[5]):
            assert math.isnan(got[3]) and math.isnan(got[4])
            continue
        assert abs(got[3] - math.sin(play[5])) <= 4e-15
        assert abs(got[4] - math.cos(play[5])) <= 4e-15
        assert abs(math.hypot(got[3], got[4]) - 1.0) <= 4e-16
        primary += play[1] == 1 and math.hypot(xi, yi) <= 0.98 * game.detection_radius
    assert primary >= 50


# ---------------------------------------------------------------------- the faster rotation solve
@settings(max_examples=300, deadline=None)
@given(
    rho_v=st.floats(0.0, 0.999),
    rho_l=st.floats(1.001, 1e4),
    r_frac=st.floats(0.0, 1.0),
    beta=st.floats(0.0, np.pi / 2),
    a=st.floats(0.0, 1.0),
    b=st.floats(0.0, 1.0),
)
def test_the_rotation_residual_decreases_for_r_at_least_b(rho_v, rho_l, r_frac, beta, a, b):
    """docs/paper-notes.md: dG/ds = (cos s − ρ_v)(sin s/√(r² − cos² s) − 1 − 1/sin² s) < 0."""
    r = 1.0 + r_frac * (rho_l - 1.0)
    top = np.arccos(rho_v)
    s1, s2 = sorted((1e-3 + a * (top - 2e-3), 1e-3 + b * (top - 2e-3)))
    ex = (r - rho_l) * (r + rho_l)  # r² − r_d²
    g1, slope1 = kernel.residual(s1, r, beta, rho_l, rho_v, ex)[:2]
    g2 = kernel.residual(s2, r, beta, rho_l, rho_v, ex)[0]
    assert slope1 < 0
    if s2 - s1 > 1e-9:
        assert g2 < g1
    # the slope is the derivative of the residual (central difference)
    h = 1e-6 * max(s1, 1e-3)
    fd = (kernel.residual(s1 + h, r, beta, rho_l, rho_v, ex)[0]
          - kernel.residual(s1 - h, r, beta, rho_l, rho_v, ex)[0]) / (2 * h)
    g1_again = kernel.residual(s1, r, beta, rho_l, rho_v, ex)[0]
    assert abs(fd - slope1) <= 1e-4 * (abs(slope1) + abs(g1_again) / h * 1e-9 + 1)


def test_rotation_states_have_r_at_least_b():
    """The monotone case is the only one the rotation region meets (r < b evaluates the ends)."""
    for game in list(GAMES.values()) + [Game(1.0, 0.5, 1.0, 1.01), Game(1.0, 0.6, 1.0, 100.0)]:
        x, y = uniform_disk(game, 100_000, 3)
        sol = solve(game, x, y)
        rot = sol.region == 2
        assert np.all(np.hypot(x[rot], y[rot]) >= game.half_axle)


@pytest.mark.parametrize("name", ["paper", "fast_region", "large_l", "small_l"])
def test_the_table_only_chooses_where_newton_starts(name):
    """From the bracket's midpoint or from the table: the same root to a few ulps."""
    game = unit_game(GAMES[name])
    x, y = uniform_disk(game, 20_000, 8)
    X, Y = np.abs(x), np.abs(y)
    r = np.hypot(X, Y)
    with compiled.use("numpy"):
        sol = solve(game, X, Y)
    rot = sol.region == 2
    r, beta = r[rot], np.arctan2(X[rot], Y[rot])
    lo, hi = rotation.rotation_bracket(game, r)
    start = guess.initial_guess(guess.guess_table(game), r, beta, lo, hi)
    from_mid = rotation.solve_rotation(game, lo, hi, r, beta)
    from_table = rotation.solve_rotation(game, lo, hi, r, beta, start)
    # equal up to G's own rounding (about eps r_d, next to the circle) over its slope
    rd, rho = game.detection_radius, game.pursuer_speed
    slope = np.abs(rotation.residual(from_mid, r, beta, rd, rho)[1])
    assert np.all(np.abs(from_mid - from_table) <= 64 * np.finfo(float).eps * (1 + rd) / slope)
    # and the table is a good start: far closer than the bracket's midpoint
    assert np.median(np.abs(start - from_table)) < 1e-3 * np.median(np.abs(0.5 * (lo + hi)
                                                                           - from_table))


@pytest.mark.parametrize("choice", ["numpy", "compiled"])
def test_a_rotation_state_takes_about_two_evaluations(choice, request):
    """Counted, not timed: the table and the last-step rule cut 9.4 evaluations to ~2."""
    if choice == "compiled":
        request.getfixturevalue("compiled_ready")
    game = GAMES["paper"]
    x, y = uniform_disk(game, 50_000, 2)
    with compiled.use(choice):
        folded.evaluation_counts(reset=True)
        value(game, x, y)
        states, evaluations = folded.evaluation_counts(reset=True)
    assert states > 5000
    assert evaluations / states <= 2.5


# ---------------------------------------------------------------------- choosing a kernel
def test_use_rejects_an_unknown_kernel():
    with pytest.raises(ValueError, match="choice must be one of auto, numpy, compiled"):
        with compiled.use("fortran"):
            pass


def test_threads_come_from_one_persistent_pool():
    game = GAMES["paper"]
    x, y = uniform_disk(game, 5 * 65536, 4)
    first = value(game, x, y)
    pool = value_module._pool
    second = value(game, x, y)
    assert pool is not None and value_module._pool is pool
    assert np.array_equal(first, second)
    # and the chunks on the pool give what one thread gives
    single = np.concatenate([value(game, x[i:i + 65536], y[i:i + 65536])
                             for i in range(0, x.size, 65536)])
    assert np.array_equal(first, single)


_BLOCK_NUMBA = """
import importlib.abc, sys
class _NoNumba(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "numba" or name.startswith("numba."):
            raise ModuleNotFoundError("No module named 'numba'", name=name)
        return None
sys.meta_path.insert(0, _NoNumba())
"""


def _python(code: str, **env: str) -> subprocess.CompletedProcess:
    full_env = {**os.environ, **env}
    return subprocess.run([sys.executable, "-c", _BLOCK_NUMBA + textwrap.dedent(code)],
                          capture_output=True, text=True, env=full_env, timeout=300)


def test_without_numba_the_numpy_kernel_serves_and_says_so():
    """As with the fast extra not installed: auto falls back, compiled is a clear error."""
    proc = _python("""
        import numpy as np
        from ddr_escape import Game
        from ddr_escape.solution import _compiled as compiled
        g = Game(1.0, 0.6, 1.0, 2.0)
        rng = np.random.default_rng(0)
        x, y = rng.uniform(-2, 2, 400_000), rng.uniform(-2, 2, 400_000)
        v = g.value(x, y)
        assert compiled.warm() is False  # auto would build it now, but cannot
        print(compiled.status()["active"], compiled.available(), round(float(np.nanmean(v)), 9))
        with compiled.use("compiled"):
            try:
                g.value(x[:5], y[:5])
            except ValueError as exc:
                print("ValueError:", exc)
    """, DDR_ESCAPE_KERNEL="auto")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    active, has_numba, mean = lines[0].split()
    assert (active, has_numba) == ("numpy", "False")
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-2, 2, 400_000), rng.uniform(-2, 2, 400_000)
    assert abs(float(mean) - float(np.nanmean(GAMES["paper"].value(x, y)))) < 1e-8
    assert lines[1].startswith("ValueError: DDR_ESCAPE_KERNEL=compiled needs numba")


def test_a_bad_kernel_setting_is_one_line_on_the_command_line():
    proc = subprocess.run([sys.executable, "-m", "ddr_escape", "value", "0.5", "1.0"],
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "DDR_ESCAPE_KERNEL": "gpu"})
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "DDR_ESCAPE_KERNEL must be one of auto, numpy, compiled, got 'gpu'" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_auto_builds_the_compiled_kernel_in_the_background(compiled_ready):
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent("""
        from ddr_escape.solution import _compiled as compiled
        assert not compiled.status()["compiled_ready"]
        compiled.warm()              # returns at once; a thread builds it
        compiled._thread.join(300)
        print(compiled.status()["active"])
    """)], capture_output=True, text=True, timeout=320,
        env={**os.environ, "DDR_ESCAPE_KERNEL": "auto"})
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "compiled"

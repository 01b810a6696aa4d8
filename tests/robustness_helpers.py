"""Shared pieces of the robustness tests: strict numerics, time limits, the extreme and
singular parameter sets, states on every singular set, hypothesis strategies."""

from __future__ import annotations

import contextlib
import math
import signal
import warnings

import numpy as np
import pytest
from hypothesis import strategies as st

from ddr_escape import Game
from ddr_escape.solution import _construction as c
from ddr_escape.solution._rotation import rotation_range

from parameter_sets import GAMES

EPS = np.finfo(float).eps

# ---------------------------------------------------------------------------- helpers


@contextlib.contextmanager
def strict_numerics():
    """Every warning is an error, and so is every floating-point exception but underflow.

    (Underflow to a subnormal or zero is harmless, and numpy ignores it by default.)
    """
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with np.errstate(all="raise", under="ignore"):
            yield


class _Hang(Exception):
    pass


@contextlib.contextmanager
def time_limit(seconds: float):
    """Raise ``_Hang`` if the block runs longer than ``seconds`` (SIGALRM, main thread)."""

    def handler(signum, frame):
        raise _Hang

    old = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


_HANGS: dict[Game, str] = {}


def checked_rotation_range(game: Game, seconds: float = 2.0) -> tuple[float, float]:
    """``rotation_range(game)``, failing the test (once per game) if it does not return.

    ``rotation_range`` (value.py) steps ``hi`` down from arccos ρ_v one ulp at a time until
    |cos hi| > ρ_v. Near ρ_v = 1 one ulp of hi moves cos hi by far less than one ulp
    of cos, so the loop needs ~1e-16 / (sin a · ulp(a)) iterations: 4e5 for
    ρ_v = 1 − 1e-6, ~4e8 (hours) for ρ_v = 1 − 1e-9. Every value()/solve() of a
    rotation-region state goes through it.
    """
    if game in _HANGS:
        pytest.fail(_HANGS[game])
    try:
        with time_limit(seconds):
            return rotation_range(game)
    except _Hang:
        _HANGS[game] = (
            f"rotation_range({game}) did not return within {seconds} s (rho_v = "
            f"{game.rho_v!r}): the nextafter loop of rotation_range does not terminate in time"
        )
        pytest.fail(_HANGS[game])


def log_uniform(lo: float, hi: float):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


# The parameter space of issue 7: ρ_v in [0, 0.999], ρ_l in (1, 1000], and the scale
# (V_r, b) over six decades each.
rho_v_st = st.one_of(st.just(0.0), st.just(0.999), st.floats(0.0, 0.999))
rho_l_st = st.one_of(st.just(1.0 + 1e-6), st.just(1000.0), log_uniform(1.0 + 1e-6, 1000.0))
games_st = st.builds(
    Game.from_ratios,
    rho_v=rho_v_st,
    rho_l=rho_l_st,
    evader_speed=log_uniform(1e-3, 1e3),
    half_axle=log_uniform(1e-3, 1e3),
)


def disk_states(game: Game, n: int, seed: int, r_max: float = 1.0):
    """n states uniform (by area) in the disk of radius r_max · r_d."""
    rng = np.random.default_rng(seed)
    r = r_max * game.detection_radius * np.sqrt(rng.uniform(0, 1, n))
    th = rng.uniform(0, 2 * np.pi, n)
    return r * np.sin(th), r * np.cos(th)


def mu_of(game: Game, s: np.ndarray) -> np.ndarray:
    """μ(s) = 1/(V_r |cos s| − V_d); 0 where s is NaN (the game is over)."""
    with np.errstate(divide="ignore"):
        m = 1.0 / (game.evader_speed * np.abs(np.cos(s)) - game.pursuer_speed)
    return np.where(np.isnan(s), 0.0, m)


# ---------------------------------------------------------------------------- 2. singular sets

EXTREME_GAMES = {
    "rho_v=0": Game.from_ratios(0.0, 2.0),
    "rho_v=0,rho_l=1+1e-6": Game.from_ratios(0.0, 1.0 + 1e-6),
    "rho_v=0.999": Game.from_ratios(0.999, 2.0),
    "rho_v=0.999,rho_l=1000": Game.from_ratios(0.999, 1000.0),
    "rho_v=0.999,rho_l=1.001": Game.from_ratios(0.999, 1.001),
    "rho_v=1-1e-9": Game.from_ratios(1 - 1e-9, 2.0),
    "rho_l=1+1e-6": Game.from_ratios(0.5, 1.0 + 1e-6),
    "rho_l=1.001": Game.from_ratios(0.5, 1.001),
    "rho_l=1000": Game.from_ratios(0.6, 1000.0),
    "tiny": Game(1e-3, 5e-4, 1e-3, 3e-3),
    "huge": Game(1e3, 2e2, 1e3, 5e3),
}
SINGULAR_GAMES = {**GAMES, **EXTREME_GAMES}


def singular_states(game: Game, perturb: bool = True) -> tuple[np.ndarray, np.ndarray, list]:
    """States on every singular set, and (if ``perturb``) within 1e-12 r_d of them.

    The axes (dispersal surface = x-axis), the circle of radius b, the transition
    surface, the terminal circle, the boundary of the usable part and the origin.
    Returns x, y and a label per state.
    """
    rd, b = game.detection_radius, game.half_axle
    pts: list[tuple[float, float, str]] = [(0.0, 0.0, "origin")]
    for t in np.linspace(0, 1, 9):
        for x, y in ((t * rd, 0.0), (-t * rd, 0.0)):
            pts.append((x, y, "x-axis"))
        for x, y in ((0.0, t * rd), (0.0, -t * rd)):
            pts.append((x, y, "y-axis"))
    for x, y in ((b, 0.0), (-b, 0.0)):
        pts.append((x, y, "x-axis at b"))
    th = np.linspace(0, 2 * np.pi, 49)
    for r, name in ((b, "circle b"), (rd, "terminal circle")):
        pts += [(r * math.sin(t), r * math.cos(t), name) for t in th]
    a = math.acos(game.rho_v)
    for ang in (a, math.pi - a, math.pi + a, -a):
        pts.append((rd * math.sin(ang), rd * math.cos(ang), "BUP"))
    s_c, s_d = checked_rotation_range(game)
    if s_d > s_c:
        s = np.linspace(s_c, s_d, 17)
        s = np.concatenate([s, np.pi - s, np.pi + s, 2 * np.pi - s])
        s = s[game.in_usable_part(s) & (np.abs(np.sin(s)) > 0)]
        xs, ys = c.switch_state(game, s)
        pts += [(float(x), float(y), "transition") for x, y in zip(xs, ys, strict=True)]
    x = np.array([p[0] for p in pts])
    y = np.array([p[1] for p in pts])
    labels = [p[2] for p in pts]
    if perturb:
        d = 1e-12 * rd
        xs_, ys_, ls_ = [x], [y], list(labels)
        for dx, dy in ((d, 0), (-d, 0), (0, d), (0, -d)):
            xs_.append(x + dx)
            ys_.append(y + dy)
            ls_ += [f"{lab} + ({dx:.0e}, {dy:.0e})" for lab in labels]
        for f in (1 + 1e-12, 1 - 1e-12):
            xs_.append(x * f)
            ys_.append(y * f)
            ls_ += [f"{lab} × {f!r}" for lab in labels]
        x, y, labels = np.concatenate(xs_), np.concatenate(ys_), ls_
    return x, y, labels


EXTREME_RATIOS = [
    (0.0, 1.0 + 1e-6), (0.0, 1.001), (0.0, 2.0), (0.0, 1000.0),
    (0.999, 1.0 + 1e-6), (0.999, 1.001), (0.999, 2.0), (0.999, 1000.0),
    (1 - 1e-9, 1.001), (1 - 1e-9, 2.0), (1 - 1e-9, 1000.0),
    (0.5, 1.0 + 1e-6), (0.5, 1.001), (0.5, 1000.0),
]


def _evader_switches(controls: np.ndarray) -> int:
    """Changes of (u1, u2) between consecutive samples."""
    u = controls[:, :2]
    return int(np.count_nonzero(np.any(u[1:] != u[:-1], axis=1)))

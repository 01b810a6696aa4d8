"""Observation forms, action spaces and initial states shared by every environment.

Observations (``observation=``), all float64:

=============  =========  ================================================================
name           shape      meaning and units
=============  =========  ================================================================
"reduced"      (2,)       the reduced state (x, y) of eq. (2), m: the region's centre in the
                          robot's body frame (x to the robot's right, y along its heading);
                          inside [-r_d, r_d]² (up to rounding at the escape)
"normalized"   (2,)       (x, y) / r_d, dimensionless, in [-1, 1]²
"world"        (5,)       world poses (x_p, y_p, x_e, y_e, θ_e): m, m, m, m and rad, θ_e
                          wrapped to [-π, π], counter-clockwise from the world x-axis
=============  =========  ================================================================

Initial states (:func:`draw_start`): the reduced state uniform on the disk of
radius r_d (optionally only in one region of the solution), the robot at the
world origin with a heading uniform in [0, 2π).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces

from ..model._constants import TWO_PI
from ._core import REGIONS, optimal_at, world_of_reduced

if TYPE_CHECKING:
    from ..model._parameters import GameParameters as Game

__all__ = [
    "OBSERVATIONS",
    "START_REGIONS",
    "action_space",
    "check_choice",
    "draw_start",
    "observation_space",
    "observe",
    "raw_start",
    "start_from_option",
    "start_of",
]

OBSERVATIONS: tuple[str, ...] = ("reduced", "normalized", "world")
"""Names accepted by ``observation=``."""
START_REGIONS: tuple[str, ...] = ("any", "primary", "rotation")
"""Names accepted by ``options={"region": ...}``."""
_MARGIN = 1.0 + 1e-9  # room for the rounding of a state on the circle


def check_choice(name: str, value: object, choices: tuple[str, ...]) -> str:
    """``value`` if it is one of ``choices``, else a ValueError naming the parameter."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def observation_space(game: Game, kind: str) -> spaces.Box:
    """The Box of the observation form ``kind`` (module docstring)."""
    if kind == "reduced":
        bound = game.detection_radius * _MARGIN
        return spaces.Box(-bound, bound, shape=(2,), dtype=np.float64)
    if kind == "normalized":
        return spaces.Box(-_MARGIN, _MARGIN, shape=(2,), dtype=np.float64)
    high = np.array([np.inf, np.inf, np.inf, np.inf, math.pi * _MARGIN])
    return spaces.Box(-high, high, dtype=np.float64)


def action_space() -> spaces.Box:
    """[-1, 1]², float32 (the dtype Stable-Baselines3's ``check_env`` asks for).

    The dtype is that of the space's samples only: the environments take any real,
    finite array of shape (2,) and use it at full precision (float64), so that
    ``info["optimal_action"]``, a float64 array, is played exactly. See
    :mod:`ddr_escape.envs._core` for the scaling to physical units.
    """
    return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


def observe(game: Game, kind: str, state: tuple[float, ...], x: float, y: float) -> np.ndarray:
    """The observation of a realistic ``state`` with reduced (x, y)."""
    if kind == "reduced":
        return np.array((x, y))
    if kind == "normalized":
        rd = game.detection_radius
        return np.array((x / rd, y / rd))
    th = state[4]
    return np.array((state[0], state[1], state[2], state[3], th - TWO_PI * round(th / TWO_PI)))


def raw_start(game: Game, rng: np.random.Generator) -> tuple[float, float, float]:
    """One candidate start: reduced (x, y) uniform on the disk (m), heading θ_e (rad)."""
    u, v, w = rng.random(3)
    r = game.detection_radius * math.sqrt(float(u))
    beta = 2.0 * math.pi * float(v)
    return r * math.sin(beta), r * math.cos(beta), 2.0 * math.pi * float(w)


def draw_start(game: Game, rng: np.random.Generator, region: str = "any",
               dispersal: str = "upper") -> tuple[float, ...]:
    """A realistic initial state drawn from ``rng`` (module docstring), V > 0.

    Candidates of :func:`raw_start` are drawn until one has V > 0 and lies in
    ``region`` ("any", "primary" or "rotation").
    """
    for _ in range(100_000):
        x, y, theta = raw_start(game, rng)
        value, code = optimal_at(game, x, y, dispersal)[:2]
        if value > 0.0 and (region == "any" or REGIONS[code] == region):
            return world_of_reduced(x, y, theta)
    raise ValueError(f"no initial state found in the region {region!r} of this game")


def start_from_option(state: object) -> tuple[float, ...]:
    """A realistic state from ``options["state"]``: (x, y) reduced, or 5 realistic numbers.

    A reduced (x, y) puts the robot at the origin heading +y (θ_e = π/2), so that
    the world coordinates equal the reduced ones.
    """
    rule = ("options['state'] must be a reduced state (x, y) in m or a realistic state "
            "(x_p, y_p, x_e, y_e, theta_e) of finite numbers")
    try:
        arr = np.asarray(state, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{rule}, got {state!r}") from exc
    if arr.size not in (2, 5) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{rule}, got {state!r}")
    if arr.size == 2:
        return world_of_reduced(float(arr[0]), float(arr[1]), math.pi / 2)
    return tuple(float(v) for v in arr)


def start_of(game: Game, rng: np.random.Generator, options: dict[str, Any] | None,
             dispersal: str) -> tuple[float, ...]:
    """The realistic start of a ``reset(options=...)``: ``options["state"]``
    (:func:`start_from_option`), else drawn from ``rng`` in ``options["region"]``
    (:func:`draw_start`; default "any")."""
    options = options or {}
    if "state" in options:
        return start_from_option(options["state"])
    region = check_choice("options['region']", options.get("region", "any"), START_REGIONS)
    return draw_start(game, rng, region, dispersal)

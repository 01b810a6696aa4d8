"""The explorer's JSON API: each endpoint is a function of the query, computed by the library.

==================  ==========================================================
endpoint            what it answers (every number from the library's calls)
==================  ==========================================================
``/api/config``     defaults (the Section VII game and initial state), the
                    built-in strategies, the limits and the paper's colour code
``/api/solve``      V, the region, the terminal angle, rotation and translation
                    times, the gradient and both players' optimal controls at a
                    reduced state (:func:`~ddr_escape.solution.solve`,
                    :func:`~ddr_escape.feedback`)
``/api/play``       a play from the state with the chosen strategies
                    (:func:`~ddr_escape.sim.simulate`), its escape time,
                    V and their difference
``/api/partition``  the regions as polygons (:func:`~ddr_escape.solution.region_polygons`),
                    the singular surfaces (:mod:`ddr_escape.solution._surfaces`),
                    the usable part (:func:`~ddr_escape.model.usable_part`)
                    and the regions' area fractions
``/api/heatmap``    the value on an n x n grid of cell centres over the disk's
                    bounding square (a picture; NaN outside the disk), float32
==================  ==========================================================

Every function takes the query as a mapping of names to strings and returns a
JSON-ready dict (finite floats, ``None`` for NaN); bad input raises
:class:`~ddr_escape.web.ApiError` before any long computation.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Callable, Mapping
from functools import lru_cache
from typing import Any

import numpy as np
from matplotlib.colors import to_hex

from ..analysis._section7 import paper_initial_reduced
from ..game import Game
from ..model import _policy as policy
from ..model._frames import reduced_to_realistic
from ..model._terminal import usable_part, usable_part_boundary
from ..sim._simulator import simulate
from ..sim._strategies import (
    EVADER_STRATEGIES,
    PURSUER_STRATEGIES,
)
from ..solution._feedback import feedback
from ..solution._regions import region_fractions, region_polygons
from ..solution._surfaces import dispersal_segments, transition_surface
from ..solution._value import Region, solve
from ..viz import _style as style
from ._query import (
    GAME_PARAMETERS,
    MAX_HEATMAP,
    MAX_PLAY_SAMPLES,
    ApiError,
    check_names,
    choice,
    game_from_query,
    state_from_query,
    strategies,
    whole_number,
)

__all__ = [
    "ENDPOINTS",
    "MAX_PLAY_LENGTH",
    "MAX_SERVER_STEPS",
    "ApiError",
    "play_horizon",
    "clean",
    "config",
    "heatmap",
    "partition",
    "play",
    "solve_state",
]

_STATE = ("x", "y", *GAME_PARAMETERS, "dispersal")

MAX_SERVER_STEPS = policy.MAX_SERVER_PLAY_STEPS
"""Most steps of the play engine one /api/play request may take
(:data:`ddr_escape.model._policy.MAX_SERVER_PLAY_STEPS`; beyond: HTTP 422)."""
MAX_PLAY_LENGTH = 2000.0
"""Most distance, in units of r_d, that the two players may cover together in one play.

The simulator locates the escape on a grid of about 100 points per r_d covered, so its
work and memory grow with (V_r + V_d) T / r_d; as ρ_v -> 1 the plays last ~1/(1 - ρ_v)."""
_POLYGON_POINTS = 200  # points per quarter of the transition surface: a smooth picture


def clean(obj: Any) -> Any:
    """``obj`` with numpy scalars and arrays as Python lists and floats, NaN and inf as None."""
    if isinstance(obj, dict):
        return {str(k): clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean(obj.tolist())
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        value = float(obj)
        return value if math.isfinite(value) else None
    return obj


def _dispersal(query: Mapping[str, str]) -> str:
    return choice(query, "dispersal", ("upper", "lower"), "upper")


# ---------------------------------------------------------------------- /api/config
def config(query: Mapping[str, str]) -> dict[str, Any]:
    """The page's defaults, the built-in strategies, the limits and the colour code.

    The answer is the same for every request: computed once (it costs milliseconds, and
    it is what the page asks first), it answers in the server's fast lane.
    """
    check_names(query, ())
    return _config()


@lru_cache(maxsize=1)
def _config() -> dict[str, Any]:
    return clean(
        {
            "game": dict(policy.DEFAULT_GAME),
            "state": list(paper_initial_reduced()),
            "evader_strategies": list(EVADER_STRATEGIES),
            "pursuer_strategies": list(PURSUER_STRATEGIES),
            "max_heatmap": MAX_HEATMAP,
            "max_play_samples": MAX_PLAY_SAMPLES,
            "colors": {name: to_hex(color) for name, color in style.COLORS.items()}
            | {"primary_line": to_hex(style.PRIMARY_LINE_COLOR)},
            "widths": {"circle": style.CIRCLE_WIDTH, "usable": style.USABLE_WIDTH,
                       "surface": style.SURFACE_WIDTH},
        }
    )


# ---------------------------------------------------------------------- /api/solve
def solve_state(query: Mapping[str, str]) -> dict[str, Any]:
    """Everything about optimal play from one reduced state (x, y) in m.

    Returns V (s), the region's name, the terminal angle s (rad), the rotation
    and translation times (s), the gradient (s/m), the evader's wheel speeds
    (u1, u2) in m/s and the pursuer's speed (m/s) and reduced heading (rad,
    eq. 13).
    """
    check_names(query, _STATE)
    game = game_from_query(query)
    x, y = state_from_query(query, game)
    dispersal = _dispersal(query)
    sol = solve(game, x, y, dispersal=dispersal)
    u1, u2, v1, v2 = feedback(game, x, y, dispersal=dispersal)
    return clean(
        {
            "x": x,
            "y": y,
            "game": game.as_dict(),
            "value": sol.value,
            "region": Region(int(sol.region)).name.lower(),
            "terminal_angle": sol.terminal_angle,
            "rotation_time": sol.rotation_time,
            "translation_time": sol.translation_time,
            "rotation_rate": sol.rotation_rate,
            "gradient": [sol.gradient_x, sol.gradient_y],
            "evader_control": [u1, u2],
            "pursuer_control": [v1, v2],
        }
    )


# ---------------------------------------------------------------------- /api/play
def play_horizon(game: Game, value: float) -> float:
    """How long a play is followed before "no escape": V + 2 r_d / (V_r - V_d), s.

    Fleeing straight away from a chasing centre escapes from the centre in
    r_d / (V_r - V_d); a play still inside after V plus twice that is shown as
    "no escape". (Some strategies chatter along a sliding mode and never leave;
    following them for the simulator's default horizon, 10 V + r_d / (V_r - V_d),
    takes seconds of server time.)
    """
    return value + 2.0 * game.detection_radius / (game.evader_speed - game.pursuer_speed)


def _too_long(game: Game, query: Mapping[str, str], duration: float) -> ApiError:
    """The 422 of a play too long to simulate, naming the query's speed parameter."""
    length = (game.evader_speed + game.pursuer_speed) * duration / game.detection_radius
    return ApiError(
        f"this play would last up to {duration:.6g} s, in which the players cover "
        f"{length:.3g} r_d; the explorer plays at most {MAX_PLAY_LENGTH:g} r_d (as rho_v "
        f"= {game.rho_v!r} nears 1 the plays grow like 1 / (1 - rho_v)). V, the region "
        "and the controls are exact still", "pursuer_speed" if "rho_v" not in query
        else "rho_v", 422)


def _bounded_play(game: Game, query: Mapping[str, str], start: tuple[float, ...], evader: str,
                  pursuer: str, horizon: float, samples: int, dispersal: str) -> Any:
    """The play within :data:`MAX_SERVER_STEPS` steps of work (else 422).

    The simulator's own refusals name its arguments (``max_time``, ``max_steps``), not
    the query's: they become 422 answers naming a query parameter.
    """
    optimal = (evader, pursuer) == ("optimal", "optimal")
    try:
        if optimal:
            return simulate(game, start, max_time=horizon, samples=samples, dispersal=dispersal)
        return simulate(game, start, evader=evader, pursuer=pursuer, max_time=horizon,
                        samples=samples, dispersal=dispersal, max_steps=MAX_SERVER_STEPS)
    except ValueError as exc:
        if str(exc).startswith("max_time"):  # more steps than the library plays at all
            raise _too_long(game, query, horizon) from exc
        if "max_steps" not in str(exc):
            raise
        raise ApiError(
            f"the play of evader {evader!r} against pursuer {pursuer!r} from this state "
            f"needs more than the server's {MAX_SERVER_STEPS} steps of the play engine; "
            "try another state or strategy", "evader", 422) from exc


def play(query: Mapping[str, str]) -> dict[str, Any]:
    """A play from the reduced state (x, y) with the chosen built-in strategies.

    The realistic start puts the evader at the origin heading +y (θ_e = π/2),
    the pursuer at :func:`~ddr_escape.model.reduced_to_realistic` of
    (x, y). The answer holds :meth:`~ddr_escape.sim.SimulationResult.to_dict`
    (times in s, states in m and rad, controls, phases), V at the start, the
    escape time and its difference from V (s), and per sample whether the robot
    rotates in place (u1 = -u2 != 0). Optimal against optimal is integrated
    exactly. Other plays follow continuous feedback (the play engine's continuous
    method, sliding modes included) for :func:`play_horizon` seconds of play, within
    :data:`MAX_SERVER_STEPS` steps of work: a limit on work, not on time, so that the
    same request gives the same answer on any machine and under any load.

    Raises
    ------
    ApiError
        Bad input (400); a play longer than :data:`MAX_PLAY_LENGTH`, or one that needs
        more than :data:`MAX_SERVER_STEPS` steps (422).
    """
    check_names(query, (*_STATE, "evader", "pursuer", "samples"))
    game = game_from_query(query)
    x, y = state_from_query(query, game)
    dispersal = _dispersal(query)
    evader, pursuer = strategies(query)
    samples = whole_number(query, "samples", 400, 2, MAX_PLAY_SAMPLES)
    theta = math.pi / 2
    xp, yp = (float(v) for v in reduced_to_realistic(x, y, 0.0, 0.0, theta))
    value = float(solve(game, x, y, dispersal=dispersal).value)
    start = (xp, yp, 0.0, 0.0, theta)
    horizon = play_horizon(game, value)
    optimal = (evader, pursuer) == ("optimal", "optimal")
    duration = value if optimal else horizon  # the optimal play ends at V
    length = (game.evader_speed + game.pursuer_speed) * duration / game.detection_radius
    if length > MAX_PLAY_LENGTH:
        raise _too_long(game, query, duration)
    result = _bounded_play(game, query, start, evader, pursuer, horizon, samples, dispersal)
    out = result.to_dict()
    u1, u2 = result.controls[:, 0], result.controls[:, 1]
    tiny = 1e-12 * game.evader_speed
    out.update(
        x=x,
        y=y,
        value=value,
        escaped=result.escaped,
        difference=None if result.escape_time is None else result.escape_time - value,
        rotating=((np.abs(u1 + u2) <= tiny) & (np.abs(u1) > tiny)).tolist(),
    )
    return clean(out)


# ---------------------------------------------------------------------- /api/partition
@lru_cache(maxsize=64)
def _partition(game: Game) -> dict[str, Any]:
    polygons = region_polygons(game, _POLYGON_POINTS)
    return clean(
        {
            "game": game.as_dict(),
            "rho_v": game.rho_v,
            "rho_l": game.rho_l,
            "polygons": {
                name: [{"x": px, "y": py} for px, py in polys] for name, polys in polygons.items()
            },
            "transition": [{"x": cx, "y": cy}
                           for cx, cy in transition_surface(game, _POLYGON_POINTS)],
            "dispersal": [list(seg) for seg in dispersal_segments(game)],
            "usable_part": [list(arc) for arc in usable_part(game)],
            "usable_part_boundary": usable_part_boundary(game),
            "fractions": region_fractions(game),
            "value_at_origin": float(game.value(0.0, 0.0)),
        }
    )


def partition(query: Mapping[str, str]) -> dict[str, Any]:
    """The partition of the reduced space for the query's game (polygons in m, angles in rad)."""
    check_names(query, GAME_PARAMETERS)
    return _partition(game_from_query(query))


# ---------------------------------------------------------------------- /api/heatmap
@lru_cache(maxsize=16)
def _heatmap(game: Game, n: int) -> dict[str, Any]:
    r = game.detection_radius
    centres = -r + (np.arange(n) + 0.5) * (2.0 * r / n)
    x, y = np.meshgrid(centres, centres[::-1])  # row 0 at the top (largest y)
    inside = np.hypot(x, y) < r
    values = np.full(x.shape, np.nan)
    values[inside] = game.value(x[inside], y[inside])
    data = values.astype("<f4").tobytes()
    finite = values[inside]
    return {
        "n": n,
        "extent": [-r, r, -r, r],
        "order": "rows from y = +r down to y = -r, columns from x = -r to x = +r, cell centres",
        "encoding": "base64 float32 little-endian, NaN outside the disk",
        "values": base64.b64encode(data).decode("ascii"),
        "vmin": float(finite.min()) if finite.size else None,
        "vmax": float(finite.max()) if finite.size else None,
    }


def heatmap(query: Mapping[str, str]) -> dict[str, Any]:
    """The value (s) on an n x n grid over the disk: a picture, not an exact lookup."""
    check_names(query, (*GAME_PARAMETERS, "n"))
    game = game_from_query(query)
    n = whole_number(query, "n", 200, 2, MAX_HEATMAP)
    return _heatmap(game, n)


ENDPOINTS: dict[str, Callable[[Mapping[str, str]], dict[str, Any]]] = {
    "/api/config": config,
    "/api/solve": solve_state,
    "/api/play": play,
    "/api/partition": partition,
    "/api/heatmap": heatmap,
}
"""The API's paths and the function that answers each."""

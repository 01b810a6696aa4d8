"""Reading the explorer API's query parameters: numbers, the game, a state, names, limits.

Every parameter is checked here before any computation, by the library's own
rules (:class:`~ddr_escape.model.GameParameters`,
:func:`~ddr_escape.model._validation.check_real_scalar`); a mistake becomes an
:class:`ApiError` (HTTP 4xx) whose message names the parameter, as the
library's ``ValueError`` does.

The game is given by its four parameters (``evader_speed``, ``pursuer_speed``,
``half_axle``, ``detection_radius``: m/s, m/s, m, m) or by the paper's ratios
``rho_v`` and ``rho_l`` (then ``pursuer_speed = rho_v * evader_speed`` and
``detection_radius = rho_l * half_axle``); missing ones take the defaults of
:data:`ddr_escape.model._policy.DEFAULT_GAME` (the Section VII game).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping

from ..game import Game
from ..model import _policy as policy
from ..model._validation import check_real_scalar
from ..sim._strategies import EVADER_STRATEGIES, PURSUER_STRATEGIES

__all__ = [
    "GAME_PARAMETERS",
    "MAX_HEATMAP",
    "MAX_PLAY_SAMPLES",
    "MAX_QUERY_LENGTH",
    "MAX_VALUE_LENGTH",
    "ApiError",
    "check_names",
    "choice",
    "game_from_query",
    "number",
    "state_from_query",
    "strategies",
    "whole_number",
]

GAME_PARAMETERS = ("evader_speed", "pursuer_speed", "half_axle", "detection_radius",
                   "rho_v", "rho_l")
"""The query parameters that set the game."""

MAX_HEATMAP = 400
"""Most grid points per side of a heat map (400 x 400 = 160 000 values)."""
MAX_PLAY_SAMPLES = 2000
"""Most output samples of one simulated play."""
MAX_QUERY_LENGTH = 4096
"""Longest accepted query string, characters (longer: HTTP 414)."""
MAX_VALUE_LENGTH = 64
"""Longest accepted value of one parameter, characters."""


_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
"""A decimal number in ASCII: digits, a point, an exponent (not ``1_0``, not ``٣٣``)."""
_NOT_FINITE = re.compile(r"[+-]?(?:inf|infinity|nan)", re.IGNORECASE)
_WHOLE = re.compile(r"[+-]?[0-9]+")


class ApiError(ValueError):
    """Bad input to the API: an HTTP status (4xx), a message and the parameter it names.

    Parameters
    ----------
    message : str
        What is wrong, naming the parameter and the rule.
    parameter : str or None
        The query parameter at fault, if one is.
    status : int
        The HTTP status, 400 unless told.
    """

    def __init__(self, message: str, parameter: str | None = None, status: int = 400) -> None:
        super().__init__(message)
        self.message = message
        self.parameter = parameter
        self.status = status

    def __reduce__(self) -> tuple[type, tuple[str, str | None, int]]:
        """Pickled whole (from a worker process), not as its message alone."""
        return (type(self), (self.message, self.parameter, self.status))

    def to_dict(self) -> dict[str, object]:
        """The JSON body of the error response."""
        return {"error": self.message, "parameter": self.parameter, "status": self.status}


def _text(query: Mapping[str, str], name: str) -> str | None:
    text = query.get(name)
    if text is None:
        return None
    if len(text) > MAX_VALUE_LENGTH:
        raise ApiError(f"{name} must be at most {MAX_VALUE_LENGTH} characters long", name)
    return text.strip()


def number(query: Mapping[str, str], name: str, default: float | None = None) -> float | None:
    """The finite real number ``query[name]``, ``default`` if absent.

    Raises
    ------
    ApiError
        If the value is empty, not a number, NaN or infinite (the message names it).
    """
    text = _text(query, name)
    if text is None:
        return default
    if not (_NUMBER.fullmatch(text) or _NOT_FINITE.fullmatch(text)):
        # float() also reads "1_0" and other scripts' digits: the API reads ASCII decimals
        raise ApiError(f"{name} must be a number, got {text!r}", name)
    value = float(text)
    try:
        return check_real_scalar(name, value)
    except ValueError as exc:
        raise ApiError(str(exc), name) from None


def whole_number(query: Mapping[str, str], name: str, default: int, lo: int, hi: int) -> int:
    """The whole number ``query[name]`` in [lo, hi], ``default`` if absent."""
    text = _text(query, name)
    if text is None:
        return default
    value = int(text) if _WHOLE.fullmatch(text) else None  # ASCII digits only (not "1_0")
    if value is None or not lo <= value <= hi:
        raise ApiError(f"{name} must be a whole number in [{lo}, {hi}], got {text!r}", name)
    return value


def choice(query: Mapping[str, str], name: str, names: Iterable[str], default: str) -> str:
    """One of ``names`` (e.g. a built-in strategy), ``default`` if absent."""
    names = tuple(names)
    text = _text(query, name)
    if text is None:
        return default
    if text not in names:
        raise ApiError(f"{name} must be one of {', '.join(names)}; got {text!r}", name)
    return text


def check_names(query: Mapping[str, str], allowed: Iterable[str]) -> None:
    """Refuse unknown parameters (a misspelt one would otherwise be ignored silently)."""
    allowed = set(allowed)
    unknown = sorted(set(query) - allowed)
    if unknown:
        raise ApiError(
            f"unknown parameter {unknown[0]!r}; this endpoint takes {', '.join(sorted(allowed))}",
            unknown[0],
        )


def _parameter_named(message: str, given: set[str]) -> str | None:
    """The game parameter that a library message starts with (the one it is about)."""
    head = message.split(" ", 1)[0].strip(",:;")
    if head in GAME_PARAMETERS:
        if head == "pursuer_speed" and "rho_v" in given and "pursuer_speed" not in given:
            return "rho_v"
        if head == "detection_radius" and "rho_l" in given and "detection_radius" not in given:
            return "rho_l"
        return head
    return None


def game_from_query(query: Mapping[str, str]) -> Game:
    """The game of the query's game parameters, checked by the library's rules.

    Raises
    ------
    ApiError
        A parameter is not a finite number, a ratio conflicts with the speed or
        radius it sets, or the game breaks a rule of
        :class:`~ddr_escape.model.GameParameters` (its message, naming
        the parameter).
    """
    d = policy.DEFAULT_GAME
    values = {name: number(query, name) for name in GAME_PARAMETERS}
    given = {name for name, v in values.items() if v is not None}
    for ratio, part in (("rho_v", "pursuer_speed"), ("rho_l", "detection_radius")):
        if ratio in given and part in given:
            raise ApiError(f"give {ratio} or {part}, not both (the ratio sets {part})", ratio)
    evader_speed = d["evader_speed"] if values["evader_speed"] is None else values["evader_speed"]
    half_axle = d["half_axle"] if values["half_axle"] is None else values["half_axle"]
    try:
        if "rho_v" in given or "rho_l" in given:
            rho_v = values["rho_v"]
            rho_l = values["rho_l"]
            ratios = Game.from_ratios(
                d["pursuer_speed"] / d["evader_speed"] if rho_v is None else rho_v,
                d["detection_radius"] / d["half_axle"] if rho_l is None else rho_l,
            )  # the ratios' own rules, with their own names
            if rho_v is not None:
                values["pursuer_speed"] = ratios.rho_v * evader_speed
            if rho_l is not None:
                values["detection_radius"] = ratios.rho_l * half_axle
        return Game(
            evader_speed,
            d["pursuer_speed"] if values["pursuer_speed"] is None else values["pursuer_speed"],
            half_axle,
            d["detection_radius"] if values["detection_radius"] is None
            else values["detection_radius"],
        )
    except ValueError as exc:
        raise ApiError(str(exc), _parameter_named(str(exc), given)) from None


def state_from_query(query: Mapping[str, str], game: Game) -> tuple[float, float]:
    """The reduced state (x, y) in m of the query: required, finite, inside the open disk.

    Raises
    ------
    ApiError
        If x or y is missing or not a finite number, or the state is not inside
        the detection region, x² + y² < r_d² (outside it the game is over).
    """
    coords = []
    for name in ("x", "y"):
        value = number(query, name)
        if value is None:
            raise ApiError(f"{name} is required: the reduced state (x, y), m", name)
        coords.append(value)
    x, y = coords
    r = math.hypot(x, y)
    if not r < game.detection_radius:
        raise ApiError(
            f"x, y must lie inside the detection region, x^2 + y^2 < r_d^2: got "
            f"|(x, y)| = {r!r} m >= r_d = {game.detection_radius!r} m",
            "x",
        )
    return x, y


def strategies(query: Mapping[str, str]) -> tuple[str, str]:
    """The evader's and the pursuer's built-in strategy names (default ``optimal``)."""
    return (
        choice(query, "evader", EVADER_STRATEGIES, "optimal"),
        choice(query, "pursuer", PURSUER_STRATEGIES, "optimal"),
    )

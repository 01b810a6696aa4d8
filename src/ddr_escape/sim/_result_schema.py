"""The schema of a result file: every field of a JSON or NPZ result checked before use.

:meth:`~ddr_escape.sim.SimulationResult.from_dict` (and so ``from_json`` and
``from_npz``) builds a result only from data that passes :func:`result_fields`: the right
type for every field, finite numbers where a number must be finite, times that are finite
and non-decreasing, and arrays whose lengths agree. Anything else is a ``ValueError`` that
names the field and the rule, never another exception and never a corrupt object.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..model._parameters import GameParameters as Game

__all__ = ["result_fields"]

_COLUMNS = {"times": 0, "states": 5, "reduced": 2, "controls": 4, "switch_times": 0}
_METHODS = ("exact", "sampled", "continuous", "ode")  # "ode": files written before 0.3
_GAME_KEYS = ("evader_speed", "pursuer_speed", "half_axle", "detection_radius")
_REGIONS = ("primary", "rotation", "transition", "dispersal", "escaped", "invalid")


def _fail(field: str, rule: str) -> ValueError:
    return ValueError(f"result file: field {field!r} {rule}")


def _real(value: Any, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(field, f"must be a number, got {type(value).__name__}")
    try:
        return float(value)
    except OverflowError:
        raise _fail(field, "is beyond the range of a float") from None


def _number(data: dict, key: str, *, optional: bool = False, finite: bool = True,
            minimum: float | None = None, strict: bool = False, within: str = ""
            ) -> float | None:
    field = within + key
    if key not in data:
        raise _fail(field, "is missing")
    value = data[key]
    if value is None and optional:
        return None
    v = _real(value, field)
    if math.isnan(v) or (finite and math.isinf(v)):
        raise _fail(field, f"must be finite, got {v!r}")
    if minimum is not None and (v < minimum or (strict and v == minimum)):
        raise _fail(field, f"must be {'>' if strict else '>='} {minimum:g}, got {v!r}")
    return v


def _text(data: dict, field: str, choices: tuple[str, ...] | None = None) -> str:
    if field not in data:
        raise _fail(field, "is missing")
    value = data[field]
    if not isinstance(value, str):
        raise _fail(field, f"must be a string, got {type(value).__name__}")
    if choices is not None and value not in choices:
        raise _fail(field, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def _unjson(value: Any) -> Any:
    """JSON's stand-ins for non-finite numbers back to floats (null: NaN)."""
    if isinstance(value, list):
        return [_unjson(v) for v in value]
    if value is None:
        return math.nan
    if value == "Infinity":
        return math.inf
    if value == "-Infinity":
        return -math.inf
    return value


def _array(data: dict, field: str) -> np.ndarray:
    if field not in data:
        raise _fail(field, "is missing")
    raw = data[field]
    if not isinstance(raw, list | np.ndarray):
        raise _fail(field, f"must be a list of numbers, got {type(raw).__name__}")
    if isinstance(raw, np.ndarray) and raw.dtype.kind not in "iuf":
        raise _fail(field, f"must hold real numbers, got dtype {raw.dtype}")
    try:
        arr = np.array(_unjson(raw) if isinstance(raw, list) else raw, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise _fail(field, "must be a (rectangular) list of numbers") from None
    cols = _COLUMNS[field]
    if arr.size == 0:
        return arr.reshape((0, cols) if cols else (0,))
    want = f"(N, {cols})" if cols else "(N,)"
    if (arr.ndim != 2 or arr.shape[1] != cols) if cols else arr.ndim != 1:
        raise _fail(field, f"must have shape {want}, got {arr.shape}")
    return arr


def _labels(data: dict, field: str, choices: tuple[str, ...], default: Any = None
            ) -> tuple[str, ...]:
    raw = data.get(field, default)
    if raw is None:
        raise _fail(field, "is missing")
    if isinstance(raw, np.ndarray):
        raw = raw.tolist() if raw.dtype.kind == "U" else None
    if not isinstance(raw, list | tuple) or not all(isinstance(p, str) for p in raw):
        raise _fail(field, "must be a list of strings")
    bad = [p for p in raw if p not in choices]
    if bad:
        raise _fail(field, f"holds {bad[0]!r}, not one of {', '.join(choices)}")
    return tuple(raw)


def result_fields(data: Any, phases: tuple[str, ...]) -> dict[str, Any]:
    """The keyword arguments of :class:`~ddr_escape.sim.SimulationResult`, checked.

    ``data`` is the dict of :meth:`~ddr_escape.sim.SimulationResult.to_dict` (lists,
    or arrays when read from NPZ); ``phases`` the known phase labels.

    Raises
    ------
    ValueError
        Naming the first field that is missing, of the wrong type, not finite, or whose
        length disagrees with ``times``.
    """
    if not isinstance(data, dict):
        raise ValueError(f"result file: must be a JSON object, got {type(data).__name__}")
    game = data.get("game")
    if not isinstance(game, dict):
        raise _fail("game", "must be an object with " + ", ".join(_GAME_KEYS))
    g = [_number(game, key, within="game.") for key in _GAME_KEYS]
    try:
        parsed_game = Game(*g)
    except ValueError as exc:
        raise _fail("game", f"is not a supported game: {exc}") from None
    arrays = {name: _array(data, name) for name in _COLUMNS}
    n = arrays["times"].size
    for name in ("states", "reduced", "controls"):
        if arrays[name].shape[0] != n:
            raise _fail(name, f"has {arrays[name].shape[0]} rows, 'times' has {n}")
    times = arrays["times"]
    if not np.all(np.isfinite(times)):
        raise _fail("times", "must be finite")
    if np.any(np.diff(times) < 0):
        raise _fail("times", "must be non-decreasing")
    phase_labels = _labels(data, "phases", phases)
    regions = _labels(data, "regions", _REGIONS, default=())
    if len(phase_labels) != n:
        raise _fail("phases", f"has {len(phase_labels)} entries, 'times' has {n}")
    if regions and len(regions) != n:
        raise _fail("regions", f"has {len(regions)} entries, 'times' has {n}")
    usable = data.get("escape_on_usable_part", "missing")
    if usable == "missing":
        raise _fail("escape_on_usable_part", "is missing")
    if usable is not None and not isinstance(usable, bool):
        raise _fail("escape_on_usable_part", "must be true, false or null")
    extra = data.get("extra", {})
    if not isinstance(extra, dict):
        raise _fail("extra", f"must be an object, got {type(extra).__name__}")
    return dict(
        **arrays,
        phases=phase_labels,
        regions=regions,
        escape_time=_number(data, "escape_time", optional=True, minimum=0.0),
        escape_angle=_number(data, "escape_angle", optional=True),
        escape_on_usable_part=usable,
        game=parsed_game,
        evader=_text(data, "evader"),
        pursuer=_text(data, "pursuer"),
        method=_text(data, "method", _METHODS),
        control_period=_number(data, "control_period", optional=True, minimum=0.0,
                               strict=True),
        max_time=_number(data, "max_time", finite=False, minimum=0.0),
        extra=extra,
    )

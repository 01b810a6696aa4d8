"""Input checking shared by the public API: finite real scalars, real arrays, broadcasting.

Every user mistake becomes a ``ValueError`` that names the parameter and the rule
it broke; nothing here is part of the public API.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from numbers import Integral, Real
from typing import TypeVar

import numpy as np

__all__ = [
    "check_grid",
    "quiet",
    "as_real_array",
    "as_real_float",
    "broadcast",
    "broadcast_real",
    "check_real_scalar",
]


def check_grid(grid_points: object, margin: object) -> tuple[int, float]:
    """A grid's nodes per axis (an odd integer >= 7) and its margin (m, >= 0), or a
    ``ValueError`` naming the argument: the rule of the several-region grids."""
    if isinstance(grid_points, bool) or not isinstance(grid_points, Integral):
        raise ValueError(f"grid_points must be an integer, got {grid_points!r}")
    n = int(grid_points)
    if n < 7 or n % 2 == 0:
        raise ValueError(f"grid_points must be odd and >= 7, got {n}")
    m = check_real_scalar("margin", margin)
    if m < 0:
        raise ValueError(f"margin must be >= 0, got {margin!r}")
    return n, m


def check_real_scalar(name: str, value: object) -> float:
    """Return ``value`` as a finite float or raise ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, Real | np.integer | np.floating):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        out = float(value)
    except OverflowError:  # a Python int or Fraction beyond float range
        raise ValueError(f"{name} must be finite, got a number too large for a float") from None
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out!r}")
    return out


def as_real_array(name: str, value: object) -> np.ndarray:
    """Convert ``value`` to a float64 array.

    Real (integer, boolean or floating) input is accepted; NaN and inf are kept, so
    that callers can map them to NaN results as their documentation says. Complex,
    object, string or other non-numeric input raises ``ValueError`` naming ``name``.
    """
    try:
        arr = np.asarray(value)
    except Exception as exc:  # ragged nested sequences and the like
        raise ValueError(f"{name} must be a real number or an array of real numbers") from exc
    if arr.dtype.kind == "O" and arr.size and all(
        isinstance(v, int) and not isinstance(v, bool) for v in arr.flat
    ):
        # Python integers beyond int64: numpy keeps them as objects
        try:
            return arr.astype(np.float64)
        except OverflowError:
            raise ValueError(
                f"{name} must be within the float range, got an integer too large for a float"
            ) from None
    if arr.dtype.kind not in "biuf":
        kind = {"c": "complex", "O": "object", "U": "string", "S": "bytes"}.get(
            arr.dtype.kind, str(arr.dtype)
        )
        raise ValueError(f"{name} must be real-valued, got a {kind} array")
    return arr.astype(np.float64, copy=False)


def broadcast(**arrays: np.ndarray) -> list[np.ndarray]:
    """Broadcast named arrays together, or raise ``ValueError`` naming them."""
    try:
        return list(np.broadcast_arrays(*arrays.values()))
    except ValueError as exc:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise ValueError(f"shapes do not broadcast: {shapes}") from exc


def as_real_float(name: str, value: object) -> float:
    """A plain real number (int, float or numpy scalar) as a float, NaN and inf kept.

    The scalar twin of :func:`as_real_array`: the same ``ValueError`` for an integer
    beyond the float range.
    """
    try:
        return float(value)  # type: ignore[arg-type]
    except OverflowError:
        raise ValueError(
            f"{name} must be within the float range, got an integer too large for a float"
        ) from None


def broadcast_real(**values: object) -> list[np.ndarray]:
    """Named inputs as float64 arrays (:func:`as_real_array`), broadcast together."""
    return broadcast(**{name: as_real_array(name, v) for name, v in values.items()})


_F = TypeVar("_F", bound=Callable)


def quiet(fn: _F) -> _F:
    """Run ``fn`` with numpy's floating-point warnings off.

    For the functions whose documentation says what non-finite input and
    overflowing results give (NaN or inf): the number says it, a warning would only
    be noise (and, in a caller that treats warnings as errors, a crash).
    """

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with np.errstate(all="ignore"):
            return fn(*args, **kwargs)

    return wrapper  # type: ignore[return-value]

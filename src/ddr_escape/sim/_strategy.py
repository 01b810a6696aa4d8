"""What a strategy is: the :class:`Strategy` base class, callables as strategies, and names.

A strategy has two calls side by side: :meth:`Strategy.one` for one play (plain floats)
and :meth:`Strategy.many` for M plays at once (arrays). A subclass with a ``key`` is
registered as a built-in under that name; :func:`as_strategy` turns a name, a strategy
or any callable into a :class:`Strategy` (a callable through :class:`CallableStrategy`,
which checks what it returns). The package's built-in strategies are in
:mod:`ddr_escape.sim._strategies`, which re-exports every name of this module.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from numbers import Real
from typing import TYPE_CHECKING, ClassVar, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from ..model._parameters import GameParameters as Game

__all__ = [
    "CallableStrategy",
    "EvaderStrategy",
    "PursuerStrategy",
    "Strategy",
    "as_strategy",
    "builtin_names",
    "evader_strategy",
    "pursuer_strategy",
    "resolve_strategy",
    "summaries",
]

_REGISTRY: dict[str, dict[str, type[Strategy]]] = {"evader": {}, "pursuer": {}}


@runtime_checkable
class EvaderStrategy(Protocol):
    """What an evader strategy is to a play: ``strategy(t, state) -> (u1, u2)``, m/s."""

    def __call__(self, t: float, state: np.ndarray) -> tuple[float, float]: ...


@runtime_checkable
class PursuerStrategy(Protocol):
    """What a pursuer strategy is to a play: ``strategy(t, state) -> (speed, heading)``."""

    def __call__(self, t: float, state: np.ndarray) -> tuple[float, float]: ...


class Strategy:
    """The base of every strategy: :meth:`one` and :meth:`many` side by side.

    Subclasses set ``role`` ("evader" or "pursuer") and implement :meth:`one`;
    :meth:`many` defaults to :meth:`one` row by row, and built-ins override it with
    numpy. A subclass that sets ``key`` (a name) and ``summary`` (one line) is
    registered as a built-in; its constructor is then called as
    ``cls.build(game, dispersal)``.
    """

    role: ClassVar[str] = "evader"
    key: ClassVar[str | None] = None
    summary: ClassVar[str] = ""
    name: str = "strategy"
    breakpoints: Sequence[float] | None = None
    timeless: bool = True
    """The controls depend on the state only, not on t (the engine may then ask for the
    controls of plays at different times in one call)."""

    def __init_subclass__(cls, **kwargs: object) -> None:
        super().__init_subclass__(**kwargs)
        if cls.__dict__.get("key"):
            _REGISTRY[cls.role][cls.key] = cls  # type: ignore[index]

    @classmethod
    def build(cls, game: Game, dispersal: str = "upper") -> Strategy:
        """The built-in instance for ``game`` (``dispersal`` is for the optimal ones)."""
        return cls(game)  # type: ignore[call-arg]

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        """The controls of one play at time t (s) and realistic state ``state``."""
        raise NotImplementedError

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        """The controls of M plays at time t (s): states (M, 5) -> controls (M, 2)."""
        out = np.empty((states.shape[0], 2))
        for i in range(states.shape[0]):
            out[i] = self.one(t, states[i])
        return out

    def joint(self, other: Strategy) -> _Joint | None:
        """Both players' controls computed together with ``other``, or None (the default)."""
        return None

    def kernel_form(self) -> tuple[int, tuple[float, ...]] | None:
        """An optional compiled twin of :meth:`one` for the continuous-time engine.

        None (the default): the engine asks :meth:`many`. A built-in returns the code of
        its plain-float function in :mod:`ddr_escape.sim._strategies` (the formula its
        ``one`` runs) and that function's parameters; with numba (the ``fast`` extra) a pair
        of such strategies is played in a compiled loop (:mod:`ddr_escape.sim._flow_kernels`).
        """
        return None

    def surfaces(self) -> tuple[Callable, ...]:
        """The surfaces across which the controls jump, as switching functions of the
        reduced state: each ``(x, y) -> (σ, ∂σ/∂x, ∂σ/∂y)`` on arrays (m), σ changing
        sign across the surface. The engine follows sliding modes on them by
        Filippov's rule (:mod:`ddr_escape.sim._events`). Default: none declared."""
        return ()

    def __call__(self, t: float, state: ArrayLike) -> tuple[float, float]:
        return self.one(t, state)

    def __repr__(self) -> str:
        return f"<{self.role} strategy {self.name!r}>"


class _Joint(Protocol):
    """Both players' controls of one play (4-tuple) and of many ((M, 4) array)."""

    def one(self, t: float, state: ArrayLike) -> tuple[float, float, float, float]: ...

    def many(self, t: float, states: np.ndarray) -> np.ndarray: ...


# ---------------------------------------------------------------------------- callables
def _name_of(fn: object) -> str:
    name = getattr(fn, "name", None)
    if isinstance(name, str):
        return name
    return getattr(fn, "__name__", type(fn).__name__)


class CallableStrategy(Strategy):
    """Any callable ``(t, state) -> pair`` as a strategy, its outputs checked.

    The state passed is a read-only copy (a strategy cannot change the play). A
    callable with a true attribute ``vectorized`` is called once per step on all the
    plays, as ``(t, states (M, 5)) -> (M, 2)``; otherwise once per play.

    Raises
    ------
    ValueError
        (when called) If the callable returns anything but two real numbers (or an
        (M, 2) real array), a NaN, or a non-finite pursuer heading; the message names
        the strategy and the time.
    """

    def __init__(self, fn: Callable, role: str) -> None:
        self.fn = fn
        self.role = role  # type: ignore[misc]
        self.name = _name_of(fn)
        self.breakpoints = getattr(fn, "breakpoints", None)
        self.vectorized = bool(getattr(fn, "vectorized", False))
        self.timeless = False

    def _check(self, a: float, b: float, t: float) -> tuple[float, float]:
        if math.isnan(a) or math.isnan(b):
            raise ValueError(f"{self.role} strategy {self.name!r} returned a NaN control "
                             f"at t = {t!r} s")
        if self.role == "pursuer" and not math.isfinite(b):
            raise ValueError(f"pursuer strategy {self.name!r} returned a non-finite heading "
                             f"at t = {t!r} s")
        return a, b

    def _pair(self, out: object, t: float) -> tuple[float, float]:
        rule = (f"{self.role} strategy {self.name!r} must return two real numbers, "
                f"got {out!r} at t = {t!r} s")
        if not isinstance(out, tuple | list | np.ndarray) or len(out) != 2:
            raise ValueError(rule)  # not a string ("12"), a dict or a set read as a pair
        items = out.tolist() if isinstance(out, np.ndarray) else out
        if not all(isinstance(v, Real | np.integer | np.floating) and not isinstance(v, bool)
                   for v in items):
            raise ValueError(rule)
        return self._check(float(items[0]), float(items[1]), t)

    def one(self, t: float, state: ArrayLike) -> tuple[float, float]:
        seen = np.array(state, dtype=float)  # a read-only copy: it cannot change the play
        seen.flags.writeable = False
        if self.vectorized:
            return tuple(self.many(t, seen[None, :])[0])  # type: ignore[return-value]
        return self._pair(self.fn(t, seen), t)

    def many(self, t: float, states: np.ndarray) -> np.ndarray:
        if not self.vectorized:
            return super().many(t, states)
        seen = np.array(states, dtype=float)
        seen.flags.writeable = False
        out = self.fn(t, seen)
        rule = (f"{self.role} strategy {self.name!r} (vectorized) must return an array of "
                f"shape ({states.shape[0]}, 2) of real numbers")
        try:
            arr = np.asarray(out)
        except Exception as exc:
            raise ValueError(f"{rule}, got {type(out).__name__} at t = {t!r} s") from exc
        if arr.shape != (states.shape[0], 2) or arr.dtype.kind not in "iuf":
            raise ValueError(f"{rule}, got {arr.dtype} of shape {arr.shape} at t = {t!r} s")
        arr = arr.astype(float)
        if np.isnan(arr).any():
            self._check(math.nan, math.nan, t)
        if self.role == "pursuer" and not np.isfinite(arr[:, 1]).all():
            self._check(0.0, math.inf, t)
        return arr


# ---------------------------------------------------------------------------- names
def builtin_names(role: str) -> tuple[str, ...]:
    """The names of the built-in strategies of ``role`` ("evader" or "pursuer")."""
    return tuple(_REGISTRY[role])


def summaries(role: str) -> dict[str, str]:
    """Each built-in name of ``role`` and its one-line summary (the command line's help)."""
    return {name: cls.summary for name, cls in _REGISTRY[role].items()}




def _named(game: Game, role: str, name: str, dispersal: str) -> Strategy:
    makers = _REGISTRY[role]
    if name not in makers:
        raise ValueError(f"unknown {role} strategy {name!r}; valid names: {', '.join(makers)}")
    return makers[name].build(game, dispersal)


def evader_strategy(game: Game, name: str, *, dispersal: str = "upper") -> Strategy:
    """The built-in evader strategy called ``name``.

    Parameters
    ----------
    game : Game
    name : str
        A name of :func:`builtin_names` ("optimal", "flee", "straight", and any
        registered subclass of :class:`Strategy`).
    dispersal : {"upper", "lower"}
        Used by ``"optimal"`` on the dispersal surface.

    Raises
    ------
    ValueError
        If ``name`` is unknown (the message lists the valid names).
    """
    return _named(game, "evader", name, dispersal)


def pursuer_strategy(game: Game, name: str, *, dispersal: str = "upper") -> Strategy:
    """The built-in pursuer strategy called ``name``: "optimal", "chase" or "stationary".

    As :func:`evader_strategy`, for the pursuer: ``dispersal`` is used by "optimal"
    on the dispersal surface, and an unknown ``name`` raises ``ValueError`` listing
    the valid names.
    """
    return _named(game, "pursuer", name, dispersal)


def as_strategy(
    game: Game, spec: object, role: str, dispersal: str = "upper", *, what: str | None = None
) -> Strategy:
    """A :class:`Strategy` from a built-in name, a strategy object or any callable.

    ``what`` names the argument in the error message (default: ``role``).

    Raises
    ------
    ValueError
        If ``spec`` is an unknown name (the message lists the valid names), a strategy
        of the other role, or neither a name nor a callable.
    """
    if isinstance(spec, str):
        return _named(game, role, spec, dispersal)
    if isinstance(spec, Strategy):
        if spec.role != role and not isinstance(spec, CallableStrategy):
            raise ValueError(f"{what or role} must be an {role} strategy, got the "
                             f"{spec.role} strategy {spec.name!r}")
        return spec
    if callable(spec):
        return CallableStrategy(spec, role)
    raise ValueError(f"{what or role} must be a strategy name or a callable, got {spec!r}")


def resolve_strategy(
    game: Game, spec: object, role: str, dispersal: str = "upper", *, what: str | None = None
) -> Strategy:
    """:func:`as_strategy` (its name until 0.3)."""
    return as_strategy(game, spec, role, dispersal, what=what)

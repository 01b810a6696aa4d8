"""The compiled kernel (the ``fast`` extra): numba's build of the per-state kernel, and when.

The kernel is :mod:`ddr_escape.solution.kernel`.

With numba installed, :func:`value_many` and :func:`fold_many` are
:func:`ddr_escape.solution.kernel.value_many` and ``fold_many`` compiled into fused loops
(``nopython``, ``nogil``, ``cache=True``), and :func:`play_one` the one-state play
of :func:`ddr_escape.solution.scalar.play_at`. Which kernel runs is chosen by
the environment variable ``DDR_ESCAPE_KERNEL`` (:data:`~ddr_escape.model.policy.KERNEL_ENV`):

``auto`` (the default)
    The compiled kernel once it is ready, numpy until then. Loading it from numba's
    cache takes about half a second (compiling it, a few seconds), so it never happens
    in the foreground: once a process has done as much numpy work
    (:data:`~ddr_escape.model.policy.WARM_STATES`), or when :func:`warm` is called, a
    background thread builds the kernel. A one-shot command finishes on numpy.
``numpy``
    Always the numpy path (:mod:`.folded`, :mod:`.rotation`).
``compiled``
    Always the compiled kernel, built in the foreground on first use; an error
    (``ValueError``) if numba is not installed.

``ddr-escape kernel --build`` (:func:`build`) builds the kernel and fills numba's cache
(``make test`` runs it), so that later processes load it instead of compiling it.
numba is imported only here, and only when the kernel is built.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import threading
import types
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from ..model.policy import KERNEL_CHOICES, KERNEL_ENV, WARM_ONE_STATE, WARM_STATES
from . import kernel

__all__ = [
    "available",
    "build",
    "fold_many",
    "play_one",
    "kernel_choice",
    "status",
    "use",
    "value_many",
    "warm",
]

_built: dict[str, Any] = {}
_lock = threading.Lock()
_thread: threading.Thread | None = None
_failure: str | None = None
_requested = 0
_override: str | None = None


def _reset_in_child() -> None:
    """After ``fork``, in the child: new locks, no builder thread (it did not come along)."""
    global _lock, _thread
    _lock = threading.Lock()
    _thread = None


if hasattr(os, "register_at_fork"):  # POSIX
    os.register_at_fork(after_in_child=_reset_in_child)


@functools.cache
def available() -> bool:
    """Whether numba is installed (without importing it)."""
    try:
        return importlib.util.find_spec("numba") is not None
    except (ImportError, ValueError):
        return False


def kernel_choice() -> str:
    """The kernel asked for: ``"auto"``, ``"numpy"`` or ``"compiled"``.

    Raises
    ------
    ValueError
        If ``DDR_ESCAPE_KERNEL`` holds anything else.
    """
    return _override or _environment_choice()


@functools.cache
def _environment_choice() -> str:
    """``DDR_ESCAPE_KERNEL``, read once per process (:func:`use` switches in-process)."""
    choice = os.environ.get(KERNEL_ENV, "auto").strip().lower() or "auto"
    if choice not in KERNEL_CHOICES:
        raise ValueError(
            f"{KERNEL_ENV} must be one of {', '.join(KERNEL_CHOICES)}, got {choice!r}"
        )
    return choice


@contextmanager
def use(choice: str) -> Iterator[None]:
    """Run a block with the kernel ``choice`` (as ``DDR_ESCAPE_KERNEL``), then restore it."""
    global _override
    if choice not in KERNEL_CHOICES:
        raise ValueError(f"choice must be one of {', '.join(KERNEL_CHOICES)}, got {choice!r}")
    before, _override = _override, choice
    try:
        yield
    finally:
        _override = before


def _compile() -> dict[str, Any]:
    """Build (or load from numba's cache) the compiled kernel; idempotent and thread-safe."""
    global _failure
    with _lock:
        if _built:
            return _built
        import numba  # deferred: the fast extra, imported only to build the kernel

        # error_model="numpy": a division by zero gives inf or NaN instead of raising, as
        # in numpy; the kernel never divides by zero where CPython would raise, and without
        # the check the first pass of value_many vectorises
        jit = numba.njit(cache=True, nogil=True, error_model="numpy")
        done: dict[str, Any] = {}

        def build(fn: types.FunctionType) -> Any:
            # each function of the package that fn calls is compiled first and bound in
            # a copy of fn's globals, so that numba sees compiled callees
            if fn.__qualname__ not in done:
                env = dict(fn.__globals__)
                for name in fn.__code__.co_names:
                    target = env.get(name)
                    if (isinstance(target, types.FunctionType)
                            and target.__module__.startswith("ddr_escape.")):
                        env[name] = build(target)
                clone = types.FunctionType(fn.__code__, env, fn.__name__, fn.__defaults__)
                clone.__module__, clone.__qualname__ = fn.__module__, fn.__qualname__
                clone.__doc__ = fn.__doc__
                done[fn.__qualname__] = jit(clone)
            return done[fn.__qualname__]

        try:
            many, one = build(kernel.fold_many), build(kernel.play_one)
            values = build(kernel.value_many)
            _exercise(many, one, values)
        except Exception as exc:  # a broken numba install: stay on numpy, say why
            _failure = f"{type(exc).__name__}: {exc}"
            raise
        _built.update(fold_many=many, play_one=one, value_many=values)
        return _built


def _exercise(many: Any, one: Any, values: Any) -> None:
    """Compile for the argument types the package passes, on a tiny problem."""
    table = np.zeros((3, 2))
    table[0, :2] = (1.0, 1.0)
    table[1:] = 0.5
    table.flags.writeable = False
    x = np.array([0.5, 0.1])
    y = np.array([0.5, 1.5])
    r = np.hypot(x, y)
    out = [np.empty(2) for _ in range(4)] + [np.empty(2, dtype=np.int8)]
    many(x, y, r, 2.0, 0.6, 0.2, 0.7, table, np.empty(2), *out)
    many(x, y, r, 2.0, 0.6, 0.2, 0.7, table, np.empty(2), np.empty(0), np.empty(0),
         np.empty(0), np.empty(0), np.empty(0, dtype=np.int8))
    one(0.5, 0.5, 1.0, 0.6, 1.0, 2.0, 0.6, 0.2, 0.7, True, None)
    values(x, y, 1.0, 2.0, 0.6, 0.2, 0.7, table, 1.0, np.empty(2))
    values(x, y, 1.0, 2.0, 0.6, 0.2, 0.7, None, 1.0, np.empty(2))
    many(x, y, r, 2.0, 0.6, 0.2, 0.7, None, np.empty(2), *out)


def build() -> None:
    """Build the compiled kernel now (or load it from numba's cache), whatever the choice.

    Raises
    ------
    ValueError
        If numba is not installed, or cannot build the kernel (the message says why).
    """
    if not available():
        raise ValueError("numba is not installed: install the fast extra "
                         "(pip install 'ddr-escape[fast]')")
    try:
        _compile()
    except Exception as exc:
        raise ValueError(f"numba could not build the compiled kernel: {_failure or exc}") from exc


def _background() -> None:
    try:
        _compile()
    except Exception:  # recorded in _failure; numpy goes on serving
        pass


def warm(wait: bool = False) -> bool:
    """Start building the compiled kernel in the background (or, with ``wait``, now).

    Returns whether the compiled kernel is ready. Does nothing without numba, or when
    ``DDR_ESCAPE_KERNEL=numpy``.
    """
    global _thread
    if _built:
        return True
    if kernel_choice() == "numpy" or not available() or _failure is not None:
        return False
    if wait:
        try:
            _compile()
        except Exception:
            return False
        return True
    with _lock:
        if _thread is None:
            _thread = threading.Thread(target=_background, name="ddr-escape-kernel",
                                       daemon=True)
            _thread.start()
    return bool(_built)


def _select(name: str, states: int) -> Any:
    """The compiled function ``name`` if it should run now, else None (use numpy).

    ``states`` is the work the call brings, counted toward WARM_STATES (0: already
    counted by the caller).
    """
    global _requested
    choice = _override or _environment_choice()
    if choice == "numpy":
        return None
    ready = _built.get(name)
    if ready is not None:
        return ready
    if choice == "compiled":
        if not available():
            raise ValueError(
                f"{KERNEL_ENV}=compiled needs numba: install the fast extra "
                "(pip install 'ddr-escape[fast]')"
            )
        return _compile()[name]
    _requested += states
    if _requested >= WARM_STATES:
        warm()
    return None


def fold_many(states: int) -> Any:  # states: see _select
    """The compiled :func:`~ddr_escape.solution.kernel.fold_many` for ``states`` states, or None."""
    return _select("fold_many", states)


def value_many(states: int) -> Any:
    """The compiled :func:`~ddr_escape.solution.kernel.value_many` for ``states``, or None."""
    return _select("value_many", states)


def play_one() -> Any:
    """The compiled :func:`~ddr_escape.solution.kernel.play_one`, or None (use CPython)."""
    return _select("play_one", WARM_ONE_STATE)


def status() -> dict[str, object]:
    """Which kernel runs now, and why: for ``ddr-escape benchmark`` and bug reports."""
    choice = kernel_choice()
    ready = bool(_built)
    if choice == "numpy" or not ready:
        active = "numpy"
    else:
        active = "compiled"
    return {"choice": choice, "active": active, "numba_installed": available(),
            "compiled_ready": ready, "failure": _failure}

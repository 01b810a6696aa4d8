"""The compiled kernel (the ``fast`` extra): numba's build of the per-state kernel, and when.

The kernel is :mod:`ddr_escape.solution._kernel`.

With numba installed, :func:`value_many` and :func:`fold_many` are
:func:`ddr_escape.solution._kernel.value_many` and ``fold_many`` compiled into fused loops
(``nopython``, ``nogil``, ``cache=True``), and :func:`play_one` the one-state play
of :func:`ddr_escape.solution.play_at`. Which kernel runs is chosen by
the environment variable ``DDR_ESCAPE_KERNEL`` (:data:`~ddr_escape.model._policy.KERNEL_ENV`):

``auto`` (the default)
    **Chosen once per process, before its first result, and never changed.** The first
    call that needs a kernel (or :func:`warm`, or :func:`status` with ``decide=True``)
    decides: the compiled kernel if numba is installed and numba's cache holds the kernel
    for this source (``ddr-escape kernel --build`` and ``make install`` fill it), loaded
    then in the foreground (about half a second, most of it importing numba); numpy
    otherwise, for the rest of the process. :func:`warm` before that first call chooses
    the compiled kernel even with an empty cache (compiling it: a few seconds). The two
    kernels agree to about 1e-15 s times the game's scale but not bit for bit, so a
    process that switched would return other bits for the same call; with one choice per
    process, each call's result does not depend on what the process did before.
``numpy``
    Always the numpy path (:mod:`._folded`, :mod:`._rotation`).
``compiled``
    Always the compiled kernel, built in the foreground on first use; an error
    (``ValueError``) if numba is not installed.

:func:`use` switches the kernel for a block (an explicit choice, for comparisons).
``ddr-escape kernel --build`` (:func:`build`) builds the kernel and fills numba's cache,
so that later processes load it instead of compiling it. numba is imported only here, and
only when the kernel is built or its cache is looked up.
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

from ..model._policy import KERNEL_CHOICES, KERNEL_ENV
from . import _kernel as kernel
from ._borrowed import borrowed, borrowed_intrinsic

__all__ = ["available", "build", "function", "fold_many", "play_one", "kernel_choice", "status",
           "use", "value_many", "warm"]

_built: dict[str, Any] = {}
_lock = threading.Lock()
_thread: threading.Thread | None = None
_failure: str | None = None
_override: str | None = None
_auto: bool | None = None  # auto's choice for this process: compiled (True), numpy (False)
_decision_lock = threading.Lock()


def _reset_in_child() -> None:
    """After ``fork``, in the child: new locks, no builder thread (it did not come along)."""
    global _lock, _thread, _decision_lock
    _lock = threading.Lock()
    _decision_lock = threading.Lock()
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
        if _failure is not None:
            raise RuntimeError(_failure)
        _jit()
        try:
            many, one = _build(kernel.fold_many), _build(kernel.play_one)
            values = _build(kernel.value_many)
            _exercise(many, one, values)
        except Exception as exc:  # a broken numba install: stay on numpy, say why
            _failure = f"{type(exc).__name__}: {exc}"
            raise
        _built.update(fold_many=many, play_one=one, value_many=values)
        return _built


_done: dict[str, Any] = {}
_jitter: list[Any] = []


def _jit() -> None:
    """Import numba (deferred: the fast extra) and make the decorator, once (under _lock)."""
    if not _jitter:
        import numba  # deferred: the fast extra, imported only to build a kernel

        # error_model="numpy": a division by zero gives inf or NaN instead of raising, as
        # in numpy; the kernel never divides by zero where CPython would raise, and without
        # the check the first pass of value_many vectorises
        _jitter.append(numba.njit(cache=True, nogil=True, error_model="numpy"))
        _jitter.append(_inline_into)


def _build(fn: types.FunctionType, loop: str = "", inline: frozenset[str] = frozenset()) -> Any:
    """fn compiled, each function of the package that it calls compiled first and bound in a
    copy of fn's globals, so that numba sees compiled callees (under _lock, after _jit).

    The callees named in ``inline`` (and theirs, below them) are built apart, for the
    compiled loop ``loop`` only: numba inlines them into it (a cost model that says yes only
    there), so that LLVM optimises the loop's body as one function. Inlining changes no
    operation, so no bit of a result.
    """
    inlined = fn.__name__ in inline
    key = f"{fn.__module__}.{fn.__qualname__}" + (f"@{loop}" if inlined else "")
    if key not in _done:
        env = dict(fn.__globals__)
        for name in fn.__code__.co_names:
            target = env.get(name)
            if target is borrowed:
                env[name] = borrowed_intrinsic()
            elif isinstance(target, types.FunctionType) and target.__module__.startswith(
                    "ddr_escape."):
                env[name] = _build(target, loop, inline)
        clone = types.FunctionType(fn.__code__, env, fn.__name__, fn.__defaults__)
        clone.__module__, clone.__qualname__ = fn.__module__, fn.__qualname__
        clone.__doc__ = fn.__doc__
        _done[key] = _jitter[1](loop)(clone) if inlined else _jitter[0](clone)
    return _done[key]


def _inline_into(loop: str) -> Any:
    """The decorator of a callee that numba inlines into the loop named ``loop`` only."""
    import numba  # deferred: the fast extra (imported already by _jit)

    def only_there(expr: Any, caller: Any, callee: Any) -> bool:
        return caller.func_id.func_qualname == loop

    return numba.njit(cache=True, nogil=True, error_model="numpy", inline=only_there)


def function(fn: types.FunctionType, inline: tuple[str, ...] = ()) -> Any:
    """``fn``, a plain-float function of the package written for numba, compiled, or None.

    None when the numpy path runs (the choice of :func:`fold_many`); otherwise ``fn`` is
    compiled on first use, its callees in the package compiled with it (numba's cache keeps
    it for later processes). For the fused kernels of the layers above (the environments'
    one-period reply). ``inline`` names callees (at any depth) that numba inlines into
    ``fn`` (``_build``): the same operations, fewer calls, a longer compilation.
    """
    if _select("play_one") is None:
        return None
    key = f"{fn.__module__}.{fn.__qualname__}"
    ready = _extra.get(key)
    if ready is None:
        with _lock:
            _jit()
            ready = _extra[key] = _build(fn, fn.__qualname__, frozenset(inline))
    return ready


_extra: dict[str, Any] = {}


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
    except Exception:  # recorded in _failure; the first call then falls back to numpy
        pass


def _cache_holds_kernel() -> bool:
    """Whether numba's cache holds the compiled kernel for this source (fresh, this numba).

    Reads numba's cache index of the three entry points, as numba would before loading
    them; any trouble reading it counts as no.
    """
    try:
        from numba.core.caching import FunctionCache  # deferred: the fast extra

        return all(FunctionCache(fn)._cache_file._load_index()
                   for fn in (kernel.value_many, kernel.fold_many, kernel.play_one))
    except Exception:
        return False


def _auto_compiled() -> bool:
    """``auto``'s choice for this process, made on the first call (see the module docstring)."""
    global _auto
    if _auto is None:
        with _decision_lock:
            if _auto is None:
                chosen = available() and _failure is None and (
                    bool(_built) or _cache_holds_kernel())
                if chosen:
                    try:
                        _compile()  # load it now, before the first result
                    except Exception:
                        chosen = False
                _auto = chosen
    return _auto


def warm(wait: bool = False) -> bool:
    """Choose the compiled kernel for ``auto`` now, and build it (in the background, or now).

    Before a process's first value, this makes ``auto`` choose the compiled kernel even if
    numba's cache does not hold it yet; without ``wait``, a background thread builds it
    and the first call waits for it. Once ``auto`` has chosen numpy (the first call found
    no cached kernel), the process stays on numpy: this returns False (``build()`` fills
    the cache for later processes). Returns whether the compiled kernel is ready. Does
    nothing without numba, or when ``DDR_ESCAPE_KERNEL=numpy``.
    """
    global _thread, _auto
    choice = kernel_choice()
    if choice == "numpy" or not available() or _failure is not None:
        return False
    if choice == "auto":
        with _decision_lock:
            if _auto is False:
                return False
            _auto = True
    if _built:
        return True
    if wait:
        try:
            _compile()
        except Exception:
            if choice == "auto":
                _auto = False  # no compiled result was given: numpy from the first result on
            return False
        return True
    with _lock:
        if _thread is None:
            _thread = threading.Thread(target=_background, name="ddr-escape-kernel",
                                       daemon=True)
            _thread.start()
    return bool(_built)


def _select(name: str) -> Any:
    """The compiled function ``name`` if it should run, else None (use numpy)."""
    global _auto
    choice = _override or _environment_choice()
    if choice == "numpy":
        return None
    if choice == "compiled":
        ready = _built.get(name)
        if ready is not None:
            return ready
        if not available():
            raise ValueError(
                f"{KERNEL_ENV}=compiled needs numba: install the fast extra "
                "(pip install 'ddr-escape[fast]')"
            )
        return _compile()[name]
    if not _auto_compiled():
        return None
    ready = _built.get(name)
    if ready is not None:
        return ready
    try:
        return _compile()[name]  # at once when built; waits for warm()'s background build
    except Exception:
        # only a background build started by warm() can fail here, before any compiled
        # result: numpy from the first result on
        _auto = False
        return None


def fold_many(states: int = 0) -> Any:
    """The compiled :func:`~ddr_escape.solution._kernel.fold_many`, or None (use numpy).

    ``states`` is not used (until 0.3 it counted toward building the kernel).
    """
    return _select("fold_many")


def value_many(states: int = 0) -> Any:
    """The compiled :func:`~ddr_escape.solution._kernel.value_many` or None (``states``: unused)."""
    return _select("value_many")


def play_one() -> Any:
    """The compiled :func:`~ddr_escape.solution._kernel.play_one`, or None (use CPython)."""
    return _select("play_one")


def status(decide: bool = False) -> dict[str, object]:
    """Which kernel runs, and why: for ``ddr-escape kernel``, benchmarks and bug reports.

    ``active`` is ``"numpy"`` or ``"compiled"``; in ``auto`` before the process's first
    value it is ``"undecided"``, unless ``decide`` makes the choice now (as the first call
    would, loading the compiled kernel if it is chosen).
    """
    choice = kernel_choice()
    if choice == "numpy":
        active = "numpy"
    elif choice == "compiled":
        active = "compiled" if _built else "compiled (built on first use)"
    else:
        if decide:
            _auto_compiled()
        active = {None: "undecided", True: "compiled", False: "numpy"}[_auto]
    return {"choice": choice, "active": active, "numba_installed": available(),
            "compiled_ready": bool(_built), "failure": _failure}

"""A read-only array passed down a compiled loop without reference counts.

:func:`borrowed` is the identity in Python; :mod:`._compiled` replaces it, in the functions
it compiles, by :func:`borrowed_intrinsic`'s numba intrinsic: the same array without its
memory record. numba is imported only when that intrinsic is made.
"""

from __future__ import annotations

from typing import Any

__all__ = ["borrowed", "borrowed_intrinsic"]

_intrinsics: dict[str, Any] = {}  # the intrinsic, made once


def borrowed(array: Any) -> Any:
    """``array`` itself; in a compiled function, a view of it that counts no references.

    numba counts a reference (an atomic operation) each time an array is bound to a name,
    in particular at each call of an inlined callee that takes it; a compiled loop that
    passes a read-only table down such calls in every stage spends a share of its time
    there. The compiled form (:func:`borrowed_intrinsic`) returns the same array without
    its memory record, so that those counts are no-ops. The caller keeps ``array`` alive
    for as long as the view is used (an argument of the compiled function does).
    """
    return array


def borrowed_intrinsic() -> Any:
    """The compiled form of :func:`borrowed` (numba imported, by :mod:`._compiled` under its
    lock)."""
    if "borrowed" not in _intrinsics:
        from numba.core import cgutils  # deferred: the fast extra (as in ._compiled)
        from numba.extending import intrinsic  # deferred: the fast extra
        from numba.np.arrayobj import make_array  # deferred: the fast extra

        @intrinsic
        def borrowed_view(typingctx: Any, array: Any) -> Any:
            def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
                src = make_array(sig.args[0])(context, builder, value=args[0])
                out = make_array(sig.return_type)(context, builder)
                for field in ("nitems", "itemsize", "data", "shape", "strides"):
                    setattr(out, field, getattr(src, field))
                out.meminfo = cgutils.get_null_value(out.meminfo.type)
                out.parent = cgutils.get_null_value(out.parent.type)
                return out._getvalue()

            return array(array), codegen

        _intrinsics["borrowed"] = borrowed_view
    return _intrinsics["borrowed"]

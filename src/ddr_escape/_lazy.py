"""Lazy public names of a subpackage: one documented list, loaded on first use (PEP 562).

A subpackage's ``__init__`` names its public API in one dictionary, name -> the module
(relative to the subpackage) that defines it, and binds :func:`public`'s two functions
as its ``__getattr__`` and ``__dir__``. ``from ddr_escape.solution import solve`` then
imports only the module that defines ``solve``, so a subpackage's list costs nothing at
``import ddr_escape`` (``viz`` stays without matplotlib until a figure is asked for).
Every other name of the package is internal and may change between releases.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable

__all__ = ["public"]


def public(package: str, names: dict[str, str]) -> tuple[Callable, Callable]:
    """``(__getattr__, __dir__)`` for ``package`` whose public ``names`` live in the modules given.

    Parameters
    ----------
    package : str
        The subpackage's ``__name__``.
    names : dict of str to str
        Public name -> the defining module, relative (``".value"``).
    """

    def __getattr__(name: str) -> object:
        home = names.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(home, package), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[package])) | set(names))

    return __getattr__, __dir__

"""The module paths of ddr-escape 0.1, kept working after the move to layers (0.2).

``import ddr_escape.feedback`` (and every other 0.1 path below) gives the module
at its new place: the same module object, not a copy, so its attributes,
private helpers included, are the ones the package uses. The two 0.1 modules
that were split (``characterization``, ``plotting``) become a module that holds
the public names of their parts. New code should import from the new paths;
CHANGELOG.md lists the moves.

Each old path warns (:class:`DeprecationWarning`, once per path and process) the first
time it is imported: the paths go in the release after 0.3. Nothing is aliased ahead of
use, so an import of an old path always goes through the finder here and always warns.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "install"]

MOVED: dict[str, str | tuple[str, ...]] = {
    "animation": "viz.animation",
    "benchmarking": "analysis.benchmarking",
    "characterization": (
        "solution.regions", "analysis.baselines", "analysis.sweep", "viz.sweep_plots"
    ),
    "construction": "solution.construction",
    "dynamics": "model.dynamics",
    "feedback": "solution.feedback",
    "figures": "viz.figures",
    "frames": "model.frames",
    "hamiltonian": "model.hamiltonian",
    "hji": "verify.hji",
    "integration": "solution.characteristics",
    "plotting": ("viz.style", "viz.partition", "viz.schematic"),
    "section7": "viz.plays",
    "simulation": "sim.simulator",
    "strategies": "sim.strategies",
    "surfaces": "solution.surfaces",
    "terminal": "model.terminal",
    "value": "solution.value",
}
"""Old submodule name -> new dotted path inside ``ddr_escape`` (several for a split module)."""


class _Alias(importlib.abc.Loader):
    """Loads an old path: the moved module itself, or the public names of a split one."""

    def __init__(self, targets: tuple[str, ...]) -> None:
        self.targets = targets

    def exec_module(self, module: ModuleType) -> None:
        old = module.__name__
        warnings.warn(
            f"{old} is the 0.1 path of {', '.join(self.targets)}; import it from there "
            "(the 0.1 paths go in the release after 0.3)", DeprecationWarning,
            stacklevel=2)  # the import system's own frames are skipped
        parts = [importlib.import_module(t) for t in self.targets]
        if len(parts) == 1:
            sys.modules[module.__name__] = parts[0]  # the import system returns this one
            return
        names: list[str] = []
        for part in parts:
            names += part.__all__
            module.__dict__.update({name: getattr(part, name) for name in part.__all__})
        module.__all__ = names
        module.__doc__ = "The 0.1 path of a split module: " + ", ".join(self.targets) + "."


class _Finder(importlib.abc.MetaPathFinder):
    """Finds ``ddr_escape.<old name>`` for every name of :data:`MOVED`."""

    def find_spec(self, fullname: str, path: object = None, target: object = None):
        package, _, name = fullname.rpartition(".")
        if package != __package__ or name not in MOVED:
            return None
        moved = MOVED[name]
        targets = (moved,) if isinstance(moved, str) else moved
        return importlib.util.spec_from_loader(
            fullname, _Alias(tuple(f"{__package__}.{t}" for t in targets))
        )


class _Package(ModuleType):
    """The package's module type: an old path's import does not rebind a 0.1 attribute.

    ``import ddr_escape.feedback`` would bind the module to ``ddr_escape.feedback``, the
    function of that name in 0.1 and now; the import system's binding of a moved
    name is ignored where the package already holds a name that is not a module.
    """

    def __setattr__(self, name: str, value: object) -> None:
        if (name in MOVED and isinstance(value, ModuleType)
                and not isinstance(self.__dict__.get(name, value), ModuleType)):
            return
        super().__setattr__(name, value)


def install() -> None:
    """Put the finder on ``sys.meta_path`` (once) and guard the package's 0.1 names."""
    package = sys.modules[__package__]
    if type(package) is ModuleType:
        package.__class__ = _Package
    if not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.append(_Finder())

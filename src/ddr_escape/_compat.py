"""Old module paths, kept working: those of ddr-escape 0.1, and the modules made private in 0.3.

``import ddr_escape.feedback`` (and every other 0.1 path of :data:`MOVED`) gives the module
at its new place: the same module object, not a copy, so its attributes,
private helpers included, are the ones the package uses. The two 0.1 modules
that were split (``characterization``, ``plotting``) become a module that holds
the public names of their parts. New code should import from the new paths;
CHANGELOG.md lists the moves.

``import ddr_escape.sim._arcs`` (and every other path of :data:`RENAMED`) gives the module
that is now private, ``ddr_escape.sim._arcs``: the same object, so that code, mocks and
pickles that name the old path keep working. Its public names are importable from the
subpackage (``from ddr_escape.sim import escape_many``), which is where to import them from.

Each old path warns (:class:`DeprecationWarning`, once per path and process) the first
time it is imported, naming the new home: the paths go in the release after 0.3. Nothing
is aliased ahead of use, so an import of an old path always goes through the finder here
and always warns. The finder sits last on ``sys.meta_path``: it is asked only about the
modules that no other finder found, and answers with two dictionary look-ups.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings
from types import ModuleType

__all__ = ["MOVED", "RENAMED", "install", "private_path"]

MOVED: dict[str, str | tuple[str, ...]] = {
    "animation": "viz._animation",
    "benchmarking": "analysis._benchmarking",
    "characterization": (
        "solution._regions", "analysis._baselines", "analysis._sweep", "viz._sweep_plots"
    ),
    "construction": "solution._construction",
    "dynamics": "model._dynamics",
    "feedback": "solution._feedback",
    "figures": "viz._figures",
    "frames": "model._frames",
    "hamiltonian": "model._hamiltonian",
    "hji": "verify._hji",
    "integration": "solution._characteristics",
    "plotting": (
        "viz._style", "viz._partition", "viz._schematic"
    ),
    "section7": "viz._plays",
    "simulation": "sim._simulator",
    "strategies": "sim._strategies",
    "surfaces": "solution._surfaces",
    "terminal": "model._terminal",
    "value": "solution._value",
}
"""Old submodule name -> new dotted path inside ``ddr_escape`` (several for a split module)."""

RENAMED: tuple[str, ...] = (
    "analysis.baselines",
    "analysis.benchmarking",
    "analysis.leaderboard",
    "analysis.section7",
    "analysis.sweep",
    "analysis.tables",
    "cli.app",
    "cli.args",
    "cli.batch",
    "cli.demo",
    "cli.draw",
    "cli.explore",
    "cli.files",
    "cli.kernel",
    "cli.multi",
    "cli.parser",
    "cli.play",
    "cli.report",
    "cli.solve",
    "cli.study",
    "envs.core",
    "envs.escape",
    "envs.fused",
    "envs.held_wheels",
    "envs.parallel",
    "envs.period_kernel",
    "envs.period_reply",
    "envs.render",
    "envs.reply",
    "envs.shaping",
    "envs.spaces",
    "envs.vector",
    "model.arrayfiles",
    "model.atomic",
    "model.constants",
    "model.controls",
    "model.dynamics",
    "model.frames",
    "model.hamiltonian",
    "model.parameters",
    "model.policy",
    "model.terminal",
    "model.validation",
    "multi.bounds",
    "multi.cooperation",
    "multi.figures",
    "multi.game",
    "multi.grid_data",
    "multi.hji",
    "multi.kernels",
    "multi.numerical",
    "multi.plans",
    "multi.pruning",
    "multi.roots",
    "multi.semi_lagrangian",
    "multi.simulator",
    "multi.strategies",
    "multi.study",
    "multi.turn",
    "multi.union",
    "sim.arcs",
    "sim.batch",
    "sim.continuous",
    "sim.controllers",
    "sim.engine",
    "sim.escape",
    "sim.escape_node",
    "sim.events",
    "sim.flow",
    "sim.flow_kernels",
    "sim.flow_one",
    "sim.integrators",
    "sim.many",
    "sim.many_result",
    "sim.many_strategies",
    "sim.open_loop",
    "sim.pair",
    "sim.radau",
    "sim.record",
    "sim.result",
    "sim.result_schema",
    "sim.simulator",
    "sim.sliding",
    "sim.step_kernels",
    "sim.stiff",
    "sim.strategies",
    "sim.strategy",
    "solution.characteristics",
    "solution.compensated",
    "solution.compiled",
    "solution.construction",
    "solution.feedback",
    "solution.folded",
    "solution.guess",
    "solution.kernel",
    "solution.kernel_rotation",
    "solution.regions",
    "solution.rotation",
    "solution.scalar",
    "solution.surfaces",
    "solution.value",
    "verify.hji",
    "viz.animation",
    "viz.figures",
    "viz.partition",
    "viz.plays",
    "viz.schematic",
    "viz.style",
    "viz.sweep_plots",
    "web.api",
    "web.compute",
    "web.connections",
    "web.guard",
    "web.query",
    "web.server",
)
"""The modules made private in 0.3, by their old dotted path inside ``ddr_escape``: each one is
now the same path with a leading underscore on its last part (:func:`private_path`). Written by
the rename (issue 21); tests/test_private_modules.py checks every entry."""

_RENAMED = frozenset(RENAMED)


def private_path(old: str) -> str:
    """The private path of a module of :data:`RENAMED`: ``"sim._arcs"`` -> ``"sim._arcs"``."""
    head, _, last = old.rpartition(".")
    return f"{head}._{last}" if head else f"_{last}"


class _Alias(importlib.abc.Loader):
    """Loads an old path: the moved module itself, or the public names of a split one."""

    def __init__(self, targets: tuple[str, ...], message: str) -> None:
        self.targets = targets
        self.message = message

    def exec_module(self, module: ModuleType) -> None:
        warnings.warn(self.message, DeprecationWarning,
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


def _public_package(path: str) -> str:
    """The public package of a dotted path: its parts up to the first private one."""
    parts = path.split(".")
    keep = next((i for i, p in enumerate(parts) if p.startswith("_")), len(parts))
    return ".".join(parts[:keep])


class _Finder(importlib.abc.MetaPathFinder):
    """Finds ``ddr_escape.<old name>`` for every name of :data:`MOVED` and :data:`RENAMED`."""

    def find_spec(self, fullname: str, path: object = None, target: object = None):
        package, _, rest = fullname.partition(".")
        if package != __package__ or not rest:
            return None
        if rest in _RENAMED:
            new = f"{__package__}.{private_path(rest)}"
            message = (f"{fullname} is private since 0.3: it is {new}; import its public names "
                       f"from {_public_package(new)} (the old path goes in the release after 0.3)")
            return importlib.util.spec_from_loader(fullname, _Alias((new,), message))
        if rest not in MOVED:
            return None
        moved = MOVED[rest]
        targets = tuple(f"{__package__}.{t}" for t in ((moved,) if isinstance(moved, str)
                                                        else moved))
        homes = sorted({_public_package(t) for t in targets})
        message = (f"{fullname} is the 0.1 path of {', '.join(targets)}; import it from "
                   f"{', '.join(homes)} (the 0.1 paths go in the release after 0.3)")
        return importlib.util.spec_from_loader(fullname, _Alias(targets, message))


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

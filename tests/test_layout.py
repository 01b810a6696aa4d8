"""The house rules, read from the code: imports run only downward, no cycle, few local imports.

Every module's imports are read with ``ast`` (local ones and ``TYPE_CHECKING``
ones included) and checked against the layers of ``ddr_escape/__init__.py``:

* a module may import from its own layer and from the layers below, never from a
  layer above or from a sibling layer of the same rank;
* the import graph of the package's modules has no cycle;
* an import inside a function (a local import) may only defer a heavy
  third-party dependency or, in the command line (whose parser must build without
  them, each command's ``run_<name>`` importing what it draws with), a module of the
  package that imports one when it loads; it says so in a comment on its line or
  the line above.

The checker runs on the real package and on copies with a planted violation of
each rule, to show that it can fail.
"""

from __future__ import annotations

import ast
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

import ddr_escape

PACKAGE = Path(ddr_escape.__file__).parent

LAYERS: dict[str, int] = {
    "_lazy": -1,
    "_version": 0,
    "model": 0,
    "solution": 1,
    "sim": 2,
    "analysis": 3,
    "viz": 4,
    "verify": 4,
    "envs": 5,
    "multi": 5,
    "_compat": 6,
    "game": 6,
    "__init__": 7,
    "web": 7,
    "cli": 8,
    "__main__": 9,
}
"""Rank of each layer (a subpackage or a top-level module); imports go to lower ranks."""

HEAVY = ("matplotlib", "scipy", "jax", "hj_reachability", "dask", "tqdm", "numba")
"""Third-party packages that a local import may defer."""

DEFERS_OWN_HEAVY = ("cli",)
"""Layers whose local imports may also defer a heavy module of the package (one that
imports a :data:`HEAVY` package when it loads)."""

MAX_LINES = 400


@dataclass(frozen=True)
class Import:
    source: str  # dotted module name of the importing module
    target: str  # dotted name imported (module, or module.attribute)
    line: int
    local: bool  # inside a function or method
    typing_only: bool = False  # under ``if TYPE_CHECKING:``


def module_name(root: Path, path: Path) -> str:
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def is_package(path: Path) -> bool:
    return path.name == "__init__.py"


def read_imports(root: Path) -> tuple[dict[str, Path], list[Import]]:
    """Every module under ``root`` and every import statement in it."""
    modules = {module_name(root, p): p for p in sorted(root.rglob("*.py"))}
    found: list[Import] = []
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        package = name if is_package(path) else name.rpartition(".")[0]
        local_nodes = {
            id(sub)
            for node in ast.walk(tree)
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
            for sub in ast.walk(node)
        }
        typing_nodes = {
            id(sub)
            for node in ast.walk(tree)
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
            for sub in ast.walk(node)
        }
        for node in ast.walk(tree):
            local, typing_only = id(node) in local_nodes, id(node) in typing_nodes
            if isinstance(node, ast.Import):
                found += [Import(name, a.name, node.lineno, local, typing_only)
                          for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - node.level + 1]
                    prefix = ".".join(base + ([node.module] if node.module else []))
                else:
                    prefix = node.module or ""
                for alias in node.names:
                    target = f"{prefix}.{alias.name}"
                    if f"{prefix}.{alias.name}" not in modules:
                        target = prefix  # an attribute of the module ``prefix``
                    found.append(Import(name, target, node.lineno, local, typing_only))
    return modules, found


def layer_of(top: str, name: str) -> str:
    parts = name.split(".")
    if parts == [top]:
        return "__init__"
    return parts[1]


def internal(modules: dict[str, Path], target: str) -> str | None:
    """The package module that ``target`` names (itself, or its module), if any."""
    while target:
        if target in modules:
            return target
        target = target.rpartition(".")[0]
    return None


def heavy_modules(modules: dict[str, Path], imports: list[Import]) -> set[str]:
    """The package's modules that import a :data:`HEAVY` package when they load, directly
    or through other modules of the package (local and ``TYPE_CHECKING`` imports aside)."""
    loads: dict[str, set[str]] = {m: set() for m in modules}
    heavy: set[str] = set()
    for imp in imports:
        if imp.local or imp.typing_only:
            continue
        target = internal(modules, imp.target)
        if target is None:
            if imp.target.startswith(HEAVY):
                heavy.add(imp.source)
        else:
            loads[imp.source].add(target)
            # importing a submodule loads its packages' __init__ first
            parent = target.rpartition(".")[0]
            while parent in modules:
                loads[imp.source].add(parent)
                parent = parent.rpartition(".")[0]
    changed = True
    while changed:
        grown = {m for m, targets in loads.items() if targets & heavy} - heavy
        heavy |= grown
        changed = bool(grown)
    return heavy


def violations(root: Path) -> list[str]:
    """Every broken rule in the package at ``root``, as readable lines."""
    top = root.name
    modules, imports = read_imports(root)
    heavy = heavy_modules(modules, imports)
    problems: list[str] = []
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for imp in imports:
        target = internal(modules, imp.target)
        where = f"{imp.source} line {imp.line}"
        if target is None:
            if imp.local:
                lines = modules[imp.source].read_text(encoding="utf-8").splitlines()
                context = " ".join(lines[max(0, imp.line - 2) : imp.line]).lower()
                if not imp.target.startswith(HEAVY):
                    problems.append(f"{where}: local import of {imp.target} (not a heavy extra)")
                elif "defer" not in context:
                    problems.append(f"{where}: local import of {imp.target} without a comment")
            continue
        if imp.local:
            lines = modules[imp.source].read_text(encoding="utf-8").splitlines()
            context = " ".join(lines[max(0, imp.line - 2) : imp.line]).lower()
            if layer_of(top, imp.source) not in DEFERS_OWN_HEAVY or target not in heavy:
                problems.append(f"{where}: local import of the package's own {target}")
            elif "defer" not in context:
                problems.append(f"{where}: local import of {target} without a comment")
        src_layer, dst_layer = layer_of(top, imp.source), layer_of(top, target)
        if src_layer not in LAYERS:
            problems.append(f"{where}: {src_layer} is in no layer")
            continue
        if dst_layer != src_layer:
            if LAYERS[dst_layer] >= LAYERS[src_layer]:
                problems.append(
                    f"{where}: imports {target} ({dst_layer}, rank {LAYERS[dst_layer]}) "
                    f"from {src_layer} (rank {LAYERS[src_layer]})"
                )
        if target != imp.source and not (is_package(modules[target]) and
                                         imp.source.startswith(target + ".")):
            graph[imp.source].add(target)
    problems += [f"import cycle: {' -> '.join(c)}" for c in cycles(graph)]
    return problems


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle through each strongly connected component with more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


# ---------------------------------------------------------------------- the real package
def test_imports_run_only_downward_without_cycles():
    assert violations(PACKAGE) == []


def test_every_module_is_in_a_layer():
    modules, _ = read_imports(PACKAGE)
    layers = {layer_of(PACKAGE.name, m) for m in modules}
    assert layers <= set(LAYERS), layers - set(LAYERS)
    assert {"model", "solution", "sim", "analysis", "viz", "verify", "game", "cli"} <= layers


def test_every_module_says_what_it_holds():
    for path in PACKAGE.rglob("*.py"):
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))
        assert doc and len(doc) > 20, path


def test_subpackages_say_which_layers_they_may_use():
    for path in PACKAGE.glob("*/__init__.py"):
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        assert "May use" in doc, path


def test_no_module_is_over_400_lines_unless_it_says_why():
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        if text.count("\n") > MAX_LINES:
            doc = ast.get_docstring(ast.parse(text)) or ""
            assert "400 lines" in doc, f"{path}: {text.count(chr(10))} lines"


# ---------------------------------------------------------------------- planted violations
@pytest.fixture()
def copy(tmp_path: Path) -> Path:
    dest = tmp_path / PACKAGE.name
    shutil.copytree(PACKAGE, dest, ignore=shutil.ignore_patterns("__pycache__"))
    return dest


def plant(path: Path, line: str, *, after: str = "from __future__ import annotations\n") -> None:
    text = path.read_text(encoding="utf-8")
    assert after in text
    path.write_text(text.replace(after, after + line + "\n", 1), encoding="utf-8")


def test_catches_an_upward_import(copy):
    plant(copy / "model" / "_frames.py", "from ..viz import _style as style")
    found = violations(copy)
    assert any("model._frames" in p and "viz._style" in p for p in found), found


def test_catches_an_upward_import_hidden_in_a_function(copy):
    plant(
        copy / "solution" / "_value.py",
        "def _sneaky():\n    from ..sim._simulator import simulate  # deferred\n",
    )
    found = violations(copy)
    assert any("solution._value" in p and "sim._simulator" in p for p in found), found


def test_catches_an_import_of_a_sibling_layer(copy):
    plant(copy / "verify" / "_hji.py", "from ..viz._style import COLORS")
    assert any("verify._hji" in p for p in violations(copy))


def test_catches_a_cycle_inside_a_layer(copy):
    # parameters uses validation
    plant(copy / "model" / "_validation.py", "from . import _parameters as parameters")
    found = violations(copy)
    assert found == ["import cycle: ddr_escape.model._parameters -> ddr_escape.model._validation"]


def test_catches_a_local_import_of_an_own_module_or_without_a_comment(copy):
    plant(copy / "solution" / "_feedback.py", "def _a():\n    from . import _scalar as scalar\n")
    plant(copy / "solution" / "_surfaces.py", "def _b():\n    import scipy.optimize\n")
    found = violations(copy)
    assert any("solution._feedback" in p and "local import" in p for p in found), found
    assert any("solution._surfaces" in p and "without a comment" in p for p in found), found


def test_the_heavy_modules_are_found():
    modules, imports = read_imports(PACKAGE)
    heavy = heavy_modules(modules, imports)
    assert {"ddr_escape.viz._figures", "ddr_escape.viz._animation", "ddr_escape.web"} <= heavy
    assert not {"ddr_escape.viz", "ddr_escape.solution._value", "ddr_escape.cli._parser"} & heavy


def test_the_cli_may_defer_only_a_heavy_module_of_the_package(copy):
    plant(copy / "cli" / "_kernel.py", "def _a():\n    from ._report import fmt  # deferred\n")
    plant(copy / "cli" / "_solve.py", "def _b():\n    from ..viz import _figures as figures\n")
    plant(copy / "web" / "_server.py",
          "def _c():\n    from ..viz import _figures as figures  # deferred\n")
    found = violations(copy)
    assert any("cli._kernel" in p and "own ddr_escape.cli._report" in p for p in found), found
    assert any("cli._solve" in p and "without a comment" in p for p in found), found
    assert any("web._server" in p and "own ddr_escape.viz._figures" in p for p in found), found
    assert len(found) == 3, found

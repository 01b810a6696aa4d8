"""The curated API (issue 21): internal modules are private, the old paths still work.

* Every module under ``ddr_escape`` but the public ones (the package, each subpackage,
  ``game``, ``__main__``) has a leading underscore on its name (docs/api/index.md says so).
* Every old path of ``_compat.RENAMED`` (``ddr_escape.sim._arcs``) imports with one
  ``DeprecationWarning`` that names the new home, and gives the private module itself; so does
  a pickle that names the old path.
* The public names of each subpackage (its ``__all__``) resolve, to objects of the package.
"""

from __future__ import annotations

import importlib
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import ddr_escape
from ddr_escape._compat import MOVED, RENAMED, private_path

PACKAGE = Path(ddr_escape.__file__).parent
SUBPACKAGES = sorted(p.parent.name for p in PACKAGE.glob("*/__init__.py"))
PUBLIC = {"ddr_escape", "ddr_escape.game"} | {f"ddr_escape.{s}" for s in SUBPACKAGES}
"""The public modules (docs/api/index.md) besides ``__main__`` (``python -m ddr_escape``): every
other one is private."""


def modules() -> list[str]:
    names = []
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        names.append(".".join(parts))
    return names


def test_every_module_but_the_public_ones_is_private():
    public = [m for m in modules() if not m.rpartition(".")[2].startswith("_")]
    assert sorted(public) == sorted(PUBLIC & set(modules())), sorted(set(public) - PUBLIC)
    assert {"ddr_escape.sim", "ddr_escape.game", "ddr_escape.cli"} <= set(public)


def test_the_rule_can_fail(tmp_path, monkeypatch):
    """A module without the underscore is caught (a copy of the check on a planted tree)."""
    (tmp_path / "ddr_escape" / "sim").mkdir(parents=True)
    (tmp_path / "ddr_escape" / "sim" / "__init__.py").write_text("")
    (tmp_path / "ddr_escape" / "sim" / "arcs.py").write_text("")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", tmp_path / "ddr_escape")
    with pytest.raises(AssertionError, match="ddr_escape.sim.arcs"):
        test_every_module_but_the_public_ones_is_private()


def test_the_renamed_table_names_private_modules_that_exist():
    assert RENAMED and len(set(RENAMED)) == len(RENAMED)
    for old in RENAMED:
        assert (PACKAGE / (private_path(old).replace(".", "/") + ".py")).is_file(), old
        assert not (PACKAGE / (old.replace(".", "/") + ".py")).exists(), old
    for target in MOVED.values():  # the 0.1 paths point at the new homes, not at old paths
        for t in (target,) if isinstance(target, str) else target:
            assert t not in RENAMED, t


@pytest.mark.parametrize("old", RENAMED)
def test_an_old_path_warns_once_and_gives_the_same_module(old):
    full, new = f"ddr_escape.{old}", f"ddr_escape.{private_path(old)}"
    module = importlib.import_module(new)
    sys.modules.pop(full, None)  # as in a fresh process
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        first = importlib.import_module(full)
        again = importlib.import_module(full)
    deprecations = [w for w in caught if issubclass(w.category, DeprecationWarning)]
    assert len(deprecations) == 1, [str(w.message) for w in deprecations]
    assert new in str(deprecations[0].message) and full in str(deprecations[0].message)
    assert first is module and again is module


def test_import_statements_of_old_paths_work_and_point_at_the_import():
    old = next(r for r in RENAMED if r.startswith("sim."))
    sys.modules.pop(f"ddr_escape.{old}", None)
    package, _, name = f"ddr_escape.{old}".rpartition(".")
    vars(importlib.import_module(package)).pop(name, None)  # bound by an earlier import
    with pytest.warns(DeprecationWarning, match=rf"ddr_escape\.{old} is private") as warned:
        exec(f"from {package} import {name} as by_from", (space := {}))
    assert space["by_from"] is importlib.import_module(f"ddr_escape.{private_path(old)}")
    assert all(w.filename == "<string>" for w in warned)  # the warning points at the import


def test_old_paths_are_not_loaded_ahead_and_cost_nothing_at_import():
    code = ("import sys, ddr_escape, ddr_escape.sim, ddr_escape.solution\n"
            "from ddr_escape._compat import RENAMED\n"
            "print(sum(f'ddr_escape.{r}' in sys.modules for r in RENAMED))")
    out = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "0"


def test_a_pickle_that_names_an_old_path_still_loads():
    from ddr_escape.model import GameParameters

    params = GameParameters(1.0, 0.6, 1.0, 2.0)
    new = pickle.dumps(params, protocol=0)
    home = type(params).__module__
    assert home.rpartition(".")[2].startswith("_") and home.encode() in new
    old = new.replace(home.encode(), home.replace("._", ".").encode())
    sys.modules.pop(home.replace("._", "."), None)
    with pytest.warns(DeprecationWarning, match="is private since 0.3"):
        assert pickle.loads(old) == params


@pytest.mark.parametrize("sub", SUBPACKAGES)
def test_the_public_names_of_each_subpackage_resolve(sub):
    package = importlib.import_module(f"ddr_escape.{sub}")
    assert package.__all__, sub
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)  # no public name is an old path
        for name in package.__all__:
            obj = getattr(package, name)
            home = getattr(obj, "__module__", None)
            if isinstance(home, str) and not isinstance(obj, str | int | float | tuple):
                assert home.split(".")[0] in ("ddr_escape", "builtins", "typing"), (name, home)


def test_the_public_names_of_the_package_resolve():
    for name in ddr_escape.__all__:
        assert getattr(ddr_escape, name) is not None, name


def test_the_ros2_package_imports_only_public_names():
    """The ROS 2 shell is a user of the library: it imports subpackages, never a private module."""
    import re

    root = Path(__file__).resolve().parents[1] / "ros2"
    sources = sorted(root.rglob("*.py"))
    assert sources, "the ROS 2 package's sources are missing"
    private = re.compile(r"^\s*(?:from|import)\s+ddr_escape(?:\.\w+)*\._\w+", re.MULTILINE)
    offenders = [str(p.relative_to(root)) for p in sources if private.search(p.read_text())]
    assert offenders == []

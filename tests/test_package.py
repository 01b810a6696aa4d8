"""The package as a whole: a light import, one version, typing marker, the public API and the
0.1 module paths that still work."""

from __future__ import annotations

import importlib
import importlib.metadata
import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import ddr_escape
from ddr_escape import Game
from ddr_escape._compat import MOVED

HEAVY = ("scipy", "matplotlib", "jax", "dask", "tqdm", "hj_reachability", "numba")


def loaded_after(code: str, **env: str) -> list[str]:
    """Top-level packages in ``sys.modules`` after running ``code`` in a fresh interpreter."""
    listing = "sorted({m.split('.')[0] for m in sys.modules})"
    probe = f"{code}\nimport sys, json; print(json.dumps({listing}))"
    proc = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120, check=True,
        env={**os.environ, **env},
    )
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_import_is_light():
    loaded = loaded_after("import ddr_escape")
    assert "numpy" in loaded
    assert [m for m in HEAVY if m in loaded] == []


def test_building_the_parser_is_light():
    """Every command module is imported to build the parser; none loads what it draws with."""
    code = ("from ddr_escape.cli import build_parser\nbuild_parser()\n"
            "import sys, json; print(json.dumps(sorted(sys.modules)))")
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    loaded = json.loads(proc.stdout.strip().splitlines()[-1])
    assert {f"ddr_escape.cli._{m}" for m in ("demo", "play", "draw", "study", "explore")} <= set(
        loaded)
    assert [m for m in HEAVY if m in {name.split(".")[0] for name in loaded}] == []
    assert [m for m in loaded if m.startswith(("ddr_escape.viz.", "ddr_escape.web", "http.server"))
            ] == []


def test_the_value_command_is_light():
    """Nothing heavy; numba only as auto's choice (numba's cache holds the kernel, issue 25)."""
    code = "from ddr_escape.cli import main\nassert main(['value', '1.7', '0.3', '--json']) == 0"
    loaded = loaded_after(code, DDR_ESCAPE_KERNEL="numpy")
    assert [m for m in HEAVY if m in loaded] == []
    loaded = loaded_after(code, DDR_ESCAPE_KERNEL="auto")
    allowed = ("numba", "scipy") if "numba" in loaded else ()  # numba imports scipy itself
    assert [m for m in HEAVY if m in loaded and m not in allowed] == []


def test_one_version():
    assert importlib.metadata.version("ddr-escape") == ddr_escape.__version__


def test_typed():
    assert (Path(ddr_escape.__file__).parent / "py.typed").is_file()


def test_public_api():
    for name in ddr_escape.__all__:
        assert hasattr(ddr_escape, name), name
    params = list(inspect.signature(Game).parameters)
    assert params == ["evader_speed", "pursuer_speed", "half_axle", "detection_radius"]
    for method in ("value", "solve", "region", "value_and_gradient", "usable_part",
                   "retro_state", "switch_time", "end_of_validity", "region_fractions",
                   "evader_control", "pursuer_control", "from_ratios", "paper"):
        assert callable(getattr(Game, method)), method


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_module_paths_still_work(old):
    sys.modules.pop(f"ddr_escape.{old}", None)  # as in a fresh process
    with pytest.warns(DeprecationWarning, match=rf"ddr_escape\.{old} is the 0\.1 path"):
        module = importlib.import_module(f"ddr_escape.{old}")
    moved = MOVED[old]
    if isinstance(moved, str):
        assert module is importlib.import_module(f"ddr_escape.{moved}")
    else:
        for part in moved:
            new = importlib.import_module(f"ddr_escape.{part}")
            for name in new.__all__:
                assert getattr(module, name) is getattr(new, name), (old, name)


def test_old_paths_the_readme_and_benchmarks_used():
    for old in ("feedback", "section7", "simulation", "value"):
        sys.modules.pop(f"ddr_escape.{old}", None)
    with pytest.warns(DeprecationWarning) as warned:
        from ddr_escape.feedback import feedback, realistic_feedback
        from ddr_escape.section7 import paper_initial_state, paper_play
        from ddr_escape.simulation import SimulationResult, propagate, simulate
        from ddr_escape.value import rotation_range, solve
    assert len(warned) == 4
    assert all(w.filename == __file__ for w in warned)  # the warning points at the import

    assert feedback is ddr_escape.feedback and realistic_feedback is ddr_escape.realistic_feedback
    assert callable(ddr_escape.feedback)  # the function, as in 0.1, not the module
    assert simulate is ddr_escape.simulate and SimulationResult is ddr_escape.SimulationResult
    assert solve is ddr_escape.solve and rotation_range is ddr_escape.rotation_range
    assert callable(propagate) and callable(paper_play) and len(paper_initial_state()) == 5


def test_an_unknown_old_path_is_still_an_error():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("ddr_escape.no_such_module")


SUBPACKAGES = ("model", "solution", "sim", "analysis", "viz", "verify", "envs", "multi")


@pytest.mark.parametrize("sub", SUBPACKAGES)
def test_each_subpackage_lists_its_public_names(sub):
    package = importlib.import_module(f"ddr_escape.{sub}")
    assert package.__all__ and len(set(package.__all__)) == len(package.__all__)
    for name in package.__all__:
        obj = getattr(package, name)
        if callable(obj) or isinstance(obj, type):
            assert obj.__doc__, f"ddr_escape.{sub}.{name} has no docstring"
        assert name in dir(package)
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        package.no_such_name  # noqa: B018


def test_the_public_lists_load_nothing_heavy():
    code = ("import sys, ddr_escape, ddr_escape.viz, ddr_escape.verify, ddr_escape.analysis;"
            "from ddr_escape.solution import solve;"
            "print(sorted(m for m in ('matplotlib', 'jax', 'scipy.integrate')"
            " if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"

"""The documentation: the tutorials run (nbmake), the API pages cover every public name.

`make docs` builds the whole site strictly (warnings are errors); these tests are the parts of
it that `make test` checks: each notebook in docs/tutorials executes without error (a notebook
that raises fails), the generated API pages name every entry of every public ``__all__``, and
a real Sphinx build of the page of :mod:`ddr_escape.game` lists ``Game.value``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TUTORIALS = sorted((DOCS / "tutorials").glob("*.ipynb"))
sys.path.insert(0, str(DOCS / "_ext"))

import ddr_docs  # noqa: E402  (docs/_ext, the site's own Sphinx extension)


def _nbmake(*paths: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ,
               PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT / "src"),
                                                        os.environ.get("PYTHONPATH")])))
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--nbmake",
         "--nbmake-timeout=300", *map(str, paths)],
        cwd=ROOT, env={k: v for k, v in env.items() if k != "MPLBACKEND"},
        capture_output=True, text=True, timeout=900,
    )


def test_there_are_the_four_tutorials():
    names = {p.stem for p in TUTORIALS}
    assert {"value-and-partition", "control-loop", "heuristic-regret", "hji-cross-check"} <= names


@pytest.mark.slow
def test_the_tutorials_run():
    done = _nbmake(*TUTORIALS)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert f"{len(TUTORIALS)} passed" in done.stdout


def test_a_notebook_that_raises_fails(tmp_path):
    book = nbformat.v4.new_notebook()
    code = "import ddr_escape\nddr_escape.Game(1.0, 2.0, 1.0, 2.0)  # V_d > V_r: ValueError"
    book.cells = [nbformat.v4.new_code_cell(code)]
    path = tmp_path / "broken.ipynb"
    nbformat.write(book, path)
    done = _nbmake(path)
    assert done.returncode != 0
    assert "1 failed" in done.stdout


def test_the_notebooks_carry_no_outputs():
    for path in TUTORIALS:
        book = nbformat.read(path, as_version=4)
        for cell in book.cells:
            if cell.cell_type == "code":
                assert not cell.outputs and cell.execution_count is None, path.name


def test_every_public_name_has_an_api_entry():
    modules = ddr_docs.public_modules()
    for sub in ("model", "solution", "sim", "analysis", "viz", "verify", "envs", "multi", "web",
                "cli"):
        assert f"ddr_escape.{sub}" in modules
    for modname in modules:
        page = ddr_docs.module_page(modname)
        assert f".. automodule:: {modname}" in page
        for name in getattr(sys.modules[modname], "__all__", []):
            assert f"{modname}.{name}" in page, (modname, name)


def test_a_reexport_points_at_its_home():
    assert ddr_docs.home_of("ddr_escape", "Game") == "ddr_escape.game.Game"
    assert ddr_docs.home_of("ddr_escape", "solve") == "ddr_escape.solution.solve"
    assert ddr_docs.canonical("ddr_escape.Game.value") == "ddr_escape.game.Game.value"
    assert ddr_docs.canonical("ddr_escape.no_such_name") is None


def test_the_api_page_lists_game_value(tmp_path):
    src, out = tmp_path / "src", tmp_path / "html"
    src.mkdir()
    (src / "conf.py").write_text(
        "extensions = ['sphinx.ext.autodoc', 'numpydoc']\n"
        "numpydoc_show_class_members = False\nautodoc_typehints = 'none'\n", encoding="utf-8")
    (src / "index.rst").write_text(ddr_docs.module_page("ddr_escape.game"), encoding="utf-8")
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", str(src), str(out)],
                          env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    html = (out / "index.html").read_text(encoding="utf-8")
    assert 'id="ddr_escape.game.Game.value"' in html
    assert 'id="ddr_escape.game.Game.solve"' in html


def test_the_site_links_each_tutorial():
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    for path in TUTORIALS:
        assert f"tutorials/{path.stem}" in index, path.name
        assert f"docs/tutorials/{path.name}" in readme, path.name

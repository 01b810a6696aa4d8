"""The package as users get it: build a wheel and an sdist, install the wheel, run the demo.

And the metadata a user and an index read: the project's links, its classifiers, no
empty extra, and a CITATION.cff whose version and links match the package's.

An editable install hides missing modules and data files; this test installs the
built wheel (not editable, no dependencies fetched) into a fresh virtual
environment and runs ``ddr-escape demo --no-animation`` from there, outside the
source tree. The new environment borrows numpy, scipy and matplotlib from the
running one through a ``.pth`` file of plain paths (which does not activate the
running environment's editable install of ddr-escape).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import site
import subprocess
import sys
import tarfile
import tomllib
import zipfile
from pathlib import Path

import pytest
import yaml

import ddr_escape

ROOT = Path(__file__).resolve().parents[1]
IGNORE = shutil.ignore_patterns(".git", ".venv", "__pycache__", ".hypothesis", ".pytest_cache",
                                ".ruff_cache", "build", "dist", "*.egg-info",
                                "ddr-escape-output", "ddr-escape-sweep")


def _run(cmd: list[str], **kwargs) -> subprocess.CompletedProcess:
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, timeout=900,
                          **kwargs)
    assert done.returncode == 0, f"{cmd}\n{done.stdout}\n{done.stderr}"
    return done


@pytest.mark.slow
def test_wheel_and_sdist_install_and_run_the_demo(tmp_path):
    pytest.importorskip("build")  # the test extra
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=IGNORE)  # build a clean copy, not the worktree
    dist = tmp_path / "dist"
    _run([sys.executable, "-m", "build", "--outdir", str(dist), str(src)])
    wheel = next(dist.glob("ddr_escape-*.whl"))
    sdist = next(dist.glob("ddr_escape-*.tar.gz"))

    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        meta = zf.read(next(n for n in names if n.endswith("dist-info/METADATA"))).decode()
    assert "ddr_escape/py.typed" in names
    assert any(n.endswith("licenses/LICENSE") for n in names)
    assert "License-Expression: MIT" in meta and "Author: ddr-escape developers" in meta
    assert "Project-URL: Paper, https://arxiv.org/abs/2501.18899" in meta
    for label, url in PROJECT["urls"].items():
        assert f"Project-URL: {label}, {url}" in meta
    assert "Programming Language :: Python :: 3.11" in meta
    assert "Provides-Extra: web" not in meta  # no empty extra
    package = {p.relative_to(ROOT / "src").as_posix() for p in (ROOT / "src").rglob("*.py")}
    assert package <= set(names)  # every module of the source tree is in the wheel
    with tarfile.open(sdist) as tf:
        members = {m.split("/", 1)[-1] for m in tf.getnames()}
    assert {"LICENSE", "README.md", "pyproject.toml"} <= members

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)])
    py = venv / "bin" / "python"
    target = _run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"])
    borrowed = [p for p in site.getsitepackages() if Path(p).is_dir()]
    (Path(target.stdout.strip()) / "_borrowed_deps.pth").write_text("\n".join(borrowed) + "\n")
    _run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "--force-reinstall",
          "--quiet", str(wheel)])

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "DDR_ESCAPE_DEBUG")}
    env["MPLBACKEND"] = "Agg"
    where = _run([str(py), "-c", "import ddr_escape, json; "
                  "print(json.dumps([ddr_escape.__file__, ddr_escape.__version__]))"],
                 cwd=tmp_path, env=env)
    location, version = json.loads(where.stdout)
    assert Path(location).is_relative_to(venv)  # the installed wheel, not a source tree
    assert wheel.name.startswith(f"ddr_escape-{version}-")
    value = _run([str(venv / "bin" / "ddr-escape"), "value", "0", "0"], cwd=tmp_path, env=env)
    assert re.search(r"value \(time to escape\)\s+5 s", value.stdout), value.stdout
    out = tmp_path / "demo"
    done = _run([str(venv / "bin" / "ddr-escape"), "demo", "--no-animation", "--quiet",
                 "--out", str(out)], cwd=tmp_path, env=env)
    assert "escape time of the simulated play" in done.stdout
    assert sorted(p.name for p in out.iterdir()) == [
        *(f"fig{k}.png" for k in range(1, 7)), "section7_play.csv"]


PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
CITATION = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))


def test_metadata_has_the_links_and_no_empty_extra():
    urls = PROJECT["urls"]
    assert {"Homepage", "Documentation", "Source", "Issues", "Paper"} <= set(urls)
    assert all(u.startswith("https://") for u in urls.values())
    assert urls["Issues"] == urls["Source"] + "/issues"
    extras = PROJECT["optional-dependencies"]
    assert all(extras.values()), [k for k, v in extras.items() if not v]
    versions = [c.rsplit(" ", 1)[-1] for c in PROJECT["classifiers"]
                if re.fullmatch(r"Programming Language :: Python :: 3\.\d+", c)]
    assert versions and versions[0] == PROJECT["requires-python"].removeprefix(">=")
    # the running interpreter is one the tests pass on: it must be listed
    assert f"{sys.version_info.major}.{sys.version_info.minor}" in versions


def test_citation_matches_the_package():
    assert CITATION["version"] == ddr_escape.__version__
    assert CITATION["repository-code"] == PROJECT["urls"]["Source"]
    assert CITATION["url"] == PROJECT["urls"]["Documentation"]
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", str(CITATION["date-released"]))
    paper = CITATION["preferred-citation"]
    assert paper["type"] == "article" and paper["authors"][0]["family-names"] == "Ruiz"
    assert "2501.18899" in paper["url"]
    cite = (ROOT / "docs" / "cite.md").read_text(encoding="utf-8")
    assert f"version = {{{ddr_escape.__version__}}}" in cite

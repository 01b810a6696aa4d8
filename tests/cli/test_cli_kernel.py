"""``ddr-escape kernel``: the kernel status, and building the compiled kernel."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from in_process import run


def test_kernel_says_which_kernel_runs(capsys):
    code, out, err = run(capsys, "kernel")
    assert code == 0 and err == ""
    lines = dict(line.split(": ", 1) for line in out.splitlines())
    assert lines["kernel asked for (DDR_ESCAPE_KERNEL)"] in ("auto", "numpy", "compiled")
    assert lines["kernel running now"] in ("numpy", "compiled")
    assert lines["numba installed (extra fast)"] in ("yes", "no")


def test_kernel_build_makes_the_compiled_kernel_run(tmp_path):
    """In a fresh process (auto chooses once per process: this one may have chosen already),
    with a cache of its own: the value's, the environments' and the several-regions bounds'
    loops all land in it."""
    pytest.importorskip("numba")  # the fast extra; make test installs it
    # (the build is 2-3 CPU-minutes; the timeout only guards against a hang, at a size that
    # a machine loaded by other work still meets: 600 s was missed at load 6 on 2 cores)
    proc = subprocess.run([sys.executable, "-m", "ddr_escape", "kernel", "--build"],
                          capture_output=True, text=True, timeout=3600,
                          env={**os.environ, "DDR_ESCAPE_KERNEL": "auto",
                               "NUMBA_CACHE_DIR": str(tmp_path)})
    assert proc.returncode == 0, proc.stderr
    assert "kernel running now: compiled" in proc.stdout
    assert "compiled kernel built or loaded from numba's cache in" in proc.stdout
    cached = {p.name.split(".")[0] for p in tmp_path.rglob("*.nbc")}
    assert {"_kernel", "_kernels"} <= cached, cached  # solution._kernel and multi._kernels


def test_kernel_build_without_numba_is_one_line_and_exit_2():
    hide = ("import importlib.abc, sys\n"
            "class H(importlib.abc.MetaPathFinder):\n"
            "    def find_spec(self, name, path=None, target=None):\n"
            "        if name.split('.')[0] == 'numba':\n"
            "            raise ModuleNotFoundError(name)\n"
            "sys.meta_path.insert(0, H())\n"
            "from ddr_escape.cli import main\n"
            "raise SystemExit(main(['kernel', '--build']))\n")
    proc = subprocess.run([sys.executable, "-c", hide], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "numba is not installed" in proc.stderr
    assert "Traceback" not in proc.stderr

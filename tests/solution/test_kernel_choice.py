"""``auto`` chooses the kernel once per process, before its first result (issue 23, item 2;
issue 25).

The two kernels agree to about 1e-15 s times the game's scale, not bit for bit. Until 0.3
``auto`` switched from numpy to the compiled kernel part-way through a process (after 2^23
states of numpy work, or on ``warm()``), so the same call returned other bits later. Now the
first call decides: compiled if numba's cache holds the kernel, numpy otherwise, for good.
Each case runs in a fresh interpreter, the only way to see a process's first call.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.solution import _compiled as compiled

_STATES = """
import numpy as np
from ddr_escape import Game
from ddr_escape.solution import _compiled as compiled
g = Game(1.0, 0.6, 1.0, 2.0)
rng = np.random.default_rng(7)
x, y = rng.uniform(-2, 2, 200_000), rng.uniform(-2, 2, 200_000)
"""


def _run(code: str, **env: str) -> list[str]:
    full_env = {**os.environ, "DDR_ESCAPE_KERNEL": "auto", **env}
    proc = subprocess.run([sys.executable, "-c", _STATES + textwrap.dedent(code)],
                          capture_output=True, text=True, env=full_env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.split()


@pytest.fixture(scope="module")
def cached_kernel():
    """The compiled kernel in numba's cache (as ``make install`` leaves it)."""
    pytest.importorskip("numba")  # the fast extra; make test installs it
    compiled.build()
    return True


def test_the_kernels_agree_to_rounding_on_these_states(cached_kernel):
    """The two kernels agree to rounding on the states of the tests below.

    Whether they also differ in the last bits depends on the libm and the numpy build (with
    numpy 2.4.6 they agree bit for bit on these states; the builds before did not), so
    the tests below name the kernel a process runs (``compiled.status()["active"]``) as well
    as comparing bits: a switch of kernel shows in the name whatever the bits.
    """
    g = Game(1.0, 0.6, 1.0, 2.0)
    rng = np.random.default_rng(7)
    x, y = rng.uniform(-2, 2, 200_000), rng.uniform(-2, 2, 200_000)
    with compiled.use("numpy"):
        a = g.value(x, y)
        assert compiled.status()["active"] == "numpy"
    with compiled.use("compiled"):
        b = g.value(x, y)
        assert compiled.status()["active"] == "compiled"
    assert np.max(np.abs(a - b)) < 1e-13


def test_the_same_call_gives_the_same_bits_after_heavy_use(cached_kernel):
    out = _run("""
        first = g.value(x, y)
        big = rng.uniform(-2, 2, 1 << 17)
        for _ in range(66):  # 8.65 million states: past 0.2's switch to the compiled kernel
            g.value(big, big[::-1])
        if compiled._thread is not None:
            compiled._thread.join(300)
        print(np.array_equal(first, g.value(x, y)), compiled.status()["active"])
    """)
    assert out == ["True", "compiled"]  # the cache holds it: compiled from the first call


def test_warm_after_the_first_result_does_not_switch(tmp_path, cached_kernel):
    """With an empty cache the process stays on numpy, whatever it calls later."""
    out = _run("""
        first = g.value(x, y)
        ready = compiled.warm()
        if compiled._thread is not None:
            compiled._thread.join(300)
        print(ready, np.array_equal(first, g.value(x, y)), compiled.status()["active"])
    """, NUMBA_CACHE_DIR=str(tmp_path))
    assert out == ["False", "True", "numpy"]
    # nothing compiled in the background either (the lookup may make numba's directory)
    assert not [p for p in tmp_path.rglob("*") if p.is_file()]


def test_a_one_state_call_runs_the_cached_compiled_kernel_from_the_first_call(cached_kernel):
    """Issue 25: controllers, feedback and environments get the compiled kernel at once."""
    out = _run("""
        from ddr_escape.solution._feedback import feedback
        assert compiled.status()["active"] == "undecided"
        u = feedback(g, 1.7, 0.3)
        v = g.value(1.7, 0.3)
        print(compiled.status()["active"], repr(float(v)))
    """)
    assert out[0] == "compiled"
    with compiled.use("compiled"):
        assert out[1] == repr(float(Game(1.0, 0.6, 1.0, 2.0).value(1.7, 0.3)))


def test_the_kernel_command_reports_auto_s_choice(cached_kernel, tmp_path):
    def active(**env: str) -> str:
        proc = subprocess.run([sys.executable, "-m", "ddr_escape", "kernel"],
                              capture_output=True, text=True, timeout=300,
                              env={**os.environ, "DDR_ESCAPE_KERNEL": "auto", **env})
        assert proc.returncode == 0, proc.stderr
        return next(line for line in proc.stdout.splitlines()
                    if line.startswith("kernel running now")).split(": ")[1]

    assert active() == "compiled"
    assert active(NUMBA_CACHE_DIR=str(tmp_path)) == "numpy"

"""``ddr-escape explore``: it serves the page, prints its URL, stops on Ctrl-C with status 0, and
refuses a port in use or a bad host in one line with status 2."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

from ddr_escape import Game
from ddr_escape.cli import main
from ddr_escape.model._policy import EPS

SRC = Path(__file__).resolve().parents[2] / "src"


def start(*argv: str) -> tuple[subprocess.Popen, str]:
    """``python -m ddr_escape explore --no-browser ARGV`` and the URL it prints."""
    env = dict(os.environ, PYTHONPATH=str(SRC))
    proc = subprocess.Popen(
        [sys.executable, "-m", "ddr_escape", "explore", "--no-browser", *argv],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        # as in a terminal: a shell's background job (CI's, say) starts with SIGINT ignored,
        # and Python then installs no KeyboardInterrupt handler, so Ctrl-C would be lost
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    line = proc.stdout.readline()
    assert line.startswith("ddr-escape explorer at http://127.0.0.1:"), line
    return proc, line.split()[3]


def test_explore_serves_prints_the_url_and_stops_on_sigint():
    proc, url = start("--port", "0")
    try:
        with urllib.request.urlopen(url, timeout=30) as resp:
            assert resp.status == 200 and b'id="value"' in resp.read()
        with urllib.request.urlopen(url + "api/solve?x=1.7&y=0.3", timeout=30) as resp:
            # the server is its own process: its kernel (compiled, if numba is installed) may
            # not be this one's (the suite's run without numba), and the two agree to ulps
            served = json.loads(resp.read())["value"]
            assert math.isclose(served, float(Game.paper().value(1.7, 0.3)), rel_tol=8 * EPS)
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert out == ""
    assert err.strip().splitlines() == ["stopped"]  # one line, no traceback


def test_a_port_in_use_is_one_line_and_status_2():
    proc, url = start("--port", "0")
    try:
        port = url.rstrip("/").rsplit(":", 1)[1]
        env = dict(os.environ, PYTHONPATH=str(SRC))
        again = subprocess.run(
            [sys.executable, "-m", "ddr_escape", "explore", "--no-browser", "--port", port],
            capture_output=True, text=True, env=env, timeout=60,
        )
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=30)
    assert again.returncode == 2
    lines = again.stderr.strip().splitlines()
    assert len(lines) == 1 and f"port {port}" in lines[0] and "in use" in lines[0], lines


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--host", "no-such-host.invalid"], "cannot serve on no-such-host.invalid"),
        (["--port", "70000"], "--port"),
        (["--port", "http"], "--port"),
    ],
)
def test_bad_addresses_are_one_line_and_status_2(capsys, argv, words):
    code = main(["explore", "--no-browser", *argv])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ddr-escape: error: ") and words in lines[0]


def test_the_help_names_the_flags(capsys):
    assert main(["explore", "--help"]) == 0
    out = capsys.readouterr().out
    for flag in ("--host", "--port", "--no-browser", "127.0.0.1", "8050"):
        assert flag in out

"""Interrupted ``figures`` and ``demo`` leave the output directory as it was (issue 23, item 6).

A real ``ddr-escape`` process is sent SIGINT or SIGTERM once it has written its first file:
it must exit 130 or 143 with one line on stderr, remove the directory it created, and leave a
directory that existed with exactly its old files and their old contents.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

DEADLINE = 120.0  # s: far more than the first figure takes
_FINISHED = re.compile(r"fig\d\.png|section7_play\.csv")  # a file written (not a probe)


def _snapshot(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def _names(root: Path) -> set[str]:
    """The files under ``root`` now, by name only: while the command runs, its staging files
    come and go between the listing and a read (reading them would race it)."""
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _interrupt(argv: list[str], watch: Path, before: dict[str, bytes], sig: int
               ) -> subprocess.CompletedProcess:
    """Run ``ddr-escape argv``; send ``sig`` once a finished file appears under ``watch``."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "ddr_escape", *argv], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # as in a terminal
    end = time.monotonic() + DEADLINE
    try:
        while time.monotonic() < end and proc.poll() is None:
            try:
                new = _names(watch) - set(before) if watch.exists() else set()
            except FileNotFoundError:  # a staging directory removed during the listing
                new = set()
            if any(_FINISHED.fullmatch(Path(name).name) for name in new):
                break
            time.sleep(0.01)
        assert proc.poll() is None, "the command ended before it could be interrupted"
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=DEADLINE)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_figures_into_a_new_directory_leave_nothing(tmp_path, sig, status):
    out = tmp_path / "new" / "figs"
    done = _interrupt(["figures", "--out", str(out), "--quiet"], tmp_path, {}, sig)
    assert done.returncode == status, done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("command", ["figures", "demo"])
def test_an_interrupted_run_leaves_an_existing_directory_as_it_was(tmp_path, command):
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig1.png").write_bytes(b"an older figure")
    (out / "notes.txt").write_text("the user's own file")
    before = _snapshot(out)
    argv = [command, "--out", str(out), "--quiet"]
    if command == "demo":
        argv.append("--no-animation")
    done = _interrupt(argv, out, before, signal.SIGTERM)
    assert done.returncode == 143, done.stderr
    assert _snapshot(out) == before
    assert sorted(p.name for p in out.iterdir()) == ["fig1.png", "notes.txt"]


def test_a_sigterm_that_surfaces_as_an_import_error_still_exits_143(monkeypatch, capsys):
    """CPython replaces an exception raised while a C extension module initialises by
    ``ImportError: initialization failed``: a SIGTERM that lands there (seen in a clean-clone
    CI, in ``demo`` between two figures) is still reported as one, with its status."""
    from ddr_escape.cli import _app as app

    def run(args):
        try:
            app._on_sigterm(signal.SIGTERM, None)
        except app.Terminated:
            raise ImportError("initialization failed") from None

    monkeypatch.setattr(app, "_run", run)
    assert app.main(["figures", "--out", "unused"]) == 143
    assert "terminated (SIGTERM)" in capsys.readouterr().err
    monkeypatch.setattr(app, "_run", lambda args: (_ for _ in ()).throw(ImportError("other")))
    assert app.main(["figures", "--out", "unused"]) == 1  # a real import error stays one

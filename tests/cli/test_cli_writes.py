"""Failed writes: checked before computing, exit 2 with one line, nothing left behind.

A real full file system (a 64 KiB tmpfs, mounted since tests run as root), a real
read-only one, a real permission error (the CLI run as user nobody), /dev/full,
/proc and a 300-character name; and a simulated ENOSPC that always runs.
"""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ddr_escape.cli import _play as cli_play
from ddr_escape.viz import _animation as animation

from in_process import run

SRC = Path(__file__).resolve().parents[2] / "src"




def one_line_error(code: int, err: str, *words: str) -> None:
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ddr-escape: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], err


def listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))




def _mount(target: Path, options: str) -> None:
    target.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(target)],
                          capture_output=True, check=False)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")


@pytest.fixture
def full_fs(tmp_path):
    """A 64 KiB tmpfs: a real disk that fills up (skipped only if mounting is refused)."""
    target = tmp_path / "small"
    _mount(target, "size=64k")
    yield target
    subprocess.run(["umount", "-l", str(target)], check=False)


@pytest.fixture
def read_only_fs(tmp_path):
    target = tmp_path / "ro"
    _mount(target, "size=64k,ro")
    yield target
    subprocess.run(["umount", "-l", str(target)], check=False)


# ---------------------------------------------------------------- a real full disk
def test_full_disk_leaves_no_partial_csv(capsys, full_fs):
    code, _, err = run(capsys, "simulate", "--reduced", "1.5", "0.2",
                       "--output", str(full_fs / "play" / "trajectory.csv"))
    # 400 rows of 14 columns is about 100 KiB: more than the disk holds
    one_line_error(code, err, "--output", "No space left on device")
    assert listing(full_fs) == []  # no file, no temporary file, no created directory


@pytest.mark.parametrize("name", ["play.json", "play.npz", "play.png", "play.gif"])
def test_full_disk_json_npz_figure_gif(capsys, full_fs, name):
    flag = {"png": "--figure", "gif": "--gif"}.get(name.split(".")[1], "--output")
    filler = full_fs / "filler"
    filler.write_bytes(b"\0" * (60 * 1024))  # leave 4 KiB
    code, _, err = run(capsys, "simulate", "--reduced", "1.5", "0.2", flag,
                       str(full_fs / name))
    one_line_error(code, err, flag, "No space left on device")
    assert listing(full_fs) == ["filler"]


def test_full_disk_demo_removes_what_it_wrote(capsys, full_fs):
    out = full_fs / "demo"
    code, _, err = run(capsys, "demo", "--out", str(out), "--no-animation", "--quiet")
    one_line_error(code, err, "--out", "No space left on device")
    assert listing(full_fs) == []  # the CSV written before the figures is gone too


def test_read_only_file_system_is_found_before_the_work(capsys, read_only_fs, monkeypatch):
    monkeypatch.setattr(cli_play, "simulate", lambda *a, **k: pytest.fail("computed first"))
    code, _, err = run(capsys, "simulate", "--output", str(read_only_fs / "a.csv"))
    one_line_error(code, err, "--output", "Read-only file system")


# ---------------------------------------------------------------- always runs
def test_simulated_enospc_on_every_writer(capsys, tmp_path, monkeypatch):
    real_replace = os.replace

    def no_space(src, dst, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(dst))

    monkeypatch.setattr(os, "replace", no_space)
    for flag, name in (("--output", "out/a.csv"), ("--output", "out/a.json"),
                       ("--output", "out/a.npz"), ("--figure", "out/a.png"),
                       ("--gif", "out/a.gif")):
        code, _, err = run(capsys, "simulate", "--reduced", "1.5", "0.2", "--max-time", "1",
                           flag, name)
        one_line_error(code, err, flag, "No space left on device")
        assert listing(tmp_path) == [], flag  # the directory "out" it created is gone
    for argv in (["value", "--input", "in.csv", "--output", "v/values.csv"],
                 ["partition", "--out", "p/part.png"],
                 ["sweep", "--rho-v", "0.5", "--rho-l", "2", "--n-states", "50", "-q",
                  "--out", "sw"]):
        monkeypatch.setattr(os, "replace", real_replace)
        (tmp_path / "in.csv").write_text("x,y\n1,0.5\n")
        monkeypatch.setattr(os, "replace", no_space)
        code, _, err = run(capsys, *argv)
        one_line_error(code, err, "No space left on device")
        assert listing(tmp_path) == ["in.csv"], argv


# ---------------------------------------------------------------- unwritable places
@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["simulate", "--output", "/proc/x.csv"], ["--output", "/proc/x.csv"]),
        (["simulate", "--figure", "/proc/x.png"], ["--figure"]),
        (["simulate", "--gif", "/proc/x.gif"], ["--gif"]),
        (["partition", "--out", "/proc/x.png"], ["--out"]),
        (["figures", "--out", "/proc/figs"], ["--out"]),
        (["simulate", "--output", "/dev/full"], ["--output"]),
        (["value", "--input", "in.csv", "--output", "devfull.csv"], ["--output", "regular file"]),
        (["simulate", "--figure", "devfull.png"], ["--figure", "regular file"]),
        (["simulate", "--output", "a" * 296 + ".csv"], ["--output", "too long"]),
        (["simulate", "--figure", "b" * 296 + ".png"], ["--figure", "too long"]),
    ],
)
def test_unwritable_outputs_fail_before_the_work(capsys, tmp_path, monkeypatch, argv, words):
    (tmp_path / "in.csv").write_text("1,0.5\n")
    for name in ("devfull.csv", "devfull.png"):
        (tmp_path / name).symlink_to("/dev/full")  # a device under an output's name
    monkeypatch.setattr(cli_play, "simulate", lambda *a, **k: pytest.fail("computed first"))
    code, _, err = run(capsys, *argv)
    one_line_error(code, err, *words)
    assert listing(tmp_path) == ["devfull.csv", "devfull.png", "in.csv"]
    assert Path("/dev/full").is_char_device()


def test_dev_full_is_never_replaced(capsys):
    code, _, err = run(capsys, "value", "--input", "/dev/null", "--output", "/dev/full")
    assert code == 2
    assert Path("/dev/full").is_char_device()


def test_created_directories_are_removed_when_a_later_check_fails(capsys, tmp_path):
    code, _, err = run(capsys, "simulate", "--output", "new/deep/a.csv", "--figure", "f.txt")
    one_line_error(code, err, "--figure")
    assert listing(tmp_path) == []
    code, _, err = run(capsys, "simulate", "--output", "new/a.csv", "--gif", "g/x.mp4")
    if code == 2:  # no ffmpeg (or none on PATH): refused, and "new", "g" are gone
        assert listing(tmp_path) == []


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("setpriv") is None,
                    reason="needs root and setpriv to drop the override of file permissions")
def test_permission_denied_without_root_powers(tmp_path):
    """The CLI as root without CAP_DAC_OVERRIDE, into a directory it does not own."""
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o755)
    os.chown(locked, 65534, 65534)  # nobody's: others may not write here
    env = {**os.environ, "PYTHONPATH": str(SRC), "MPLBACKEND": "Agg"}
    env.pop("DDR_ESCAPE_DEBUG", None)
    done = subprocess.run(
        ["setpriv", "--inh-caps=-all", "--ambient-caps=-all", "--bounding-set=-all", "--",
         sys.executable, "-m", "ddr_escape", "simulate", "--output", str(locked / "a.csv")],
        capture_output=True, text=True, env=env, check=False, timeout=120,
    )
    one_line_error(done.returncode, done.stderr, "--output", "Permission denied")
    assert listing(locked) == []


def test_mp4_without_ffmpeg_is_refused_before_the_work(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(animation, "_ffmpeg", lambda: None)
    monkeypatch.setattr(cli_play, "simulate", lambda *a, **k: pytest.fail("computed first"))
    code, _, err = run(capsys, "simulate", "--output", "out/a.csv", "--gif", "movies/x.mp4")
    one_line_error(code, err, "--gif", "ffmpeg")
    assert listing(tmp_path) == []  # "out" and "movies", created by the checks, are gone

"""Safe writes: the final name holds the whole file, or nothing."""

from __future__ import annotations

import errno

import pytest

from ddr_escape.model._atomic import atomic_path, atomic_write


def test_a_complete_write_appears_under_its_name(tmp_path):
    target = tmp_path / "out.csv"
    with atomic_write(target, newline="") as fh:
        fh.write("a,b\n1,2\n")
        assert not target.exists()  # not before the block ends
    assert target.read_text() == "a,b\n1,2\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]


def test_a_failed_write_leaves_nothing(tmp_path):
    target = tmp_path / "out.json"
    with pytest.raises(OSError, match="No space"), atomic_write(target) as fh:
        fh.write("{")
        raise OSError(errno.ENOSPC, "No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_keeps_the_old_file(tmp_path):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_write(target, "wb") as fh:
        fh.write(b"new, half")
        raise RuntimeError("interrupted")
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.bin"]


def test_atomic_path_keeps_the_suffix(tmp_path):
    with atomic_path(tmp_path / "fig.svg") as tmp:
        assert tmp.suffix == ".svg" and tmp.parent == tmp_path
        tmp.write_text("<svg/>")
    assert (tmp_path / "fig.svg").read_text() == "<svg/>"


def test_only_writing_modes(tmp_path):
    with pytest.raises(ValueError, match="mode"):
        with atomic_write(tmp_path / "x", mode="a"):
            pass
    assert list(tmp_path.iterdir()) == []

"""``value --input`` refuses oversized input before reading it (issue 23, item 5).

An ``.npy`` header that claims 10^11 rows used to be allocated (MemoryError, exit 1); CSV
was read whole before its rows were counted; an ``.npz`` member was inflated before its
size was known. Each is now one line on stderr and exit 2, before the data is read.
"""

from __future__ import annotations

import io
import zipfile

import numpy as np
import pytest

from ddr_escape.model import _policy as policy

from in_process import run


def _header(shape: tuple[int, ...]) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buf.getvalue()


def _refused(capsys, name: str, *words: str) -> None:
    code, out, err = run(capsys, "value", "--input", name)
    assert code == 2, err
    assert out == "" and len(err.strip().splitlines()) == 1
    assert "Traceback" not in err and "MemoryError" not in err
    for w in words:
        assert w in err, err


def test_an_npy_header_that_claims_1e11_rows(capsys, tmp_path):
    (tmp_path / "liar.npy").write_bytes(_header((10**11, 2)) + b"\0" * 160)
    _refused(capsys, "liar.npy", "liar.npy", "header claims shape (100000000000, 2)")


def test_an_npy_shorter_than_its_header(capsys, tmp_path):
    (tmp_path / "short.npy").write_bytes(_header((100, 2)) + b"\0" * 16 * 10)
    _refused(capsys, "short.npy", "truncated")


def test_an_npz_member_whose_header_lies(capsys, tmp_path):
    with zipfile.ZipFile(tmp_path / "liar.npz", "w") as zf:
        zf.writestr("x.npy", _header((10**11,)) + b"\0" * 64)
        zf.writestr("y.npy", _header((10**11,)) + b"\0" * 64)
    _refused(capsys, "liar.npz", "array 'x'", "header claims shape (100000000000,)")


def test_a_decompression_bomb_is_refused_before_it_is_inflated(capsys, tmp_path,
                                                               monkeypatch):
    """Zeros compress 1000-fold: the declared size gives the bomb away before inflating."""
    monkeypatch.setattr(policy, "MAX_STATES", 1000)
    np.savez_compressed(tmp_path / "bomb.npz", x=np.zeros(100_000), y=np.zeros(100_000))
    assert (tmp_path / "bomb.npz").stat().st_size < 10_000
    _refused(capsys, "bomb.npz", "declares", "refused before inflating")


def test_an_npz_of_many_members_is_refused_in_all(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr(policy, "MAX_STATES", 1000)
    np.savez_compressed(tmp_path / "many.npz",
                        **{f"a{i}": np.zeros(1500) for i in range(5)})
    _refused(capsys, "many.npz", "in all")


def test_a_csv_stops_at_the_first_row_beyond_the_limit(capsys, tmp_path, monkeypatch):
    """The rows after the limit are not read (here they would not even parse)."""
    monkeypatch.setattr(policy, "MAX_STATES", 1000)
    (tmp_path / "s.csv").write_text("x,y\n" + "0.5,0.5\n" * 1001 + "not,numbers\n" * 10)
    _refused(capsys, "s.csv", "at most 1000 rows")


def test_a_csv_line_longer_than_the_limit(capsys, tmp_path):
    (tmp_path / "s.csv").write_text("x,y\n" + "1," * policy.MAX_INPUT_LINE + "1\n")
    _refused(capsys, "s.csv", "line 2", f"longer than {policy.MAX_INPUT_LINE} characters")


@pytest.mark.parametrize("rows", [1, 65_536 + 3])
def test_a_csv_read_in_chunks_gives_every_row(capsys, tmp_path, rows):
    rng = np.random.default_rng(2)
    states = rng.uniform(-1, 1, (rows, 2))
    (tmp_path / "s.csv").write_text("# a comment\nx,y\n" + "".join(
        f"{float(a)!r},{float(b)!r}\n" for a, b in states))
    code, _, err = run(capsys, "value", "--input", "s.csv", "--output", "v.npz")
    assert code == 0, err
    with np.load(tmp_path / "v.npz") as data:
        assert np.array_equal(data["x"], states[:, 0])
        assert np.array_equal(data["y"], states[:, 1])

"""``ddr-escape value --input``: many states in, value/region/controls out, exactly."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.model._frames import realistic_to_reduced
from ddr_escape.solution._feedback import feedback, realistic_feedback

from in_process import run

GAME = Game.paper()
RNG = np.random.default_rng(7)
XY = np.vstack([RNG.uniform(-2.5, 2.5, (40, 2)), [[1.5, 0.0], [0.0, 0.0], [5.0, 5.0]]])
POSES = np.column_stack([RNG.uniform(-2, 2, (30, 4)), RNG.uniform(-4, 4, 30)])






def read_csv_rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(ln for ln in text.splitlines() if not ln.startswith("#")))


def check_reduced(rows: dict[str, np.ndarray], game: Game = GAME) -> None:
    x, y = rows["x"], rows["y"]
    for k in range(x.size):
        sol = game.solve(float(x[k]), float(y[k]))
        assert rows["value"][k] == float(sol.value)  # the library's number, exactly
        assert rows["region"][k] == {0: "escaped", 1: "primary", 2: "rotation",
                                     3: "transition", 4: "dispersal"}[int(sol.region)]
        want = feedback(game, float(x[k]), float(y[k]))
        got = [rows[c][k] for c in ("u1", "u2", "v1", "v2")]
        assert got == pytest.approx([float(w) for w in want], abs=1e-12)


@pytest.mark.parametrize("fmt", ["csv", "csv-header", "npy", "npz", "npz-columns"])
def test_reduced_inputs_every_format_to_csv(capsys, tmp_path, fmt):
    path = tmp_path / f"states.{fmt.split('-')[0]}"
    if fmt == "csv":
        np.savetxt(path, XY, delimiter=",", fmt="%.17g")
    elif fmt == "csv-header":
        body = "".join(f"{float(b)!r},{float(a)!r}\n" for a, b in XY)
        path.write_text("# my states\ny,x\n" + body)  # columns named, in another order
    elif fmt == "npy":
        np.save(path, XY)
    elif fmt == "npz":
        np.savez(path, states=XY)
    else:
        np.savez(path, x=XY[:, 0], y=XY[:, 1])
    code, _, err = run(capsys, "value", "--input", str(path), "--output", "v.csv")
    assert code == 0, err
    text = (tmp_path / "v.csv").read_text()
    assert "# game: evader_speed=1.0 m/s" in text and "value s (time to escape" in text
    rows = read_csv_rows(text)
    assert len(rows) == len(XY)
    cols = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k != "region"}
    cols["region"] = [r["region"] for r in rows]
    np.testing.assert_array_equal(cols["x"], XY[:, 0])
    check_reduced(cols)
    over = sum(r == "escaped" for r in cols["region"])
    assert over == int(np.count_nonzero(GAME.value(XY[:, 0], XY[:, 1]) == 0)) > 0
    assert f"{over} of {len(XY)} states have already escaped" in err


def test_npz_output_and_realistic_poses(capsys, tmp_path):
    np.save(tmp_path / "poses.npy", POSES)
    code, _, err = run(capsys, "value", "--input", "poses.npy", "--realistic", "--output",
                       "v.npz", "--rho-l", "3")
    assert code == 0, err
    game = Game(1, 0.6, 1, 3)
    with np.load(tmp_path / "v.npz") as z:
        meta = json.loads(str(z["metadata"]))
        rows = {k: z[k] for k in z.files if k != "metadata"}
    assert meta["game"] == game.as_dict() and meta["units"]["u1"].startswith("m/s")
    x, y = realistic_to_reduced(*POSES.T)
    np.testing.assert_array_equal(rows["x"], x)
    check_reduced({**rows, "region": [str(r) for r in rows["region"]]}, game)
    for k in range(len(POSES)):
        want = realistic_feedback(game, *(float(v) for v in POSES[k]))
        gap = (rows["pursuer_heading"][k] - float(want[3]) + math.pi) % (2 * math.pi) - math.pi
        assert abs(gap) < 1e-12


def test_csv_to_stdout_for_pipelines(capsys, tmp_path):
    (tmp_path / "s.csv").write_text("x,y\n1.2,0.5\n")
    code, out, err = run(capsys, "value", "--input", "s.csv")
    assert code == 0, err
    rows = read_csv_rows(out)
    assert float(rows[0]["value"]) == float(GAME.value(1.2, 0.5))


@pytest.mark.parametrize(
    ("content", "argv", "words"),
    [
        ("1,2,3\n", [], ["2 columns"]),
        ("x,y\n1,abc\n", [], ["not a table of numbers"]),
        ("", [], ["no rows"]),
        ("1,2\n", ["--realistic"], ["5 columns"]),
        ("1,2\n", ["--json"], ["--json"]),
        ("1,2\n", ["--realistic", "1", "2", "3", "4", "5"], ["--realistic"]),
        ("1,2\n", ["--output", "v.txt"], ["--output", ".csv, .npz"]),
    ],
)
def test_bad_batch_input_is_one_line(capsys, tmp_path, content, argv, words):
    (tmp_path / "s.csv").write_text(content)
    code, _, err = run(capsys, "value", "--input", "s.csv", *argv)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv"]


@pytest.mark.parametrize("suffix", ["csv", "npz"])
def test_invalid_rows_give_nan_and_valid_0_and_one_note(capsys, tmp_path, suffix):
    (tmp_path / "s.csv").write_text("x,y\n1.2,0.5\n1,nan\n2e300,0\ninf,1\n0,0\n")
    code, _, err = run(capsys, "value", "--input", "s.csv", "--output", f"v.{suffix}")
    assert code == 0, err
    notes = [ln for ln in err.splitlines() if "invalid" in ln]
    assert len(notes) == 1 and "3 of 5 rows are invalid" in notes[0] and "row 2" in notes[0]
    if suffix == "csv":
        rows = read_csv_rows((tmp_path / "v.csv").read_text())
        valid = [int(r["valid"]) for r in rows]
        values = [float(r["value"]) for r in rows]
        regions = [r["region"] for r in rows]
        xs = [float(r["x"]) for r in rows]
    else:
        with np.load(tmp_path / "v.npz") as z:
            valid, values = z["valid"].tolist(), z["value"].tolist()
            regions, xs = [str(r) for r in z["region"]], z["x"].tolist()
    assert valid == [1, 0, 0, 0, 1]
    assert values[0] == float(GAME.value(1.2, 0.5)) and values[4] == 5.0
    assert all(math.isnan(v) for v in values[1:4])
    assert regions[1:4] == ["invalid"] * 3
    assert xs[2] == 2e300  # the input as read


def test_invalid_world_poses_give_nan(capsys, tmp_path):
    (tmp_path / "p.csv").write_text("1,0.5,0,0,0\n1,nan,0,0,1\n")
    code, out, err = run(capsys, "value", "--input", "p.csv", "--realistic")
    assert code == 0, err
    rows = read_csv_rows(out)
    assert [r["valid"] for r in rows] == ["1", "0"] and "1 of 2 rows are invalid" in err
    assert rows[1]["region"] == "invalid" and math.isnan(float(rows[1]["pursuer_heading"]))


def test_missing_input_and_output_without_input(capsys):
    code, _, err = run(capsys, "value", "--input", "nope.csv")
    assert code == 2 and "cannot read" in err
    code, _, err = run(capsys, "value", "1", "0", "--output", "v.csv")
    assert code == 2 and "--output needs --input" in err

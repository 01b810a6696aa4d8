"""``ddr-escape multi {bounds,play}``: numbers match the library, mistakes are one line, exit 2."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from ddr_escape.cli import main
from ddr_escape.multi import MultiGame

from in_process import run

TWO = ["--region", "0.6", "2", "--region", "0.4", "2.5", "--centre", "0.5", "1",
       "--centre", "-1", "0.2"]




def test_bounds_json_matches_the_library(capsys):
    code, out, err = run(capsys, "multi", "bounds", *TWO, "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    mg = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.4, 2.5)])
    lo, up = mg.bounds([[0.5, 1.0], [-1.0, 0.2]])
    assert data["lower_bound"] == float(lo) and data["upper_bound"] == float(up)
    assert data["plan"]["direction"] in (-1, 1)
    assert data["exact"] is True  # the two bounds agree at this state
    assert len(data["single_region_values"]) == 2


def test_bounds_text(capsys):
    code, out, _ = run(capsys, "multi", "bounds", *TWO)
    assert code == 0 and "lower bound" in out and "plan: then drive" in out


def test_play_writes_the_trajectory_and_respects_the_upper_bound(capsys, tmp_path):
    path = tmp_path / "sub" / "play.csv"
    code, out, _ = run(capsys, "multi", "play", *TWO, "--pursuers", "guard", "--json",
                       "--output", str(path))
    assert code == 0
    data = json.loads(out)
    assert data["escape_time"] <= data["upper_bound"] + 1e-9
    rows = list(csv.reader(path.open()))
    assert rows[0] == ["t", "x_e", "y_e", "theta_e", "x_1", "y_1", "x_2", "y_2"]
    assert float(rows[-1][0]) == pytest.approx(data["escape_time"], abs=1e-12)
    assert np.isfinite(np.array(rows[1:], dtype=float)).all()


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["bounds", "--centre", "0", "0"], "--region"),
        (["bounds", "--region", "1.2", "2", "--centre", "0", "0"], "--region #1 SPEED"),
        (["bounds", "--region", "0.5", "0.5", "--centre", "0", "0"], "--region #1 RADIUS"),
        (["bounds", "--region", "0.5", "2"], "--centre"),
        (["bounds", "--region", "0.5", "2", "--centre", "0", "0", "--half-axle", "-1"],
         "--half-axle"),
        (["play", "--region", "0.5", "2", "--centre", "0", "0", "--pursuers", "x"], "--pursuers"),
        (["play", *TWO, "--pursuers", "chase,guard"], "--pursuers"),
        (["play", "--region", "0.5", "2", "--centre", "0", "0", "--evader", "x"], "--evader"),
        (["play", "--region", "0.5", "2", "--centre", "0", "0", "--control-period", "1e-9"],
         "--control-period"),
        (["play", "--region", "0.5", "2", "--centre", "0", "0", "--output", "a.txt"],
         "--output"),
        (["bounds", "--region", "0.5", "2", "--centre", "0", "nan"], "--centre"),
    ],
)
def test_mistakes_are_one_line_and_exit_2(capsys, argv, flag):
    with pytest.raises(SystemExit) as info:
        code = main(["multi", *argv])
        raise SystemExit(code)
    _, err = capsys.readouterr()
    assert info.value.code == 2
    assert err.count("\n") == 1 and flag in err


def test_play_with_a_stored_hji_solution(capsys, tmp_path):
    """--hji plumbing: a stored solution (here the lower bound on a grid, no JAX needed)."""
    from ddr_escape.multi._hji import save_solution

    mg = MultiGame(1.0, 1.0, [(0.6, 2.0), (0.4, 2.5)])
    axis = np.linspace(-2.6, 2.6, 9)
    grid = np.stack(np.meshgrid(axis, axis, axis, axis, indexing="ij"), -1)
    grid = grid.reshape(9, 9, 9, 9, 2, 2)
    values = mg.lower_bound(grid)
    path = tmp_path / "s.npz"
    save_solution(path, {"axis": axis, "values": values,
                         "gradient": np.stack(np.gradient(values, axis[1] - axis[0])),
                         "metadata": {"game": mg.as_dict(), "spacing": axis[1] - axis[0]}})
    code, out, _ = run(capsys, "multi", "play", *TWO, "--pursuers", "hji", "--hji", str(path),
                       "--json")
    data = json.loads(out)
    assert code == 0 and data["pursuers"] == "hji"
    assert data["escape_time"] <= data["upper_bound"] + 1e-9
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["multi", "play", *TWO, "--evader", "hji"]))
    assert info.value.code == 2 and "--hji" in capsys.readouterr().err

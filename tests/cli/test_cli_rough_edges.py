"""What a new user hit (issue 11): help texts, flags, already-over states, --json, figures."""

from __future__ import annotations

import json

import matplotlib
import pytest
from PIL import Image

from ddr_escape import SimulationResult
from ddr_escape.cli._parser import build_parser
from ddr_escape.cli._play import result_figure
from ddr_escape.game import Game
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._simulator import simulate

from in_process import run

matplotlib.use("Agg")






def test_simulate_help_says_what_each_strategy_does(capsys):
    code, out, _ = run(capsys, "simulate", "--help")
    assert code == 0
    for line in ("flee        turn in place to face away", "chase       full speed straight at",
                 "stationary  stay put", "straight    drive along the current heading"):
        assert line in out


def test_unknown_flag_points_to_the_subcommand_help(capsys):
    code, _, err = run(capsys, "simulate", "--evader", "optimal", "--bogus")
    assert code == 2 and "(see 'ddr-escape simulate --help')" in err
    code, _, err = run(capsys, "--bogus")
    assert code == 2 and "(see 'ddr-escape --help')" in err


def test_whole_numbers_may_be_written_as_floats():
    args = build_parser().parse_args(["sweep", "--n-states", "1e6"])
    assert args.n_states == 10**6 and isinstance(args.n_states, int)
    with pytest.raises(SystemExit):
        build_parser().parse_args(["sweep", "--n-states", "1.5e0"])


@pytest.mark.parametrize(
    ("flag", "value"),
    [("--evader-speed", "1e-60"), ("--half-axle", "1e60"), ("--detection-radius", "-3"),
     ("--pursuer-speed", "-1")],
)
def test_a_bad_game_flag_is_blamed_on_itself(capsys, flag, value):
    code, _, err = run(capsys, "value", "1", "0", flag, value)
    assert code == 2
    assert err.startswith(f"ddr-escape: error: {flag}:"), err


def test_already_over_is_said_out_loud(capsys):
    code, out, _ = run(capsys, "value", "5", "5")
    assert code == 0 and "the game is already over" in out and "outside" in out
    d = json.loads(run(capsys, "value", "5", "5", "--json")[1])
    assert d["escaped"] is True and "already over" in d["note"]
    d = json.loads(run(capsys, "value", "1", "0.5", "--json")[1])
    assert d["escaped"] is False and "note" not in d
    assert d["units"]["value"] == "s" and d["game"]["half_axle"] == 1.0
    code, out, _ = run(capsys, "simulate", "--reduced", "5", "5")
    assert code == 0 and "already over" in out
    code, out, _ = run(capsys, "value", "0", "2")  # on the usable part
    assert "usable part" in out


def test_phases_printed_are_the_ones_played(capsys):
    code, out, _ = run(capsys, "simulate", "--reduced", "1.5", "0.4", "--evader", "straight",
                       "--pursuer", "stationary")
    assert code == 0
    assert "phases (from the applied controls): translation" in out and "rotation" not in out


def test_simulate_json_is_the_result(capsys, tmp_path):
    code, out, err = run(capsys, "simulate", "--reduced", "1.2", "0.5", "--json",
                         "--output", "p.npz")
    assert code == 0
    res = SimulationResult.from_json(out)  # stdout is only the JSON
    assert "escape time" in err and "trajectory written" in err
    back = SimulationResult.from_npz(tmp_path / "p.npz")
    assert back.times.tobytes() == res.times.tobytes()
    assert res.escape_time == pytest.approx(float(Game.paper().value(1.2, 0.5)), abs=1e-12)
    # indented as value --json: one key per line, not one long line
    lines = out.splitlines()
    assert len(lines) > 20 and lines[1].startswith('  "') and max(map(len, lines[:5])) < 200


@pytest.mark.parametrize("reduced", [(1.5, 0.0), (-0.6, 1.85), (1.9, -0.3), (0.2, -1.9)])
def test_simulate_figure_legends_hide_nothing_and_labels_fit(reduced):
    game = Game.paper()
    xp, yp = reduced_to_realistic(*reduced, 0.0, 0.0, 1.5707963267948966)
    fig = result_figure(simulate(game, (float(xp), float(yp), 0.0, 0.0, 1.5707963267948966)))
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    page = fig.bbox
    for ax in fig.axes:
        legend = ax.get_legend().get_window_extent(renderer)
        assert not legend.overlaps(ax.get_window_extent(renderer))  # outside the axes
        for text in ax.texts:
            box = text.get_window_extent(renderer)
            assert page.x0 <= box.x0 and box.x1 <= page.x1
            assert page.y0 <= box.y0 and box.y1 <= page.y1
    labels = [t.get_text() for t in fig.axes[0].texts]
    assert "escape" in labels and "start" in labels
    matplotlib.pyplot.close(fig)


def test_gif_flags(capsys, tmp_path):
    code, _, err = run(capsys, "simulate", "--reduced", "1.2", "0.5", "--gif", "a.gif",
                       "--fps", "10", "--dpi", "40")
    assert code == 0, err
    with Image.open(tmp_path / "a.gif") as im:
        assert im.info["duration"] == 100 and im.size[1] == 200
    code, _, err = run(capsys, "simulate", "--gif", "a.gif", "--fps", "0")
    assert code == 2 and "--fps" in err

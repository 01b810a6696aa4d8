"""The ``ddr-escape`` command line: outputs, bad input, help texts and a fuzz test.

Bad input must print exactly one line on stderr naming the parameter and exit 2;
nothing may ever print a traceback.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ddr_escape import cli
from ddr_escape.analysis._tables import format_table
from ddr_escape.cli import _solve as cli_solve
from ddr_escape.cli import main
from ddr_escape.cli._args import number_list

from in_process import run

SUBCOMMANDS = ["demo", "value", "simulate", "figures", "partition", "sweep", "benchmark"]
GAME_SUBCOMMANDS = ["value", "simulate", "partition"]




def value_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    code, out, err = run(capsys, "value", *argv, "--json")
    assert code == 0, err
    return json.loads(out)


def assert_bad_input(code: int, err: str, *names: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ddr-escape: error: "), err
    assert any(name in lines[0] for name in names), (names, err)




# ---------------------------------------------------------------------- value
def test_value_at_origin_is_rd_over_speed_difference(capsys):
    data = value_json(capsys, "0", "0")
    assert data["value"] == pytest.approx(2.0 / (1.0 - 0.6), rel=1e-12)  # 5 s
    assert data["region"] == "dispersal"
    assert data["evader_control"] == pytest.approx([-1.0, -1.0])
    assert data["pursuer_control"][0] == pytest.approx(0.6)
    assert set(data) >= {"value", "region", "evader_control", "pursuer_control"}
    assert data["game"] == {
        "evader_speed": 1.0,
        "pursuer_speed": 0.6,
        "half_axle": 1.0,
        "detection_radius": 2.0,
    }


def test_value_matches_library(capsys):
    from ddr_escape import Game
    from ddr_escape.solution._feedback import feedback

    game = Game(1.0, 0.6, 1.0, 2.0)
    data = value_json(capsys, "1.5", "0.2")
    sol = game.solve(1.5, 0.2)
    assert data["value"] == pytest.approx(float(sol.value), rel=1e-14)
    assert data["region"] == "rotation"
    u1, u2, v1, v2 = (float(c) for c in feedback(game, 1.5, 0.2))
    assert data["evader_control"] == pytest.approx([u1, u2])
    assert data["pursuer_control"] == pytest.approx([v1, v2])
    assert data["rotation_time"] == pytest.approx(float(sol.rotation_time))


def test_value_outside_the_disk_is_zero_and_json_is_valid(capsys):
    code, out, err = run(capsys, "value", "5", "5", "--json")
    assert code == 0, err
    data = json.loads(out)  # NaN must not leak into JSON
    assert data["value"] == 0.0
    assert data["region"] == "escaped"
    assert data["terminal_angle"] is None


def test_value_text_output(capsys):
    code, out, err = run(capsys, "value", "1.5", "0.2")
    assert code == 0, err
    assert err == ""
    assert "rotation" in out
    assert "m/s" in out and "rad" in out
    assert "3.548" in out


def test_value_negative_numbers_in_scientific_notation(capsys):
    a = value_json(capsys, "-1e-3", "-0.5")
    code, out, err = run(capsys, "value", "--json", "--", "-1e-3", "-0.5")
    assert code == 0, err
    assert a["x"] == -1e-3 and a["y"] == -0.5
    assert a == json.loads(out)


def test_value_realistic_state(capsys):
    from ddr_escape.model._frames import realistic_to_reduced

    state = ("0.3", "-0.2", "0.5", "1", "1.2")
    data = value_json(capsys, "--realistic", *state)
    x, y = (float(v) for v in realistic_to_reduced(*map(float, state)))
    assert data["x"] == pytest.approx(x) and data["y"] == pytest.approx(y)
    reduced = value_json(capsys, repr(x), repr(y))
    assert data["value"] == pytest.approx(reduced["value"], rel=1e-12)
    assert 0 <= data["pursuer_heading_world"] < 2 * 3.141592653589794


def test_value_lower_dispersal_choice(capsys):
    upper = value_json(capsys, "1.5", "0")
    lower = value_json(capsys, "1.5", "0", "--dispersal", "lower")
    assert upper["value"] == pytest.approx(lower["value"])
    assert upper["evader_control"] == pytest.approx([-u for u in lower["evader_control"]])


# ---------------------------------------------------------------------- game flags
def test_game_flags(capsys):
    data = value_json(
        capsys,
        "0",
        "0",
        "--evader-speed",
        "2",
        "--pursuer-speed",
        "1",
        "--half-axle",
        "0.5",
        "--detection-radius",
        "3",
    )
    assert data["value"] == pytest.approx(3.0 / (2.0 - 1.0))
    assert data["game"]["half_axle"] == 0.5


def test_rho_shortcuts(capsys):
    data = value_json(capsys, "0", "0", "--rho-v", "0.5", "--rho-l", "3")
    assert data["game"]["pursuer_speed"] == pytest.approx(0.5)
    assert data["game"]["detection_radius"] == pytest.approx(3.0)
    assert data["value"] == pytest.approx(3.0 / (1.0 - 0.5))
    # the ratios scale the evader speed and the half-axle
    data = value_json(
        capsys,
        "0",
        "0",
        "--rho-v",
        "0.5",
        "--evader-speed",
        "2",
        "--rho-l",
        "3",
        "--half-axle",
        "0.5",
    )
    assert data["game"]["pursuer_speed"] == pytest.approx(1.0)
    assert data["game"]["detection_radius"] == pytest.approx(1.5)
    # the same game given either way
    explicit = value_json(
        capsys, "1.1", "0.4", "--pursuer-speed", "0.3", "--detection-radius", "2.5"
    )
    ratios = value_json(capsys, "1.1", "0.4", "--rho-v", "0.3", "--rho-l", "2.5")
    assert explicit == ratios
    # consistent explicit values are accepted
    both = value_json(
        capsys,
        "1.1",
        "0.4",
        "--rho-v",
        "0.3",
        "--pursuer-speed",
        "0.3",
        "--rho-l",
        "2.5",
        "--detection-radius",
        "2.5",
    )
    assert both == explicit


def test_game_from_args_defaults():
    args = cli.build_parser().parse_args(["value", "0", "0"])
    game = cli.game_from_args(args)
    assert (game.evader_speed, game.pursuer_speed, game.half_axle, game.detection_radius) == (
        1.0,
        0.6,
        1.0,
        2.0,
    )


# ---------------------------------------------------------------------- bad input
BAD_INPUTS = [
    (["value", "0", "0", "--pursuer-speed", "1"], ["pursuer"]),
    (["value", "0", "0", "--pursuer-speed", "1.5"], ["pursuer"]),
    (["value", "0", "0", "--pursuer-speed", "-0.1"], ["pursuer"]),
    (["value", "0", "0", "--detection-radius", "0.5"], ["detection"]),
    (["value", "0", "0", "--detection-radius", "1"], ["detection"]),
    (["value", "0", "0", "--half-axle", "-1"], ["half"]),
    (["value", "0", "0", "--evader-speed", "0"], ["evader"]),
    (["value", "0", "0", "--evader-speed", "inf"], ["--evader-speed"]),
    (["value", "nan", "0"], ["X"]),
    (["value", "abc", "0"], ["X"]),
    (["value", "0", "1e999"], ["Y"]),
    (["value", "0", "-inf"], ["Y"]),
    (["value", "0"], ["Y"]),
    (["value"], ["X"]),
    (["value", "0", "0", "1"], ["unrecognized"]),
    (["value", "0", "0", "--bogus"], ["--bogus"]),
    (["value", "0", "0", "--rho-v", "1"], ["--rho-v"]),
    (["value", "0", "0", "--rho-v", "nan"], ["--rho-v"]),
    (["value", "0", "0", "--rho-l", "0.5"], ["--rho-l"]),
    (["value", "0", "0", "--rho-v", "0.5", "--pursuer-speed", "0.3"], ["--rho-v"]),
    (["value", "0", "0", "--rho-l", "3", "--detection-radius", "2"], ["--rho-l"]),
    (["value", "0", "0", "--realistic", "1", "2", "3", "4", "5"], ["--realistic"]),
    (["value", "--realistic", "1", "2", "3", "x", "5"], ["--realistic"]),
    (["value", "--realistic", "1", "2"], ["--realistic"]),
    (["value", "0", "0", "--dispersal", "middle"], ["--dispersal"]),
    (["bogus"], ["bogus"]),
    ([], ["SUBCOMMAND"]),
    (["--bogus"], ["--bogus", "SUBCOMMAND"]),
    (["simulate", "--evader", "teleport"], ["--evader"]),
    (["simulate", "--pursuer", "magic"], ["--pursuer"]),
    (["simulate", "--state", "1", "2", "3"], ["--state"]),
    (["simulate", "--state", "0", "0", "0", "nan", "0"], ["--state"]),
    (["simulate", "--reduced", "1", "abc"], ["--reduced"]),
    (["simulate", "--reduced", "1", "0", "--state", "0", "0", "0", "0", "0"], ["--state"]),
    (["simulate", "--max-time", "-1"], ["--max-time"]),
    (["simulate", "--max-time", "1e999"], ["--max-time"]),
    (["simulate", "--control-period", "0"], ["--control-period"]),
    (["simulate", "--output", "play.txt"], ["--output"]),
    (["simulate", "--reduced", "1", "1", "--control-period", "1e-9"], ["--control-period"]),
    (["simulate", "--figure", "play.gif"], ["--figure"]),
    (["simulate", "--pursuer-speed", "2"], ["pursuer"]),
    (["figures", "--format", "gif"], ["--format"]),
    (["demo", "--format", "bmp"], ["--format"]),
    (["partition", "--contours", "-1"], ["--contours"]),
    (["partition", "--out", "partition.txt"], ["--out"]),
    (["partition", "--rho-l", "1"], ["--rho-l"]),
    (["sweep", "--rho-v", "0.5,1.5"], ["--rho-v"]),
    (["sweep", "--rho-v", "0:1:abc"], ["--rho-v"]),
    (["sweep", "--rho-v", "0:0.5"], ["--rho-v"]),
    (["sweep", "--rho-l", "1,2"], ["--rho-l"]),
    (["sweep", "--rho-l", ""], ["--rho-l"]),
    (["sweep", "--n-states", "1"], ["--n-states"]),
    (["benchmark", "--n-states", "0"], ["--n-states"]),
    (["benchmark", "--n-states", "99"], ["--n-states"]),
    (["benchmark", "--repeats", "1000"], ["--repeats"]),
    (["sweep", "--n-states", "100000000"], ["--n-states"]),
    (["partition", "--contours", "2.5"], ["--contours"]),  # 1e3 is a whole number now
    (["value", "0", "0", "--pursuer-speed", "0.9999999999"], ["--pursuer-speed"]),
    (["value", "0", "0", "--rho-v", "0.9999999999"], ["--rho-v"]),
    (["value", "0", "0", "--rho-l", "1e7"], ["--rho-l"]),
    (["value", "0", "0", "--detection-radius", "1e154"], ["--detection-radius"]),
    (["value", "0", "0", "--half-axle", "1e-60"], ["--half-axle"]),
    (["value", "1e300", "0"], ["X"]),
    (["simulate", "--state", "1e101", "0", "0", "0", "0"], ["--state"]),
    (["sweep", "--rho-v", "0.9999999999"], ["--rho-v"]),
    (["sweep", "--rho-l", "2,1e9"], ["--rho-l"]),
    (["benchmark", "--n-states", "many"], ["--n-states"]),
]


@pytest.mark.parametrize(
    ("argv", "names"), BAD_INPUTS, ids=[" ".join(a) or "<empty>" for a, _ in BAD_INPUTS]
)
def test_bad_input_is_one_line_and_status_2(capsys, argv, names):
    code, out, err = run(capsys, *argv)
    assert_bad_input(code, err, *names)


@pytest.mark.parametrize("sub", ["demo", "figures", "sweep"])
def test_output_directory_that_cannot_be_created(capsys, tmp_path, sub):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    code, out, err = run(capsys, sub, "--out", str(blocker / "sub"))
    assert_bad_input(code, err, "--out")
    code, out, err = run(capsys, sub, "--out", str(blocker))
    assert_bad_input(code, err, "--out")


@pytest.mark.parametrize("flag", ["--output", "--figure", "--gif"])
def test_simulate_output_file_parent_that_cannot_be_created(capsys, tmp_path, flag):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    suffix = {"--output": "csv", "--figure": "png", "--gif": "gif"}[flag]
    code, out, err = run(capsys, "simulate", flag, str(blocker / f"x.{suffix}"))
    assert_bad_input(code, err, flag)


def test_bad_input_in_a_real_process():
    """The console entry point: one line, status 2, no traceback."""
    for argv in (["value", "0", "0", "--pursuer-speed", "1"], ["value", "abc", "0"], ["nope"]):
        proc = subprocess.run(
            [sys.executable, "-m", "ddr_escape", *argv],
            capture_output=True,
            text=True,
            timeout=60,
            env={k: v for k, v in os.environ.items() if k != "DDR_ESCAPE_DEBUG"},
        )
        assert proc.returncode == 2, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert "Traceback" not in proc.stderr


def test_python_dash_m(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "ddr_escape", "value", "0", "0", "--json"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["value"] == pytest.approx(5.0)


def test_console_script_is_installed():
    script = Path(sys.executable).with_name("ddr-escape")  # `make test` installs it
    assert script.exists(), script
    proc = subprocess.run([str(script), "--version"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert "ddr-escape" in proc.stdout


# ---------------------------------------------------------------------- unexpected failures
def _boom(*args, **kwargs):
    raise RuntimeError("something broke inside")


def test_unexpected_error_is_one_line_and_status_1(capsys, monkeypatch):
    monkeypatch.setattr(cli_solve, "solve", _boom)
    code, out, err = run(capsys, "value", "1", "1")
    assert code == 1
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert "something broke inside" in err
    assert "DDR_ESCAPE_DEBUG" in err


def test_debug_environment_variable_shows_the_error(capsys, monkeypatch):
    monkeypatch.setattr(cli_solve, "solve", _boom)
    monkeypatch.setenv("DDR_ESCAPE_DEBUG", "1")
    with pytest.raises(RuntimeError, match="something broke inside"):
        main(["value", "1", "1"])


def test_library_value_error_is_status_2(capsys, monkeypatch):
    def bad(*args, **kwargs):
        raise ValueError("x must be real-valued,\nreally")

    monkeypatch.setattr(cli_solve, "solve", bad)
    code, out, err = run(capsys, "value", "1", "1")
    assert_bad_input(code, err, "x must be real-valued")


# ---------------------------------------------------------------------- help
def test_top_level_help(capsys):
    code, out, err = run(capsys, "--help")
    assert code == 0
    for sub in SUBCOMMANDS:
        assert sub in out
    assert "example" in out.lower()


@pytest.mark.parametrize("sub", SUBCOMMANDS)
def test_subcommand_help_has_units_and_an_example(capsys, sub):
    code, out, err = run(capsys, sub, "--help")
    assert code == 0
    assert err == ""
    assert "units:" in out
    assert any(unit in out for unit in ("m/s", " s ", " s,", " s)", " m,", " m)", "rad"))
    assert "examples:" in out
    assert f"ddr-escape {sub}" in out


@pytest.mark.parametrize("sub", GAME_SUBCOMMANDS)
def test_game_subcommands_document_the_game_flags(capsys, sub):
    code, out, err = run(capsys, sub, "-h")
    assert code == 0
    for flag in (
        "--evader-speed",
        "--pursuer-speed",
        "--half-axle",
        "--detection-radius",
        "--rho-v",
        "--rho-l",
    ):
        assert flag in out
    assert "m/s" in out


def test_version(capsys):
    from ddr_escape import __version__

    code, out, err = run(capsys, "--version")
    assert code == 0
    assert __version__ in out


# ---------------------------------------------------------------------- helpers
def test_number_lists():
    assert number_list("0.1,0.2, 0.3") == [0.1, 0.2, 0.3]
    assert number_list("0:1:5") == pytest.approx([0, 0.25, 0.5, 0.75, 1])
    assert number_list("2:2:1") == [2.0]
    assert number_list("0:0.9:10")[-1] == 0.9
    for bad in ("", ",", "a,b", "0:1", "0:1:0", "0:1:x", "nan,1", "0:1:100000"):
        with pytest.raises(Exception, match="must|COUNT|range|at most"):
            number_list(bad)


def test_format_table():
    rows = [{"name": "value", "time_s": 0.001234567}, {"name": "b", "x": 3}]
    lines = format_table(rows).splitlines()
    assert lines[0].split() == ["name", "time_s", "x"]
    assert set(lines[1]) <= {"-", " "}
    assert "0.001235" in lines[2]
    assert format_table([]) == "(no rows)"
    md = format_table(rows, markdown=True).splitlines()
    assert md[0] == "| name | time_s | x |" and md[1] == "|---|---|---|"


# ---------------------------------------------------------------------- demo
def test_demo_summary(capsys, tmp_path):
    """The summary of the Section VII game: parameters, usable part, switch time, value."""
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, "demo", "--out", str(out_dir), "--no-animation")
    assert code == 0, err
    assert "Traceback" not in err
    assert "0.6" in out and "rho_v" in out and "rho_l" in out
    assert "[0.000000, 0.927295]" in out  # usable part, rad: arccos(0.6)
    assert "3.23273 s" in out  # tau_s(0.3) of eq. (20)
    assert "3.83666 s" in out  # the value of the Section VII play
    assert "3.84" in out
    assert "rotation" in out and "translation" in out
    assert out_dir.is_dir()
    assert err.startswith("[1/")


@pytest.mark.slow
def test_demo_full(capsys, tmp_path):
    out_dir = tmp_path / "ddr-escape-output"
    code, out, err = run(capsys, "demo")  # the default ./ddr-escape-output of the tmp cwd
    assert code == 0, err
    assert "skipped" not in out
    assert "escape time of the simulated play" in out
    names = {p.name for p in out_dir.iterdir()}
    for i in range(1, 7):
        assert any(n.startswith(f"fig{i}") or f"figure{i}" in n for n in names), names
    assert any(n.endswith(".gif") for n in names), names
    lines = err.strip().splitlines()
    assert lines[0].startswith("[1/9] solving")
    assert lines[-1].startswith("[9/9] writing section7.gif")


# ---------------------------------------------------------------------- other subcommands
def test_simulate_reduced_state(capsys, tmp_path):
    code, out, err = run(
        capsys, "simulate", "--reduced", "1.5", "0.2", "--output", "play.csv", "--max-time", "10"
    )
    assert code == 0, err
    assert "escape time" in out
    assert (tmp_path / "play.csv").stat().st_size > 0
    from ddr_escape import Game

    escape = float(out.split("escape time:")[1].split()[0])
    assert escape == pytest.approx(float(Game.paper().value(1.5, 0.2)), abs=0.05)


def test_simulate_realistic_state_json(capsys, tmp_path):
    code, out, err = run(
        capsys,
        "simulate",
        "--state",
        "0",
        "0",
        "0.5",
        "1",
        "1.57",
        "--evader",
        "straight",
        "--pursuer",
        "chase",
        "--output",
        "sub/play.json",
        "--control-period",
        "0.05",
    )
    assert code == 0, err
    json.loads((tmp_path / "sub" / "play.json").read_text())


def test_simulate_figure(capsys, tmp_path):
    code, out, err = run(capsys, "simulate", "--reduced", "1.5", "0", "--figure", "figs/play.svg")
    assert code == 0, err
    assert "phases (from the applied controls)" in out
    assert (tmp_path / "figs" / "play.svg").stat().st_size > 0


def test_simulate_gif(capsys, tmp_path):
    code, out, err = run(
        capsys, "simulate", "--reduced", "1.5", "0", "--gif", "play.gif", "--max-time", "0.5"
    )
    assert code == 0, err
    assert (tmp_path / "play.gif").stat().st_size > 0


def test_simulate_default_is_the_paper_play(capsys):
    code, out, err = run(capsys, "simulate")
    assert code == 0, err
    escape = float(out.split("escape time:")[1].split()[0])
    assert escape == pytest.approx(3.84, abs=0.01)


@pytest.mark.slow
def test_figures_svg(capsys, tmp_path):
    code, out, err = run(capsys, "figures", "--out", "figs", "--format", "svg", "--quiet")
    assert code == 0, err

    files = sorted(p.name for p in (tmp_path / "figs").glob("*.svg"))
    assert files == [f"fig{i}.svg" for i in range(1, 7)], files
    assert out.count("written:") == 6


def test_partition(capsys, tmp_path):
    code, out, err = run(
        capsys, "partition", "--out", "p.png", "--contours", "5", "--arrows", "--rho-v", "0.3"
    )
    assert code == 0, err
    assert (tmp_path / "p.png").stat().st_size > 0


def test_sweep_tiny(capsys, tmp_path):
    code, out, err = run(
        capsys,
        "sweep",
        "--rho-v",
        "0.2,0.6",
        "--rho-l",
        "1.5:2:2",
        "--n-states",
        "50",
        "--out",
        "sw",
        "--quiet",
    )
    assert code == 0, err
    assert (tmp_path / "sw" / "sweep.csv").read_text().count("\n") == 5
    assert len(list((tmp_path / "sw").glob("*.png"))) == 3
    assert "rotation_fraction" in out


def test_sweep_on_a_local_dask_cluster(capsys, tmp_path):
    pytest.importorskip("dask.distributed")
    argv = ["sweep", "--rho-v", "0.3,0.7", "--rho-l", "2", "--n-states", "50", "--quiet"]
    code, out, err = run(capsys, *argv, "--out", "local")
    assert code == 0, err
    code, out, err = run(capsys, *argv, "--out", "dask", "--scheduler", "local")
    assert code == 0, err
    local = (tmp_path / "local" / "sweep.csv").read_text()
    assert (tmp_path / "dask" / "sweep.csv").read_text() == local


def test_benchmark_tiny(capsys):
    code, out, err = run(
        capsys, "benchmark", "--n-states", "2000", "--latency-calls", "5", "--repeats", "1"
    )
    assert code == 0, err
    lines = out.strip().splitlines()
    assert lines[0].split()[:2] == ["quantity", "measured"]
    assert len(lines) >= 4
    assert "2,000 states" in out


# ---------------------------------------------------------------------- fuzz
# Only cheap subcommands: demo, figures, sweep, partition and benchmark are slow
# and are covered above. simulate always gets a tiny --max-time (and no --gif,
# --figure or --control-period, which could make it slow).
_FLAGS = [
    "--evader-speed",
    "--pursuer-speed",
    "--half-axle",
    "--detection-radius",
    "--rho-v",
    "--rho-l",
    "--json",
    "--realistic",
    "--dispersal",
    "--state",
    "--reduced",
    "--evader",
    "--pursuer",
    "--output",
    "--help",
    "-h",
    "--",
    "-",
    "--version",
    "--quiet",
]
_WORDS = [
    "value",
    "simulate",
    "bogus",
    "optimal",
    "flee",
    "straight",
    "chase",
    "stationary",
    "upper",
    "lower",
    "out.csv",
    "out.json",
    "out.txt",
    "dir",
    "",
    " ",
]
_NUMBER_TEXT = [
    "0",
    "0.6",
    "1",
    "2",
    "-1",
    "-0.5",
    "1e999",
    "-1e999",
    "nan",
    "inf",
    "-inf",
    "1e-3",
    "-1e-3",
    "1e308",
    "5e-324",
    "0x10",
    "1_000",
    "+1",
    ".5",
    "-.5",
]
_token = st.one_of(
    st.sampled_from(_FLAGS),
    st.sampled_from(_WORDS),
    st.sampled_from(_NUMBER_TEXT),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10, max_value=10).map(str),
    # junk without path separators, so that no file can land outside the tmp cwd
    st.text(
        alphabet=st.characters(blacklist_characters="/\\~\x00", blacklist_categories=("Cs",)),
        max_size=6,
    ),
)
_number = st.one_of(
    st.sampled_from(_NUMBER_TEXT),
    st.floats(min_value=-3, max_value=3).map(repr),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)
_game_flag_pairs = st.lists(
    st.tuples(
        st.sampled_from(
            [
                "--evader-speed",
                "--pursuer-speed",
                "--half-axle",
                "--detection-radius",
                "--rho-v",
                "--rho-l",
            ]
        ),
        _number,
    ),
    max_size=3,
).map(lambda pairs: [t for pair in pairs for t in pair])
# well-formed commands with random numbers, so that the solver and the simulator run
_value_argv = st.tuples(_number, _number, _game_flag_pairs, st.booleans()).map(
    lambda t: ["value", t[0], t[1], *t[2], *(["--json"] if t[3] else [])]
)
_simulate_argv = st.tuples(
    st.one_of(
        st.tuples(_number, _number).map(lambda xy: ["--reduced", *xy]),
        st.lists(_number, min_size=5, max_size=5).map(lambda s: ["--state", *s]),
    ),
    _game_flag_pairs,
    st.sampled_from(["optimal", "flee", "straight", "nobody"]),
    st.sampled_from(["optimal", "chase", "stationary", "nobody"]),
).map(
    lambda t: ["simulate", "--max-time", "0.05", *t[0], *t[1], "--evader", t[2], "--pursuer", t[3]]
)
_argv = st.one_of(
    st.lists(_token, max_size=8),
    st.tuples(st.sampled_from(["value", "simulate"]), st.lists(_token, max_size=10)).map(
        lambda t: [t[0], *(["--max-time", "0.05"] if t[0] == "simulate" else []), *t[1]]
    ),
    _value_argv,
    _simulate_argv,
)


@contextlib.contextmanager
def _time_limit(seconds: int):
    """Raise TimeoutError after ``seconds`` (where SIGALRM exists; otherwise no limit)."""
    if not hasattr(signal, "SIGALRM"):
        yield
        return

    def handler(signum, frame):
        raise TimeoutError(f"took more than {seconds} s")

    previous = signal.signal(signal.SIGALRM, handler)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


@settings(
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(argv=_argv)
def test_fuzz_never_a_traceback(capsys, argv):
    with _time_limit(30):  # a hang is a failure, not a stuck test run
        code = main(argv)
    out, err = capsys.readouterr()
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err and "Traceback" not in out, argv
    if code == 2:
        assert len(err.strip().splitlines()) == 1, (argv, err)
    if code == 1:
        # only an environment problem (a module not there yet) may give status 1
        assert "ddr_escape." in err or "needs" in err, (argv, err)

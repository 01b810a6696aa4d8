"""benchmarks/train_baselines.py: its own logic without Stable-Baselines3, and a smoke run with it.

The reference policies, the learning-curve points, the figure and the argument checks
run everywhere. The smoke run trains PPO and SAC for a few steps and needs the
optional extra ``rl-baselines`` (stable-baselines3 and torch, third-party), so it is
skipped where that extra is not installed; the full training is the script's.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape import Game  # noqa: E402
from ddr_escape.analysis.leaderboard import evaluate_policy, summarize  # noqa: E402

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "train_baselines.py"


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("train_baselines", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_reference_policies_and_curve_points(script):
    make = script.make_env_factory(Game.paper(), 0.05, 30.0)
    seeds = script.seeds_from(script.EVAL_SEED0, 12)
    optimal = evaluate_policy(make, script.optimal_policy, seeds)
    straight = evaluate_policy(make, script.straight_policy, seeds)
    assert optimal.escaped.all() and straight.escaped.all()
    np.testing.assert_array_equal(optimal.region, straight.region)
    # the optimal action loses only what the hold costs; straight is V in the primary region
    assert optimal.regret.max() < 0.01
    primary = straight.region == "primary"
    np.testing.assert_allclose(straight.regret[primary], 0.0, atol=1e-9)
    point = script.curve_point(500, straight)
    assert point == {"steps": 500, "mean": pytest.approx(straight.regret.mean(), abs=1e-15),
                     "p95": summarize(straight)[0]["p95 regret (s)"], "not escaped": 0,
                     "starts": 12}


def test_the_learning_curve_figure(script, tmp_path):
    points = [{"steps": s, "mean": m, "p95": m, "not escaped": f, "starts": 4}
              for s, m, f in ((0, 25.0, 4), (100, 2.0, 1), (200, 0.05, 0))]
    curves = [{"algorithm": a, "seed": 0, "seed_index": 0, "points": points}
              for a in ("ppo", "sac")]
    path = tmp_path / "curve.png"
    script.plot_curves(curves, {"optimal": 3e-4, "straight": 0.04}, path, "title")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["curve.png"]  # no temporary file left


@pytest.mark.parametrize("argv, word", [
    (["--steps", "0"], "--steps"),
    (["--starts", "0"], "--starts"),
    (["--period", "nan"], "--period"),
    (["--horizon", "-1"], "--horizon"),
    (["--algorithms", "dqn"], "--algorithms"),
    (["--out", "/nonexistent/dir"], "--out"),
    (["--opponent", "nobody"], "--opponent"),
])
def test_bad_arguments_exit_2_before_any_training(script, argv, word, capsys):
    with pytest.raises(SystemExit) as exc:
        script.parse_args(argv)
    assert exc.value.code == 2
    assert word in capsys.readouterr().err


def test_smoke_run_with_stable_baselines3(script, tmp_path):
    pytest.importorskip("stable_baselines3")
    result = script.main(["--seeds", "0", "--steps", "64", "--eval-every", "32",
                          "--curve-starts", "3", "--starts", "4", "--horizon", "3",
                          "--out", str(tmp_path)])
    rows = result["rows"]
    # two references and one run of each algorithm, three rows each (all, primary, rotation)
    assert [r["algorithm"] for r in rows[::3]] == ["optimal", "straight", "PPO", "SAC"]
    assert all(r["starts"] == 4 for r in rows[::3])
    sac = result["curves"][1]
    assert sac["algorithm"] == "sac" and [p["steps"] for p in sac["points"]] == [0, 32, 64]
    table = (tmp_path / "leaderboard.txt").read_text()
    assert table.startswith("| algorithm | seed | steps | start region |")
    assert "| SAC | 0 | 64 | all | 4 |" in table
    assert json.loads((tmp_path / "learning_curve.json").read_text())["curves"][0]["points"]
    assert (tmp_path / "learning_curve.png").read_bytes()[:4] == b"\x89PNG"

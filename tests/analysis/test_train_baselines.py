"""benchmarks/train_baselines.py: its own logic without Stable-Baselines3, and a smoke run with it.

The reference policies, the learning-curve points, the figure and the argument checks
need only the extra ``rl``. The smoke run trains PPO for one rollout and SAC for a few
steps and needs the extra ``rl-baselines`` (stable-baselines3 and torch), which ``make
test`` installs; the full training is the script's.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from ddr_escape import Game  # noqa: E402
from ddr_escape.analysis._leaderboard import evaluate_policy, summarize  # noqa: E402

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
    refs = {name: {"mean": m, "p95": m, "not escaped": f}
            for name, m, f in (("optimal", 3e-4, 0), ("straight", 0.04, 0), ("random", 12.0, 4))}
    script.plot_curves(curves, refs, path, "title")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["curve.png"]  # no temporary file left


@pytest.mark.parametrize("argv, word", [
    (["--ppo-steps", "0"], "--ppo-steps"),
    (["--sac-steps", "-1"], "--sac-steps"),
    (["--gamma", "1.5"], "--gamma"),
    (["--jobs", "0"], "--jobs"),
    (["--shaping", "potential"], "--shaping"),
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
    """A few hundred steps of PPO (one rollout of 8 x 256) and a few of SAC, against the
    default optimal pursuer: the leaderboard's rows, exact regret >= 0 where escaped."""
    pytest.importorskip("stable_baselines3")
    result = script.main(["--seeds", "0", "--ppo-steps", "300", "--sac-steps", "64",
                          "--curve-points", "1", "--curve-starts", "3", "--starts", "4",
                          "--horizon", "3", "--out", str(tmp_path)])
    rows = result["rows"]
    # three references and one run of each algorithm, three rows each (all, primary, rotation)
    assert [r["algorithm"] for r in rows[::3]] == ["optimal", "straight", "random", "PPO", "SAC"]
    assert all(r["starts"] == 4 for r in rows[::3])
    for r in rows:  # a mean of regrets >= 0 (to rounding) or of lower bounds horizon - V > 0
        assert r["starts"] == 0 or r["mean regret (s)"] >= -1e-9
    ppo, sac = result["curves"]
    assert ppo["algorithm"] == "ppo" and [p["steps"] for p in ppo["points"]] == [0, 2048]
    assert sac["algorithm"] == "sac" and [p["steps"] for p in sac["points"]] == [0, 64]
    table = (tmp_path / "leaderboard.txt").read_text()
    assert table.startswith("| algorithm | seed | steps | start region |")
    assert "| PPO | 0 | 2048 | all | 4 |" in table
    assert "| SAC | 0 | 64 | all | 4 |" in table
    assert json.loads((tmp_path / "learning_curve.json").read_text())["curves"][0]["points"]
    assert (tmp_path / "learning_curve.png").read_bytes()[:4] == b"\x89PNG"

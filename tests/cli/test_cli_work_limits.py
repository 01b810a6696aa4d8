"""``sweep`` and ``benchmark`` refuse work beyond their limits before starting (issue 23, item 9).

Until 0.3 a sweep of 1000 x 1000 games of 10^7 states each (10^13 states) and a benchmark at
its largest allowed values (10^7 states and 10^6 latency calls, 100 repeats) were accepted.
"""

from __future__ import annotations

import pytest

from ddr_escape.analysis._benchmarking import run_benchmarks
from ddr_escape.analysis._sweep import sweep
from ddr_escape.model import _policy as policy

from in_process import run


@pytest.mark.parametrize("argv, words", [
    (["--rho-v", "0:0.9:1000", "--rho-l", "1.5:100:1000"], ["--rho-v, --rho-l", "games"]),
    (["--rho-v", "0:0.9:100", "--rho-l", "1.5:100:100", "--n-states", "10000000"],
     ["--n-states", "states in all"]),
])
def test_a_sweep_beyond_its_work_limit_is_refused_at_once(capsys, tmp_path, argv, words):
    code, out, err = run(capsys, "sweep", *argv, "--out", "sw", "--quiet")
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err
    assert not (tmp_path / "sw").exists()


@pytest.mark.parametrize("argv, flag", [
    (["--n-states", str(policy.MAX_STATES), "--repeats", "100"], "--n-states"),
    (["--n-states", "100", "--latency-calls", "1000000", "--repeats", "100"], "--latency-calls"),
    (["--latency-calls", "1000000"], "--latency-calls"),  # times the default 3 repeats
])
def test_a_benchmark_beyond_its_work_limit_is_refused_at_once(capsys, argv, flag):
    code, out, err = run(capsys, "benchmark", *argv)
    assert code == 2, err
    assert out == "" and len(err.strip().splitlines()) == 1
    assert flag in err and "work limit" in err


def test_the_library_checks_the_same_limits():
    with pytest.raises(ValueError, match="games"):
        sweep([0.5] * 101, [2.0] * 100, n_states=2)
    with pytest.raises(ValueError, match="n_states"):
        sweep([0.5] * 10, [2.0] * 10, n_states=policy.MAX_SWEEP_STATES // 100 + 1)
    with pytest.raises(ValueError, match="n_states x repeats"):
        run_benchmarks(n_states=policy.MAX_STATES, repeats=100)
    with pytest.raises(ValueError, match="latency_calls x repeats"):
        run_benchmarks(latency_calls=10**6, repeats=2)


def test_a_sweep_within_the_limits_runs(capsys, tmp_path):
    code, _, err = run(capsys, "sweep", "--rho-v", "0.5", "--rho-l", "2", "--n-states", "100",
                       "--out", "sw", "--quiet")
    assert code == 0, err
    assert (tmp_path / "sw" / "sweep.csv").exists()

"""``ddr-escape benchmark``: each row's measured figure, target and verdict, the conditions
(kernel, load) and the command that reproduces the run, and progress lines on stderr.

Run with the smallest work the command accepts; no test asserts a time, only that the
verdict printed is the one the printed figure and target give.
"""

from __future__ import annotations

import re

import pytest

from ddr_escape.analysis._benchmarking import BenchmarkRow, table_rows

from in_process import run

TINY = ("benchmark", "--n-states", "100", "--latency-calls", "1", "--repeats", "1")
UNIT_SCALE = {"ns": 1e-9, "µs": 1e-6, "s": 1.0}


def table(out: str) -> list[dict[str, str]]:
    """The plain table at the top of the output, as rows of {column: text}."""
    lines = out.splitlines()
    header, rule = lines[0], lines[1]
    spans = [(m.start(), m.end()) for m in re.finditer(r"-+", rule)]
    names = [header[a:b].strip() for a, b in spans]
    rows = []
    for line in lines[2:]:
        if not line.strip():
            break
        cells = [line[a:b if k < len(spans) - 1 else None].strip()
                 for k, (a, b) in enumerate(spans)]
        rows.append(dict(zip(names, cells, strict=True)))
    return rows


def seconds(text: str) -> float:
    number, unit = text.split()
    return float(number) * UNIT_SCALE[unit]


def target_seconds(text: str) -> float | None:
    """'<= 50 µs' -> 5e-5; '<= 0.5 s for 10^6 states' -> 5e-7 (per state); '–' -> None."""
    if text == "–":
        return None
    m = re.fullmatch(r"<= ([\d.]+) (ns|µs|s)( for 10\^6 states)?", text)
    assert m, text
    value = float(m.group(1)) * UNIT_SCALE[m.group(2)]
    return value / 1e6 if m.group(3) else value


def test_every_row_has_a_target_a_measured_figure_and_its_verdict(capsys):
    code, out, err = run(capsys, *TINY)
    assert code == 0, err
    rows = table(out)
    assert list(rows[0]) == ["quantity", "measured", "target", "verdict", "kernel", "CPU"]
    names = [r["quantity"] for r in rows]
    assert names == [
        "value on 100 states, per state", "solve (all outputs) on 100 states, per state",
        "feedback latency, one primary state", "feedback latency, one rotation state",
        "realistic_feedback latency (world poses)", "EvaderController.wheels (world poses)",
    ]
    for r in rows:
        limit = target_seconds(r["target"])
        measured = seconds(r["measured"])
        assert measured > 0
        if limit is None:
            assert r["verdict"] == "no target"
        else:  # the verdict the printed figures give (4 significant digits: away from a tie)
            if abs(measured - limit) > 1e-3 * limit:
                assert r["verdict"] == ("meets" if measured <= limit else "misses"), r
            assert r["verdict"] in ("meets", "misses")
        assert r["kernel"] in ("numpy", "compiled")
        assert seconds(r["CPU"]) >= 0
    # below the table: the count of targets met, the conditions and the command
    met = sum(r["verdict"] == "meets" for r in rows)
    assert f"verdict: {met} of 5 targets met" in out
    assert re.search(r"^kernel: asked for (auto|numpy|compiled) \(DDR_ESCAPE_KERNEL\); ran ", out,
                     re.M)
    assert re.search(r"^load: (1-minute load average [\d.]+ at the start, [\d.]+ at the end, "
                     r"on \d+ CPUs|unknown)", out, re.M)
    assert re.search(r"^reproduce: DDR_ESCAPE_KERNEL=\w+ ddr-escape benchmark --n-states 100 "
                     r"--latency-calls 1 --repeats 1$", out, re.M)
    # progress: one line per row on stderr, none with --quiet
    steps = [line for line in err.splitlines() if line.startswith("[")]
    assert len(steps) == 6 and steps[0].startswith("[1/6] timing the value on 100 states")
    code, out, err = run(capsys, *TINY, "--quiet")
    assert code == 0 and err == ""


def test_a_game_of_its_own_is_in_the_command_that_reproduces_it(capsys):
    code, out, err = run(capsys, *TINY, "--quiet", "--rho-l", "4")
    assert code == 0, err
    line = next(li for li in out.splitlines() if li.startswith("reproduce: "))
    assert line.endswith("--evader-speed 1.0 --pursuer-speed 0.6 --half-axle 1.0 "
                         "--detection-radius 4.0")


@pytest.mark.parametrize(("measured", "verdict"), [(49.9, "meets"), (50.0, "meets"),
                                                   (499.5, "misses")])
def test_the_verdict_is_measured_against_the_limit(measured, verdict):
    row = BenchmarkRow("feedback latency", measured, "µs", "<= 50 µs", 50.0, "numpy")
    assert row.verdict == verdict
    assert table_rows([row])[0]["verdict"] == verdict
    assert BenchmarkRow("solve", 1.0, "ns", "").verdict == "no target"  # the 0.3 signature


def test_a_control_loop_rate_adds_the_controller_called_at_that_rate(capsys):
    code, out, err = run(capsys, "benchmark", "--n-states", "100", "--latency-calls", "3",
                         "--repeats", "1", "--loop-hz", "1000")
    assert code == 0, err
    row = table(out)[-1]
    assert row["quantity"] == "EvaderController.wheels in a 1000 Hz loop, median"
    assert row["target"] == "<= 50 µs" and row["verdict"] in ("meets", "misses")
    assert "verdict: " in out and " of 6 targets met" in out
    assert out.rstrip().endswith("--repeats 1 --loop-hz 1000")
    assert "[7/7] timing EvaderController.wheels in a 1000 Hz loop" in err


@pytest.mark.parametrize("rate", ["0", "-5", "nan", "1e9"])
def test_a_loop_rate_out_of_range_is_one_line_and_exit_2(capsys, rate):
    code, out, err = run(capsys, "benchmark", "--loop-hz", rate)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--loop-hz must be in [0.1, 10000]" in err

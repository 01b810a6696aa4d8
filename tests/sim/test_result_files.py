"""SimulationResult's files: exact JSON/NPZ round trips, units and parameters, repr, phases."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ddr_escape import Game, SimulationResult, simulate
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._result import FORMAT, PHASES, UNITS
from ddr_escape.sim._strategies import OptimalEvader, OptimalPursuer

GAME = Game.paper()


def _world(x, y, theta=math.pi / 2):
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, theta)
    return (float(xp), float(yp), 0.0, 0.0, theta)


def _same(a: SimulationResult, b: SimulationResult) -> None:
    """Bit-for-bit equality of every field."""
    for name in ("times", "states", "reduced", "controls", "switch_times"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype, name
        assert x.tobytes() == y.tobytes(), name  # bit for bit, NaN included
    for name in ("phases", "regions", "escape_time", "escape_angle", "escape_on_usable_part",
                 "evader", "pursuer", "method", "control_period", "max_time"):
        assert getattr(a, name) == getattr(b, name), name
    assert a.game.as_dict() == b.game.as_dict()
    assert json.dumps(a.to_dict()["extra"]) == json.dumps(b.to_dict()["extra"])


PLAYS = {
    "exact": lambda: simulate(GAME, _world(1.2, 0.5)),
    "sampled": lambda: simulate(GAME, _world(0.3, -1.1), "flee", "chase", control_period=0.05),
    "continuous": lambda: simulate(GAME, _world(1.5, 0.3), OptimalEvader(GAME),
                                   OptimalPursuer(GAME, "lower")),
    "no escape": lambda: simulate(GAME, _world(0.5, 0.5), "straight", "chase", max_time=0.7),
    "escaped at start": lambda: simulate(GAME, _world(3.0, 1.0)),
}


@pytest.mark.parametrize("kind", list(PLAYS))
def test_json_and_npz_round_trip_exactly(kind, tmp_path):
    res = PLAYS[kind]()
    _same(res, SimulationResult.from_json(res.to_json()))
    res.to_json(tmp_path / "r.json")
    _same(res, SimulationResult.from_json(tmp_path / "r.json"))
    res.to_npz(tmp_path / "r.npz")
    _same(res, SimulationResult.from_npz(tmp_path / "r.npz"))
    json.loads((tmp_path / "r.json").read_text(), parse_constant=pytest.fail)  # standard JSON


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=4,
                max_size=4))
def test_json_keeps_any_float_bit_for_bit(values):
    res = simulate(GAME, _world(1.2, 0.5), samples=2)
    controls = res.controls.copy()
    controls[0] = values
    object.__setattr__(res, "controls", controls)
    back = SimulationResult.from_json(res.to_json())
    np.testing.assert_array_equal(back.controls, controls)  # NaN == NaN here
    real = ~np.isnan(controls)  # NaN reads back as NaN (JSON null); the rest bit for bit
    assert back.controls[real].tobytes() == controls[real].tobytes()


def test_files_carry_units_and_the_game(tmp_path):
    game = Game(2.0, 0.5, 0.25, 1.5)
    res = simulate(game, _world(0.5, 0.4))
    res.to_csv(tmp_path / "r.csv")
    text = (tmp_path / "r.csv").read_text()
    comments = [ln for ln in text.splitlines() if ln.startswith("#")]
    assert "evader_speed=2.0 m/s" in comments[1] and "half_axle=0.25 m" in comments[1]
    assert "# units: t s;" in text and "u1 m/s" in text
    lines = [ln for ln in text.splitlines() if not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    assert [float(r["t"]) for r in rows] == res.times.tolist()  # repr floats: exact
    assert [r["region"] for r in rows] == list(res.regions)
    assert [r["phase"] for r in rows] == list(res.phases)
    d = json.loads(res.to_json())
    assert d["format"] == FORMAT and d["units"] == UNITS and d["game"] == game.as_dict()
    res.to_npz(tmp_path / "r.npz")
    with np.load(tmp_path / "r.npz") as z:
        assert json.loads(str(z["metadata"]))["game"] == game.as_dict()


def test_repr_is_one_short_line():
    text = repr(simulate(GAME, _world(1.2, 0.5), samples=1000))
    assert "\n" not in text and len(text) < 200
    assert "escape_time=" in text and "optimal vs optimal" in text and "V_d=0.6" in text


def test_phases_come_from_the_applied_controls():
    # the robot never turns: no "rotation", although the states lie in the rotation region
    res = simulate(GAME, _world(1.5, 0.4), "straight", "stationary")
    assert set(res.phases) == {"translation"}
    assert "rotation" in res.regions
    assert set(res.phases) <= set(PHASES)
    # the optimal play rotates, then translates; the regions column is the partition's
    opt = simulate(GAME, _world(1.5, 0.4))
    first = opt.phases.index("translation")
    assert set(opt.phases[:first]) == {"rotation"} and set(opt.phases[first:]) == {"translation"}
    assert opt.times[first] == pytest.approx(float(GAME.solve(1.5, 0.4).rotation_time), abs=1e-12)
    # an arc is "turning"
    arc = simulate(GAME, _world(1.5, 0.4), lambda t, s: (0.2, 0.9), "stationary", max_time=1.0)
    assert set(arc.phases) == {"turning"}
    assert simulate(GAME, _world(3.0, 0.0)).phases == ("escaped",)

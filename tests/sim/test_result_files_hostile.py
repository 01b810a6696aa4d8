"""Hostile result files (issue 23, item 4): every corrupt JSON or NPZ is a ValueError naming
the field, never another exception and never a result that loads silently corrupt."""

from __future__ import annotations

import io
import json
import math
import zipfile

import numpy as np
import pytest

from ddr_escape import Game, SimulationResult, simulate
from ddr_escape.model._frames import reduced_to_realistic


@pytest.fixture(scope="module")
def play() -> SimulationResult:
    xp, yp = reduced_to_realistic(1.2, 0.5, 0.0, 0.0, math.pi / 2)
    return simulate(Game.paper(), (float(xp), float(yp), 0.0, 0.0, math.pi / 2))


def _json_with(play: SimulationResult, **changes) -> str:
    d = play.to_dict()
    for key, value in changes.items():
        if value is KeyError:
            del d[key]
        else:
            d[key] = value
    return json.dumps(d)


@pytest.mark.parametrize("text, match", [
    ("[]", "must be a JSON object|format"),
    ("null", "format"),
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ("{" + '"a":' * 3, "not valid JSON"),
])
def test_json_that_is_not_a_result_object(text, match, tmp_path):
    path = tmp_path / "r.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        SimulationResult.from_json(path)


@pytest.mark.parametrize("field", ["times", "states", "phases", "game", "escape_time",
                                   "evader", "method", "max_time", "escape_on_usable_part"])
def test_a_missing_field_is_named(play, field):
    with pytest.raises(ValueError, match=f"'{field}'"):
        SimulationResult.from_json(_json_with(play, **{field: KeyError}))


def test_escape_time_beyond_a_float_is_named(play):
    text = _json_with(play).replace(f'"escape_time": {play.escape_time!r}',
                                    '"escape_time": 1' + "0" * 400)
    assert "0" * 400 in text
    with pytest.raises(ValueError, match="'escape_time'.*range of a float"):
        SimulationResult.from_json(text)


@pytest.mark.parametrize("changes, field", [
    (lambda d: {"states": d["states"][:-1]}, "states"),  # states shorter than times
    (lambda d: {"times": [None] + d["times"][1:]}, "times"),  # a NaN time
    (lambda d: {"times": d["times"][::-1]}, "times"),  # decreasing times
    (lambda d: {"controls": [[1, 2]] * len(d["times"])}, "controls"),
    (lambda d: {"reduced": "x"}, "reduced"),
    (lambda d: {"times": [[1.0, "a"]]}, "times"),
    (lambda d: {"phases": ["flying"] * len(d["times"])}, "phases"),
    (lambda d: {"phases": d["phases"][:-1]}, "phases"),
    (lambda d: {"regions": ["primary"]}, "regions"),
    (lambda d: {"escape_time": "soon"}, "escape_time"),
    (lambda d: {"escape_time": -1.0}, "escape_time"),
    (lambda d: {"escape_angle": "Infinity"}, "escape_angle"),
    (lambda d: {"control_period": 0.0}, "control_period"),
    (lambda d: {"max_time": None}, "max_time"),
    (lambda d: {"method": "warp"}, "method"),
    (lambda d: {"evader": 3}, "evader"),
    (lambda d: {"escape_on_usable_part": "yes"}, "escape_on_usable_part"),
    (lambda d: {"extra": []}, "extra"),
    (lambda d: {"game": {"evader_speed": 1.0}}, "game"),
    (lambda d: {"game": {**d["game"], "pursuer_speed": 5.0}}, "game"),
    (lambda d: {"game": {**d["game"], "half_axle": True}}, "game"),
])
def test_a_corrupt_field_is_named(play, changes, field):
    text = _json_with(play, **changes(play.to_dict()))
    with pytest.raises(ValueError, match=f"'{field}[.']"):
        SimulationResult.from_json(text)


def _npz(play: SimulationResult, tmp_path, **arrays) -> str:
    path = tmp_path / "r.npz"
    play.to_npz(path)
    with np.load(path) as data:
        content = {k: data[k] for k in data.files}
    for key, value in arrays.items():
        if value is KeyError:
            del content[key]
        else:
            content[key] = value
    np.savez(path, **content)
    return str(path)


def test_npz_arrays_of_different_lengths(play, tmp_path):
    path = _npz(play, tmp_path, reduced=play.reduced[:-1])
    with pytest.raises(ValueError, match="'reduced'"):
        SimulationResult.from_npz(path)


@pytest.mark.parametrize("name", ["times", "metadata", "phases"])
def test_npz_missing_array(play, tmp_path, name):
    with pytest.raises(ValueError, match=f"'{name}'"):
        SimulationResult.from_npz(_npz(play, tmp_path, **{name: KeyError}))


def test_npz_with_nan_times_or_text_where_numbers_go(play, tmp_path):
    times = play.times.copy()
    times[1] = np.nan
    with pytest.raises(ValueError, match="'times'"):
        SimulationResult.from_npz(_npz(play, tmp_path, times=times))
    with pytest.raises(ValueError, match="'states'.*real numbers"):
        SimulationResult.from_npz(_npz(play, tmp_path, states=np.array(["a", "b"])))
    with pytest.raises(ValueError, match="'metadata'"):
        SimulationResult.from_npz(_npz(play, tmp_path, metadata=np.array("[" * 100_000)))


@pytest.mark.parametrize("content", [b"", b"not a zip at all", b"PK\x03\x04" + b"\0" * 40])
def test_npz_that_is_not_a_zip(tmp_path, content):
    path = tmp_path / "bad.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match="not a valid .npz"):
        SimulationResult.from_npz(path)


def test_a_truncated_npz(play, tmp_path):
    path = tmp_path / "r.npz"
    play.to_npz(path)
    whole = path.read_bytes()
    for cut in (len(whole) // 3, len(whole) - 30):
        path.write_bytes(whole[:cut])
        with pytest.raises(ValueError):
            SimulationResult.from_npz(path)


def test_a_pickled_object_array_is_refused_unread(play, tmp_path):
    path = _npz(play, tmp_path, extra_object=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ValueError, match="extra_object.*dtype object"):
        SimulationResult.from_npz(path)


def test_a_header_that_lies_about_its_shape(play, tmp_path):
    """A member whose header claims 10^11 rows is refused before anything is allocated."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buf, {"descr": "<f8", "fortran_order": False, "shape": (10**11, 5)})
    path = _npz(play, tmp_path)
    with zipfile.ZipFile(path, "a") as zf:
        zf.writestr("liar.npy", buf.getvalue() + b"\0" * 64)
    with pytest.raises(ValueError, match="liar.*header claims shape"):
        SimulationResult.from_npz(path)

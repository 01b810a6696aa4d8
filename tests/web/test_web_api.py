"""The explorer's HTTP API, on a real server on a free loopback port: answers and refusals.

Every number must be the library's own (``Game.value`` to 1e-12, the simulator's
escape time, the partition's polygons); every bad request must answer 4xx with a
JSON message naming the parameter, never 500 and never a hang.
"""

from __future__ import annotations

import base64
import http.client
import json
import math
import tomllib
import urllib.parse
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ddr_escape import EVADER_STRATEGIES, PURSUER_STRATEGIES, Game
from ddr_escape.model._frames import reduced_to_realistic
from ddr_escape.sim._simulator import simulate
from ddr_escape.solution._feedback import feedback
from ddr_escape.solution._regions import region_polygons
from ddr_escape.solution._value import Region
from ddr_escape.web import _api as web_api
from ddr_escape.web import serve_in_thread
from ddr_escape.web._api import play_horizon
from ddr_escape.web._query import MAX_HEATMAP
from ddr_escape.web._server import STATIC_FILES

ROOT = Path(__file__).resolve().parents[2]
GAMES = {
    "paper": Game(1.0, 0.6, 1.0, 2.0),
    "slow_pursuer": Game(2.0, 0.2, 0.5, 3.0),
    "fast_pursuer": Game(1.0, 0.95, 1.0, 1.2),
    "still": Game(1.0, 0.0, 1.0, 4.0),
}


@pytest.fixture(scope="module")
def server():
    srv, thread = serve_in_thread("127.0.0.1", 0)
    yield srv
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=10)
    assert srv.failures == 0  # no request ended in an internal error


def request(server, path: str, params: dict | None = None, method: str = "GET"):
    """(status, headers, body as JSON or bytes) of one request."""
    host, port = server.server_address[:2]
    if params:
        path = f"{path}?{urllib.parse.urlencode(params)}"
    conn = http.client.HTTPConnection(host, port, timeout=30)
    try:
        conn.request(method, path)
        resp = conn.getresponse()
        body = resp.read()
        headers = {k.lower(): v for k, v in resp.getheaders()}
    finally:
        conn.close()
    if headers.get("content-type", "").startswith("application/json"):
        return resp.status, headers, json.loads(body)
    return resp.status, headers, body


def game_params(game: Game) -> dict[str, str]:
    return {name: repr(v) for name, v in game.as_dict().items()}


def points_in_disk(game: Game, n: int, seed: int) -> list[tuple[float, float]]:
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.uniform(0, 0.999, n))
    a = rng.uniform(0, 2 * np.pi, n)
    return [(float(x), float(y)) for x, y in zip(r * np.sin(a), r * np.cos(a), strict=True)]


# ---------------------------------------------------------------------- good requests
def test_config_lists_the_library_defaults_and_strategies(server):
    status, headers, data = request(server, "/api/config")
    assert status == 200 and headers["cache-control"] == "no-store"
    assert data["evader_strategies"] == list(EVADER_STRATEGIES)
    assert data["pursuer_strategies"] == list(PURSUER_STRATEGIES)
    assert data["game"] == Game.paper().as_dict()
    assert data["colors"]["primary"] == "#7fa7dc" and data["colors"]["transition"] == "#ff0000"
    assert data["max_heatmap"] == MAX_HEATMAP


@pytest.mark.parametrize("name", list(GAMES))
def test_solve_equals_the_library(server, name):
    game = GAMES[name]
    for x, y in points_in_disk(game, 25, seed=len(name)):
        status, headers, data = request(server, "/api/solve",
                                        {"x": repr(x), "y": repr(y), **game_params(game)})
        assert status == 200, data
        assert "app;dur=" in headers["server-timing"]
        sol = game.solve(x, y)
        assert data["value"] == pytest.approx(float(game.value(x, y)), rel=1e-12, abs=1e-12)
        assert data["region"] == Region(int(sol.region)).name.lower()
        assert data["terminal_angle"] == pytest.approx(float(sol.terminal_angle), abs=1e-12)
        u1, u2, v1, v2 = (float(c) for c in feedback(game, x, y))
        assert data["evader_control"] == pytest.approx([u1, u2], abs=1e-12)
        assert data["pursuer_control"] == pytest.approx([v1, v2], abs=1e-12)
        assert data["game"] == game.as_dict()


def test_solve_by_ratios_is_the_game_of_the_ratios(server):
    status, _, data = request(server, "/api/solve", {"x": "1.1", "y": "-0.4", "rho_v": "0.3",
                                                     "rho_l": "4"})
    assert status == 200
    game = Game.from_ratios(0.3, 4.0)
    assert data["game"] == pytest.approx(game.as_dict())
    assert data["value"] == pytest.approx(float(game.value(1.1, -0.4)), rel=1e-12)


def test_the_optimal_play_escapes_at_the_value(server):
    game = GAMES["paper"]
    status, _, data = request(server, "/api/play", {"x": "1.7", "y": "0.3"})
    assert status == 200
    value = float(game.value(1.7, 0.3))
    assert data["value"] == pytest.approx(value, rel=1e-12)
    assert data["escape_time"] == pytest.approx(value, rel=1e-9)
    assert abs(data["difference"]) < 1e-9
    assert data["method"] == "exact" and data["escaped"] is True
    assert data["times"][0] == 0 and data["times"][-1] == pytest.approx(data["escape_time"])
    xp, yp = reduced_to_realistic(1.7, 0.3, 0.0, 0.0, math.pi / 2)
    assert data["states"][0] == pytest.approx([float(xp), float(yp), 0.0, 0.0, math.pi / 2])
    assert data["reduced"][0] == pytest.approx([1.7, 0.3])
    assert len(data["rotating"]) == len(data["times"])
    assert data["rotating"][0] is True and data["rotating"][-1] is False  # rotation first


def reference_play(game, x, y, evader, pursuer, **kwargs):
    xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, math.pi / 2)
    horizon = play_horizon(game, float(game.value(x, y)))
    return simulate(game, (float(xp), float(yp), 0.0, 0.0, math.pi / 2), evader=evader,
                    pursuer=pursuer, max_time=horizon, **kwargs)


@pytest.mark.parametrize(("evader", "pursuer"), [("flee", "optimal"), ("optimal", "chase"),
                                                 ("straight", "stationary")])
def test_other_plays_are_the_simulators(server, evader, pursuer):
    game = GAMES["paper"]
    status, _, data = request(server, "/api/play", {"x": "1.0", "y": "-0.5", "evader": evader,
                                                    "pursuer": pursuer})
    assert status == 200
    assert data["method"] == "continuous" and data["control_period"] is None
    ref = reference_play(game, 1.0, -0.5, evader, pursuer)
    assert data["escape_time"] == pytest.approx(ref.escape_time, rel=1e-12)
    assert data["max_time"] == pytest.approx(play_horizon(game, float(game.value(1.0, -0.5))))
    value = float(game.value(1.0, -0.5))
    assert data["difference"] == pytest.approx(ref.escape_time - value, rel=1e-9, abs=1e-12)
    if pursuer == "optimal":
        assert data["difference"] > -1e-9  # no evader beats the optimal pursuer
    if evader == "optimal":
        assert data["difference"] < 1e-9  # no pursuer delays the optimal evader
    assert (data["evader"], data["pursuer"]) == (evader, pursuer)


def test_a_play_is_limited_in_work_not_in_time(server, monkeypatch):
    """The same request gives the same answer on any machine: a 422 only beyond the steps."""
    game = GAMES["paper"]
    params = {"x": "1.0", "y": "-0.5", "evader": "flee", "pursuer": "chase"}
    status, _, first = request(server, "/api/play", params)
    assert status == 200 and first["method"] == "continuous"
    ref = reference_play(game, 1.0, -0.5, "flee", "chase", max_steps=web_api.MAX_SERVER_STEPS)
    assert first["escape_time"] == ref.escape_time  # bit for bit: no clock decides anything
    status, _, again = request(server, "/api/play", params)
    assert again["escape_time"] == first["escape_time"]
    monkeypatch.setattr(web_api, "MAX_SERVER_STEPS", 20)
    status, _, data = request(server, "/api/play", params)
    assert status == 422 and data["parameter"] == "evader" and "20 steps" in data["error"]
    # optimal against optimal is exact and takes no steps of the continuous method
    status, _, data = request(server, "/api/play", {"x": "1.0", "y": "-0.5"})
    assert status == 200 and data["method"] == "exact"


@pytest.mark.parametrize(
    ("params", "parameter"),
    [({"rho_v": "0.999999"}, "rho_v"),
     ({"pursuer_speed": "0.999999"}, "pursuer_speed"),
     ({"rho_v": "0.999", "evader": "flee"}, "rho_v")],
)
def test_a_play_too_long_to_simulate_is_a_422_but_its_value_is_served(server, params,
                                                                       parameter):
    state = {"x": "0.6", "y": "0.4"}
    status, _, data = request(server, "/api/play", {**state, **params})
    assert status == 422 and data["parameter"] == parameter
    assert f"at most {web_api.MAX_PLAY_LENGTH:g} r_d" in data["error"]
    params.pop("evader", None)
    status, _, data = request(server, "/api/solve", {**state, **params})
    assert status == 200
    game = Game(1.0, 0.999999 if "0.999999" in params.values() else 0.999, 1.0, 2.0)
    assert data["value"] == pytest.approx(float(game.value(0.6, 0.4)), rel=1e-12)


def test_the_422_of_a_long_play_prints_the_ratio_it_was_given(server):
    """Issue 23: with .6g, rho_v = 0.9999999 read "rho_v = 1 nears 1"."""
    status, _, data = request(server, "/api/play", {"x": "0.6", "y": "0.4",
                                                    "rho_v": "0.9999999"})
    assert status == 422 and data["parameter"] == "rho_v"
    assert "rho_v = 0.9999999 nears 1" in data["error"], data


def test_a_play_the_simulator_refuses_names_a_query_parameter(server, monkeypatch):
    """Issue 23: the audit's 400 named the simulator's ``max_time``, with parameter null."""
    params = {"x": "1.99999", "y": "0", "rho_l": "1000000", "evader": "straight",
              "pursuer": "stationary"}
    status, _, data = request(server, "/api/play", params)
    assert status == 200 or (status == 422 and data["parameter"] in params), data
    assert "max_time" not in json.dumps(data.get("error", ""))
    # without the API's own bound on the length of a play, the simulator refuses the
    # horizon (more than MAX_PLAY_STEPS steps): a 422 in the API's terms still
    monkeypatch.setattr(web_api, "MAX_PLAY_LENGTH", 1e300)
    for extra in ({"rho_v": "0.9999999"}, {"pursuer_speed": "0.9999999"}):
        query = {"x": "0.6", "y": "0.4", "evader": "straight", "pursuer": "stationary", **extra}
        status, _, data = request(server, "/api/play", query)
        assert status == 422 and data["parameter"] == next(iter(extra)), data
        assert "max_time" not in data["error"] and "nears 1" in data["error"]


@pytest.mark.parametrize("name", ["paper", "still"])
def test_partition_is_the_librarys_geometry(server, name):
    game = GAMES[name]
    status, _, data = request(server, "/api/partition", game_params(game))
    assert status == 200
    ref = region_polygons(game, 200)
    for region, polys in ref.items():
        assert len(data["polygons"][region]) == len(polys)
        for got, (px, py) in zip(data["polygons"][region], polys, strict=True):
            assert np.array_equal(got["x"], px) and np.array_equal(got["y"], py)
    assert np.allclose(data["usable_part"], game.usable_part(), rtol=0, atol=1e-15)
    fractions = data["fractions"]
    assert fractions["rotation"] + fractions["primary"] == pytest.approx(1.0)
    assert (len(data["transition"]) == 0) == (len(ref["rotation"]) == 0)


def test_heatmap_is_the_value_at_the_cell_centres(server):
    game = GAMES["paper"]
    n = 37
    status, _, data = request(server, "/api/heatmap", {"n": str(n)})
    assert status == 200 and data["n"] == n
    values = np.frombuffer(base64.b64decode(data["values"]), dtype="<f4").reshape(n, n)
    r = game.detection_radius
    centres = -r + (np.arange(n) + 0.5) * 2 * r / n
    x, y = np.meshgrid(centres, centres[::-1])
    inside = np.hypot(x, y) < r
    assert np.all(np.isnan(values[~inside]))
    ref = game.value(x[inside], y[inside])
    assert np.allclose(values[inside], ref, rtol=1e-6, atol=0)  # float32 of the exact value
    assert data["vmax"] == pytest.approx(float(ref.max()))


def test_the_largest_heatmap_is_served(server):
    status, _, data = request(server, "/api/heatmap", {"n": str(MAX_HEATMAP), "rho_v": "0.5"})
    assert status == 200
    assert len(base64.b64decode(data["values"])) == 4 * MAX_HEATMAP**2


def test_the_page_and_its_files_are_served_from_the_package(server):
    status, headers, body = request(server, "/?x=1.7&y=0.3")
    assert status == 200 and headers["content-type"].startswith("text/html")
    assert "default-src 'none'" in headers["content-security-policy"]
    html = body.decode("utf-8")
    for name, content_type in STATIC_FILES.items():
        status, headers, data = request(server, f"/static/{name}")
        assert status == 200 and headers["content-type"] == content_type
        text = data.decode("utf-8")
        # offline: no address outside the server (the SVG's namespace is not a request)
        assert "http://" not in text.replace('xmlns="http://www.w3.org/2000/svg"', ""), name
        assert "https://" not in text and "//cdn" not in text, name
    assert 'id="value"' in html and 'id="region"' in html
    assert request(server, "/favicon.ico")[0] == 204


def test_the_wheel_ships_the_static_files():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    patterns = config["tool"]["setuptools"]["package-data"]["ddr_escape"]
    static = ROOT / "src" / "ddr_escape" / "web" / "static"
    shipped = {p.name for pattern in patterns for p in (ROOT / "src" / "ddr_escape").glob(pattern)
               if p.parent == static}
    assert set(STATIC_FILES) <= shipped
    assert {p.name for p in static.iterdir()} == set(STATIC_FILES)  # and nothing unserved


# ---------------------------------------------------------------------- bad requests
BAD = [
    ("/api/solve", {"x": "abc", "y": "0"}, "x", "must be a number"),
    ("/api/solve", {"x": "nan", "y": "0"}, "x", "finite"),
    ("/api/solve", {"x": "0", "y": "inf"}, "y", "finite"),
    ("/api/solve", {"x": "", "y": "0"}, "x", "must be a number"),
    ("/api/solve", {"y": "0"}, "x", "required"),
    ("/api/solve", {"x": "3", "y": "0"}, "x", "inside the detection region"),
    ("/api/solve", {"x": "2", "y": "0"}, "x", "inside the detection region"),
    ("/api/solve", {"x": "1e308", "y": "1e308"}, "x", "inside the detection region"),
    ("/api/solve", {"x": "0", "y": "0", "pursuer_speed": "1.5"}, "pursuer_speed",
     "pursuer_speed must be < evader_speed"),
    ("/api/solve", {"x": "0", "y": "0", "evader_speed": "-1"}, "evader_speed", "> 0"),
    ("/api/solve", {"x": "0", "y": "0", "detection_radius": "0.5"}, "detection_radius",
     "> half_axle"),
    ("/api/solve", {"x": "0", "y": "0", "rho_v": "1"}, "rho_v", "rho_v must be in [0, 1)"),
    ("/api/solve", {"x": "0", "y": "0", "rho_l": "0.9"}, "rho_l", "rho_l must be > 1"),
    ("/api/solve", {"x": "0", "y": "0", "rho_v": "0.5", "pursuer_speed": "0.5"}, "rho_v",
     "not both"),
    ("/api/solve", {"x": "0", "y": "0", "speed": "1"}, "speed", "unknown parameter"),
    ("/api/solve", {"x": "0", "y": "0", "dispersal": "middle"}, "dispersal", "upper"),
    ("/api/solve", {"x": "1" * 65, "y": "0"}, "x", "at most 64 characters"),
    ("/api/play", {"x": "1", "y": "0", "evader": "teleport"}, "evader", "optimal, flee"),
    ("/api/play", {"x": "1", "y": "0", "pursuer": "OPTIMAL"}, "pursuer", "optimal, chase"),
    ("/api/play", {"x": "1", "y": "0", "samples": "100000"}, "samples", "whole number"),
    ("/api/heatmap", {"n": str(MAX_HEATMAP + 1)}, "n", f"[2, {MAX_HEATMAP}]"),
    ("/api/heatmap", {"n": "1e3"}, "n", "whole number"),
    ("/api/heatmap", {"n": "-5"}, "n", "whole number"),
    # issue 23: float() and int() read other scripts' digits and underscores; the API does not
    ("/api/heatmap", {"n": "\u0663\u0663"}, "n", "whole number"),
    ("/api/heatmap", {"n": "1_0"}, "n", "whole number"),
    ("/api/solve", {"x": "1_0", "y": "0"}, "x", "must be a number"),
    ("/api/solve", {"x": "\u0663", "y": "0"}, "x", "must be a number"),
    ("/api/solve", {"x": "0", "y": "\uff11"}, "y", "must be a number"),  # a full-width 1
    ("/api/solve", {"x": "0x1", "y": "0"}, "x", "must be a number"),
    ("/api/solve", {"x": "2.0000001", "y": "0"}, "x", "2.0000001 m >= r_d = 2.0 m"),
    ("/api/partition", {"rho_v": "0.99999999999"}, "rho_v", "supported range"),
    ("/api/partition", {"half_axle": "1e60", "detection_radius": "2e60"}, "half_axle",
     "supported range"),
]


@pytest.mark.parametrize(("path", "params", "parameter", "words"), BAD)
def test_bad_input_is_a_400_naming_the_parameter(server, path, params, parameter, words):
    status, headers, data = request(server, path, params)
    assert status == 400, data
    assert headers["content-type"].startswith("application/json")
    assert data["parameter"] == parameter, data
    assert words in data["error"], data
    assert data["status"] == 400


def test_a_repeated_parameter_is_refused(server):
    status, _, data = request(server, "/api/solve?x=1&x=2&y=0")
    assert status == 400 and data["parameter"] == "x" and "once" in data["error"]


def test_wrong_paths_methods_and_sizes(server):
    status, _, data = request(server, "/api/nothing")
    assert status == 404 and "/api/solve" in data["error"]
    assert request(server, "/static/../server.py")[0] == 404
    assert request(server, "/static/%2e%2e/api.py")[0] == 404
    assert request(server, "/static/")[0] == 404
    status, headers, data = request(server, "/api/solve?x=1&y=0", method="POST")
    assert status == 405 and headers["allow"] == "GET" and "GET" in data["error"]
    assert request(server, "/", method="DELETE")[0] == 405
    status, _, data = request(server, "/api/solve?x=1&y=0&" + "a=1&" * 2000)
    assert status == 414 and "query string" in data["error"]
    status, _, data = request(server, "/api/solve?" + "&".join(f"k{i}=1" for i in range(70)))
    assert status == 400 and "too many" in data["error"]


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    name=st.sampled_from(["x", "y", "evader_speed", "pursuer_speed", "half_axle",
                          "detection_radius", "rho_v", "rho_l", "n", "evader", "samples"]),
    text=st.one_of(st.text(max_size=20), st.floats().map(repr), st.integers().map(str)),
    path=st.sampled_from(["/api/solve", "/api/play", "/api/heatmap", "/api/partition"]),
)
def test_any_input_is_answered_with_200_or_a_4xx(server, name, text, path):
    params = {"x": "0.5", "y": "0.5"} if path in ("/api/solve", "/api/play") else {}
    params[name] = text
    status, _, data = request(server, path, params)
    assert status in (200, 400), (status, data)
    if status == 400:
        assert data["error"] and isinstance(data["error"], str)


# ---------------------------------------------------------------------- load
def test_200_concurrent_value_requests_are_all_answered_correctly(server):
    game = GAMES["paper"]
    states = points_in_disk(game, 200, seed=7)

    def one(state):
        x, y = state
        return request(server, "/api/solve", {"x": repr(x), "y": repr(y)})

    with ThreadPoolExecutor(max_workers=200) as pool:
        answers = list(pool.map(one, states))
    for (x, y), (status, _, data) in zip(states, answers, strict=True):
        assert status == 200
        assert data["value"] == pytest.approx(float(game.value(x, y)), rel=1e-12, abs=1e-12)

"""Tests of ddr_escape.characterization: region areas, baselines and the sweep (Sec. VI)."""

from __future__ import annotations

import csv
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath

from ddr_escape import Game, Region
from ddr_escape import characterization as ch
from ddr_escape.construction import switch_state, switch_state_derivative
from ddr_escape.value import rotation_range, solve

from parameter_sets import GAMES

RHO_V = st.floats(0.0, 0.97)
RHO_L = st.floats(1.02, 30.0)
FIG2 = [Game.from_ratios(rv, 4.0) for rv in (0.2, 0.4, 0.6, 0.8)]
FIG3 = [Game.from_ratios(0.0, rl) for rl in (2.0, 4.0, 6.0, 8.0)]


def uniform_disk(game: Game, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.random(n))
    t = 2 * np.pi * rng.random(n)
    return r * np.sin(t), r * np.cos(t)


def shoelace(x: np.ndarray, y: np.ndarray) -> float:
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


# ---------------------------------------------------------------------- geometry


@settings(max_examples=40, deadline=None)
@given(RHO_V, RHO_L)
def test_switch_state_derivative_is_the_derivative_of_the_transition_surface(rho_v, rho_l):
    game = Game.from_ratios(rho_v, rho_l)
    s_c, s_d = rotation_range(game)
    s = np.linspace(s_c, s_d, 9)[1:-1]
    if s.size == 0 or s_d - s_c < 1e-6:
        return
    h = 1e-6 * (s_d - s_c)
    xp, yp = switch_state(game, s + h)
    xm, ym = switch_state(game, s - h)
    dx, dy = switch_state_derivative(game, s)
    scale = game.detection_radius / min(1.0, float(np.min(np.sin(s))) ** 2)
    assert np.allclose((xp - xm) / (2 * h), dx, atol=1e-5 * scale)
    assert np.allclose((yp - ym) / (2 * h), dy, atol=1e-5 * scale)


@settings(max_examples=40, deadline=None)
@given(RHO_V, RHO_L)
def test_transition_surface_meets_the_axis_on_the_evader_circle(rho_v, rho_l):
    """y_s(s_c) = 0 gives r_d sin s = b (1 - ρ_v cos s), hence x_s(s_c) = b exactly."""
    game = Game.from_ratios(rho_v, rho_l, half_axle=0.7)
    s_c, _ = rotation_range(game)
    x, y = switch_state(game, s_c)
    assert x == pytest.approx(game.half_axle, rel=1e-9)
    assert abs(y) < 1e-9 * game.detection_radius


@pytest.mark.parametrize("game", FIG2 + FIG3 + list(GAMES.values()))
def test_polygons_partition_the_disk_and_match_the_exact_area(game):
    polys = ch.region_polygons(game, n=3000)
    disk = np.pi * game.detection_radius**2
    rot = sum(shoelace(*p) for p in polys["rotation"])
    prim = sum(shoelace(*p) for p in polys["primary"])
    # a polygon inscribed in the arcs loses O(n^-2) of the area
    assert rot + prim == pytest.approx(disk, rel=1e-5)
    assert rot == pytest.approx(4 * ch.rotation_area(game), rel=1e-5, abs=1e-9 * disk)
    for px, py in polys["rotation"] + polys["primary"]:
        assert np.all(np.hypot(px, py) <= game.detection_radius * (1 + 1e-12))


@pytest.mark.parametrize("game", FIG2 + FIG3 + list(GAMES.values()))
def test_region_fractions_agree_with_a_monte_carlo_count_of_solve(game):
    """N = 200 000 uniform states: the count's standard error is sqrt(p(1-p)/N) <= 1.2e-3.

    5 standard errors (plus 2e-5 for the states on the measure-zero surfaces) is a
    false-alarm rate below 1e-6 for a fixed seed; the exact value must be closer
    than 1e-3 anyway to pass for most games.
    """
    n = 200_000
    x, y = uniform_disk(game, n, seed=7)
    reg = solve(game, x, y).region
    frac = ch.region_fractions(game)
    assert frac["rotation"] + frac["primary"] == pytest.approx(1.0, abs=1e-15)
    p = frac["rotation"]
    count = np.mean(reg == Region.ROTATION)
    sigma = np.sqrt(p * (1 - p) / n)
    assert abs(count - p) <= 5 * sigma + 2e-5, (count, p, sigma)
    assert np.mean(np.isin(reg, (Region.PRIMARY, Region.ROTATION))) > 1 - 1e-4


@pytest.mark.parametrize("game", [FIG2[2], FIG3[1], GAMES["fast_region_small_l"]])
def test_points_in_the_golden_polygons_are_exactly_the_rotation_states(game):
    polys = ch.region_polygons(game, n=1500)
    x, y = uniform_disk(game, 30_000, seed=11)
    inside = np.zeros(x.size, dtype=bool)
    for px, py in polys["rotation"]:
        inside |= MplPath(np.column_stack([px, py])).contains_points(np.column_stack([x, y]))
    rot = solve(game, x, y).region == Region.ROTATION
    # only states within the polygon's chord error of the exact boundary may differ
    assert np.sum(inside != rot) <= 3


def test_region_fractions_of_the_paper_figures():
    """The values reported for Figs. 2-3 (regression, computed to 1e-12)."""
    fig2 = [ch.region_fractions(g)["rotation"] for g in FIG2]
    fig3 = [ch.region_fractions(g)["rotation"] for g in FIG3]
    assert fig2 == pytest.approx([0.381026, 0.434253, 0.497785, 0.575820], abs=1e-6)
    assert fig3 == pytest.approx([0.103930, 0.336427, 0.472194, 0.558521], abs=1e-6)
    assert Game.from_ratios(0.0, 4.0).region_fractions() == ch.region_fractions(FIG3[1])


def test_rotation_region_grows_with_rho_v_at_rho_l_4():
    """Sec. VI, Fig. 2: as the pursuer becomes faster the golden region becomes larger."""
    rvs = np.linspace(0.0, 0.95, 20)
    fr = [ch.region_fractions(Game.from_ratios(rv, 4.0))["rotation"] for rv in rvs]
    assert np.all(np.diff(fr) > 0)


def test_rotation_region_grows_with_rho_l_at_rho_v_0():
    """Sec. VI, Fig. 3: with a stationary region the golden region grows with ρ_l."""
    rls = np.linspace(1.05, 20.0, 20)
    fr = [ch.region_fractions(Game.from_ratios(0.0, rl))["rotation"] for rl in rls]
    assert np.all(np.diff(fr) > 0)


def test_usable_part_shrinks_as_rho_v_grows():
    rvs = np.linspace(0.0, 0.99, 30)
    fr = [ch.usable_fraction(Game.from_ratios(rv, 4.0)) for rv in rvs]
    assert fr[0] == pytest.approx(1.0)
    assert np.all(np.diff(fr) < 0)
    # it is the measure of the usable intervals of eq. (7)
    game = GAMES["paper"]
    total = sum(hi - lo for lo, hi in game.usable_part())
    assert ch.usable_fraction(game) == pytest.approx(total / (2 * np.pi), rel=1e-14)


# ---------------------------------------------------------------------- baselines


def _states(game: Game, data) -> tuple[float, float]:
    r = data.draw(st.floats(0.0, 0.999)) * game.detection_radius
    beta = data.draw(st.floats(-np.pi, np.pi))
    return r * np.sin(beta), r * np.cos(beta)


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(list(GAMES)), st.data())
def test_baselines_never_beat_optimal_play(name, data):
    """The baselines face the pursuer's best response, which does at least as well as V."""
    game = GAMES[name]
    x, y = _states(game, data)
    v = float(game.value(x, y))
    tol = 1e-9 * (1 + v)
    assert float(ch.straight_time(game, x, y)) >= v - tol
    assert float(ch.flee_time(game, x, y)) >= v - tol
    assert float(ch.flee_time(game, x, y, allow_reverse=True)) >= v - tol
    saved = ch.time_saved(game, x, y)
    assert float(saved["value"]) == v
    assert min(float(saved["flee"]), float(saved["straight"])) >= -tol


def test_straight_is_optimal_in_the_primary_region(game):
    x, y = uniform_disk(game, 20_000, seed=3)
    sol = solve(game, x, y)
    prim = sol.region == Region.PRIMARY
    t = ch.straight_time(game, x, y)
    assert np.allclose(t[prim], sol.value[prim], rtol=1e-10, atol=1e-12)
    # and strictly worse in the rotation region (the robot must turn to do better)
    rot = sol.region == Region.ROTATION
    assert np.all(t[rot] > sol.value[rot])


def test_straight_time_is_the_exit_time_against_a_pursuer_heading_at_the_exit_point(game):
    """The best response: run straight at e(T); the distance is r_d first at T."""
    x, y = uniform_disk(game, 200, seed=5)
    t_exit = ch.straight_time(game, x, y)
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    for xi, yi, ti in zip(x, y, t_exit, strict=True):
        e0 = np.array([-xi, -yi])  # evader relative to the centre's start (reduced frame)
        d = np.array([0.0, -1.0]) if yi >= 0 else np.array([0.0, 1.0])
        e_t = e0 + vr * ti * d
        assert np.linalg.norm(e_t) - vd * ti == pytest.approx(rd, abs=1e-9 * rd)
        ts = np.linspace(0.0, ti, 50)[:-1]
        p = vd * ts[:, None] * (e_t / np.linalg.norm(e_t))[None]  # at V_d toward e(T)
        gap = np.linalg.norm(e0[None] + vr * ts[:, None] * d[None] - p, axis=1)
        assert np.all(gap < rd * (1 + 1e-12))


def _flee_brute_force(game: Game, x: np.ndarray, y: np.ndarray, dt: float) -> np.ndarray:
    """Time-step the 1-D greedy best response: the centre runs along the flight ray.

    It moves at V_d but never passes the robot by r_d or more (that would let the
    robot out); the gap g = e - q is tracked until |g| >= r_d. Exact up to one step.
    """
    vr, vd, rd, b = game.evader_speed, game.pursuer_speed, game.detection_radius, game.half_axle
    r = np.hypot(x, y)
    t_r = np.where(r > 0, (np.pi - np.abs(np.arctan2(x, y))) * b / vr, 0.0)
    t = np.zeros_like(r)
    q = np.zeros_like(r)
    running = np.ones(r.shape, dtype=bool)
    k = 0
    while running.any():
        k += 1
        now = k * dt
        e = r + vr * np.maximum(0.0, now - t_r)
        q = np.where(running, np.minimum(q + vd * dt, e + rd * (1 - 1e-12)), q)
        out = running & (np.abs(e - q) >= rd)
        t = np.where(out, now, t)
        running &= ~out
    return t


@pytest.mark.parametrize("name", ["paper", "fast_region_small_l", "stationary"])
def test_flee_time_matches_a_time_stepped_best_response(name):
    game = GAMES[name]
    rng = np.random.default_rng(2)
    r = rng.uniform(0, 0.95, 8) * game.detection_radius
    beta = rng.uniform(-np.pi, np.pi, 8)
    # plus the centre just ahead: a half turn, during which a fast centre would pass the
    # robot by more than r_d if it did not hold back
    x = np.append(r * np.sin(beta), 0.0)
    y = np.append(r * np.cos(beta), 0.05 * game.detection_radius)
    dt = 5e-4
    assert np.allclose(ch.flee_time(game, x, y), _flee_brute_force(game, x, y, dt), atol=2 * dt)


def test_flee_special_states(game):
    vr, vd, rd = game.evader_speed, game.pursuer_speed, game.detection_radius
    # centre at the robot: flee at once
    assert float(ch.flee_time(game, 0.0, 0.0)) == pytest.approx(rd / (vr - vd), rel=1e-14)
    # centre straight behind: no turn, same as driving straight, which is optimal
    y = -0.5 * rd
    assert float(ch.flee_time(game, 0.0, y)) == pytest.approx(
        float(ch.straight_time(game, 0.0, y)), rel=1e-12
    )
    assert float(ch.flee_time(game, 0.0, y)) == pytest.approx(float(game.value(0.0, y)), rel=1e-9)
    # centre straight ahead: a half turn first, unless reversing is allowed
    t_half = np.pi * game.half_axle / vr
    ahead = float(ch.flee_time(game, 0.0, -y))
    assert ahead > float(ch.flee_time(game, 0.0, y)) + 0.99 * t_half * (vr - vd) / vr
    assert float(ch.flee_time(game, 0.0, -y, allow_reverse=True)) == pytest.approx(
        float(ch.flee_time(game, 0.0, y)), rel=1e-12
    )


def test_baselines_outside_and_invalid():
    game = GAMES["paper"]
    for f in (ch.straight_time, ch.flee_time):
        out = f(game, [3.0, np.nan, 0.0], [0.0, 0.0, np.inf])
        assert out[0] == 0.0 and np.isnan(out[1]) and np.isnan(out[2])
        assert f(game, np.zeros((2, 3)), 0.0).shape == (2, 3)
    with pytest.raises(ValueError):
        ch.straight_time(game, [1.0, 2.0], [1.0, 2.0, 3.0])


# ---------------------------------------------------------------------- sweep


def test_disk_samples_are_equal_area_and_cover_the_half_disk():
    game = GAMES["paper"]
    x, y = ch.disk_samples(game, 5000)
    assert 4500 <= x.size <= 5500
    assert np.all(x > 0) and np.all(np.hypot(x, y) < game.detection_radius)
    # mean of r² over the disk is r_d²/2 and the mean of y is 0
    assert np.mean(x * x + y * y) == pytest.approx(game.detection_radius**2 / 2, rel=1e-12)
    assert abs(np.mean(y)) < 1e-12
    with pytest.raises(ValueError):
        ch.disk_samples(game, 1)


def test_sweep_table():
    rvs, rls = [0.0, 0.3, 0.7], [2.0, 5.0]
    table = ch.sweep(rvs, rls, n_states=2000, progress=False)
    assert table.dtype.names == ch.SWEEP_COLUMNS
    assert table.shape == (6,)
    assert list(table["rho_v"]) == [0.0, 0.0, 0.3, 0.3, 0.7, 0.7]
    assert list(table["rho_l"]) == rls * 3
    for row in table:
        game = Game.from_ratios(row["rho_v"], row["rho_l"])
        assert row["rotation_fraction"] == ch.region_fractions(game)["rotation"]
        assert row["usable_fraction"] == pytest.approx(ch.usable_fraction(game))
        assert row["primary_fraction"] == pytest.approx(1 - row["rotation_fraction"])
        x, y = ch.disk_samples(game, 2000)
        saved = ch.time_saved(game, x, y)
        assert row["mean_saved_straight"] == pytest.approx(np.mean(saved["straight"]))
        assert row["max_saved_flee"] == pytest.approx(np.max(saved["flee"]))
        assert row["mean_value"] == pytest.approx(np.mean(saved["value"]))
        assert 0 <= row["mean_saved_straight"] <= row["max_saved_straight"]
        assert 0 <= row["mean_saved_flee"] <= row["max_saved_flee"]
    # the mean value of the stationary game grows with its radius
    assert table["mean_value"][1] > table["mean_value"][0]


def test_sweep_validates_its_grid():
    with pytest.raises(ValueError):
        ch.sweep([], [2.0])
    with pytest.raises(ValueError):
        ch.sweep([1.0], [2.0])
    with pytest.raises(ValueError):
        ch.sweep([0.1], [0.5])
    with pytest.raises(ValueError):
        ch.sweep([0.1], [2.0], n_states=1)


def test_sweep_progress_bar_and_its_fallback(monkeypatch, capsys):
    pytest.importorskip("tqdm")
    plain = ch.sweep([0.1, 0.2], [2.0], n_states=200, progress=False)
    shown = ch.sweep([0.1, 0.2], [2.0], n_states=200, progress=True)
    assert "sweep" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "tqdm", None)  # as if tqdm were not installed
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    silent = ch.sweep([0.1, 0.2], [2.0], n_states=200, progress=True)
    assert capsys.readouterr().err == ""
    assert np.array_equal(plain, shown) and np.array_equal(plain, silent)


def test_write_csv_round_trip(tmp_path):
    table = ch.sweep([0.0, 0.5], [3.0], n_states=500, progress=False)
    path = ch.write_csv(table, tmp_path / "sweep.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == ch.SWEEP_COLUMNS
    back = np.array([[float(v) for v in row] for row in rows[1:]])
    assert np.array_equal(back, np.array(table.tolist()))
    with pytest.raises(ValueError):
        ch.write_csv(np.zeros(3), tmp_path / "bad.csv")


def test_sweep_on_a_dask_cluster_gives_the_local_table():
    distributed = pytest.importorskip("dask.distributed")
    rvs, rls = [0.0, 0.4, 0.8], [1.5, 4.0]
    local = ch.sweep(rvs, rls, n_states=1000, progress=False)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = ch.sweep(rvs, rls, n_states=1000, progress=False, client=client)
    assert np.array_equal(local, remote)


def test_sweep_figures():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = ch.sweep([0.0, 0.5, 0.9], [2.0, 6.0], n_states=500, progress=False)
    figs = ch.sweep_figures(table)
    try:
        assert len(figs) == 3
        titles = [[ax.get_title() for ax in f.axes] for f in figs]
        assert "Rotation region (golden)" in titles[0]
        for fig in figs:
            panels = [ax for ax in fig.axes if ax.get_title()]
            assert len(panels) == 2 and all(len(ax.collections) == 1 for ax in panels)
        # the heatmap holds the table's values on the (ρ_v, ρ_l) grid
        mesh = figs[0].axes[0].collections[0]
        z = np.asarray(mesh.get_array()).reshape(3, 2)
        assert np.allclose(z, table["rotation_fraction"].reshape(3, 2))
    finally:
        for f in figs:
            plt.close(f)

"""Parameter sweeps: the table, its CSV, its validation, tqdm and Dask, the heatmaps."""

from __future__ import annotations

import csv
import sys

import numpy as np
import pytest

from ddr_escape import Game
from ddr_escape.analysis._baselines import disk_samples, time_saved
from ddr_escape.analysis._sweep import SWEEP_COLUMNS, sweep, write_csv
from ddr_escape.solution._regions import region_fractions, usable_fraction
from ddr_escape.viz._sweep_plots import sweep_figures

from parameter_sets import GAMES

# ---------------------------------------------------------------------- sweep


def test_disk_samples_are_equal_area_and_cover_the_half_disk():
    game = GAMES["paper"]
    x, y = disk_samples(game, 5000)
    assert 4500 <= x.size <= 5500
    assert np.all(x > 0) and np.all(np.hypot(x, y) < game.detection_radius)
    # mean of r² over the disk is r_d²/2 and the mean of y is 0
    assert np.mean(x * x + y * y) == pytest.approx(game.detection_radius**2 / 2, rel=1e-12)
    assert abs(np.mean(y)) < 1e-12
    with pytest.raises(ValueError):
        disk_samples(game, 1)


def test_sweep_table():
    rvs, rls = [0.0, 0.3, 0.7], [2.0, 5.0]
    table = sweep(rvs, rls, n_states=2000, progress=False)
    assert table.dtype.names == SWEEP_COLUMNS
    assert table.shape == (6,)
    assert list(table["rho_v"]) == [0.0, 0.0, 0.3, 0.3, 0.7, 0.7]
    assert list(table["rho_l"]) == rls * 3
    for row in table:
        game = Game.from_ratios(row["rho_v"], row["rho_l"])
        assert row["rotation_fraction"] == region_fractions(game)["rotation"]
        assert row["usable_fraction"] == pytest.approx(usable_fraction(game))
        assert row["primary_fraction"] == pytest.approx(1 - row["rotation_fraction"])
        x, y = disk_samples(game, 2000)
        saved = time_saved(game, x, y)
        assert row["mean_saved_straight"] == pytest.approx(np.mean(saved["straight"]))
        assert row["max_saved_flee"] == pytest.approx(np.max(saved["flee"]))
        assert row["mean_value"] == pytest.approx(np.mean(saved["value"]))
        assert 0 <= row["mean_saved_straight"] <= row["max_saved_straight"]
        assert 0 <= row["mean_saved_flee"] <= row["max_saved_flee"]
    # the mean value of the stationary game grows with its radius
    assert table["mean_value"][1] > table["mean_value"][0]


def test_sweep_validates_its_grid():
    with pytest.raises(ValueError):
        sweep([], [2.0])
    with pytest.raises(ValueError):
        sweep([1.0], [2.0])
    with pytest.raises(ValueError):
        sweep([0.1], [0.5])
    with pytest.raises(ValueError):
        sweep([0.1], [2.0], n_states=1)


def test_sweep_progress_bar_and_its_fallback(monkeypatch, capsys):
    pytest.importorskip("tqdm")
    plain = sweep([0.1, 0.2], [2.0], n_states=200, progress=False)
    shown = sweep([0.1, 0.2], [2.0], n_states=200, progress=True)
    assert "sweep" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "tqdm", None)  # as if tqdm were not installed
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    silent = sweep([0.1, 0.2], [2.0], n_states=200, progress=True)
    assert capsys.readouterr().err == ""
    assert np.array_equal(plain, shown) and np.array_equal(plain, silent)


def test_write_csv_round_trip(tmp_path):
    table = sweep([0.0, 0.5], [3.0], n_states=500, progress=False)
    path = write_csv(table, tmp_path / "sweep.csv")
    with path.open() as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == SWEEP_COLUMNS
    back = np.array([[float(v) for v in row] for row in rows[1:]])
    assert np.array_equal(back, np.array(table.tolist()))
    with pytest.raises(ValueError):
        write_csv(np.zeros(3), tmp_path / "bad.csv")


def test_sweep_on_a_dask_cluster_gives_the_local_table():
    distributed = pytest.importorskip("dask.distributed")
    rvs, rls = [0.0, 0.4, 0.8], [1.5, 4.0]
    local = sweep(rvs, rls, n_states=1000, progress=False)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = sweep(rvs, rls, n_states=1000, progress=False, client=client)
    assert np.array_equal(local, remote)


def test_sweep_figures():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = sweep([0.0, 0.5, 0.9], [2.0, 6.0], n_states=500, progress=False)
    figs = sweep_figures(table)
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

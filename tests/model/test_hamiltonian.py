"""Tests of ddr_escape.hamiltonian: eqs. (9)-(16) against brute force and finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from ddr_escape.model._hamiltonian import (
    costate_retro_rate,
    hamiltonian,
    minmax_hamiltonian,
    optimal_evader_controls,
    optimal_pursuer_controls,
    switching_functions,
)


def test_optimal_controls_solve_the_min_max_of_eq_11(game):
    rng = np.random.default_rng(2)
    vr = game.evader_speed
    grid = np.linspace(-vr, vr, 21)
    u1g, u2g = np.meshgrid(grid, grid)
    v2g = np.linspace(0, 2 * np.pi, 361)[:, None, None]
    for _ in range(20):
        x, y, lx, ly = rng.normal(size=4)
        u1, u2 = optimal_evader_controls(game, x, y, lx, ly)
        v1, v2 = optimal_pursuer_controls(game, lx, ly)
        h_star = hamiltonian(game, x, y, lx, ly, u1, u2, v1, v2)
        brute = hamiltonian(game, x, y, lx, ly, u1g, u2g, game.pursuer_speed, v2g)
        assert h_star == pytest.approx(brute.max(axis=0).min(), abs=1e-3)
        assert h_star == pytest.approx(minmax_hamiltonian(game, x, y, lx, ly), abs=1e-12)
        # saddle point: no unilateral deviation improves H for the deviating player
        assert h_star <= hamiltonian(game, x, y, lx, ly, u1g, u2g, v1, v2).min() + 1e-12
        h_dev = hamiltonian(game, x, y, lx, ly, u1, u2, game.pursuer_speed, v2g)
        assert h_star >= h_dev.max() - 1e-12


def test_switching_functions_are_twice_the_control_derivatives(game):
    x, y, lx, ly = 0.4, -1.3, 0.8, 0.35
    h = 1e-6
    base = dict(v1=game.pursuer_speed, v2=0.3)

    def ham(u1, u2):
        return hamiltonian(game, x, y, lx, ly, u1, u2, **base)

    d1 = (ham(h, 0.0) - ham(-h, 0.0)) / (2 * h)
    d2 = (ham(0.0, h) - ham(0.0, -h)) / (2 * h)
    s1, s2 = switching_functions(game, x, y, lx, ly)
    assert s1 == pytest.approx(2 * d1, abs=1e-8)
    assert s2 == pytest.approx(2 * d2, abs=1e-8)


def test_costate_equation_is_dH_dx(game):
    x, y, lx, ly = 0.4, -1.3, 0.8, 0.35
    u1, u2, v1, v2 = 0.2 * game.evader_speed, -0.7 * game.evader_speed, game.pursuer_speed, 2.0
    h = 1e-6
    dx = (hamiltonian(game, x + h, y, lx, ly, u1, u2, v1, v2)
          - hamiltonian(game, x - h, y, lx, ly, u1, u2, v1, v2)) / (2 * h)
    dy = (hamiltonian(game, x, y + h, lx, ly, u1, u2, v1, v2)
          - hamiltonian(game, x, y - h, lx, ly, u1, u2, v1, v2)) / (2 * h)
    rx, ry = costate_retro_rate(game, lx, ly, u1, u2)
    assert rx == pytest.approx(dx, abs=1e-8)
    assert ry == pytest.approx(dy, abs=1e-8)


def test_pursuer_moves_along_the_costate(game):
    v1, v2 = optimal_pursuer_controls(game, -0.6, -0.8)
    assert v1 == game.pursuer_speed
    assert (np.sin(v2), np.cos(v2)) == pytest.approx((-0.6, -0.8))

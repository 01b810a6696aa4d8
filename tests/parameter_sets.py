"""Parameter sets that every verification runs over (shared by the tests)."""

from __future__ import annotations

import numpy as np

from ddr_escape import Game

# rho_v = 0 (stationary region), near 1, small and large rho_l, and the paper's game.
GAMES = {
    "paper": Game(1.0, 0.6, 1.0, 2.0),
    "stationary": Game(1.0, 0.0, 1.0, 4.0),
    "stationary_small_l": Game(2.0, 0.0, 0.5, 0.6),
    "fast_region": Game(1.0, 0.95, 1.0, 3.0),
    "fast_region_small_l": Game(1.0, 0.9, 1.0, 1.05),
    "small_l": Game(1.5, 0.3, 1.0, 1.2),
    "large_l": Game(1.0, 0.5, 0.1, 20.0),
}


def uniform_disk(game: Game, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """n reduced states uniform by area in the disk of radius r_d, m."""
    rng = np.random.default_rng(seed)
    r = game.detection_radius * np.sqrt(rng.random(n))
    t = 2 * np.pi * rng.random(n)
    return r * np.sin(t), r * np.cos(t)


def world_starts(game: Game, n: int, seed: int, spread: float, pose_seed: int) -> np.ndarray:
    """n realistic starts (N, 5): reduced states uniform in the disk (:func:`uniform_disk`,
    ``seed``), evaders uniform in the square of half-side ``spread`` r_d, any heading (from
    ``pose_seed``)."""
    from ddr_escape.model._frames import reduced_to_realistic

    x, y = uniform_disk(game, n, seed)
    rng = np.random.default_rng(pose_seed)
    xe, ye = rng.uniform(-spread, spread, (2, n)) * game.detection_radius
    th = rng.uniform(-np.pi, np.pi, n)
    xp, yp = reduced_to_realistic(x, y, xe, ye, th)
    return np.column_stack([xp, yp, xe, ye, th])

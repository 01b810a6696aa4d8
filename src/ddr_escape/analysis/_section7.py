"""The paper's Section VII simulation: its game, its initial state and the play.

Parameters (Sec. VII): V_r^max = 1 m/s, V_d^max = 0.6 m/s, b = 1 m, r_d = 2 m,
terminal angle s = 0.3 rad. The paper's last snapshot (Fig. 6) is at 3.84 s.

**Initial state.** The trajectory ending at s = 0.3 rotates in place first
(τ_s = 3.2327 s < τ_i) and stops being optimal where it reaches the x-axis, the
dispersal surface, at retro time ``end_of_validity(game, 0.3)`` = 3.83666 s,
which rounds to the paper's 3.84 s. The play starts exactly there: at the reduced
state (x_0, 0) = ``retro_state(game, 0.3, τ_0)`` with τ_0 the end of validity and
y set to exactly 0. On the dispersal surface both mirror plays are optimal; the
``"upper"`` choice follows the s = 0.3 trajectory, rotation in place for
0.6039 s then backward translation, escaping at 3.83666 s. Starting at
τ_0 = 3.84 s instead would put the state 0.004 m past the x-axis, where the optimal
play heads for the mirror arc s = π - 0.3 and escapes sooner (3.8264 s): the
s = 0.3 characteristic is no longer optimal there, so that start does not
reproduce the paper's play.

The evader starts at the world origin heading +y (θ_e = π/2); the pursuer is
placed by :func:`ddr_escape.model.reduced_to_realistic` (eq. 2).

Figs. 4-6 of this play are drawn by :mod:`ddr_escape.viz._plays`.
"""

from __future__ import annotations

import numpy as np

from ..model._frames import reduced_to_realistic
from ..model._parameters import GameParameters
from ..sim._result import SimulationResult
from ..sim._simulator import simulate
from ..solution._construction import end_of_validity, retro_state

__all__ = [
    "PAPER_ESCAPE_TIME",
    "PAPER_TERMINAL_ANGLE",
    "paper_game",
    "paper_initial_reduced",
    "paper_initial_state",
    "paper_play",
]

PAPER_TERMINAL_ANGLE = 0.3
"""s of Sec. VII, rad."""
PAPER_ESCAPE_TIME = 3.84
"""The time of the paper's last snapshot (Fig. 6d), s."""


def paper_game() -> GameParameters:
    """The game of Sec. VII: V_r = 1 m/s, V_d = 0.6 m/s, b = 1 m, r_d = 2 m."""
    return GameParameters.paper()


def paper_initial_reduced() -> tuple[float, float]:
    """The reduced start (x_0, y_0) in m: on the dispersal surface, y_0 = 0.

    ``retro_state(game, 0.3, end_of_validity(game, 0.3))`` with y set to 0 (it is
    -2e-16 by rounding); see the module docstring.
    """
    game = paper_game()
    tau0 = float(end_of_validity(game, PAPER_TERMINAL_ANGLE))
    x0, _ = retro_state(game, PAPER_TERMINAL_ANGLE, tau0)
    return float(x0), 0.0


def paper_initial_state() -> np.ndarray:
    """Realistic start (x_p, y_p, x_e, y_e, θ_e) of Sec. VII: evader at the origin heading +y."""
    x0, y0 = paper_initial_reduced()
    xe, ye, th = 0.0, 0.0, np.pi / 2
    xp, yp = reduced_to_realistic(x0, y0, xe, ye, th)
    return np.array([float(xp), float(yp), xe, ye, th])


def paper_play(samples: int = 400) -> SimulationResult:
    """Optimal vs optimal from :func:`paper_initial_state` (exact integrator).

    Escapes at 3.83666 s (the paper: 3.84 s) at s = 0.3 rad.
    """
    return simulate(paper_game(), paper_initial_state(), samples=samples, dispersal="upper")

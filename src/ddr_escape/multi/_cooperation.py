"""Cooperative region strategies read off the numerical value (N = 2; docs/multi.md).

Both strategies use a :class:`~ddr_escape.multi._numerical.NumericalValue` (or anything
with ``interpolate(centres)``, the grid solution at reduced centres (..., N, 2), and
``spacing``) through the scheme's own one-step game, played the regions' way round: the
regions commit to a velocity and the robot answers (a max-min, the discrete lower value
of :mod:`._semi_lagrangian` with ``informed="robot"``). Over a look-ahead τ the regions
pick, among K headings at full speed (and standing still), the joint move that maximises

    min over the robot's four vertex controls u of  T(Φ_u(p + τ d)),

with Φ_u the robot's exact move of eq. (3) (translation by ∓V_r τ in y, or a turn in
place by ±V_r τ / b) and T the grid interpolant. Moves within ``margin`` (s) of the best
count as equally good; among them the regions take the one nearest to independent play
(every region's single-region optimal velocity), so that they cooperate only where the
numerical value says that it is worth more than ``margin``. Unlike the gradient of the grid
solution (:class:`~ddr_escape.multi._strategies.HJIGradientPursuers`), the max-min is
defined at the value's kinks, where cooperative play lives (the robot is indifferent
between two escapes there).

* :class:`SchemePolicyPursuers`: both regions play the max-min. No guarantee of its own.
* :class:`LeaderPolicyPursuers`: the *leader* (the region with the largest V_i(p_i),
  chosen again at every call) plays its single-region optimum, the other region the
  max-min given the leader's move. This keeps independent play's guarantee, the lower
  bound max_i V_i(p_i(0)) (proof in docs/multi.md, "Cooperation that pays"), up to the
  sample-and-hold loss.

Where the certified bounds agree at the current state the value is the lower bound and
independent play attains it: both strategies then play every region's single-region
optimum. Strategies follow the joint signature of :mod:`ddr_escape.multi._strategies`:
``(t, robot, centres) -> (N, 2)`` rows of (speed, world heading).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..sim._strategies import OptimalPursuer
from ..solution._value import solve
from ._strategies import _world_heading, reduced_centres

__all__ = ["DEFAULT_MARGIN", "LeaderPolicyPursuers", "SchemePolicyPursuers", "one_step_values"]

DEFAULT_MARGIN = 0.005
"""s: moves whose max-min is within this of the best count as equally good, and among them
the regions take the one nearest to independent play (docs/multi.md, "Cooperation that
pays": 0.005 s against 0.02 s and 0.05 s)."""

_AGREE = 1e-12  # relative: bounds this close agree (as multi._numerical)


def _robot_moves(p: np.ndarray, vr: float, b: float, tau: float) -> np.ndarray:
    """The reduced centres (..., N, 2) after each of the robot's four vertex moves of τ s.

    Returns shape (4, ..., N, 2): forward, backward (every centre moves by ∓V_r τ in
    y) and the two turns in place by ±V_r τ / b (a still point at (x, y) moves to
    (x cos θ + y sin θ, -x sin θ + y cos θ) after a clockwise turn by θ).
    """
    out = np.empty((4,) + p.shape)
    out[0] = p
    out[0, ..., 1] -= vr * tau
    out[1] = p
    out[1, ..., 1] += vr * tau
    for k, theta in ((2, vr * tau / b), (3, -vr * tau / b)):
        c, s = math.cos(theta), math.sin(theta)
        out[k, ..., 0] = p[..., 0] * c + p[..., 1] * s
        out[k, ..., 1] = -p[..., 0] * s + p[..., 1] * c
    return out


def one_step_values(game: Any, value: Any, p: np.ndarray, moves: np.ndarray,
                    tau: float) -> np.ndarray:
    """min over the robot's vertex controls of T(Φ_u(p + τ d)) for every joint move.

    Parameters
    ----------
    game : MultiGame
    value : NumericalValue
        Anything with ``interpolate(centres)``.
    p : ndarray (N, 2)
        Reduced centres, m.
    moves : ndarray (M, N, 2)
        Joint region velocities in the reduced frame, m/s (each |d_i| <= V_i).
    tau : float
        Look-ahead, s.

    Returns
    -------
    ndarray (M,)
        The robot's best answer to each joint move, s (the grid value, plus τ).
    """
    moved = p[None] + tau * moves  # (M, N, 2)
    after = _robot_moves(moved, game.evader_speed, game.half_axle, tau)  # (4, M, N, 2)
    return tau + value.interpolate(after).min(axis=0)


def _headings(k: int) -> np.ndarray:
    """K unit directions and the zero vector, shape (K + 1, 2)."""
    a = 2 * math.pi * np.arange(k) / k
    return np.concatenate([np.stack([np.sin(a), np.cos(a)], -1), np.zeros((1, 2))])


def _reduced_direction(robot: np.ndarray, heading: float) -> np.ndarray:
    """A world heading (rad, ccw from x) as a reduced-frame unit vector (right, ahead)."""
    wx, wy = math.cos(heading), math.sin(heading)
    s, c = math.sin(robot[2]), math.cos(robot[2])
    return np.array([wx * s - wy * c, wx * c + wy * s])


class _Base:
    def __init__(self, game: Any, value: Any, headings: int = 32,
                 lookahead: float | None = None, margin: float = DEFAULT_MARGIN) -> None:
        if game.n_regions != 2:
            raise ValueError(f"game must have 2 regions, got {game.n_regions}")
        if isinstance(headings, bool) or not isinstance(headings, int) or headings < 4:
            raise ValueError(f"headings must be an integer >= 4, got {headings!r}")
        self.game, self.value = game, value
        self.units = _headings(headings)
        # 2 h / V_r by default: the time step of the grid before issue 24 (the cooperation
        # table of docs/multi.md was measured with it; the scheme's default is now 3 h)
        self.tau = float(lookahead) if lookahead is not None else (
            2.0 * float(value.spacing) / game.evader_speed)
        if not self.tau > 0:
            raise ValueError(f"lookahead must be > 0, got {lookahead!r}")
        if not margin >= 0:
            raise ValueError(f"margin must be >= 0, got {margin!r}")
        self.margin = float(margin)
        self.members = [OptimalPursuer(g) for g in game.games]

    def _choose(self, robot: np.ndarray, own: np.ndarray, moves: np.ndarray,
                scores: np.ndarray) -> int:
        """The move of best score; among those within ``margin`` of it, the nearest to
        independent play (every region's single-region optimum, ``own``)."""
        best = float(np.max(scores))
        near = np.nonzero(scores >= best - self.margin)[0]
        if near.size == 1:
            return int(near[0])
        ind = np.stack([own[i, 0] * _reduced_direction(robot, float(own[i, 1]))
                        for i in range(2)])
        dist = ((moves[near] - ind[None]) ** 2).sum(axis=(-1, -2))
        return int(near[np.argmin(dist)])

    def _independent(self, t: float, robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
        return np.array(
            [m(t, (c[0], c[1], *robot)) for m, c in zip(self.members, centres, strict=True)]
        )

    def _known(self, p: np.ndarray) -> bool:
        lo, up = self.game.bounds(p[None])
        return bool(up[0] - lo[0] <= _AGREE * max(1.0, float(up[0])))

    def __call__(self, t: float, robot: np.ndarray, centres: np.ndarray) -> np.ndarray:
        """The regions' moves (speed, heading) per region, (2, 2): independent play where
        the bounds agree (the value is known there), else the strategy's own choice."""
        p = reduced_centres(robot, centres)
        own = self._independent(t, robot, centres)
        if self._known(p):
            return own
        return self._cooperate(robot, p, own)

    def _cooperate(self, robot: np.ndarray, p: np.ndarray, own: np.ndarray) -> np.ndarray:
        raise NotImplementedError  # pragma: no cover

    def _rows(self, robot: np.ndarray, move: np.ndarray) -> np.ndarray:
        out = np.zeros((2, 2))
        for i in range(2):
            speed = float(np.hypot(*move[i]))
            if speed > 0:
                out[i] = (speed, _world_heading(robot, move[i, 0], move[i, 1]))
        return out


class SchemePolicyPursuers(_Base):
    """Both regions play the scheme's max-min move (module docstring); N = 2.

    Parameters
    ----------
    game : MultiGame
    value : NumericalValue
    headings : int
        K, the headings tried per region (and standing still): (K + 1)² joint moves.
    lookahead : float, optional
        τ, s; default 2 h / V_r (the scheme's time step before issue 24; docs/multi.md).
    margin : float
        s, default :data:`DEFAULT_MARGIN` (module docstring).
    """

    name = "scheme"

    def _cooperate(self, robot: np.ndarray, p: np.ndarray, own: np.ndarray) -> np.ndarray:
        v = self.game.speeds
        k = self.units.shape[0]
        moves = np.empty((k, k, 2, 2))
        moves[:, :, 0] = v[0] * self.units[:, None]
        moves[:, :, 1] = v[1] * self.units[None, :]
        moves = moves.reshape(-1, 2, 2)
        scores = one_step_values(self.game, self.value, p, moves, self.tau)
        return self._rows(robot, moves[self._choose(robot, own, moves, scores)])


class LeaderPolicyPursuers(_Base):
    """The leader plays its single-region optimum, the other region the max-min; N = 2.

    The leader is the region with the largest single-region value V_i(p_i), chosen
    again at every call. This keeps the guarantee of independent play (docs/multi.md).
    Parameters as :class:`SchemePolicyPursuers`.
    """

    name = "leader"

    def _cooperate(self, robot: np.ndarray, p: np.ndarray, own: np.ndarray) -> np.ndarray:
        values = [float(solve(g, p[i, 0], p[i, 1]).value) for i, g in enumerate(self.game.games)]
        leader = int(np.argmax(values))
        helper = 1 - leader
        if values[leader] <= 0:
            return own
        lead = self.game.speeds[leader] * _reduced_direction(robot, float(own[leader, 1]))
        if own[leader, 0] <= 0:
            lead = np.zeros(2)
        k = self.units.shape[0]
        moves = np.zeros((k, 2, 2))
        moves[:, leader] = lead
        moves[:, helper] = self.game.speeds[helper] * self.units
        scores = one_step_values(self.game, self.value, p, moves, self.tau)
        out = self._rows(robot, moves[self._choose(robot, own, moves, scores)])
        out[leader] = own[leader]
        return out

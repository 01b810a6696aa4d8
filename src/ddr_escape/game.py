"""The front door: :class:`Game`, the game's parameters with the whole solution as methods.

``Game`` is a :class:`~ddr_escape.model.GameParameters` (the four
physical parameters of the paper's Section III, validated once) whose methods
delegate to the layer where each equation lives: :mod:`ddr_escape.model._terminal`,
:mod:`ddr_escape.solution._construction`, :mod:`ddr_escape.solution._value`,
:mod:`ddr_escape.solution._feedback` and :mod:`ddr_escape.solution._regions`. It is
a thin facade at the top of the house and imports only downward.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .model import _terminal as terminal
from .model._parameters import GameParameters
from .solution import _construction as construction
from .solution import _feedback as feedback
from .solution import _regions as regions
from .solution import _value as _value

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .solution._value import Solution

__all__ = ["Game"]


@dataclass(frozen=True)
class Game(GameParameters):
    """A differential-drive robot escaping a circular detection region: the whole solution.

    ``Game(evader_speed, pursuer_speed, half_axle, detection_radius)`` takes
    V_r^max (m/s), V_d^max (m/s), b (m) and r_d (m), with the rules, units and
    supported range of :class:`~ddr_escape.model.GameParameters`, and
    raises ``ValueError`` naming the parameter that breaks one.

    Examples
    --------
    >>> game = Game(evader_speed=1.0, pursuer_speed=0.6, half_axle=1.0, detection_radius=2.0)
    >>> round(game.rho_v, 3), game.rho_l
    (0.6, 2.0)
    """

    # ------------------------------------------------------------------ terminal (Sec. IV)
    def usable_part(self) -> list[tuple[float, float]]:
        """Intervals of the terminal angle s in [0, 2π) that form the usable part (eq. 7).

        The usable part is where the robot can leave the circle x² + y² = r_d²: the
        arcs |cos s| > ρ_v, centred at s = 0 and s = π, of half-width a = arccos ρ_v.

        Returns
        -------
        list of (float, float)
            ``[(0, a), (π - a, π + a), (2π - a, 2π)]``, rad, open intervals in
            increasing order (the arc around 0 is split at 0 = 2π, which belongs to it).

        Notes
        -----
        Computed by :func:`ddr_escape.model.usable_part`.
        """
        return terminal.usable_part(self)

    def usable_part_boundary(self) -> np.ndarray:
        """The terminal angles of the boundary of the usable part (eq. 8).

        Returns
        -------
        ndarray, shape (4,)
            ``[a, π - a, π + a, 2π - a]``, rad, with a = arccos ρ_v (increasing).

        Notes
        -----
        Computed by :func:`ddr_escape.model.usable_part_boundary`.
        """
        return terminal.usable_part_boundary(self)

    def in_usable_part(self, s: ArrayLike) -> np.ndarray:
        """Whether terminal angles lie in the usable part (eq. 7).

        Parameters
        ----------
        s : array_like
            Terminal angles, rad, clockwise from +y.

        Returns
        -------
        ndarray of bool
            |cos s| > ρ_v, with the shape of ``s``.

        Notes
        -----
        Computed by :func:`ddr_escape.model.in_usable_part`.
        """
        return terminal.in_usable_part(self, s)

    # ------------------------------------------------------------------ construction (Sec. V)
    def switch_time(self, s: ArrayLike) -> np.ndarray:
        """The switch time τ_s(s) = |b cos s / (V_r sin s)| of eq. (20).

        Parameters
        ----------
        s : array_like
            Terminal angles, rad.

        Returns
        -------
        ndarray
            Retro time of the switch from translation to rotation, s (inf where
            sin s = 0).

        Notes
        -----
        Computed by :func:`ddr_escape.solution.switch_time`.
        """
        return construction.switch_time(self, s)

    def intersection_time(self, s: ArrayLike) -> np.ndarray:
        """The time τ_i(s) = r_d |cos s| / (V_r - V_d |cos s|) of eq. (19).

        Parameters
        ----------
        s : array_like
            Terminal angles, rad.

        Returns
        -------
        ndarray
            Retro time at which the primary line of eq. (18) reaches the x-axis, s.

        Notes
        -----
        Computed by :func:`ddr_escape.solution._construction.intersection_time`.
        """
        return construction.intersection_time(self, s)

    def retro_state(self, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The reduced state of the optimal trajectory ending at s, τ before the end.

        The primary solution (eq. 18) for τ <= τ_s, the rotation in place (eq. 22,
        with the corrected signs) after.

        Parameters
        ----------
        s : array_like
            Terminal angle, rad, clockwise from +y; in the usable part.
        tau : array_like
            Retro time τ = t_f - t >= 0, s. ``s`` and ``tau`` broadcast.

        Returns
        -------
        x, y : ndarray
            The reduced state, m.

        Raises
        ------
        ValueError
            If some s is outside the usable part (eq. 7).

        Notes
        -----
        Computed by :func:`ddr_escape.solution.retro_state`.
        """
        return construction.retro_state(self, s, tau)

    def retro_costate(self, s: ArrayLike, tau: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """The costate along the trajectory ending at s, scaled so that H = 0 (eqs. 15, 21).

        Parameters
        ----------
        s : array_like
            Terminal angle, rad; in the usable part.
        tau : array_like
            Retro time, s (>= 0). ``s`` and ``tau`` broadcast.

        Returns
        -------
        lambda_x, lambda_y : ndarray
            The costate, s/m: the gradient of the value along the trajectory.

        Notes
        -----
        Computed by :func:`ddr_escape.solution._construction.retro_costate`.
        """
        return construction.retro_costate(self, s, tau)

    def end_of_validity(self, s: ArrayLike) -> np.ndarray:
        """Retro time at which the trajectory ending at s stops being optimal.

        Parameters
        ----------
        s : array_like
            Terminal angles, rad; in the usable part.

        Returns
        -------
        ndarray
            Retro time, s: where the trajectory first meets the x-axis (the dispersal
            surface) or leaves the disk.

        Notes
        -----
        Computed by :func:`ddr_escape.solution.end_of_validity`.
        """
        return construction.end_of_validity(self, s)

    # ------------------------------------------------------------------ value (forward)
    def value(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Time to escape under optimal play from reduced states (x, y).

        Exact to rounding: a closed form in the primary region, a bracketed 1-D solve
        in the rotation region, r_d / (V_r - V_d) at the centre.

        Parameters
        ----------
        x, y : array_like
            Reduced state, m: the region's centre in the robot's frame (eq. 2); they
            broadcast.

        Returns
        -------
        ndarray
            V(x, y), s, with the broadcast shape (a numpy scalar for scalars): 0 outside
            the disk and on the usable part, NaN for non-finite input.

        Raises
        ------
        ValueError
            If x or y is not real-valued or they do not broadcast.

        Notes
        -----
        Computed by :func:`ddr_escape.solution._value.value`.

        Examples
        --------
        >>> Game.paper().value(0.0, 0.0)
        np.float64(5.0)
        """
        return _value.value(self, x, y)

    def value_and_gradient(
        self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The value and its gradient, the costate scaled so that H = 0 (eqs. 11, 14-16).

        Parameters
        ----------
        x, y : array_like
            Reduced state, m; they broadcast.
        dispersal : {"upper", "lower"}, optional
            Which one-sided gradient on the dispersal surface y = 0 (and the y-axis),
            where V has a kink; see :meth:`solve`.

        Returns
        -------
        value : ndarray
            V, s.
        dv_dx, dv_dy : ndarray
            ∂V/∂x and ∂V/∂y, s/m (0 outside the disk).

        Notes
        -----
        Computed by :func:`ddr_escape.solution.value_and_gradient`.
        """
        return _value.value_and_gradient(self, x, y, dispersal=dispersal)

    def solve(self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper") -> Solution:
        """Everything about optimal play from reduced states (x, y), from one solve.

        Parameters
        ----------
        x, y : array_like
            Reduced state, m; they broadcast.
        dispersal : {"upper", "lower"}, optional
            On the dispersal surface (y = 0) two plays are optimal: toward the usable
            arc at y > 0 (``"upper"``, the default) or at y < 0. The choice sets the
            terminal angle, the costate and the rotation direction there, not the value.

        Returns
        -------
        Solution
            Value (s), region (a :class:`~ddr_escape.solution.Region` for one
            state), terminal angle (rad), rotation and translation times (s), costate
            angle (rad), gradient (s/m) and rotation rate (rad/s).

        Raises
        ------
        ValueError
            If x or y is not real-valued, they do not broadcast, or ``dispersal`` is
            unknown.

        Notes
        -----
        Computed by :func:`ddr_escape.solution.solve`.
        """
        return _value.solve(self, x, y, dispersal=dispersal)

    def region(self, x: ArrayLike, y: ArrayLike) -> np.ndarray | _value.Region:
        """Where reduced states lie in the partition of the solution (Figs. 2-3).

        Parameters
        ----------
        x, y : array_like
            Reduced state, m; they broadcast.

        Returns
        -------
        ndarray of int8 or Region
            :class:`~ddr_escape.solution.Region` codes; a ``Region`` for one
            state.

        Notes
        -----
        Computed by :func:`ddr_escape.solution.region`.
        """
        return _value.region(self, x, y)

    def evader_control(
        self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
    ) -> tuple[np.ndarray, np.ndarray]:
        """The robot's optimal wheel speeds at reduced states (eq. 12).

        Parameters
        ----------
        x, y : array_like
            Reduced state, m; they broadcast.
        dispersal : {"upper", "lower"}, optional
            Which optimal play on the dispersal surface y = 0 (see :meth:`solve`).

        Returns
        -------
        u1, u2 : ndarray
            Left and right wheel speeds, m/s, each ±V_r (bang-bang).

        Notes
        -----
        Computed by :func:`ddr_escape.solution.evader_control`.
        """
        return feedback.evader_control(self, x, y, dispersal=dispersal)

    def pursuer_control(
        self, x: ArrayLike, y: ArrayLike, *, dispersal: str = "upper"
    ) -> tuple[np.ndarray, np.ndarray]:
        """The pursuer's optimal control at reduced states (eq. 13).

        Parameters
        ----------
        x, y : array_like
            Reduced state, m; they broadcast.
        dispersal : {"upper", "lower"}, optional
            Which optimal play on the dispersal surface y = 0 (see :meth:`solve`).

        Returns
        -------
        v1 : ndarray
            Speed, m/s (V_d).
        v2 : ndarray
            Heading in the robot's frame, rad in [0, 2π), clockwise from the robot's
            heading (v2 = θ_e - ψ_p).

        Notes
        -----
        Computed by :func:`ddr_escape.solution.pursuer_control`.
        """
        return feedback.pursuer_control(self, x, y, dispersal=dispersal)

    # ------------------------------------------------------------------ characterization (Sec. VI)
    def region_fractions(self) -> dict[str, float]:
        """The fractions of the disk x² + y² < r_d² that each region covers (Figs. 2-3).

        Returns
        -------
        dict
            ``{"rotation": a, "primary": 1 - a}``, dimensionless, exact to about 1e-12
            (the transition and dispersal surfaces have no area).

        Notes
        -----
        Computed by :func:`ddr_escape.solution.region_fractions`.
        """
        return regions.region_fractions(self)

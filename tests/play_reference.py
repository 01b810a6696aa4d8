"""Independent references for closed-loop plays (eq. 1), written apart from ``ddr_escape.sim``.

Nothing here imports the simulator or its integrators. Two references, both calling
the strategies as black boxes ``(t, state) -> (a, b)`` and clipping their outputs as the
simulator documents (wheel speeds to [-V_r, V_r], the pursuer's speed to [0, V_d]):

* :func:`reference_play`: ``scipy.integrate.solve_ivp`` (DOP853 or Radau) on the closed
  loop, with a terminal event on |p - e|² - r_d² crossing upward. Meant for SMOOTH pairs
  (controls continuous and piecewise smooth along the play): :func:`continuous_along`
  checks that premise on the computed play. For bang-bang feedback it still runs but
  is only as good as the step control's handling of the jumps (about the tolerance), and
  it grinds to a halt in a sliding mode (``max_nfev`` stops it). The integration
  restarts at the strategies' declared ``breakpoints`` (open-loop schedules).
* :func:`reference_sampled`: zero-order hold with period T, the motion between samples
  in closed form (the robot on a circular arc, the centre on a line), written here from
  eq. (1) directly; the exit inside a period is bracketed on a grid and refined by
  ``brentq``. For the discontinuous feedbacks, whose continuous-time play is the limit
  T -> 0 (where that limit exists).

Times in s, lengths in m, angles in rad. The game is any object with ``evader_speed``,
``pursuer_speed``, ``half_axle`` and ``detection_radius``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


@dataclass
class RefPlay:
    """The outcome of a reference play."""

    escape_time: float | None  # s; None if no escape before t_max
    final_state: np.ndarray  # (x_p, y_p, x_e, y_e, θ_e) at the escape or at t_max
    nfev: int  # evaluations of the strategy pair
    pieces: list = field(default_factory=list)  # (t0, t1, dense) of each ODE stretch


def clipped_controls(game, evader, pursuer, t: float, state) -> tuple[float, float, float, float]:
    """(u1, u2, v_p, ψ) from the two black boxes, clipped to the admissible sets."""
    seen = np.array(state, dtype=float)
    seen.flags.writeable = False
    u1, u2 = (float(v) for v in evader(t, seen))
    vp, psi = (float(v) for v in pursuer(t, seen))
    vr = game.evader_speed
    u1 = min(max(u1, -vr), vr)
    u2 = min(max(u2, -vr), vr)
    vp = min(max(vp, 0.0), game.pursuer_speed)
    return u1, u2, vp, psi


def rate(game, controls, state) -> np.ndarray:
    """Eq. (1): (ẋ_p, ẏ_p, ẋ_e, ẏ_e, θ̇_e) under the controls (u1, u2, v_p, ψ)."""
    u1, u2, vp, psi = controls
    th = state[4]
    v = 0.5 * (u1 + u2)
    w = (u2 - u1) / (2.0 * game.half_axle)
    return np.array([vp * math.cos(psi), vp * math.sin(psi), v * math.cos(th),
                     v * math.sin(th), w])


def gap(game, state) -> float:
    """|p - e|² - r_d², m²: < 0 inside the detection disk."""
    dx, dy = state[0] - state[2], state[1] - state[3]
    return dx * dx + dy * dy - game.detection_radius ** 2


def _breaks(strategy, t_max: float) -> list[float]:
    bp = getattr(strategy, "breakpoints", None)
    if bp is None:
        return []
    return [float(v) for v in np.ravel(bp) if 0.0 < float(v) < t_max]


def reference_play(game, state0, evader, pursuer, t_max: float, *, rtol: float = 1e-12,
                   atol: float = 1e-13, method: str = "DOP853", max_step: float = math.inf,
                   max_nfev: int = 100_000) -> RefPlay:
    """The closed loop integrated by ``solve_ivp``; the escape as a terminal upward event.

    ``atol`` is in units of b for the positions and in rad for the heading; ``max_step``
    in time units b/V_r. A feedback with a feature narrower in time than a step (the
    flee's 0.01 rad steering band is crossed in 0.02 time units while it turns) can be
    stepped over when no stage lands in it; a cap of 0.05 puts a DOP853 stage in every
    0.01 time units, and ``defect`` tells whether it happened. More than
    ``max_nfev`` evaluations raise ``RuntimeError`` (a pair that is not smooth along
    the play makes the step control grind; this reference is not meant for it).
    """
    b = game.half_axle
    atol_vec = atol * np.array([b, b, b, b, 1.0])
    count = [0]

    def f(t, s):
        count[0] += 1
        if count[0] > max_nfev:
            raise RuntimeError(f"more than {max_nfev} evaluations by t = {t!r} s")
        return rate(game, clipped_controls(game, evader, pursuer, t, s), s)

    def leaves(t, s):
        return gap(game, s)

    leaves.terminal = True
    leaves.direction = 1.0

    edges = sorted(set(_breaks(evader, t_max)) | set(_breaks(pursuer, t_max))) + [t_max]
    t, state = 0.0, np.asarray(state0, dtype=float)
    pieces = []
    for edge in edges:
        sol = solve_ivp(f, (t, edge), state, method=method, rtol=rtol, atol=atol_vec,
                        events=leaves, dense_output=True,
                        max_step=max_step * b / game.evader_speed)
        if sol.status == -1:
            raise RuntimeError(sol.message)
        if sol.t_events[0].size:
            hit = float(sol.t_events[0][0])
            pieces.append((t, hit, sol.sol))
            return RefPlay(hit, sol.y_events[0][0], count[0], pieces)
        pieces.append((t, edge, sol.sol))
        t, state = edge, sol.y[:, -1]
    return RefPlay(None, state, count[0], pieces)


def _jump(game, a, b) -> float:
    """The largest change between two control tuples, as a fraction of each control's range."""
    du = max(abs(a[0] - b[0]), abs(a[1] - b[1])) / (2.0 * game.evader_speed)
    dv = abs(a[2] - b[2]) / game.pursuer_speed if game.pursuer_speed > 0 else 0.0
    dpsi = abs(math.remainder(a[3] - b[3], 2.0 * math.pi)) / math.pi if min(a[2], b[2]) > 0 else 0.0
    return max(du, dv, dpsi)


def _step_grid(dense, t0: float, t1: float, fractions) -> np.ndarray:
    """Points inside every step the solver took on [t0, t1], at the given fractions."""
    ts = np.asarray(dense.ts, dtype=float)
    ts = np.unique(np.concatenate([[t0], ts[(ts > t0) & (ts < t1)], [t1]]))
    a, b = ts[:-1], ts[1:]
    return np.sort(np.concatenate([a + f * (b - a) for f in fractions]))


def continuous_along(game, evader, pursuer, play: RefPlay, *, threshold: float = 0.05,
                     finest: float = 1e-9) -> bool:
    """Whether the controls are continuous along the computed play (between breakpoints).

    The controls are evaluated at the ends and the middle of every step the solver took;
    wherever two neighbours differ by more than ``threshold`` of a control's range, the
    interval is bisected. A jump that survives down to intervals of ``finest`` time units
    (b/V_r) is a discontinuity; a steep but continuous change (the flee steering band)
    shrinks away.
    """
    unit = game.half_axle / game.evader_speed

    def ctrl(dense, t):
        return clipped_controls(game, evader, pursuer, t, dense(t))

    def smooth(dense, ta, tb, ca, cb, depth=0):
        if _jump(game, ca, cb) <= threshold:
            return True
        if tb - ta <= finest * unit or depth > 80:
            return False
        tm = 0.5 * (ta + tb)
        cm = ctrl(dense, tm)
        return smooth(dense, ta, tm, ca, cm, depth + 1) and smooth(dense, tm, tb, cm, cb, depth + 1)

    for t0, t1, dense in play.pieces:
        # a hair inside the stretch: its ends are breakpoints or the escape
        ts = _step_grid(dense, t0, t1, (1e-9, 0.5, 1.0 - 1e-9))
        cs = [ctrl(dense, t) for t in ts]
        for k in range(ts.size - 1):
            if not smooth(dense, ts[k], ts[k + 1], cs[k], cs[k + 1]):
                return False
    return True


def defect(game, evader, pursuer, play: RefPlay, *, step: float = 1e-7) -> float:
    """How far the reference's own dense output is from solving eq. (1): the largest
    |d/dt state - f(t, state)| at a quarter, half and three quarters of every solver
    step (central differences of ``step`` time units), as a fraction of V_r + V_d for
    the positions and of V_r / b for the heading.

    About 1e-8 for a sound integration. An explicit step that jumped over a narrow steep
    zone of the feedback (the flee steering band, when the stages all land outside it)
    leaves an O(1) defect inside that step: the check that the reference did not do that.
    """
    h = step * game.half_axle / game.evader_speed
    scale = np.array([game.evader_speed + game.pursuer_speed] * 4
                     + [game.evader_speed / game.half_axle])
    worst = 0.0
    for t0, t1, dense in play.pieces:
        for t in _step_grid(dense, t0, t1, (0.25, 0.5, 0.75)):
            if not t0 + h <= t <= t1 - h:
                continue
            s = dense(t)
            slope = (dense(t + h) - dense(t - h)) / (2 * h)
            f = rate(game, clipped_controls(game, evader, pursuer, t, s), s)
            worst = max(worst, float(np.max(np.abs(slope - f) / scale)))
    return worst


def arc(game, state, controls, dt):
    """The exact motion of eq. (1) for dt s under constant controls (u1, u2, v_p, ψ)."""
    u1, u2, vp, psi = controls
    xp, yp, xe, ye, th = state
    v = 0.5 * (u1 + u2)
    w = (u2 - u1) / (2.0 * game.half_axle)
    dt = np.asarray(dt, dtype=float)
    th1 = th + w * dt
    # ∫ v (cos θ, sin θ) dt with θ = th + w t: a chord v dt sinc(w dt / 2) at the mid-heading
    half = 0.5 * w * dt
    safe = np.where(half == 0.0, 1.0, half)
    sinc = np.where(half == 0.0, 1.0, np.sin(safe) / safe)
    chord = v * dt * sinc
    mid = th + half
    ex = xe + chord * np.cos(mid)
    ey = ye + chord * np.sin(mid)
    px = xp + vp * dt * math.cos(psi)
    py = yp + vp * dt * math.sin(psi)
    return np.stack(np.broadcast_arrays(px, py, ex, ey, th1), axis=-1)


def reference_sampled(game, state0, evader, pursuer, period: float, t_max: float,
                      *, grid: int = 8) -> RefPlay:
    """Zero-order hold with period ``period`` (s), exact arcs in between.

    Controls are read at t = k·period and held. Inside each period the gap is looked at
    on ``grid`` + 1 points; the first upward crossing is refined by ``brentq``. Periods
    are short next to the time to cross the disk in all the uses here, so only a
    grazing chord (out and back in within period/grid) could be missed.
    """
    state = np.asarray(state0, dtype=float)
    fracs = np.linspace(0.0, 1.0, grid + 1)
    k = 0
    while k * period < t_max:
        t = k * period
        c = clipped_controls(game, evader, pursuer, t, state)
        ts = fracs * period
        states = arc(game, state, c, ts)
        g = np.array([gap(game, s) for s in states])
        up = np.nonzero((g[:-1] <= 0.0) & (g[1:] > 0.0))[0]
        if up.size:
            j = int(up[0])
            root = brentq(lambda d, s0=state, cc=c: gap(game, arc(game, s0, cc, d)),
                          ts[j], ts[j + 1], xtol=1e-15 * period, rtol=4 * np.finfo(float).eps)
            return RefPlay(t + root, arc(game, state, c, root), k + 1)
        state = states[-1]
        k += 1
    return RefPlay(None, state, k)

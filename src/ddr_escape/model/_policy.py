"""Policy in one place: the default game, the supported ranges, the numerical tolerances.

Every module that needs one of these numbers imports it from here; the command
line asks the library (:class:`~ddr_escape.model.GameParameters` checks the ranges)
instead of keeping copies.

* **Defaults.** :data:`DEFAULT_GAME` is the game of the paper's Section VII.
* **Supported ranges.** The paper's rules (0 <= V_d < V_r, r_d > b) admit games
  whose numbers overflow or lose all precision. :class:`~ddr_escape.model.GameParameters`
  refuses games outside the ranges below with a ``ValueError``; inside them the
  value is exact to rounding (docs/benchmarks.md).
* **Work limits** bound what one call of the command line may cost.
* **Tolerances** are the named thresholds that the vectorised and the scalar
  value paths (:mod:`ddr_escape.solution._value`, :mod:`ddr_escape.solution._scalar`)
  share, so that both paths classify every state alike.

This module imports nothing: it is the bottom of the house.
"""

from __future__ import annotations

__all__ = [
    "BOUND_ULPS",
    "CIRCLE_ULPS",
    "DEFAULT_GAME",
    "EPS",
    "FIGURE_FORMATS",
    "KERNEL_CHOICES",
    "KERNEL_ENV",
    "LIMIT_ULPS",
    "MAX_BENCHMARK_CALLS",
    "MAX_BENCHMARK_STATES",
    "MAX_BREAKPOINTS",
    "MAX_CONTROL_PERIODS",
    "MAX_COORDINATE",
    "MAX_ENVS",
    "MAX_FILE_NUMBERS",
    "MAX_INPUT_LINE",
    "MAX_RHO_L",
    "MAX_PLAY_STEPS",
    "MAX_RHO_V",
    "MAX_ROOT_CELLS",
    "MULTI_WORK_NUMBERS",
    "MAX_SAMPLES",
    "MAX_SCALE",
    "MAX_SERVER_PLAY_STEPS",
    "MIN_CONTROL_PERIOD",
    "MAX_STATES",
    "MAX_SWEEP_GAMES",
    "MAX_SWEEP_STATES",
    "MAX_SWEEP_VALUES",
    "MIN_SCALE",
    "NEAR_CIRCLE",
    "SIGN_MARGIN",
    "NEWTON_ACCEPT_RATIO",
    "NEWTON_ACCEPT_TOL",
    "NEWTON_ITERATIONS",
    "NEWTON_ULPS",
    "NODE_DEFAULTS",
    "PROGRESS_STEPS",
    "REPLY_CERTIFICATE_TOL",
    "REPLY_ITERATIONS",
    "ROOT_BLOCK",
    "ROTATION_SNAP",
    "TRANSITION_TOL",
    "WORKER_THREADS",
]

# ---------------------------------------------------------------------- defaults
DEFAULT_GAME: dict[str, float] = {
    "evader_speed": 1.0,  # V_r^max, m/s
    "pursuer_speed": 0.6,  # V_d^max, m/s
    "half_axle": 1.0,  # b, m
    "detection_radius": 2.0,  # r_d, m
}
"""The game of the paper's Section VII, the default everywhere a game is optional."""

NODE_DEFAULTS: dict[str, float | str] = {
    **DEFAULT_GAME,
    "rate_hz": 20.0,  # control rate, Hz: the command is held for 1 / rate_hz s
    "pose_timeout": 0.5,  # s: a pose older than this (by its stamp) stops the robot
    "frame_id": "map",  # the one world frame both poses must be in ("" accepts any one frame)
}
"""The robot node's parameters and their defaults (:mod:`ddr_escape.sim._escape_node`, and the
ROS 2 package in ros2/ddr_escape_ros, whose parameter file repeats them)."""

# ---------------------------------------------------------------------- supported ranges
MIN_SCALE = 1e-50
"""Smallest supported V_r^max (m/s), b and r_d (m): squares must not underflow."""
MAX_SCALE = 1e50
"""Largest supported V_r^max (m/s), b and r_d (m): squares must not overflow."""
MAX_RHO_V = 1.0 - 1e-9
"""Largest supported ρ_v = V_d/V_r: times grow like 1/(1 - ρ_v) and lose precision beyond."""
MAX_RHO_L = 1e6
"""Largest supported ρ_l = r_d/b: the rotation solve keeps full precision up to here."""
LIMIT_ULPS = 4
"""A ratio within this many ulps beyond :data:`MAX_RHO_V` or :data:`MAX_RHO_L` counts as at
the limit: a game built from the limit itself (V_d = ρ_v V_r, then ρ_v = V_d / V_r) reads it
back up to two roundings off, and must not be refused for it."""

# ---------------------------------------------------------------------- outputs
FIGURE_FORMATS: tuple[str, ...] = ("png", "svg", "pdf")
"""File formats of every figure the package writes."""

# ---------------------------------------------------------------------- work limits (CLI)
MAX_COORDINATE = 1e100
"""Largest magnitude of a position (m) or angle (rad) the command line accepts."""
MAX_STATES = 10_000_000
"""Most sample states one command-line call may solve."""
MAX_FILE_NUMBERS = 50_000_000
"""Most numbers one array of a file the package reads may hold (400 MB of float64): a batch
input (:data:`MAX_STATES` rows of five columns) or an array of a result file. ``.npy`` and
``.npz`` headers (and a zip member's declared size) are checked against it before anything
is read or inflated (:mod:`ddr_escape.model._arrayfiles`)."""
MAX_INPUT_LINE = 10_000
"""Longest line, in characters, of a CSV input file (a row of five numbers takes about 130)."""
MAX_SWEEP_VALUES = 1000
"""Most values of ρ_v (or ρ_l) in one sweep."""
MAX_SWEEP_GAMES = 10_000
"""Most games of one sweep: the number of ρ_v values times the number of ρ_l values (each game
costs about 10 ms besides its states, so this is a couple of minutes)."""
MAX_SWEEP_STATES = 100_000_000
"""Most sample states of one sweep in all: games times ``n_states`` (about two minutes)."""
MAX_BENCHMARK_STATES = 50_000_000
"""Most states ``benchmark`` times in all: ``n_states`` times ``repeats`` (the value and
``solve`` on each, about a minute; the default is 3·10^6)."""
MAX_BENCHMARK_CALLS = 1_000_000
"""Most single-state calls ``benchmark`` times for each latency: ``latency_calls`` times
``repeats`` (three latencies of about 20 µs each: about a minute; the default is 6,000)."""
MAX_CONTROL_PERIODS = 200_000
"""Most sample-and-hold periods in one simulated play of the command line."""

# ---------------------------------------------------------------------- work limits (library)
MAX_PLAY_STEPS = 1_000_000
"""Most steps one simulated play may need: ``max_time`` over the ODE's longest step, or
over the control period. ``simulate`` refuses a longer ``max_time`` up front, and caps its
default horizon there."""
MIN_CONTROL_PERIOD = 1e-9
"""Shortest control period of a play, in the game's time unit b/V_r: shorter periods are
below the rounding of the play's clock over its horizon (``simulate`` refuses them)."""
MAX_UNION_ROUNDS = 10_000
"""Most rounds of the several-regions union exit in one held segment
(:func:`ddr_escape.multi._union.union_exit`): each passes an exit of one disk, and a
segment on a line crosses each circle at most twice."""
__all__ += ["MAX_UNION_ROUNDS"]
MAX_SERVER_PLAY_STEPS = 20_000
"""Most steps of the play engine's continuous method one play of the explorer's server may
take (``simulate(..., max_steps=...)``): every built-in pair of strategies finishes within
it from every start of the explorer (tests/web), and a request costs at most a few seconds."""
PROGRESS_STEPS = 20_000
"""Steps of the play engine between two progress reports of a long play (``simulate(...,
progress=...)``; the command line's ``simulate`` prints them on stderr): a count of work, so
the same play reports at the same points on any machine."""
# ---------------------------------------------------------------------- the stiff step (library)
__all__ += ["HIGH_ORDER_STEP", "JACOBIAN_AGE", "JACOBIAN_THETA", "MAX_NEWTON_ITERATIONS",
            "NEWTON_NOISE", "NEWTON_SHARE", "STIFF_BACK_STEPS", "STIFF_CALM_STEPS", "STIFF_RATIO",
            "STIFF_RATIO_8", "STIFF_STEPS"]
MAX_NEWTON_ITERATIONS = 7
"""Most simplified Newton iterations of one implicit step of the play engine
(:mod:`ddr_escape.sim._radau`); a step whose iterations do not converge within them is
retried shorter (Hairer and Wanner's RADAU5 uses 7)."""
NEWTON_SHARE = 0.03
"""The Newton iterations of an implicit step stop when their remaining error (estimated from
their contraction) is at most this share of the step's local error tolerance."""
NEWTON_NOISE = 1.0
"""The Newton iterations of an implicit step also stop where every coordinate's correction is
below this many times its rounding floor: the rounding of the state the strategies read (the
world coordinates, of size |x_e| + |y_e| + |(x, y)| m, and θ_e), one unit of it per
coordinate, through the step's Jacobian over the step, h Σ_j |J_cj| ε m_j
(:mod:`ddr_escape.sim._radau`). Below it the corrections are the rates' rounding, their
ratios no contraction."""
JACOBIAN_AGE = 20
"""Implicit steps of a play that one Jacobian serves at most (a Jacobian is 10 evaluations of
the strategies; it is also recomputed when Newton's iterations contract slowly,
:data:`JACOBIAN_THETA`, or fail)."""
JACOBIAN_THETA = 0.2
"""The last contraction ratio θ of an accepted implicit step's Newton iterations above which
the play's Jacobian is recomputed for its next step (stale; RADAU5 recomputes it above
θ = 0.001, where a Jacobian costs less than here: 10 evaluations of the strategies)."""
STIFF_RATIO = 2.5
"""h |λ| of an explicit step beyond which it is taken as limited by stability, not accuracy.
The Dormand-Prince pair is stable on the negative real axis down to about -3.3 (Hairer and
Wanner II, Sec. IV.2, test 3.25); on a smooth stiff play its step-size control settles just
below, at h |λ| = 3.14-3.24 (the `flee` robot aligned with a moving centre), so the test is
made at 2.5. It stays above the engine's turn cap (h |ω| <= 2 for a rotation)."""
HIGH_ORDER_STEP = True
"""The play engine takes the 8th-order explicit step (Dormand-Prince 8(5,3),
:mod:`ddr_escape.sim._dop853`) on smooth stretches that cannot contain the escape, the
Dormand-Prince 5(4) step elsewhere, and an explicit step accepted right after a rejected
trial does not grow the next one (False: 5(4) everywhere, the engine before issue 21)."""
STIFF_RATIO_8 = 4.7
"""STIFF_RATIO for the 8th-order explicit step (:mod:`ddr_escape.sim._dop853`): stable on
the negative real axis down to about -6 (Hairer's DOP853 tests 6.1), so the same share of
it as STIFF_RATIO of 3.25."""
STIFF_STEPS = 6
"""Accepted explicit steps of a play with h |λ| > STIFF_RATIO, with fewer than
STIFF_CALM_STEPS others between them, after which the play takes implicit steps (15 before
issue 21's flee rows: the `flee` robot aligned then took 9 more stability-limited explicit
steps; at 6, 2-6 % fewer trials on the flee rows of benchmarks/bench_plays.py and none more on
the others, docs/benchmarks.md)."""
STIFF_CALM_STEPS = 6
"""Consecutive explicit steps with h |λ| <= STIFF_RATIO that clear the count toward
STIFF_STEPS."""
STIFF_BACK_STEPS = 6
"""Consecutive implicit steps whose length h has h ρ(J) <= STIFF_RATIO / 2 (the explicit
step would be stable with room to spare) after which the play takes explicit steps again."""
MAX_SAMPLES = 1_000_000
"""Most output samples of one simulated play."""
MAX_ENVS = 1_000_000
"""Sub-environments of one :class:`ddr_escape.envs.EscapeVectorEnv` at most (about 100 MB
of state and per-step arrays); checked before anything is allocated."""
MAX_BREAKPOINTS = 10_000
"""Most breakpoints a strategy may declare for one play."""
MAX_ROOT_CELLS = 256
"""Most live cells of one root-isolation problem of the several-regions upper bound
(:func:`ddr_escape.multi._roots.isolate_roots`: one state, branch and region or pair of
regions; it starts with 16). Near a root of multiplicity three or more Taylor's second-order
test cannot decide the cells next to it, and their number grows at every halving (without
the limit, two identical regions at (-r, 0) and (r, 0) allocated gigabytes). A problem that
reaches the limit stops halving: its cells' ends and centres are candidates."""
ROOT_BLOCK = 65_536
"""Cells whose functions the root isolation evaluates at once (bounds its temporaries)."""
MULTI_WORK_NUMBERS = 2 ** 22
"""Numbers (float64: 32 MB) in one work array of the several-regions upper bound: the states
of a chunk (4 N x 16 cells each: 4096 states up to N = 16, fewer beyond) and the candidate
plans evaluated at once (2 N numbers each). With N = 60 regions the candidate list of 2000
states once asked for 52 GB."""

# ---------------------------------------------------------------------- work limits (web server)
__all__ += [
    "SERVER_EVICT_AFTER", "SERVER_HEAD_TIMEOUT", "SERVER_LANES", "SERVER_MAX_CONNECTIONS",
    "SERVER_MAX_HEAD", "SERVER_POOL_CLOSE_WAIT", "SERVER_RETRY_AFTER", "SERVER_SWITCH_INTERVAL",
    "SERVER_WRITE_TIMEOUT",
]
SERVER_LANES: dict[str, tuple[int, int]] = {"fast": (2, 256), "solve": (1, 256), "work": (1, 16)}
"""The explorer server's lanes, (worker threads, most queued requests) each (docs/optional/
explorer.md): ``fast`` the page, its files, ``/api/config`` and every refusal; ``solve`` one
state (``/api/solve``, about 1 ms); ``work`` ``/api/play`` (at most MAX_SERVER_PLAY_STEPS steps),
``/api/heatmap`` and ``/api/partition``. A request whose lane is full is answered 503 at once.
One computing worker per lane (a thread, or a process: ``web._compute``)."""
SERVER_MAX_CONNECTIONS = 256
"""Most connections the explorer's server holds open. Beyond, a new one closes the oldest that
has its answer, else the oldest without a request after SERVER_EVICT_AFTER, else is answered 503."""
SERVER_EVICT_AFTER = 1.0
"""Seconds after which a connection that has not sent its request may be dropped for a new one
(a slowloris socket; a client sends its request at once)."""
SERVER_MAX_HEAD = 16_384
"""Longest request line and headers the explorer's server reads, bytes (longer: HTTP 431)."""
SERVER_HEAD_TIMEOUT = 10.0
"""Seconds a connection may take to send its request line and headers (I/O, not results)."""
SERVER_WRITE_TIMEOUT = 30.0
"""Seconds a client may take to read its answer before the connection is dropped (I/O)."""
SERVER_RETRY_AFTER = 1
"""The ``Retry-After`` of the server's 503 answers, s."""
SERVER_POOL_CLOSE_WAIT = 10.0
"""How long stopping the explorer (Ctrl-C) waits, at most, for its worker pool's thread to
close the pool's queues after the workers have ended (s): a safety net of a shutdown, on
which no result depends."""
SERVER_SWITCH_INTERVAL = 0.001
"""The interpreter's thread switch interval (``sys.setswitchinterval``, s) while a server serves
(5 ms by default): after each system call the I/O thread waits up to this long for the GIL
while a worker computes. Only scheduling changes: no result does."""

# ---------------------------------------------------------------------- tolerances
EPS = 2.220446049250313e-16
"""Machine epsilon of float64 (``numpy.finfo(float).eps``), without importing numpy."""
BOUND_ULPS = 64
"""The several-regions bounds (``MultiGame.bounds``) are rounded outward by this many ulps of
max(t, b/V_r): the lower bound down, the upper bound up. Where the best plan is a region's
own optimum the two computed times are the same number up to the rounding of each (seen: 13
ulps), and the margin keeps lower <= upper."""
CIRCLE_ULPS = 4
"""States within this many ulps of r_d outside the circle count as on it (rounding of
r_d (sin s, cos s))."""
TRANSITION_TOL = 1e-13
"""States within this tolerance, relative to b + r_d, of the transition surface count as
on it: both sides of the surface then agree."""
ROTATION_SNAP = 256
"""A rotation shorter than this many ulps of 1 + r/b (in units of b/V_r, r the state's
distance from the origin) is the state's own rounding: the state is on the transition
surface. (Until 0.2 it was 1e-12 (1 + τ_s), which at ρ_v near 1 and large ρ_l labelled
most of the rotation region as the transition surface, so that the feedback translated
where it should rotate.)"""
SIGN_MARGIN = 1e-6
"""rad: :func:`ddr_escape.solution._kernel.play_controls_one` reads the signs of a rotation
state's controls off the quadrant of its terminal angle s only when s is at least this far
from 0 and π/2 (where a rounding could flip them it takes ``play_one``'s own)."""
NEAR_CIRCLE = 1.0 - 1e-2
"""States with r > NEAR_CIRCLE r_d get x² + y² − r_d² and y V_r − r_d V_d in compensated
arithmetic (:mod:`ddr_escape.solution._compensated`); farther in, plain arithmetic loses
at most a relative eps r_d / (r_d − r) < 2.3e-14 of them."""
NEWTON_ULPS = 4
"""The rotation solve stops once a Newton step is below this many ulps of s."""
NEWTON_ACCEPT_RATIO = 1e-3
"""A Newton step at most this fraction of the one before shows quadratic convergence..."""
NEWTON_ACCEPT_TOL = 0.25
"""...and such a step δ_k after δ_(k-1) is taken as the last when the error it leaves,
about |δ_k|³/δ_(k-1)², is below this fraction of NEWTON_ULPS ulps of s: it saves the
evaluation that would only confirm it (docs/benchmarks.md)."""
NEWTON_ITERATIONS = 60
"""Most iterations of the rotation solve (it needs about 7)."""

# ---------------------------------------------------------------------- the environments' reply
REPLY_ITERATIONS = 1
"""Fixed-point steps of the optimal pursuer's one-period reply after the held direction
(:mod:`ddr_escape.envs._period_reply`): each costs one solve of the game per play."""
REPLY_CERTIFICATE_TOL = 1e-12
"""s: a one-period reply is kept while V(z_k) + t_k >= V(s_0) - this (or does not fall);
else the continuous-time reply plays the period (:mod:`ddr_escape.envs._period_reply`)."""

# ---------------------------------------------------------------------- kernels and threads
KERNEL_ENV = "DDR_ESCAPE_KERNEL"
"""The environment variable that chooses the value's kernel (see
:mod:`ddr_escape.solution._compiled`)."""
KERNEL_CHOICES: tuple[str, ...] = ("auto", "numpy", "compiled")
"""Its values: ``auto`` (the default: chosen once per process, before its first result,
compiled if numba's cache holds the kernel, else numpy), always numpy, always compiled."""
WORKER_THREADS = 8
"""Most threads of the persistent pool that solves large inputs in chunks."""

"""The ``ddr-escape`` command line.

Subcommands (``ddr-escape SUBCOMMAND --help`` gives units and an example for each):

``demo``
    Solve the game of the paper's Section VII, print a summary (parameters, ratios,
    usable part, switch time, escape time of the Section VII play against the
    paper's 3.84 s, its phases) and write every paper figure and an animation.
``value X Y``
    The value (time to escape), the region and both players' optimal controls at a
    reduced state, or at a realistic one with ``--realistic XP YP XE YE THETA``.
``simulate``
    Play a game from a realistic or reduced state with chosen strategies; write the
    trajectory (CSV/JSON), a figure and a GIF.
``figures``
    Write the paper's figures 1-6.
``partition``
    Draw the partition of the reduced space into regions.
``sweep``
    Characterize the solution over a grid of (rho_v, rho_l).
``benchmark``
    Time the solver and print the table.

Every subcommand that takes a game has the flags ``--evader-speed``,
``--pursuer-speed``, ``--half-axle`` and ``--detection-radius`` (defaults: the
paper's Section VII values 1 m/s, 0.6 m/s, 1 m, 2 m) and the shortcuts ``--rho-v``
(pursuer speed = rho_v x evader speed) and ``--rho-l`` (detection radius =
rho_l x half-axle).

Bad input prints one line ``ddr-escape: error: ...`` on stderr naming the parameter
and the rule, and exits with status 2. An unexpected failure prints one line and
exits with status 1; set ``DDR_ESCAPE_DEBUG=1`` to see its traceback instead.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

if TYPE_CHECKING:
    from .game import Game

__all__ = ["CLIError", "build_parser", "main"]

PROG = "ddr-escape"
PAPER_ESCAPE_TIME = 3.84
"""The escape time of the Section VII play reported by the paper (Fig. 6), s."""
PAPER_SWITCH_S = 0.3
"""The terminal angle s of the Section VII play, rad."""

DEFAULTS = {
    "evader_speed": 1.0,
    "pursuer_speed": 0.6,
    "half_axle": 1.0,
    "detection_radius": 2.0,
}
EVADER_STRATEGIES = ("optimal", "flee", "straight")
PURSUER_STRATEGIES = ("optimal", "chase", "stationary")
FIGURE_FORMATS = ("png", "svg", "pdf")
MAX_SWEEP_VALUES = 1000
MAX_CONTROL_PERIODS = 200_000
MAX_RHO_V = 0.999999999
MAX_RHO_L = 1e6
MIN_SCALE, MAX_SCALE = 1e-50, 1e50
MAX_COORDINATE = 1e100
MAX_STATES = 10_000_000

_GAME_FLAGS = {
    "evader_speed": "--evader-speed",
    "pursuer_speed": "--pursuer-speed",
    "half_axle": "--half-axle",
    "detection_radius": "--detection-radius",
    "rho_v": "--rho-v",
    "rho_l": "--rho-l",
}

# Take "-1", "-.5", "-1e-3", "-2.5E+2" (and "-inf", "-nan", to reject them by name) as
# negative numbers, not as options.
_NEGATIVE_NUMBER = re.compile(
    r"^-((\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|inf|infinity|nan)$", re.IGNORECASE
)


class CLIError(Exception):
    """Bad input found after parsing; the message names the parameter and the rule."""


class _Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line on stderr and exit status 2."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        hint = f" (see '{self.prog} --help')"
        _error_line(message + hint)
        raise SystemExit(2)


def _error_line(message: str) -> None:
    """Print ``ddr-escape: error: MESSAGE`` on stderr as exactly one line."""
    text = " ".join(str(message).split())
    print(f"{PROG}: error: {text}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------------- argument types
def _parse_float(text: str) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def _finite(text: str) -> float:
    """argparse type: a finite float (rejects 'nan', 'inf', '1e999', 'abc')."""
    return _parse_float(text)


def _coordinate(text: str) -> float:
    """argparse type: a finite position (m) or angle (rad) with magnitude <= MAX_COORDINATE."""
    value = _parse_float(text)
    if abs(value) > MAX_COORDINATE:
        raise argparse.ArgumentTypeError(
            f"must be within +-{MAX_COORDINATE:g} (the CLI's supported range), got {text!r}"
        )
    return value


def _whole_number(lo: int, hi: int) -> Callable[[str], int]:
    """argparse type factory: a whole number in [lo, hi]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except (TypeError, ValueError):
            value = None
        if value is None or not lo <= value <= hi:
            raise argparse.ArgumentTypeError(
                f"must be a whole number in [{lo}, {hi}], got {text!r}"
            )
        return value

    return parse


def _number_list(text: str) -> list[float]:
    """argparse type: ``A,B,C`` (a list) or ``START:STOP:COUNT`` (COUNT evenly spaced values)."""
    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"a range must be START:STOP:COUNT, got {text!r}")
        start, stop = _parse_float(parts[0]), _parse_float(parts[1])
        try:
            count = int(parts[2])
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"the COUNT of START:STOP:COUNT must be a whole number, got {parts[2]!r}"
            ) from None
        if not 1 <= count <= MAX_SWEEP_VALUES:
            raise argparse.ArgumentTypeError(
                f"the COUNT of START:STOP:COUNT must be in 1..{MAX_SWEEP_VALUES}, got {count}"
            )
        if count == 1:
            return [start]
        step = (stop - start) / (count - 1)
        return [start + i * step for i in range(count - 1)] + [stop]
    items = [item for item in text.split(",") if item.strip()]
    if not items:
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of numbers, got {text!r}")
    if len(items) > MAX_SWEEP_VALUES:
        raise argparse.ArgumentTypeError(f"at most {MAX_SWEEP_VALUES} values, got {len(items)}")
    return [_parse_float(item.strip()) for item in items]


# ---------------------------------------------------------------------- the game
def _game_parent() -> argparse.ArgumentParser:
    parent = argparse.ArgumentParser(add_help=False)
    group = parent.add_argument_group(
        "game parameters",
        "Defaults: the paper's Section VII game (1 m/s, 0.6 m/s, 1 m, 2 m). Supported\n"
        f"range: speeds and lengths in [{MIN_SCALE:g}, {MAX_SCALE:g}], rho_v <= {MAX_RHO_V},\n"
        f"rho_l <= {MAX_RHO_L:g}.",
    )
    group.add_argument(
        "--evader-speed",
        type=_finite,
        metavar="M_PER_S",
        help="V_r^max, the robot's largest wheel speed, m/s; > 0 (default 1)",
    )
    group.add_argument(
        "--pursuer-speed",
        type=_finite,
        metavar="M_PER_S",
        help="V_d^max, the detection region's largest speed, m/s; "
        "0 <= it < evader speed (default 0.6)",
    )
    group.add_argument(
        "--half-axle",
        type=_finite,
        metavar="M",
        help="b, distance from the robot's centre to a wheel, m; > 0 (default 1)",
    )
    group.add_argument(
        "--detection-radius",
        type=_finite,
        metavar="M",
        help="r_d, radius of the detection region, m; > half-axle (default 2)",
    )
    group.add_argument(
        "--rho-v",
        type=_finite,
        metavar="RATIO",
        help="shortcut: pursuer speed = RATIO x evader speed; 0 <= RATIO < 1 (dimensionless)",
    )
    group.add_argument(
        "--rho-l",
        type=_finite,
        metavar="RATIO",
        help="shortcut: detection radius = RATIO x half-axle; RATIO > 1 (dimensionless)",
    )
    return parent


def game_from_args(args: argparse.Namespace) -> Game:
    """Build the :class:`~ddr_escape.game.Game` of the common game flags.

    Raises
    ------
    CLIError
        If a ratio breaks its rule, a ratio conflicts with an explicit speed or
        radius, or the game's own validation fails (the message names the flag).
    """
    from .game import Game

    evader_speed = _or_default(args.evader_speed, "evader_speed")
    half_axle = _or_default(args.half_axle, "half_axle")
    pursuer_speed = args.pursuer_speed
    detection_radius = args.detection_radius
    if args.rho_v is not None:
        if not 0 <= args.rho_v < 1:
            raise CLIError(
                f"--rho-v must be in [0, 1) (the region slower than the robot), got {args.rho_v!r}"
            )
        derived = args.rho_v * evader_speed
        if pursuer_speed is not None and not math.isclose(pursuer_speed, derived, rel_tol=1e-12):
            raise CLIError(
                f"--rho-v conflicts with --pursuer-speed: rho_v x evader speed = {derived!r} "
                f"!= {pursuer_speed!r}; give only one of them"
            )
        pursuer_speed = derived
    if args.rho_l is not None:
        if not args.rho_l > 1:
            raise CLIError(
                f"--rho-l must be > 1 (radius larger than the half-axle), got {args.rho_l!r}"
            )
        derived = args.rho_l * half_axle
        if detection_radius is not None and not math.isclose(
            detection_radius, derived, rel_tol=1e-12
        ):
            raise CLIError(
                f"--rho-l conflicts with --detection-radius: rho_l x half-axle = {derived!r} "
                f"!= {detection_radius!r}; give only one of them"
            )
        detection_radius = derived
    if pursuer_speed is None:
        pursuer_speed = DEFAULTS["pursuer_speed"]
    if detection_radius is None:
        detection_radius = DEFAULTS["detection_radius"]
    try:
        game = Game(evader_speed, pursuer_speed, half_axle, detection_radius)
    except ValueError as exc:
        message = str(exc)
        for name, flag in _GAME_FLAGS.items():
            if message.startswith(name):
                raise CLIError(f"{flag}: {message}") from None
        raise CLIError(message) from None
    check_supported_range(game, ratio_flags=(args.rho_v is not None, args.rho_l is not None))
    return game


def check_supported_range(game: Game, ratio_flags: tuple[bool, bool] = (False, False)) -> None:
    """Refuse valid games outside the range where the solver is known to work.

    The paper's rules (0 <= V_d < V_r, r_d > b) admit games whose numbers overflow or
    lose all precision: V_d/V_r within 1e-9 of 1 (times grow like 1/(1 - rho_v)),
    r_d/b above 1e6 (the solver's root brackets fail near 1e9), or lengths and
    speeds far from 1 m and 1 m/s (squares overflow or underflow). The CLI refuses
    those with a one-line message.
    """
    lo, hi = MIN_SCALE, MAX_SCALE
    for name in ("evader_speed", "half_axle", "detection_radius"):
        value = getattr(game, name)
        if not lo <= value <= hi:
            raise CLIError(
                f"{_GAME_FLAGS[name]}: {name} must be between {lo:g} and {hi:g} "
                f"(the CLI's supported range), got {value!r}"
            )
    if game.rho_v > MAX_RHO_V:
        flag = "--rho-v" if ratio_flags[0] else "--pursuer-speed"
        raise CLIError(
            f"{flag}: rho_v = pursuer_speed / evader_speed must be <= {MAX_RHO_V} (the "
            "CLI's supported range: closer to 1 the times, ~1/(1 - rho_v), lose their "
            f"precision), got {game.rho_v!r}"
        )
    if game.rho_l > MAX_RHO_L:
        flag = "--rho-l" if ratio_flags[1] else "--detection-radius"
        raise CLIError(
            f"{flag}: rho_l = detection_radius / half_axle must be <= {MAX_RHO_L:g} (the "
            f"solver's supported range), got {game.rho_l!r}"
        )


def _or_default(value: float | None, name: str) -> float:
    return DEFAULTS[name] if value is None else value


# ---------------------------------------------------------------------- small helpers
def _fmt(value: float, digits: int = 6) -> str:
    """A float for people: NaN as 'n/a', otherwise ``digits`` significant digits."""
    value = float(value)
    if math.isnan(value):
        return "n/a"
    if value == 0:
        return "0"
    return f"{value:.{digits}g}"


def _json_number(value: Any) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _table(rows: Sequence[tuple[str, str]], indent: str = "  ") -> str:
    width = max(len(key) for key, _ in rows)
    return "\n".join(f"{indent}{key.ljust(width)}  {val}" for key, val in rows)


def _prepare_dir(path: str | os.PathLike[str], flag: str) -> Path:
    """Create directory ``path`` (and parents) or raise CLIError naming ``flag``."""
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise CLIError(f"{flag}: '{out}' exists and is not a directory") from None
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise CLIError(f"{flag}: cannot create directory '{out}': {reason}") from None
    if not out.is_dir():
        raise CLIError(f"{flag}: '{out}' is not a directory")
    return out


def _prepare_file(
    path: str | os.PathLike[str], flag: str, suffixes: Sequence[str] | None = None
) -> Path:
    """Check an output file's suffix and create its parent directory, or raise CLIError."""
    out = Path(path)
    if suffixes is not None and out.suffix.lower() not in suffixes:
        allowed = ", ".join(suffixes)
        raise CLIError(f"{flag}: the file name must end in one of {allowed}, got '{out}'")
    if out.name in ("", ".", ".."):
        raise CLIError(f"{flag}: '{out}' is not a file name")
    if out.is_dir():
        raise CLIError(f"{flag}: '{out}' is a directory, not a file")
    parent = out.parent
    if str(parent) not in ("", "."):
        _prepare_dir(parent, flag)
    return out


class _Progress:
    """Progress lines ``[k/N] message`` on stderr (silent with ``--quiet``)."""

    def __init__(self, total: int, enabled: bool = True) -> None:
        self.total = total
        self.count = 0
        self.enabled = enabled
        self.start = time.perf_counter()

    def step(self, message: str) -> None:
        self.count += 1
        self.total = max(self.total, self.count)
        if self.enabled:
            elapsed = time.perf_counter() - self.start
            print(
                f"[{self.count}/{self.total}] {message} ({elapsed:.1f} s)",
                file=sys.stderr,
                flush=True,
            )

    def note(self, message: str) -> None:
        if self.enabled:
            print(f"      {message}", file=sys.stderr, flush=True)


def _use_agg() -> None:
    """Draw off-screen: the CLI only writes files."""
    import matplotlib

    matplotlib.use("Agg")


def _save_figure(fig: Any, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=150, bbox_inches="tight")
    plt.close(fig)


def _optional_module(name: str) -> Any | None:
    """Import ``ddr_escape.NAME`` if it exists, else None (for demo's graceful degradation)."""
    import importlib

    try:
        return importlib.import_module(f"ddr_escape.{name}")
    except ModuleNotFoundError as exc:
        if exc.name in (f"ddr_escape.{name}",):
            return None
        raise


def _require_module(name: str, what: str) -> Any:
    module = _optional_module(name)
    if module is None:
        raise RuntimeError(f"{what} needs the module ddr_escape.{name}, which is not installed")
    return module


def _game_rows(game: Game) -> list[tuple[str, str]]:
    return [
        ("evader speed V_r^max", f"{_fmt(game.evader_speed)} m/s"),
        ("pursuer speed V_d^max", f"{_fmt(game.pursuer_speed)} m/s"),
        ("half-axle b", f"{_fmt(game.half_axle)} m"),
        ("detection radius r_d", f"{_fmt(game.detection_radius)} m"),
        ("rho_v = V_d^max / V_r^max", _fmt(game.rho_v)),
        ("rho_l = r_d / b", _fmt(game.rho_l)),
    ]


def _usable_part_text(game: Game) -> str:
    return " U ".join(f"[{a:.6f}, {b:.6f}]" for a, b in game.usable_part()) + " rad"


# ---------------------------------------------------------------------- value
def _cmd_value(args: argparse.Namespace) -> int:
    import numpy as np

    from .feedback import feedback, realistic_feedback
    from .frames import realistic_to_reduced
    from .value import Region, solve

    game = game_from_args(args)
    world = None
    if args.realistic is not None:
        if args.x is not None or args.y is not None:
            raise CLIError("give either X Y (a reduced state) or --realistic, not both")
        xp, yp, xe, ye, theta = args.realistic
        x, y = (float(v) for v in realistic_to_reduced(xp, yp, xe, ye, theta))
        world = realistic_feedback(game, xp, yp, xe, ye, theta, dispersal=args.dispersal)
    else:
        if args.x is None:
            raise CLIError("X and Y are required (the reduced state, m), or use --realistic")
        if args.y is None:
            raise CLIError("argument Y is required (the reduced y, m)")
        x, y = args.x, args.y
    sol = solve(game, x, y, dispersal=args.dispersal)
    u1, u2, v1, v2 = (float(np.asarray(c)) for c in feedback(game, x, y, dispersal=args.dispersal))
    region = Region(int(np.asarray(sol.region))).name.lower()
    value = float(np.asarray(sol.value))
    extras = {
        "terminal_angle": float(np.asarray(sol.terminal_angle)),
        "rotation_time": float(np.asarray(sol.rotation_time)),
        "translation_time": float(np.asarray(sol.translation_time)),
        "rotation_rate": float(np.asarray(sol.rotation_rate)),
    }
    if args.json:
        out: dict[str, Any] = {
            "x": x,
            "y": y,
            "value": _json_number(value),
            "region": region,
            "evader_control": [_json_number(u1), _json_number(u2)],
            "pursuer_control": [_json_number(v1), _json_number(v2)],
        }
        out.update({k: _json_number(v) for k, v in extras.items()})
        if world is not None:
            out["realistic_state"] = list(args.realistic)
            out["pursuer_heading_world"] = _json_number(np.asarray(world[3]))
        out["game"] = {
            "evader_speed": game.evader_speed,
            "pursuer_speed": game.pursuer_speed,
            "half_axle": game.half_axle,
            "detection_radius": game.detection_radius,
        }
        print(json.dumps(out, indent=2))
        return 0
    rows = []
    if world is not None:
        xp, yp, xe, ye, theta = args.realistic
        rows.append(
            (
                "realistic state",
                f"pursuer ({_fmt(xp)}, {_fmt(yp)}) m, evader "
                f"({_fmt(xe)}, {_fmt(ye)}) m heading {_fmt(theta)} rad",
            )
        )
    rows += [
        ("reduced state (x, y)", f"({_fmt(x)}, {_fmt(y)}) m"),
        ("value (time to escape)", f"{_fmt(value)} s"),
        ("region", region),
        ("terminal angle s", f"{_fmt(extras['terminal_angle'])} rad"),
        ("rotation time", f"{_fmt(extras['rotation_time'])} s"),
        ("translation time", f"{_fmt(extras['translation_time'])} s"),
        ("evader control (u1, u2)", f"({_fmt(u1)}, {_fmt(u2)}) m/s (left, right wheel)"),
        (
            "pursuer control (v1, v2)",
            f"({_fmt(v1)} m/s, {_fmt(v2)} rad) (speed, heading in the robot's frame)",
        ),
    ]
    if world is not None:
        rows.append(("pursuer heading (world)", f"{_fmt(float(np.asarray(world[3])))} rad"))
    print(_table(rows, indent=""))
    return 0


# ---------------------------------------------------------------------- simulate
def _initial_state(args: argparse.Namespace) -> tuple[float, float, float, float, float]:
    """The realistic initial state (xp, yp, xe, ye, theta_e) of ``simulate``."""
    from .frames import reduced_to_realistic

    if args.state is not None and args.reduced is not None:
        raise CLIError("give either --state or --reduced, not both")
    if args.state is not None:
        return tuple(args.state)  # type: ignore[return-value]
    if args.reduced is not None:
        x, y = args.reduced
        theta = math.pi / 2  # evader at the origin heading +y
        xp, yp = reduced_to_realistic(x, y, 0.0, 0.0, theta)
        return float(xp), float(yp), 0.0, 0.0, theta
    section7 = _require_module("section7", "the default initial state of simulate")
    return tuple(float(v) for v in section7.paper_initial_state())  # type: ignore[return-value]


def _check_period_count(
    game: Game, state: Sequence[float], max_time: float | None, period: float
) -> None:
    """Refuse a sample-and-hold play of more than MAX_CONTROL_PERIODS periods (hours of CPU)."""
    if max_time is None:
        from .frames import realistic_to_reduced

        x, y = realistic_to_reduced(*state)
        value = float(game.value(x, y))
        speed_gap = game.evader_speed - game.pursuer_speed
        # the simulator's default horizon
        max_time = 10 * value + game.detection_radius / speed_gap
    count = max_time / period
    if count > MAX_CONTROL_PERIODS:
        raise CLIError(
            f"--control-period: at most {MAX_CONTROL_PERIODS} control periods per play, "
            f"got {max_time:.6g} s / {period:.6g} s = {count:.3g}; raise the period or "
            "lower --max-time"
        )


def _write_result(result: Any, path: Path) -> None:
    if path.suffix.lower() == ".json":
        result.to_json(path)
    else:
        result.to_csv(path)


def _result_figure(result: Any) -> Any:
    """A figure of a simulated play: reduced space (left), realistic space (right)."""
    import matplotlib.pyplot as plt

    from . import section7

    fig, (ax_r, ax_w) = plt.subplots(1, 2, figsize=(11, 5), layout="constrained")
    section7.draw_reduced_play(ax_r, result)
    section7.draw_realistic_play(ax_w, result)
    ax_r.set_title("reduced space (the region's centre in the robot's frame)")
    escape = result.escape_time
    title = "no escape" if escape is None else f"escape at t = {escape:.3f} s"
    ax_w.set_title(f"realistic space: {title} ({result.evader} vs {result.pursuer})")
    return fig


def _cmd_simulate(args: argparse.Namespace) -> int:
    game = game_from_args(args)
    if args.max_time is not None and args.max_time <= 0:
        raise CLIError(f"--max-time must be > 0 s, got {args.max_time!r}")
    if args.control_period is not None and args.control_period <= 0:
        raise CLIError(f"--control-period must be > 0 s, got {args.control_period!r}")
    output = _prepare_file(args.output, "--output", (".csv", ".json")) if args.output else None
    figure = (
        _prepare_file(args.figure, "--figure", tuple(f".{f}" for f in FIGURE_FORMATS))
        if args.figure
        else None
    )
    gif = _prepare_file(args.gif, "--gif", (".gif", ".mp4")) if args.gif else None
    state = _initial_state(args)
    if args.control_period is not None:
        _check_period_count(game, state, args.max_time, args.control_period)
    simulation = _require_module("simulation", "simulate")
    result = simulation.simulate(
        game,
        state,
        evader=args.evader,
        pursuer=args.pursuer,
        max_time=args.max_time,
        control_period=args.control_period,
    )
    escape = getattr(result, "escape_time", None)
    if escape is None or (isinstance(escape, float) and math.isnan(escape)):
        end = float(result.times[-1]) if len(result.times) else 0.0
        print(f"no escape within {_fmt(end)} s (evader {args.evader}, pursuer {args.pursuer})")
    else:
        print(
            f"escape time: {_fmt(float(escape))} s (evader {args.evader}, pursuer {args.pursuer})"
        )
    phases = _phase_durations(game, result)
    if phases:
        print(f"time in each region: {phases}")
    if output is not None:
        _write_result(result, output)
        print(f"trajectory written to {output}")
    if figure is not None:
        _use_agg()
        _save_figure(_result_figure(result), figure)
        print(f"figure written to {figure}")
    if gif is not None:
        _use_agg()
        animation = _require_module("animation", "--gif")
        written = animation.animate(result, gif)
        print(f"animation written to {written if written is not None else gif}")
    return 0


# ---------------------------------------------------------------------- figures
def _cmd_figures(args: argparse.Namespace) -> int:
    out = _prepare_dir(args.out, "--out")
    _use_agg()
    figures = _require_module("figures", "figures")
    progress = _Progress(_paper_figure_steps(), enabled=not args.quiet)
    paths = figures.write_paper_figures(out, fmt=args.format, progress=_figure_callback(progress))
    for path in paths:
        print(f"written: {path}")
    return 0


def _paper_figure_steps() -> int:
    """Progress steps of ``write_paper_figures``: six figures and the Section VII play."""
    return 3 if _optional_module("section7") is None else 7


def _figure_callback(progress: _Progress) -> Callable[[str], None]:
    """Turn ``write_paper_figures``' messages into ``[k/N] ...`` progress lines.

    "drawing fig2" and "computing ..." are steps (that is where the time goes);
    "writing fig2.png" follows its drawing at once and is not shown; anything else
    (e.g. "skipping fig4-fig6: ...") is a note.
    """
    state = {"fmt": None}

    def callback(message: Any = "", *rest: Any, **kw: Any) -> None:
        text = str(message)
        if text.startswith("writing"):
            state["fmt"] = text.rsplit(".", 1)[-1] if "." in text else None
        elif text.startswith(("drawing", "computing")):
            progress.step(text)
        else:
            progress.note(text)

    return callback


# ---------------------------------------------------------------------- partition
def _cmd_partition(args: argparse.Namespace) -> int:
    game = game_from_args(args)
    out = _prepare_file(args.out, "--out", tuple(f".{f}" for f in FIGURE_FORMATS))
    _use_agg()
    plotting = _require_module("plotting", "partition")
    fig = plotting.partition_figure(game, contours=args.contours, arrows=args.arrows or False)
    fig = getattr(fig, "figure", fig)  # an Axes or a Figure
    _save_figure(fig, out)
    print(f"partition written to {out}")
    return 0


# ---------------------------------------------------------------------- sweep
def _cmd_sweep(args: argparse.Namespace) -> int:
    for flag, values, rule, ok in (
        ("--rho-v", args.rho_v_values, f"in [0, {MAX_RHO_V}]", lambda v: 0 <= v <= MAX_RHO_V),
        ("--rho-l", args.rho_l_values, f"in (1, {MAX_RHO_L:g}]", lambda v: 1 < v <= MAX_RHO_L),
    ):
        bad = [v for v in values if not ok(v)]
        if bad:
            raise CLIError(f"{flag}: every value must be {rule}, got {bad[0]!r}")
    out = _prepare_dir(args.out, "--out")
    _use_agg()
    characterization = _require_module("characterization", "sweep")
    progress = _Progress(2 + len(SWEEP_FIGURE_NAMES), enabled=not args.quiet)
    n_games = len(args.rho_v_values) * len(args.rho_l_values)
    progress.step(f"solving {n_games} games ({args.n_states} states each)")
    with contextlib.ExitStack() as stack:
        client = _dask_client(args.scheduler, stack) if args.scheduler else None
        table = characterization.sweep(
            args.rho_v_values,
            args.rho_l_values,
            n_states=args.n_states,
            progress=False if args.quiet else None,
            client=client,
        )
    csv_path = out / "sweep.csv"
    progress.step(f"writing {csv_path.name}")
    characterization.write_csv(table, csv_path)
    written = [csv_path]
    for i, fig in enumerate(characterization.sweep_figures(table)):
        name = SWEEP_FIGURE_NAMES[i] if i < len(SWEEP_FIGURE_NAMES) else f"sweep_{i + 1}"
        path = out / f"{name}.{args.format}"
        progress.step(f"writing {path.name}")
        _save_figure(fig, path)
        written.append(path)
    print(_format_rows(_sweep_rows(table)))
    print()
    for path in written:
        print(f"written: {path}")
    return 0


SWEEP_FIGURE_NAMES = ("sweep_regions", "sweep_saved_flee", "sweep_saved_straight")


def _sweep_rows(table: Any) -> list[dict[str, Any]]:
    names = table.dtype.names or ()
    return [{name: float(row[name]) for name in names} for row in table]


def _dask_client(address: str, stack: contextlib.ExitStack) -> Any:
    """A Dask client for ``--scheduler``: 'local' starts a cluster on this machine."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise RuntimeError(
            "--scheduler needs dask.distributed (pip install 'ddr-escape[distributed]')"
        ) from None
    if address == "local":
        cluster = stack.enter_context(
            LocalCluster(
                n_workers=max(1, min(os.cpu_count() or 1, 8)),
                threads_per_worker=1,
                processes=False,
                dashboard_address=None,
            )
        )
        return stack.enter_context(Client(cluster))
    try:
        return stack.enter_context(Client(address, timeout="10s"))
    except (OSError, TimeoutError) as exc:
        raise CLIError(f"--scheduler: cannot connect to {address!r}: {exc}") from None


# ---------------------------------------------------------------------- benchmark
def _cmd_benchmark(args: argparse.Namespace) -> int:
    import dataclasses

    game = game_from_args(args)
    benchmarking = _require_module("benchmarking", "benchmark")
    kwargs: dict[str, Any] = {"game": game}
    for name in ("n_states", "latency_calls", "repeats"):
        if getattr(args, name) is not None:
            kwargs[name] = getattr(args, name)
    rows = list(benchmarking.run_benchmarks(**kwargs))
    table = []
    for row in rows:
        item = dataclasses.asdict(row) if dataclasses.is_dataclass(row) else row
        if isinstance(item, dict) and {"name", "measured", "unit"} <= set(item):
            item = dict(item)
            item = {
                "quantity": item.pop("name"),
                "measured": f"{_fmt(item.pop('measured'), 4)} {item.pop('unit')}",
                **item,
            }
        table.append(item)
    print(_format_rows(table))
    return 0


def _format_rows(rows: Any) -> str:
    """A plain-text table of a list of dicts (or of sequences, or of strings)."""
    rows = list(rows)
    if not rows:
        return "(no benchmarks)"
    if all(isinstance(r, str) for r in rows):
        return "\n".join(rows)
    if all(isinstance(r, dict) for r in rows):
        header = list(dict.fromkeys(k for r in rows for k in r))
        body = [[_cell(r.get(k, "")) for k in header] for r in rows]
    else:
        header = []
        body = [[_cell(v) for v in r] for r in rows]
    table = ([header] if header else []) + body
    widths = [max(len(row[i]) for row in table if i < len(row)) for i in range(len(table[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False)) for row in table]
    if header:
        lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(line.rstrip() for line in lines)


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return _fmt(value, 4)
    return str(value)


# ---------------------------------------------------------------------- demo
def _cmd_demo(args: argparse.Namespace) -> int:
    import numpy as np

    from .game import Game

    start = time.perf_counter()
    out = _prepare_dir(args.out, "--out")
    game = Game.paper()
    simulation = _optional_module("simulation")
    section7 = _optional_module("section7")
    figures = _optional_module("figures")
    animation = None if args.no_animation else _optional_module("animation")
    simulated = section7 is not None or simulation is not None
    fig_steps = _paper_figure_steps() if figures else 0
    total = 1 + simulated + fig_steps + (1 if animation else 0)
    progress = _Progress(total, enabled=not args.quiet)
    skipped: list[str] = []

    progress.step("solving the Section VII game")
    tau_s = float(np.asarray(game.switch_time(PAPER_SWITCH_S)))
    # The Section VII play ends at s = 0.3 and starts where that trajectory stops
    # being optimal (on the dispersal surface).
    t0 = float(np.asarray(game.end_of_validity(PAPER_SWITCH_S)))
    x0, y0 = (float(np.asarray(v)) for v in game.retro_state(PAPER_SWITCH_S, t0))
    if abs(y0) < 1e-12 * game.detection_radius:
        y0 = 0.0  # on the dispersal surface, up to rounding
    result = None
    if section7 is not None:
        progress.step("simulating the Section VII play")
        result = section7.paper_play()
        from .frames import realistic_to_reduced

        state = tuple(float(v) for v in section7.paper_initial_state())
        x0, y0 = (float(np.asarray(v)) for v in realistic_to_reduced(*state))
    elif simulation is not None:
        from .frames import reduced_to_realistic

        progress.step("simulating the Section VII play")
        theta = math.pi / 2
        xp, yp = (float(np.asarray(v)) for v in reduced_to_realistic(x0, y0, 0.0, 0.0, theta))
        result = simulation.simulate(game, (xp, yp, 0.0, 0.0, theta))
    else:
        skipped.append("simulation of the play (ddr_escape.simulation not available)")
    sol = game.solve(x0, y0)
    value = float(np.asarray(sol.value))
    rows = _game_rows(game) + [
        ("usable part", _usable_part_text(game)),
        (f"switch time tau_s(s={PAPER_SWITCH_S})", f"{_fmt(tau_s)} s"),
        ("initial reduced state (x, y)", f"({_fmt(x0)}, {_fmt(y0)}) m"),
        (
            "value at the initial state",
            f"{_fmt(value)} s (paper: {PAPER_ESCAPE_TIME} s, "
            f"difference {_fmt(value - PAPER_ESCAPE_TIME, 3)} s)",
        ),
    ]
    if result is not None:
        escape = float(result.escape_time) if result.escape_time is not None else float("nan")
        rows.append(
            (
                "escape time of the simulated play",
                f"{_fmt(escape)} s (paper: {PAPER_ESCAPE_TIME} s, "
                f"difference {_fmt(escape - PAPER_ESCAPE_TIME, 3)} s)",
            )
        )
    rows += [
        ("phase 1: rotation in place", f"{_fmt(float(np.asarray(sol.rotation_time)))} s"),
        ("phase 2: full-speed translation", f"{_fmt(float(np.asarray(sol.translation_time)))} s"),
    ]
    if result is not None:
        phases = _phase_durations(game, result)
        if phases:
            rows.append(("phases of the simulated play", phases))

    print("ddr-escape demo: the game of Section VII of U. Ruiz, 'Minimum Time Strategies for a")
    print("Differential Drive Robot Escaping from a Circular Detection Region'")
    print()
    print(_table(rows))
    print(flush=True)

    written: list[Path] = []
    if result is not None:
        csv_path = out / "section7_play.csv"
        result.to_csv(csv_path)
        written.append(csv_path)
    if figures is not None:
        _use_agg()
        paths = [
            Path(p)
            for p in figures.write_paper_figures(
                out, fmt=args.format, progress=_figure_callback(progress)
            )
        ]
        written += paths
        missing = [f"fig{i}" for i in range(1, 7) if not any(p.stem == f"fig{i}" for p in paths)]
        if missing:
            reason = "ddr_escape.section7 not available" if section7 is None else "not written"
            skipped.append(f"{', '.join(missing)} ({reason})")
    else:
        skipped.append("paper figures (ddr_escape.figures not available)")
    if args.no_animation:
        pass
    elif animation is None:
        skipped.append("animation (ddr_escape.animation not available)")
    elif result is None:
        skipped.append("animation (no simulated play)")
    else:
        _use_agg()
        gif = out / "section7.gif"
        progress.step(f"writing {gif.name}")
        made = animation.animate(result, gif)
        written.append(Path(made) if made is not None else gif)

    if written:
        print(f"files written to {out}/:")
        for path in written:
            print(f"  {path.name}")
    if skipped:
        print("skipped:")
        for item in skipped:
            print(f"  {item}")
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0


def _phase_durations(game: Game, result: Any) -> str:
    """'rotation 0.604 s, primary 3.233 s': time spent in each region during a play.

    Each interval between two samples is labelled by the region of the midpoint of
    its reduced states (the samples themselves may lie on a surface, or on the
    wrong side of it by rounding; the simulator puts a sample at every switch).
    """
    import numpy as np

    from .value import Region

    times = np.asarray(getattr(result, "times", ()), dtype=float)
    reduced = np.asarray(getattr(result, "reduced", ()), dtype=float)
    if times.size < 2 or reduced.shape != (times.size, 2):
        return ""
    mid = 0.5 * (reduced[1:] + reduced[:-1])
    labels = game.solve(mid[:, 0], mid[:, 1]).region
    durations: dict[str, float] = {}
    for label, dt in zip(labels, np.diff(times), strict=True):
        name = Region(int(label)).name.lower()
        durations[name] = durations.get(name, 0.0) + float(dt)
    return ", ".join(f"{name} {_fmt(d, 4)} s" for name, d in durations.items() if d > 0)


# ---------------------------------------------------------------------- the parser
_GAME_EPILOG = """\
units: lengths in m, speeds in m/s, angles in rad, times in s.
"""


def _add_output_dir_options(p: argparse.ArgumentParser, default: str) -> None:
    """--out DIR, --format and --quiet, shared by the subcommands that write figures."""
    p.add_argument(
        "--out",
        default=default,
        metavar="DIR",
        help=f"output directory, created if needed (default ./{default})",
    )
    p.add_argument(
        "--format", choices=FIGURE_FORMATS, default="png", help="figure file format (default png)"
    )
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")


def _sub(
    subparsers: Any,
    name: str,
    help_: str,
    description: str,
    examples: str,
    parents: Sequence[argparse.ArgumentParser] = (),
) -> argparse.ArgumentParser:
    epilog = _GAME_EPILOG + "\nexamples:\n" + examples
    return subparsers.add_parser(
        name,
        help=help_,
        description=description,
        epilog=epilog,
        parents=list(parents),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def build_parser() -> argparse.ArgumentParser:
    """The ``ddr-escape`` argument parser with all its subcommands."""
    from . import __version__

    parser = _Parser(
        prog=PROG,
        description=(
            "Exact solution of the pursuit-evasion game of a differential drive robot\n"
            "escaping from a circular detection region (U. Ruiz, arXiv 2501.18899)."
        ),
        epilog=_GAME_EPILOG + "\nexamples:\n  ddr-escape demo\n  ddr-escape value 1.5 0.2 --json\n"
        "\nRun 'ddr-escape SUBCOMMAND --help' for the flags of a subcommand.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    subparsers = parser.add_subparsers(
        dest="command", metavar="SUBCOMMAND", required=True, parser_class=_Parser
    )
    game = _game_parent()

    p = _sub(
        subparsers,
        "demo",
        "solve the paper's Section VII game, print a summary, write figures",
        "Solve the game of the paper's Section VII (V_r = 1 m/s, V_d = 0.6 m/s, b = 1 m,\n"
        "r_d = 2 m), print a summary (ratios, usable part, switch time, the escape time\n"
        "of the Section VII play against the paper's 3.84 s and its phases), and write\n"
        "the paper's figures and an animation of the play into DIR.",
        "  ddr-escape demo\n  ddr-escape demo --out results --no-animation\n",
    )
    p.add_argument(
        "--out",
        default="ddr-escape-output",
        metavar="DIR",
        help="output directory, created if needed (default ./ddr-escape-output)",
    )
    p.add_argument(
        "--format", choices=FIGURE_FORMATS, default="png", help="figure file format (default png)"
    )
    p.add_argument("--no-animation", action="store_true", help="do not write the GIF")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    p.set_defaults(handler=_cmd_demo)

    p = _sub(
        subparsers,
        "value",
        "value, region and optimal controls at a state",
        "The value V (time to escape under optimal play, s), the region of the\n"
        "solution and both players' optimal controls at a reduced state (x, y): the\n"
        "pursuer's position in the robot's frame (robot at the origin heading +y,\n"
        "x to its right), in m. Or give a realistic (world) state with --realistic.\n"
        "Controls: evader wheel speeds u1, u2 (left, right) in m/s; pursuer speed v1\n"
        "in m/s and heading v2 in rad (in the robot's frame, clockwise from its heading).",
        "  ddr-escape value 1.5 0.2\n"
        "  ddr-escape value 0 0 --json --rho-v 0.5\n"
        "  ddr-escape value --realistic 0 0 0.5 1 1.57   # XP YP XE YE THETA\n"
        "  ddr-escape value -1e-3 -0.5\n",
        parents=[game],
    )
    p.add_argument("x", nargs="?", type=_coordinate, metavar="X", help="reduced x, m")
    p.add_argument("y", nargs="?", type=_coordinate, metavar="Y", help="reduced y, m")
    p.add_argument(
        "--realistic",
        nargs=5,
        type=_coordinate,
        metavar=("XP", "YP", "XE", "YE", "THETA"),
        help="realistic state instead: pursuer (XP, YP) m, evader (XE, YE) m, "
        "evader heading THETA rad (counter-clockwise from world x)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object")
    p.add_argument(
        "--dispersal",
        choices=("upper", "lower"),
        default="upper",
        help="which optimal play on the dispersal surface y = 0 (default upper)",
    )
    p.set_defaults(handler=_cmd_value)

    p = _sub(
        subparsers,
        "simulate",
        "simulate a play and write its trajectory",
        "Simulate a play from a realistic state (--state) or a reduced state (--reduced,\n"
        "the robot at the origin heading +y); without either, the paper's Section VII\n"
        "initial state. Prints the escape time; writes the trajectory (CSV or JSON, by\n"
        "the suffix of --output), a figure and an animation.",
        "  ddr-escape simulate --reduced 1.5 0 --output play.csv --figure play.png\n"
        "  ddr-escape simulate --state 0 0 0.5 1 1.57 --evader flee --pursuer chase\n",
        parents=[game],
    )
    p.add_argument(
        "--state",
        nargs=5,
        type=_coordinate,
        metavar=("XP", "YP", "XE", "YE", "THETA"),
        help="realistic initial state: pursuer (XP, YP) m, evader (XE, YE) m, heading THETA rad",
    )
    p.add_argument(
        "--reduced",
        nargs=2,
        type=_coordinate,
        metavar=("X", "Y"),
        help="reduced initial state (x, y), m",
    )
    p.add_argument(
        "--evader",
        choices=EVADER_STRATEGIES,
        default="optimal",
        help="evader strategy (default optimal)",
    )
    p.add_argument(
        "--pursuer",
        choices=PURSUER_STRATEGIES,
        default="optimal",
        help="pursuer strategy (default optimal)",
    )
    p.add_argument(
        "--max-time",
        type=_finite,
        metavar="S",
        help="stop after S seconds of play, s (default: well past the optimal escape time)",
    )
    p.add_argument(
        "--control-period",
        type=_finite,
        metavar="S",
        help="sample-and-hold period of the controls, s (default continuous)",
    )
    p.add_argument("--output", metavar="PATH", help="write the trajectory: PATH.csv or PATH.json")
    p.add_argument("--figure", metavar="PATH", help="write a figure: .png, .svg or .pdf")
    p.add_argument("--gif", metavar="PATH", help="write an animation: .gif (or .mp4)")
    p.set_defaults(handler=_cmd_simulate)

    p = _sub(
        subparsers,
        "figures",
        "write the paper's figures 1-6",
        "Write the paper's figures 1-6 (Section VII game) into DIR.",
        "  ddr-escape figures --out figs --format pdf\n",
    )
    _add_output_dir_options(p, "ddr-escape-output")
    p.set_defaults(handler=_cmd_figures)

    p = _sub(
        subparsers,
        "partition",
        "draw the regions of the reduced space",
        "Draw the partition of the reduced space (x, y in m) into the primary (blue)\n"
        "and rotation (golden) regions, with the transition (red) and dispersal (green)\n"
        "surfaces and optionally contours of the value (s) and the players' controls.",
        "  ddr-escape partition --out partition.png --contours 10 --arrows --rho-v 0.3\n"
        "  ddr-escape partition --out p.svg --arrows pursuer --rho-l 4\n",
        parents=[game],
    )
    p.add_argument(
        "--out",
        default="partition.png",
        metavar="PATH",
        help="output file: .png, .svg or .pdf (default partition.png)",
    )
    p.add_argument(
        "--contours",
        type=_whole_number(0, 1000),
        nargs="?",
        const=10,
        default=0,
        metavar="N",
        help="number of value contours (time to escape, s); 10 when the flag is given "
        "alone, 0 for none",
    )
    p.add_argument(
        "--arrows",
        nargs="?",
        const="velocity",
        choices=("velocity", "pursuer"),
        help="arrows on a grid: 'velocity' (the default when the flag is given) is the\n"
        "reduced-space velocity under optimal play; 'pursuer' its optimal heading",
    )
    p.set_defaults(handler=_cmd_partition)

    p = _sub(
        subparsers,
        "sweep",
        "characterize the solution over (rho_v, rho_l)",
        "Solve the game for every pair of ratios rho_v = V_d/V_r (in [0, 1)) and\n"
        "rho_l = r_d/b (> 1), with V_r = 1 m/s and b = 1 m (so times are in units of\n"
        "b/V_r, s), and write a CSV table (sweep.csv) and heatmaps into DIR.\n"
        "A LIST is A,B,C or START:STOP:COUNT (COUNT evenly spaced values).",
        "  ddr-escape sweep --rho-v 0:0.9:10 --rho-l 1.5,2,4 --out sweep\n",
    )
    p.add_argument(
        "--rho-v",
        dest="rho_v_values",
        type=_number_list,
        default=[0.2, 0.4, 0.6, 0.8],
        metavar="LIST",
        help="values of rho_v, dimensionless (default 0.2,0.4,0.6,0.8)",
    )
    p.add_argument(
        "--rho-l",
        dest="rho_l_values",
        type=_number_list,
        default=[1.5, 2.0, 4.0],
        metavar="LIST",
        help="values of rho_l, dimensionless (default 1.5,2,4)",
    )
    p.add_argument(
        "--n-states",
        type=_whole_number(2, MAX_STATES),
        default=20_000,
        metavar="N",
        help="sample states of the disk per game for the mean/max columns "
        "(default 20000; about 0.03 s per game)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on a Dask cluster: its scheduler's address, e.g. tcp://127.0.0.1:8786, "
        "or 'local' for a cluster on this machine (needs dask.distributed)",
    )
    _add_output_dir_options(p, "ddr-escape-sweep")
    p.set_defaults(handler=_cmd_sweep)

    p = _sub(
        subparsers,
        "benchmark",
        "time the solver and print a table",
        "Time the value on many random states of the disk (s, and ns per state) and\n"
        "the feedback latency for one state (microseconds), and print a table.",
        "  ddr-escape benchmark --n-states 100000 --repeats 1\n",
        parents=[game],
    )
    p.add_argument(
        "--n-states",
        type=_whole_number(100, MAX_STATES),
        metavar="N",
        help="random states for the vectorised value, >= 100 (default 1000000)",
    )
    p.add_argument(
        "--latency-calls",
        type=_whole_number(1, 1_000_000),
        metavar="N",
        help="calls averaged for each single-state latency (default 2000)",
    )
    p.add_argument(
        "--repeats",
        type=_whole_number(1, 100),
        metavar="N",
        help="best of N runs (default 3)",
    )
    p.set_defaults(handler=_cmd_benchmark)
    return parser


# ---------------------------------------------------------------------- entry point
def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 failure, 2 bad input)."""
    debug = os.environ.get("DDR_ESCAPE_DEBUG", "") not in ("", "0")
    try:
        parser = build_parser()
        args = parser.parse_args(None if argv is None else list(argv))
        with warnings.catch_warnings():
            if not debug:
                # numpy's overflow/invalid warnings are noise in a command's output
                warnings.simplefilter("ignore", RuntimeWarning)
            return int(args.handler(args) or 0)
    except SystemExit as exc:  # argparse: --help, --version, usage errors
        code = exc.code
        if code is None:
            return 0
        if isinstance(code, int):
            return code
        _error_line(str(code))
        return 2
    except CLIError as exc:
        _error_line(str(exc))
        return 2
    except ValueError as exc:  # the library's input validation
        if debug:
            raise
        _error_line(str(exc))
        return 2
    except KeyboardInterrupt:
        _error_line("interrupted")
        return 130
    except BrokenPipeError:
        with contextlib.suppress(Exception):
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115
        return 1
    except Exception as exc:  # never a traceback for the user, unless debugging
        if debug:
            raise
        _error_line(f"{type(exc).__name__}: {exc} (set DDR_ESCAPE_DEBUG=1 for a traceback)")
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

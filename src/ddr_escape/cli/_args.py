"""Reading the command line: the parser class, argument types, the game flags and the
helpers that every command's parser shares.

Every value is checked where it is parsed or, for the game, by the library's own
rules (:class:`~ddr_escape.model.GameParameters`); a mistake becomes a
:class:`CLIError` whose message names the flag.

Each command module adds its own subcommand with :func:`add_subcommand` (the units
line, optional notes and the examples as its epilog) and the shared flags with
:func:`add_animation_options` and :func:`add_output_dir_options`.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import re
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from ..game import Game
from ..model import _policy as policy
from ._report import error_line

__all__ = [
    "GAME_EPILOG",
    "CLIError",
    "Parser",
    "add_animation_options",
    "add_output_dir_options",
    "add_subcommand",
    "coordinate",
    "finite",
    "game_from_args",
    "game_parent",
    "number_list",
    "whole_number",
]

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


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line on stderr and exit status 2."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        error_line(f"{message} (see '{self.prog} --help')")
        raise SystemExit(2)

    def parse_args(self, args: Any = None, namespace: Any = None) -> argparse.Namespace:
        """Parse; an unknown flag after a subcommand points to that subcommand's help."""
        ns, extras = self.parse_known_args(args, namespace)
        if extras:
            sub = self
            for action in self._actions:
                if isinstance(action, argparse._SubParsersAction):
                    sub = action.choices.get(getattr(ns, action.dest, None), self)
            sub.error(f"unrecognized arguments: {' '.join(extras)}")
        return ns


# ---------------------------------------------------------------------- argument types
def finite(text: str) -> float:
    """argparse type: a finite float (rejects 'nan', 'inf', '1e999', 'abc')."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def coordinate(text: str) -> float:
    """argparse type: a finite position (m) or angle (rad) within ±MAX_COORDINATE."""
    value = finite(text)
    if abs(value) > policy.MAX_COORDINATE:
        raise argparse.ArgumentTypeError(
            f"must be within +-{policy.MAX_COORDINATE:g} (the supported range), got {text!r}"
        )
    return value


def whole_number(lo: int, hi: int) -> Callable[[str], int]:
    """argparse type factory: a whole number in [lo, hi]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except (TypeError, ValueError):
            value = None
            with contextlib.suppress(TypeError, ValueError, OverflowError):
                number = float(text)  # "1e6", "2.0e4": whole numbers written as floats
                if number.is_integer():
                    value = int(number)
        if value is None or not lo <= value <= hi:
            raise argparse.ArgumentTypeError(
                f"must be a whole number in [{lo}, {hi}], got {text!r}"
            )
        return value

    return parse


def number_list(text: str) -> list[float]:
    """argparse type: ``A,B,C`` (a list) or ``START:STOP:COUNT`` (COUNT evenly spaced values)."""
    most = policy.MAX_SWEEP_VALUES
    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise argparse.ArgumentTypeError(f"a range must be START:STOP:COUNT, got {text!r}")
        start, stop = finite(parts[0]), finite(parts[1])
        try:
            count = int(parts[2])
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"the COUNT of START:STOP:COUNT must be a whole number, got {parts[2]!r}"
            ) from None
        if not 1 <= count <= most:
            raise argparse.ArgumentTypeError(
                f"the COUNT of START:STOP:COUNT must be in 1..{most}, got {count}"
            )
        if count == 1:
            return [start]
        step = (stop - start) / (count - 1)
        return [start + i * step for i in range(count - 1)] + [stop]
    items = [item for item in text.split(",") if item.strip()]
    if not items:
        raise argparse.ArgumentTypeError(f"must be a comma-separated list of numbers, got {text!r}")
    if len(items) > most:
        raise argparse.ArgumentTypeError(f"at most {most} values, got {len(items)}")
    return [finite(item.strip()) for item in items]


# ---------------------------------------------------------------------- subcommand parsers
GAME_EPILOG = """\
units: lengths in m, speeds in m/s, angles in rad, times in s.
"""
"""The units line that opens the epilog of the top-level parser and of every subcommand."""


def add_subcommand(
    subparsers: Any,
    name: str,
    help_: str,
    description: str,
    examples: str,
    parents: Sequence[argparse.ArgumentParser] = (),
    notes: str = "",
) -> argparse.ArgumentParser:
    """Add subcommand ``name`` to ``subparsers`` and return its parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The top-level parser's subcommands.
    name, help_, description : str
        The subcommand's name, its one line in the top-level help, and the text
        under its usage line.
    examples : str
        Example command lines, each indented by two spaces and ending with a newline.
    parents : sequence of argparse.ArgumentParser
        Parent parsers whose flags it takes (:func:`game_parent`).
    notes : str
        Text between the units line and the examples (empty: none).

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser; its epilog is :data:`GAME_EPILOG`, the notes and
        the examples, printed as written.
    """
    epilog = GAME_EPILOG + ("\n" + notes if notes else "") + "\nexamples:\n" + examples
    return subparsers.add_parser(
        name,
        help=help_,
        description=description,
        epilog=epilog,
        parents=list(parents),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def add_animation_options(p: argparse.ArgumentParser) -> None:
    """Add ``--fps`` and ``--dpi``, the frame rate and resolution of an animation."""
    p.add_argument("--fps", type=whole_number(1, 100), default=20, metavar="N",
                   help="frames per second of the animation (default 20)")
    p.add_argument("--dpi", type=whole_number(20, 600), default=80, metavar="N",
                   help="resolution of the animation, pixels per inch; the figure is 5 in "
                   "high (default 80)")


def add_output_dir_options(p: argparse.ArgumentParser, default: str) -> None:
    """Add ``--out DIR`` (default ``./default``), ``--format`` and ``--quiet``: figures to a
    directory."""
    p.add_argument(
        "--out",
        default=default,
        metavar="DIR",
        help=f"output directory, created if needed (default ./{default})",
    )
    p.add_argument(
        "--format",
        choices=policy.FIGURE_FORMATS,
        default="png",
        help="figure file format (default png)",
    )
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")


# ---------------------------------------------------------------------- the game
def game_parent() -> argparse.ArgumentParser:
    """The parent parser of the game flags, shared by every subcommand that takes a game."""
    d = policy.DEFAULT_GAME
    parent = argparse.ArgumentParser(add_help=False)
    group = parent.add_argument_group(
        "game parameters",
        f"Defaults: the paper's Section VII game ({d['evader_speed']:g} m/s, "
        f"{d['pursuer_speed']:g} m/s, {d['half_axle']:g} m, {d['detection_radius']:g} m).\n"
        f"Supported range: speeds and lengths in [{policy.MIN_SCALE:g}, {policy.MAX_SCALE:g}], "
        f"rho_v <= {policy.MAX_RHO_V!r},\nrho_l <= {policy.MAX_RHO_L:g}.",
    )
    flags = [
        ("--evader-speed", "M_PER_S",
         f"V_r^max, the robot's largest wheel speed, m/s; > 0 (default {d['evader_speed']:g})"),
        ("--pursuer-speed", "M_PER_S",
         "V_d^max, the detection region's largest speed, m/s; "
         f"0 <= it < evader speed (default {d['pursuer_speed']:g})"),
        ("--half-axle", "M",
         f"b, distance from the robot's centre to a wheel, m; > 0 (default {d['half_axle']:g})"),
        ("--detection-radius", "M",
         f"r_d, radius of the detection region, m; > half-axle (default "
         f"{d['detection_radius']:g})"),
        ("--rho-v", "RATIO",
         "shortcut: pursuer speed = RATIO x evader speed; 0 <= RATIO < 1 (dimensionless)"),
        ("--rho-l", "RATIO",
         "shortcut: detection radius = RATIO x half-axle; RATIO > 1 (dimensionless)"),
    ]
    for flag, metavar, text in flags:
        group.add_argument(flag, type=finite, metavar=metavar, help=text)
    return parent


def _derived(args: argparse.Namespace, ratio: str, base: float, explicit: float | None,
             what: str, base_what: str) -> float | None:
    """The parameter that a ratio flag sets, or ``explicit`` when the ratio is not given."""
    value = getattr(args, ratio)
    if value is None:
        return explicit
    derived = value * base
    if explicit is not None and not math.isclose(explicit, derived, rel_tol=1e-12):
        flag, other = _GAME_FLAGS[ratio], _GAME_FLAGS[what]
        raise CLIError(
            f"{flag} conflicts with {other}: {ratio} x {base_what} = {derived!r} "
            f"!= {explicit!r}; give only one of them"
        )
    return derived


def game_from_args(args: argparse.Namespace) -> Game:
    """The game of the common game flags, checked by the library's rules.

    Raises
    ------
    CLIError
        If a ratio conflicts with an explicit speed or radius, or the game breaks
        a rule or the supported range (the message names the flag).
    """
    d = policy.DEFAULT_GAME
    _check_flag_ranges(args)
    evader_speed = d["evader_speed"] if args.evader_speed is None else args.evader_speed
    half_axle = d["half_axle"] if args.half_axle is None else args.half_axle
    try:
        if args.rho_v is not None or args.rho_l is not None:
            # the ratios' own rules, with their own names
            Game.from_ratios(
                d["pursuer_speed"] / d["evader_speed"] if args.rho_v is None else args.rho_v,
                d["detection_radius"] / d["half_axle"] if args.rho_l is None else args.rho_l,
            )
        pursuer_speed = _derived(
            args, "rho_v", evader_speed, args.pursuer_speed, "pursuer_speed", "evader speed"
        )
        detection_radius = _derived(
            args, "rho_l", half_axle, args.detection_radius, "detection_radius", "half-axle"
        )
        return Game(
            evader_speed,
            d["pursuer_speed"] if pursuer_speed is None else pursuer_speed,
            half_axle,
            d["detection_radius"] if detection_radius is None else detection_radius,
        )
    except ValueError as exc:
        raise CLIError(_flag_message(str(exc), args)) from None


def _check_flag_ranges(args: argparse.Namespace) -> None:
    """Each speed or length flag's own rule and supported range, blamed on that flag."""
    lo, hi = policy.MIN_SCALE, policy.MAX_SCALE
    for name in ("evader_speed", "pursuer_speed", "half_axle", "detection_radius"):
        value = getattr(args, name, None)
        if value is None:
            continue
        flag = _GAME_FLAGS[name]
        if name == "pursuer_speed":
            if not 0 <= value <= hi:
                raise CLIError(f"{flag}: must be in [0, {hi:g}] m/s, got {value!r}")
        elif value <= 0:
            raise CLIError(f"{flag}: {name} must be > 0, got {value!r}")
        elif not lo <= value <= hi:
            raise CLIError(
                f"{flag}: {name} must be between {lo:g} and {hi:g} (the supported range), "
                f"got {value!r}"
            )


def _flag_message(message: str, args: argparse.Namespace) -> str:
    """The library's message about a parameter, prefixed with the flag the user gave."""
    given = {"rho_v": "pursuer_speed", "rho_l": "detection_radius"}
    for name, flag in _GAME_FLAGS.items():
        if message.startswith(name):
            if name in given and getattr(args, name) is None:
                flag = _GAME_FLAGS[given[name]]  # the user set the ratio through its parts
            return f"{flag}: {message}"
    return message

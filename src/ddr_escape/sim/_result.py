"""The result of a simulated play, and its files: CSV (one row per sample), JSON and NPZ.

Every file carries the units and the game's parameters: the CSV in ``#`` comment
lines before its header row, the JSON and NPZ in a metadata block. JSON and NPZ
round-trip exactly (:meth:`SimulationResult.from_json`, :meth:`SimulationResult.from_npz`):
JSON writes each float as its shortest repr, which reads back bit for bit (NaN
is written as null and reads back as NaN), and NPZ stores the arrays themselves.
Every file is written atomically (:mod:`ddr_escape.model._atomic`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model._arrayfiles import read_npz
from ..model._atomic import atomic_path, atomic_write
from ..model._parameters import GameParameters as Game
from ..model._policy import MAX_FILE_NUMBERS
from ._result_schema import result_fields

__all__ = ["FORMAT", "PHASES", "UNITS", "SimulationResult"]

FORMAT = "ddr-escape.simulation/1"
"""The name and version of the JSON and NPZ layouts."""

PHASES = ("translation", "rotation", "turning", "stopped", "escaped")
"""Phase labels, read off the evader's applied wheel speeds: u1 = u2 != 0 translation,
u1 = -u2 != 0 rotation in place, both 0 stopped, anything else turning (an arc);
"escaped" only for a play that starts escaped."""

UNITS: dict[str, str] = {
    "t": "s",
    "xp": "m",
    "yp": "m",
    "xe": "m",
    "ye": "m",
    "theta_e": "rad (counter-clockwise from world x)",
    "x": "m (reduced, eq. 2)",
    "y": "m (reduced, eq. 2)",
    "u1": "m/s (left wheel)",
    "u2": "m/s (right wheel)",
    "pursuer_speed": "m/s",
    "pursuer_heading": "rad (world, counter-clockwise from x, in [0, 2 pi))",
    "phase": "label from the applied controls (" + ", ".join(PHASES) + ")",
    "region": "region of the optimal partition at the reduced state",
}
"""Units of the CSV columns (and of the JSON/NPZ arrays of the same names)."""

_ARRAYS = ("times", "states", "reduced", "controls", "switch_times")

_CSV_COLUMNS = (
    "t",
    "xp",
    "yp",
    "xe",
    "ye",
    "theta_e",
    "x",
    "y",
    "u1",
    "u2",
    "pursuer_speed",
    "pursuer_heading",
    "phase",
    "region",
)


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One simulated play.

    Attributes
    ----------
    times : ndarray, shape (N,)
        Sample times, s, increasing from 0. They include every exact switch
        instant (``switch_times``) and the escape instant.
    states : ndarray, shape (N, 5)
        Realistic states (x_p, y_p, x_e, y_e, θ_e) of eq. (1), m and rad.
    reduced : ndarray, shape (N, 2)
        Reduced states (x, y) of eq. (2), m.
    controls : ndarray, shape (N, 4)
        (u1, u2, v_p, ψ_p): wheel speeds (m/s), pursuer speed (m/s) and world
        heading (rad in [0, 2π)) in force from each sample on (at the escape
        instant, the controls in force just before it). Clipped to the
        admissible sets.
    phases : tuple of str
        What the evader does from each sample on, read off the applied controls
        (:data:`PHASES`): "translation", "rotation", "turning", "stopped"
        ("escaped" for a play that starts escaped).
    regions : tuple of str
        Region of the optimal partition at each sample's reduced state,
        :class:`~ddr_escape.solution.Region` names in lower case ("primary",
        "rotation", "transition", "dispersal", "escaped"): where the state is,
        whatever the players do.
    escape_time : float or None
        Time of escape, s; None if the evader had not escaped by ``max_time``.
    escape_angle : float or None
        Terminal angle s (rad in [0, 2π), clockwise from +y, eq. 4) of the
        reduced state at the escape; None if no escape.
    escape_on_usable_part : bool or None
        Whether the escape point lies on the usable part (eq. 7). False only when
        a non-optimal pursuer let the state cross the circle elsewhere.
    switch_times : ndarray
        Instants (s) at which the controls changed: phase switches of the exact
        integrator, changes of the held value of the sampled one, strategy
        breakpoints of the ODE one.
    game : Game
    evader, pursuer : str
        The strategies' names.
    method : {"exact", "sampled", "continuous"}
        The play engine's method ("ode" in files written before 0.3).
    control_period : float or None
        The zero-order-hold period T (s), None for continuous feedback.
    max_time : float
        The horizon (s).
    """

    times: np.ndarray
    states: np.ndarray
    reduced: np.ndarray
    controls: np.ndarray
    phases: tuple[str, ...]
    escape_time: float | None
    escape_angle: float | None
    escape_on_usable_part: bool | None
    switch_times: np.ndarray
    game: Game
    evader: str
    pursuer: str
    method: str
    control_period: float | None
    max_time: float
    extra: dict[str, Any] = field(default_factory=dict)
    regions: tuple[str, ...] = ()

    @property
    def escaped(self) -> bool:
        """Whether the evader escaped before ``max_time``."""
        return self.escape_time is not None

    def __repr__(self) -> str:
        g = self.game
        end = "no escape" if self.escape_time is None else f"escape_time={self.escape_time:.6g} s"
        return (
            f"SimulationResult({self.evader} vs {self.pursuer}, {end}, "
            f"{self.times.size} samples, method={self.method!r}, game=(V_r={g.evader_speed:g}, "
            f"V_d={g.pursuer_speed:g}, b={g.half_axle:g}, r_d={g.detection_radius:g}))"
        )

    # ------------------------------------------------------------------ dict and JSON
    def _metadata(self) -> dict[str, Any]:
        return {
            "format": FORMAT,
            "units": dict(UNITS),
            "game": self.game.as_dict(),
            "evader": self.evader,
            "pursuer": self.pursuer,
            "method": self.method,
            "control_period": self.control_period,
            "max_time": self.max_time,
            "escape_time": self.escape_time,
            "escape_angle": self.escape_angle,
            "escape_on_usable_part": self.escape_on_usable_part,
            "extra": _jsonable(self.extra),
        }

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict: the metadata block and one list per array (SI units).

        Non-finite numbers become null (NaN) or the strings "Infinity"/"-Infinity",
        so that the JSON is standard.
        """
        out = self._metadata()
        for name in _ARRAYS:
            out[name] = _jsonable(getattr(self, name))
        out["phases"] = list(self.phases)
        out["regions"] = list(self.regions)
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SimulationResult:
        """The result of :meth:`to_dict` (exactly).

        Raises
        ------
        ValueError
            If ``data`` is not such a dict: a wrong format, a missing field, a field of the
            wrong type or not finite, times not finite or decreasing, arrays whose lengths
            disagree (:mod:`ddr_escape.sim._result_schema`; the message names the field).
        """
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            got = data.get("format") if isinstance(data, dict) else type(data).__name__
            raise ValueError(f"not a {FORMAT} result (format {got!r})")
        return cls(**result_fields(data, PHASES))

    def to_json(self, path: str | os.PathLike[str] | None = None, *, indent: int | None = None
                ) -> str | None:
        """Write :meth:`to_dict` as JSON to ``path`` (atomically); without a path, return it."""
        text = json.dumps(self.to_dict(), indent=indent, allow_nan=False)
        if path is None:
            return text
        with atomic_write(path) as fh:
            fh.write(text)
        return None

    @classmethod
    def from_json(cls, source: str | os.PathLike[str]) -> SimulationResult:
        """Read a result written by :meth:`to_json`: a path, or the JSON text itself.

        Raises
        ------
        ValueError
            If the text is not JSON (or nested deeper than the parser allows), or not a
            valid result (:meth:`from_dict`).
        OSError
            If the file cannot be read.
        """
        text = str(source)
        if not text.lstrip().startswith(("{", "[")):
            with open(source, encoding="utf-8") as fh:
                text = fh.read()
        return cls.from_dict(_parse_json(text, "result file"))

    # ------------------------------------------------------------------ NPZ
    def to_npz(self, path: str | os.PathLike[str]) -> None:
        """Write the arrays and a JSON metadata block to a ``.npz`` file (atomically)."""
        meta = json.dumps(self._metadata(), allow_nan=False)
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(
                fh,
                metadata=np.array(meta),
                phases=np.array(self.phases, dtype=str),
                regions=np.array(self.regions, dtype=str),
                **{name: np.asarray(getattr(self, name), dtype=float) for name in _ARRAYS},
            )
            fh.flush()
            os.fsync(fh.fileno())

    @classmethod
    def from_npz(cls, path: str | os.PathLike[str]) -> SimulationResult:
        """Read a result written by :meth:`to_npz` (exactly; no pickles).

        Every array's header is checked before it is read (at most
        :data:`~ddr_escape.model._policy.MAX_FILE_NUMBERS` numbers each, no decompression
        bomb: :mod:`ddr_escape.model._arrayfiles`).

        Raises
        ------
        ValueError
            If the file is not a zip of arrays, misses an array, or is not a valid result
            (:meth:`from_dict`).
        OSError
            If the file cannot be read.
        """
        text_kinds = {"metadata": "U", "phases": "U", "regions": "U"}
        data = read_npz(path, MAX_FILE_NUMBERS, text_kinds)
        for name in ("metadata", "phases", *_ARRAYS):
            if name not in data:
                raise ValueError(f"result file: '{path}' has no array {name!r}")
        if data["metadata"].ndim != 0:
            raise ValueError(f"result file: array 'metadata' of '{path}' must be one string")
        meta = _parse_json(str(data["metadata"]), "result file: array 'metadata'")
        if not isinstance(meta, dict):
            raise ValueError("result file: array 'metadata' must hold a JSON object")
        meta.update({name: data[name] for name in _ARRAYS})
        meta["phases"] = data["phases"]
        meta["regions"] = data.get("regions", np.array([], dtype=str))
        return cls.from_dict(meta)

    # ------------------------------------------------------------------ CSV
    def header_lines(self) -> list[str]:
        """The ``#`` comment lines of the CSV: the game's parameters and the units."""
        g = self.game
        lines = [
            f"# {FORMAT}: one row per sample of a simulated play",
            f"# game: evader_speed={g.evader_speed!r} m/s, pursuer_speed={g.pursuer_speed!r} m/s, "
            f"half_axle={g.half_axle!r} m, detection_radius={g.detection_radius!r} m",
            f"# evader={self.evader}, pursuer={self.pursuer}, method={self.method}, "
            f"control_period={self.control_period!r} s, escape_time={self.escape_time!r} s",
            "# units: " + "; ".join(f"{k} {v}" for k, v in UNITS.items()),
        ]
        return lines

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write one row per sample to ``path`` (atomically), after ``#`` comment lines.

        Columns: t (s), xp, yp, xe, ye (m), theta_e (rad), x, y (m, reduced),
        u1, u2 (m/s), pursuer_speed (m/s), pursuer_heading (rad), phase (from
        the applied controls), region (of the optimal partition). Read it with
        ``pandas.read_csv(path, comment="#")``, or :mod:`csv` on the lines that do
        not start with ``#``.
        """
        regions = self.regions or ("",) * self.times.size
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(_CSV_COLUMNS)
        for k in range(self.times.size):
            w.writerow(
                [
                    repr(float(self.times[k])),
                    *(repr(float(v)) for v in self.states[k]),
                    *(repr(float(v)) for v in self.reduced[k]),
                    *(repr(float(v)) for v in self.controls[k]),
                    self.phases[k],
                    regions[k],
                ]
            )
        with atomic_write(path, newline="") as fh:
            fh.write("\n".join(self.header_lines()) + "\n")
            fh.write(buf.getvalue())


def _jsonable(value: Any) -> Any:
    """Arrays to lists; NaN to None and infinities to strings (standard JSON)."""
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, float | np.floating):
        v = float(value)
        if math.isnan(v):
            return None
        if math.isinf(v):
            return "Infinity" if v > 0 else "-Infinity"
        return v
    if isinstance(value, np.integer | np.bool_):
        return value.item()
    return value


def _parse_json(text: str, where: str) -> Any:
    """``json.loads``, with a nesting too deep for the parser as a ``ValueError``."""
    try:
        return json.loads(text)
    except RecursionError:
        raise ValueError(f"{where}: JSON nested too deeply") from None
    except ValueError as exc:
        raise ValueError(f"{where}: not valid JSON ({exc})") from None

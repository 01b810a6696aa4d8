"""``ddr-escape value --input``: the value, region and controls of many states, vectorised.

Reads reduced states (x, y) in m, or world poses (xp, yp, xe, ye, θ_e) with
``--realistic``, from a CSV, ``.npy`` or ``.npz`` file; solves them all at once
(:func:`ddr_escape.solution.solve` and
:func:`ddr_escape.solution._feedback.solution_controls`) and writes one row per
state: the input, the value, the region and both players' optimal controls, and
``valid`` (1, or 0 for a row that is not finite or lies beyond the supported range:
its outputs are NaN and its region ``invalid``; stderr says how many). The
CSV starts with ``#`` comment lines holding the game's parameters and the units;
the NPZ holds one array per column and a JSON ``metadata`` block with the same.
Files are written atomically.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..model import _policy as policy
from ..model._arrayfiles import read_npy, read_npz
from ..model._atomic import atomic_path, atomic_write
from ..model._frames import realistic_to_reduced, wrap_angle
from ..model._parameters import GameParameters
from ..solution._feedback import solution_controls
from ..solution._value import Region, solve
from ._args import CLIError, game_from_args
from ._files import prepare_file, writing

__all__ = ["BATCH_UNITS", "invalid_rows", "read_states", "run_batch", "solve_rows", "write_rows"]

REDUCED_COLUMNS = ("x", "y")
WORLD_COLUMNS = ("xp", "yp", "xe", "ye", "theta_e")

BATCH_UNITS: dict[str, str] = {
    "xp": "m", "yp": "m", "xe": "m", "ye": "m",
    "theta_e": "rad (counter-clockwise from world x)",
    "x": "m (reduced, eq. 2)", "y": "m (reduced, eq. 2)",
    "value": "s (time to escape under optimal play)",
    "region": "region of the optimal partition (" + ", ".join(
        r.name.lower() for r in Region) + ")",
    "terminal_angle": "rad (clockwise from +y, eq. 4; NaN where the game is over)",
    "rotation_time": "s", "translation_time": "s",
    "u1": "m/s (left wheel)", "u2": "m/s (right wheel)",
    "v1": "m/s (pursuer speed)",
    "v2": "rad (pursuer heading in the robot's frame, clockwise from its heading)",
    "pursuer_heading": "rad (world, counter-clockwise from x, in [0, 2 pi))",
    "valid": "1, or 0 for an input row that is not finite or beyond the supported range "
             "(its outputs NaN)",
}
"""Units of every column the batch writes."""

_REGION_NAMES = np.array([r.name.lower() for r in sorted(Region)])  # index = code + 1


def _columns_from_table(names: list[str] | None, data: np.ndarray, want: tuple[str, ...],
                        where: str) -> np.ndarray:
    if data.ndim != 2:
        raise CLIError(f"--input: {where} must be a table of {len(want)} columns "
                       f"({', '.join(want)}), got shape {data.shape}")
    if names is not None and all(w in names for w in want):
        return data[:, [names.index(w) for w in want]]
    if data.shape[1] != len(want):
        raise CLIError(f"--input: {where} must have {len(want)} columns ({', '.join(want)})"
                       f"{' or a header naming them' if names is None else ''}, "
                       f"got {data.shape[1]}")
    return data


_CSV_CHUNK = 1 << 16  # rows parsed at a time: the text in memory stays small


def _read_csv(path: Path, want: tuple[str, ...]) -> np.ndarray:
    """The rows of a CSV, read and parsed in chunks of lines, each line bounded in length.

    Stops at the first row beyond MAX_STATES, before reading the rest of the file.
    """
    names = None
    chunks: list[np.ndarray] = []
    pending: list[str] = []
    rows = 0
    width = None

    def parse() -> None:
        nonlocal width
        try:
            data = np.loadtxt(io.StringIO("\n".join(pending)), delimiter=",", ndmin=2,
                              dtype=float)
        except ValueError as exc:
            raise CLIError(f"--input: '{path}' is not a table of numbers: {exc}") from None
        if width is not None and data.shape[1] != width:
            raise CLIError(f"--input: '{path}' is not a table of numbers: rows of "
                           f"{width} and {data.shape[1]} columns")
        width = data.shape[1]
        chunks.append(data)
        pending.clear()

    with open(path, encoding="utf-8", newline="") as fh:
        number = 0
        while True:
            line = fh.readline(policy.MAX_INPUT_LINE + 2)
            if not line:
                break
            number += 1
            if len(line.rstrip("\r\n")) > policy.MAX_INPUT_LINE:
                raise CLIError(f"--input: line {number} of '{path}' is longer than "
                               f"{policy.MAX_INPUT_LINE} characters")
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            if names is None and rows == 0 and not chunks and not pending:
                first = [c.strip() for c in text.split(",")]
                try:
                    [float(c) for c in first]
                except ValueError:
                    names = first
                    continue
            rows += 1
            if rows > policy.MAX_STATES:
                raise CLIError(f"--input: at most {policy.MAX_STATES} rows, '{path}' has more")
            pending.append(text)
            if len(pending) >= _CSV_CHUNK:
                parse()
    if pending:
        parse()
    if not chunks:
        raise CLIError(f"--input: '{path}' has a header but no rows" if names else
                       f"--input: '{path}' has no rows")
    return _columns_from_table(names, np.concatenate(chunks), want, f"'{path}'")


def _max_items(want: tuple[str, ...]) -> int:
    """Most numbers an input array may hold: MAX_STATES rows of the columns wanted."""
    return policy.MAX_STATES * len(want)


def _read_npz(path: Path, want: tuple[str, ...]) -> np.ndarray:
    data = read_npz(path, _max_items(want))
    keys = list(data)
    if all(w in keys for w in want):
        cols = [np.asarray(data[w], dtype=float).ravel() for w in want]
        if len({c.size for c in cols}) != 1:
            raise CLIError(f"--input: the arrays {', '.join(want)} of '{path}' differ "
                           "in length")
        return np.column_stack(cols)
    arrays = [k for k in keys if np.asarray(data[k]).ndim == 2]
    if len(arrays) != 1:
        raise CLIError(f"--input: '{path}' must hold arrays named {', '.join(want)} or "
                       f"one array of shape (N, {len(want)}); it holds {keys}")
    return _columns_from_table(None, np.asarray(data[arrays[0]]), want,
                               f"array {arrays[0]!r} of '{path}'")


def read_states(path: str | os.PathLike[str], realistic: bool) -> np.ndarray:
    """The states of an input file: an (N, 2) array of (x, y), or (N, 5) of world poses.

    Raises
    ------
    CLIError
        For a missing or unreadable file, a wrong layout, a non-numeric entry, or more
        than :data:`~ddr_escape.model._policy.MAX_STATES` rows. Rows that are not finite
        or lie beyond the supported range are kept: :func:`invalid_rows` finds them.
    """
    path = Path(path)
    want = WORLD_COLUMNS if realistic else REDUCED_COLUMNS
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".npy", ".npz"):
        raise CLIError(f"--input: the file name must end in .csv, .npy or .npz, got '{path}'")
    try:
        if suffix == ".csv":
            data = _read_csv(path, want)
        elif suffix == ".npy":
            data = _columns_from_table(None, read_npy(path, _max_items(want)), want,
                                       f"'{path}'")
        else:
            data = _read_npz(path, want)
    except OSError as exc:
        raise CLIError(f"--input: cannot read '{path}': {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise CLIError(f"--input: '{path}' is not UTF-8 text") from None
    except ValueError as exc:  # model._arrayfiles: the message names the file and the rule
        raise CLIError(f"--input: {exc}") from None
    except TypeError as exc:
        raise CLIError(f"--input: cannot read '{path}': {exc}") from None
    if data.dtype.kind not in "iuf":
        raise CLIError(f"--input: '{path}' must hold real numbers, got dtype {data.dtype}")
    data = np.asarray(data, dtype=float)
    if data.shape[0] > policy.MAX_STATES:
        raise CLIError(f"--input: at most {policy.MAX_STATES} rows, got {data.shape[0]}")
    return data


def invalid_rows(data: np.ndarray) -> np.ndarray:
    """Rows (bool, one per row) with an entry that is not finite or beyond
    ±:data:`~ddr_escape.model._policy.MAX_COORDINATE` m (the supported range)."""
    with np.errstate(invalid="ignore"):
        return ~np.all(np.isfinite(data) & (np.abs(data) <= policy.MAX_COORDINATE), axis=1)


def solve_rows(game: GameParameters, data: np.ndarray, realistic: bool, dispersal: str
               ) -> dict[str, np.ndarray]:
    """One array per output column (:data:`BATCH_UNITS`), for every input row.

    An invalid row (:func:`invalid_rows`) keeps its input columns as read and gives
    NaN outputs (the reduced x, y too, for world poses), region ``invalid`` and
    ``valid`` 0.
    """
    out: dict[str, np.ndarray] = {}
    bad = invalid_rows(data)
    if realistic:
        for k, name in enumerate(WORLD_COLUMNS):
            out[name] = data[:, k]
        poses = np.where(bad[:, None], np.nan, data)  # solved as NaN: region INVALID
        x, y = realistic_to_reduced(*(poses[:, k] for k in range(5)))
    else:
        x, y = data[:, 0], data[:, 1]
    out["x"], out["y"] = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    xs, ys = np.where(bad, np.nan, out["x"]), np.where(bad, np.nan, out["y"])
    sol = solve(game, xs, ys, dispersal=dispersal)
    u1, u2, v1, v2 = solution_controls(game, sol, xs, ys)
    out["value"] = sol.value
    out["region"] = _REGION_NAMES[sol.region.astype(int) + 1]
    out["terminal_angle"] = sol.terminal_angle
    out["rotation_time"] = sol.rotation_time
    out["translation_time"] = sol.translation_time
    out.update(u1=u1, u2=u2, v1=v1, v2=v2)
    if realistic:
        out["pursuer_heading"] = wrap_angle(data[:, 4] - v2)
    out["valid"] = (~bad).astype(np.int8)
    return out


def _metadata(game: GameParameters, columns: list[str], dispersal: str) -> dict[str, Any]:
    return {"format": "ddr-escape.values/1", "game": game.as_dict(), "dispersal": dispersal,
            "units": {c: BATCH_UNITS[c] for c in columns}}


def write_rows(rows: dict[str, np.ndarray], game: GameParameters, dispersal: str,
               path: Path | None) -> None:
    """Write the columns as CSV (``path`` None: stdout) or NPZ, with units and parameters."""
    columns = list(rows)
    meta = _metadata(game, columns, dispersal)
    if path is not None and path.suffix.lower() == ".npz":
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, metadata=np.array(json.dumps(meta)), **rows)
        return
    g = game
    head = [
        f"# {meta['format']}: value, region and optimal controls per state "
        f"(dispersal choice: {dispersal})",
        f"# game: evader_speed={g.evader_speed!r} m/s, pursuer_speed={g.pursuer_speed!r} m/s, "
        f"half_axle={g.half_axle!r} m, detection_radius={g.detection_radius!r} m",
        "# units: " + "; ".join(f"{c} {BATCH_UNITS[c]}" for c in columns),
        ",".join(columns),
    ]
    fmt = ",".join("%s" if c in ("region", "valid") else "%r" for c in columns)
    numeric = {c: rows[c].tolist() for c in columns}

    def emit(fh) -> None:
        fh.write("\n".join(head) + "\n")
        cols = [numeric[c] for c in columns]
        chunk = []
        for row in zip(*cols, strict=True):
            chunk.append(fmt % row)
            if len(chunk) >= 65536:
                fh.write("\n".join(chunk) + "\n")
                chunk = []
        if chunk:
            fh.write("\n".join(chunk) + "\n")

    if path is None:
        emit(sys.stdout)
        return
    with atomic_write(path, newline="") as fh:
        emit(fh)


def run_batch(args: argparse.Namespace) -> int:
    """``value --input``: read, check the output, solve every row, write."""
    if args.x is not None or args.y is not None:
        raise CLIError("give either X Y or --input, not both")
    if args.realistic:
        raise CLIError("with --input, give --realistic without numbers (the rows are the poses)")
    if args.json:
        raise CLIError("--json is for one state; with --input write a .csv or .npz (--output)")
    game = game_from_args(args)
    realistic = args.realistic is not None
    output = prepare_file(args.output, "--output", (".csv", ".npz")) if args.output else None
    data = read_states(args.input, realistic)
    rows = solve_rows(game, data, realistic, args.dispersal)
    if output is None:
        write_rows(rows, game, args.dispersal, None)
    else:
        with writing(output, "--output"):
            write_rows(rows, game, args.dispersal, output)
    invalid = int(np.count_nonzero(rows["valid"] == 0))
    if invalid:
        first = int(np.argmin(rows["valid"])) + 1
        print(f"note: {invalid} of {data.shape[0]} rows are invalid (not finite, or beyond "
              f"+-{policy.MAX_COORDINATE:g} m), first row {first}: their outputs are NaN and "
              "valid is 0", file=sys.stderr)
    over = int(np.count_nonzero(rows["region"] == "escaped"))
    if over:
        print(f"note: {over} of {data.shape[0]} states have already escaped (value 0): outside "
              "the detection region or on the usable part of its boundary", file=sys.stderr)
    if output is not None:
        print(f"{data.shape[0]} states written to {output}", file=sys.stderr)
    return 0

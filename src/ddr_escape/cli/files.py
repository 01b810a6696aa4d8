"""Where the command line writes: output directories and files, checked before any work."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from .args import CLIError

__all__ = ["prepare_dir", "prepare_file"]


def prepare_dir(path: str | os.PathLike[str], flag: str) -> Path:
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


def prepare_file(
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
        prepare_dir(parent, flag)
    return out

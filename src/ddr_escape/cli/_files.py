"""Where the command line writes: output directories and files, checked before any work.

A command checks every output before it computes: :func:`prepare_file` and
:func:`prepare_dir` refuse a wrong suffix, a directory where a file should be, a
device or other non-regular file (``/dev/full``), a name too long for its file
system, and a directory that cannot be written to (they create and remove a probe
file there, the way :mod:`ddr_escape.model._atomic` will). Writes then go through
the library's atomic writers inside :func:`writing` or :func:`writing_into`,
which turn a failed write (a full disk, a permission error) into a
:class:`~ddr_escape.cli.CLIError` (one line, exit status 2). A command that
writes several files (``figures``, ``demo``) writes them into a staging directory
first (:func:`writing_into`), so that a failed or interrupted run (Ctrl-C, SIGTERM)
leaves the directory as it was.

The module remembers what this run created: directories made by the checks and
new files written. :func:`undo` (called by :func:`ddr_escape.cli.main` when a
command fails) removes them, so that a failed command leaves nothing behind.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import signal
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

from ._args import CLIError

__all__ = ["forget", "prepare_dir", "prepare_file", "undo", "writing", "writing_into"]

_CREATED_DIRS: list[Path] = []
_NEW_FILES: list[Path] = []
_PROBE_EXTRA = 10  # characters the atomic writer's temporary name adds to the final name


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _probe(directory: Path, name: str, flag: str, target: Path) -> None:
    """Create and remove a temporary file in ``directory``: can a file named ``name`` go there?"""
    try:
        limit = os.pathconf(directory, "PC_NAME_MAX")
    except (OSError, ValueError):
        limit = 255
    if len(os.fsencode(name)) + _PROBE_EXTRA + len(Path(name).suffix) > limit:
        raise CLIError(f"{flag}: cannot write '{target}': file name too long "
                       f"(at most about {limit - _PROBE_EXTRA} bytes here)")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=Path(name).suffix or ".tmp",
                                   dir=directory)
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise CLIError(f"{flag}: cannot write '{target}': file name too long") from None
        raise CLIError(f"{flag}: cannot write '{target}': {_reason(exc)}") from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def _make_dirs(out: Path, flag: str) -> None:
    """Create ``out`` and its missing parents, remembering each one created."""
    missing = []
    for p in (out, *out.parents):
        if p.exists() or p.is_symlink():
            break
        missing.append(p)
    for p in reversed(missing):
        try:
            p.mkdir()
        except FileExistsError:
            if not p.is_dir():
                raise CLIError(f"{flag}: '{p}' exists and is not a directory") from None
            continue
        except OSError as exc:
            raise CLIError(f"{flag}: cannot create directory '{out}': {_reason(exc)}") from None
        _CREATED_DIRS.append(p)


def prepare_dir(path: str | os.PathLike[str], flag: str) -> Path:
    """Create directory ``path`` (and parents) and check it is writable, or raise CLIError."""
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise CLIError(f"{flag}: '{out}' exists and is not a directory")
    _make_dirs(out, flag)
    if not out.is_dir():
        raise CLIError(f"{flag}: '{out}' is not a directory")
    _probe(out, "probe", flag, out)
    return out


def prepare_file(
    path: str | os.PathLike[str], flag: str, suffixes: Sequence[str] | None = None
) -> Path:
    """Check an output file (suffix, kind, name, writable directory), or raise CLIError.

    Creates the parent directory if needed (removed again by :func:`undo`).
    """
    out = Path(path)
    if suffixes is not None and out.suffix.lower() not in suffixes:
        allowed = ", ".join(suffixes)
        raise CLIError(f"{flag}: the file name must end in one of {allowed}, got '{out}'")
    if out.name in ("", ".", ".."):
        raise CLIError(f"{flag}: '{out}' is not a file name")
    try:
        kind = "dir" if out.is_dir() else "file" if out.is_file() else (
            "other" if out.exists() else None)
    except OSError as exc:  # e.g. a name too long to look up
        raise CLIError(f"{flag}: cannot write '{out}': {_reason(exc)}") from None
    if kind == "dir":
        raise CLIError(f"{flag}: '{out}' is a directory, not a file")
    if kind == "other":
        raise CLIError(f"{flag}: '{out}' exists and is not a regular file")
    parent = out.parent
    if str(parent) not in ("", "."):
        if parent.exists() and not parent.is_dir():
            raise CLIError(f"{flag}: '{parent}' exists and is not a directory")
        _make_dirs(parent, flag)
    _probe(parent if str(parent) else Path("."), out.name, flag, out)
    return out


@contextlib.contextmanager
def writing(path: str | os.PathLike[str], flag: str) -> Iterator[Path]:
    """Run a write of ``path``; an OSError becomes a CLIError naming ``flag``.

    Pair it with an atomic writer: then a failure leaves no file under ``path``.
    """
    out = Path(path)
    existed = out.exists()
    try:
        yield out
    except OSError as exc:
        raise CLIError(f"{flag}: cannot write '{out}': {_reason(exc)}") from None
    if not existed:
        _NEW_FILES.append(out)


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back for a short block (delivered when it ends), where possible."""
    held = {signal.SIGINT, signal.SIGTERM}
    try:
        before = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    except (AttributeError, ValueError, OSError):  # not POSIX, or not the main thread
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


@contextlib.contextmanager
def writing_into(directory: str | os.PathLike[str], flag: str) -> Iterator[Path]:
    """Run writes into ``directory`` through a hidden staging directory inside it.

    Yields the staging directory: the block writes its files there. When the block
    succeeds they are moved into ``directory`` (each ``os.replace`` is atomic, and SIGINT
    and SIGTERM are held back while they move) and remembered for :func:`undo`. When it
    fails or is interrupted (an OSError, Ctrl-C, SIGTERM, anything), the staging directory
    is removed: ``directory`` holds what it held before. An OSError becomes a CLIError.
    """
    out = Path(directory)
    try:
        stage = Path(tempfile.mkdtemp(prefix=".ddr-escape-staging-", dir=out))
    except OSError as exc:
        raise CLIError(f"{flag}: cannot write into '{out}': {_reason(exc)}") from None
    try:
        try:
            yield stage
        except OSError as exc:
            raise CLIError(f"{flag}: cannot write into '{out}': {_reason(exc)}") from None
        names = sorted(p.name for p in stage.iterdir() if p.is_file())
        with _signals_held():
            for name in names:
                target = out / name
                existed = target.exists()
                try:
                    os.replace(stage / name, target)
                except OSError as exc:
                    raise CLIError(f"{flag}: cannot write '{target}': {_reason(exc)}") from None
                if not existed:
                    _NEW_FILES.append(target)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def undo() -> None:
    """Remove the files this run wrote anew and the (then empty) directories it created."""
    while _NEW_FILES:
        with contextlib.suppress(OSError):
            _NEW_FILES.pop().unlink()
    while _CREATED_DIRS:
        with contextlib.suppress(OSError):
            _CREATED_DIRS.pop().rmdir()


def forget() -> None:
    """Forget what this run created (after a success)."""
    _NEW_FILES.clear()
    _CREATED_DIRS.clear()

"""The entry point of ``ddr-escape``: parse, run the subcommand, turn every failure into one line.

Exit status 0 on success, 2 on bad input (one line ``ddr-escape: error: ...`` on
stderr naming the parameter and the rule), 1 on an unexpected failure (one line;
``DDR_ESCAPE_DEBUG=1`` shows its traceback instead), 130 on Ctrl-C (SIGINT), 143 on
SIGTERM. An interrupted command cleans up as a failed one does: the files it wrote and
the directories it created are removed.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import threading
import warnings
from collections.abc import Sequence

from . import _files as files
from ._args import CLIError
from ._parser import build_parser
from ._report import error_line

__all__ = ["Terminated", "main"]


class Terminated(BaseException):  # noqa: N818 - a signal, as KeyboardInterrupt
    """SIGTERM, raised in the main thread while a command runs, so that it cleans up."""


_SIGTERM_SEEN = [False]  # set by the handler: the signal may surface as another exception


def _on_sigterm(signum: int, frame: object) -> None:
    _SIGTERM_SEEN[0] = True
    raise Terminated


def _interrupted(exc: BaseException) -> int:
    """130 or 143 if ``exc`` is what an interrupt became, else 0.

    A signal's exception raised while a C extension module initialises is replaced by
    ``ImportError: initialization failed`` (CPython), so the handler's flag, and the
    exception's chain, are read as well as its type.
    """
    if _SIGTERM_SEEN[0]:
        return 143
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        if isinstance(exc, KeyboardInterrupt):
            return 130
        if isinstance(exc, Terminated):
            return 143
        exc = exc.__cause__ or exc.__context__
    return 0


def _run(args: argparse.Namespace) -> int:
    """Run the subcommand's ``run_<name>`` (only now does a drawing one load matplotlib)."""
    os.environ.setdefault("MPLBACKEND", "Agg")  # draw off-screen: the CLI only writes files
    module = importlib.import_module(f"{__package__}.{args.command_module}")
    return int(getattr(module, f"run_{args.command}")(args) or 0)


# ---------------------------------------------------------------------- entry point
def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0 ok, 1 failure, 2 bad input).

    A failed command removes the files it wrote and the directories it created
    (:func:`ddr_escape.cli._files.undo`).
    """
    status = 1
    previous = None
    _SIGTERM_SEEN[0] = False
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        status = _main(argv)
    finally:
        if status == 0:
            files.forget()
        else:
            files.undo()
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
    return status


def _main(argv: Sequence[str] | None) -> int:
    debug = os.environ.get("DDR_ESCAPE_DEBUG", "") not in ("", "0")
    try:
        parser = build_parser()
        args = parser.parse_args(None if argv is None else list(argv))
        with warnings.catch_warnings():
            if not debug:
                # numpy's overflow/invalid warnings are noise in a command's output
                warnings.simplefilter("ignore", RuntimeWarning)
            return _run(args)
    except SystemExit as exc:  # argparse: --help, --version, usage errors
        code = exc.code
        if code is None:
            return 0
        if isinstance(code, int):
            return code
        error_line(str(code))
        return 2
    except CLIError as exc:
        error_line(str(exc))
        return 2
    except ValueError as exc:  # the library's input validation
        if debug:
            raise
        error_line(str(exc))
        return 2
    except KeyboardInterrupt:
        error_line("interrupted")
        return 130
    except Terminated:
        error_line("terminated (SIGTERM)")
        return 143
    except BrokenPipeError:
        with contextlib.suppress(Exception):
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115
        return 1
    except Exception as exc:  # never a traceback for the user, unless debugging
        signalled = _interrupted(exc)
        if signalled:  # an interrupt that surfaced as another exception (an import's)
            error_line("interrupted" if signalled == 130 else "terminated (SIGTERM)")
            return signalled
        if debug:
            raise
        error_line(f"{type(exc).__name__}: {exc} (set DDR_ESCAPE_DEBUG=1 for a traceback)")
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

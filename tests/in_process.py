"""Running the ``ddr-escape`` command line in-process, for the CLI tests."""

from __future__ import annotations

import pytest

from ddr_escape.cli import main


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """Call ``main`` in-process; return (status, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err

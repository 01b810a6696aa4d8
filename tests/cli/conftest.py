"""Every command-line test runs in a fresh directory, so that nothing is written elsewhere."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(autouse=True)
def _in_tmp_cwd(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("DDR_ESCAPE_DEBUG", raising=False)
    return tmp_path

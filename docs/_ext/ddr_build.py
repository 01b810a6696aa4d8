"""How ``make docs`` stays quiet and fast: logging, the notebooks' kernel and their cache.

Called by docs/conf.py before any extension or theme loads (standard library only), and by
tests/test_docs_layout.py, which shows each one's effect on a real build or kernel:

* :func:`quiet_logging`: a root handler at WARNING, installed first. A dependency that calls
  ``logging.basicConfig(level=INFO)`` when it is imported (accessible-pygments, which the
  theme's Pygments styles load, does) then changes nothing: no matplotlib or nbclient INFO
  lines under ``sphinx -q``.
* :func:`quiet_kernel`: the notebooks' kernel (a subprocess) gets an IPython directory of its
  own whose configuration keeps the kernel application's start-up warning about unencrypted
  local TCP sockets, and its history database, out of the build.
* :func:`notebook_cache`: myst-nb's execution cache (jupyter-cache) keys a notebook on its
  code cells; the notebooks' other input is the library, so the cache directory is named by a
  hash of ``src/``. A notebook runs again when its cells or the library change, and only then.
  The gallery's figures (drawn from the library alone) are kept the same way.
"""

from __future__ import annotations

import hashlib
import logging
import os
import shutil
from pathlib import Path

__all__ = ["notebook_cache", "quiet_kernel", "quiet_logging", "source_digest"]

KERNEL_CONFIG = (
    "# written by docs/_ext/ddr_build.py: the documentation's notebook kernel\n"
    "c.IPKernelApp.log_level = 'ERROR'  # not the warning about local TCP without encryption\n"
    "c.HistoryManager.enabled = False\n"
)


def quiet_logging() -> None:
    """Install a root logging handler at WARNING, so that later basicConfig calls do nothing."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")


def quiet_kernel(cache: Path) -> Path:
    """Give the notebooks' kernel the IPython directory ``cache/ipython``; returns it.

    Sets ``IPYTHONDIR`` in this process's environment, which the kernel inherits.
    """
    ipython = Path(cache) / "ipython"
    profile = ipython / "profile_default"
    profile.mkdir(parents=True, exist_ok=True)
    (profile / "ipython_kernel_config.py").write_text(KERNEL_CONFIG, encoding="utf-8")
    os.environ["IPYTHONDIR"] = str(ipython)
    return ipython


def source_digest(src: Path) -> str:
    """A hash of the files under ``src`` (their relative paths and bytes), 16 hex digits."""
    src = Path(src)
    digest = hashlib.sha256()
    for path in sorted(src.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            digest.update(path.relative_to(src).as_posix().encode() + b"\0")
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def notebook_cache(cache: Path, src: Path, kind: str = "notebooks") -> Path:
    """The cache of ``kind`` for the library in ``src``: ``cache/<kind>-<digest>``.

    ``notebooks`` is myst-nb's execution cache; ``gallery`` holds the paper's figures that the
    gallery hook (docs/_ext/ddr_docs.py) draws from the library. Caches of other digests can
    never be hit again and are removed.
    """
    here = Path(cache) / f"{kind}-{source_digest(src)}"
    for stale in Path(cache).glob(f"{kind}-*"):
        if stale != here:
            shutil.rmtree(stale, ignore_errors=True)
    return here

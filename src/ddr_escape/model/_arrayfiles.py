"""Bounded reads of ``.npy`` and ``.npz`` files: the header is checked before the data is read.

``numpy.load`` allocates what a file's header claims: a 100-byte ``.npy`` whose header says
shape (10^11, 2) asks for 1.6 TB, and a small ``.npz`` member can inflate to gigabytes.
These readers read the header first (``numpy.lib.format``), refuse a shape of more than
``max_items`` numbers, a dtype that is not a real number (or a string, where asked), and a
zip member whose declared size is larger than that shape needs, before anything is
allocated; zip's own stream then stops at the declared size, so a decompression bomb is
refused before it is inflated. No pickle is ever loaded.

Every refusal is a ``ValueError`` whose message names the file (or member) and the rule.
"""

from __future__ import annotations

import math
import os
import zipfile
import zlib
from typing import IO

import numpy as np
from numpy.lib import format as npy_format

__all__ = ["read_npy", "read_npz"]

_HEADER_BYTES = 4096  # what a member may declare beyond its data: the .npy header (~128 bytes)


def _read_array(fh: IO[bytes], where: str, max_items: int, kinds: str,
                size: int | None) -> np.ndarray:
    """One array from ``fh`` (at the start of a .npy stream), its header checked first."""
    try:
        version = npy_format.read_magic(fh)
        if version == (1, 0):
            shape, fortran, dtype = npy_format.read_array_header_1_0(fh)
        elif version in ((2, 0), (3, 0)):
            shape, fortran, dtype = npy_format.read_array_header_2_0(fh)
        else:
            raise ValueError(f"unknown .npy version {version}")
    except (ValueError, EOFError, OSError, SyntaxError) as exc:
        raise ValueError(f"{where}: not a valid .npy array ({exc})") from None
    if dtype.hasobject or dtype.kind not in kinds:
        raise ValueError(f"{where}: must hold {_KIND_NAMES.get(kinds, kinds)}, got dtype {dtype}")
    items = math.prod(shape)
    if items > max_items:
        raise ValueError(f"{where}: at most {max_items} numbers, the header claims shape "
                         f"{shape} ({items} numbers)")
    need = items * dtype.itemsize
    if need > 8 * max_items:  # text: as many bytes as max_items float64 numbers
        raise ValueError(f"{where}: at most {8 * max_items} bytes, the header claims "
                         f"{need} (shape {shape}, dtype {dtype})")
    if size is not None and size - fh.tell() < need:
        raise ValueError(f"{where}: the header claims shape {shape} ({need} bytes of data) "
                         f"but the file is shorter (truncated)")
    data = fh.read(need)
    if len(data) != need:
        raise ValueError(f"{where}: truncated ({len(data)} of {need} bytes of data)")
    arr = np.frombuffer(data, dtype=dtype)
    arr = arr.reshape(shape[::-1]).T if fortran else arr.reshape(shape)
    return arr.copy()


_KIND_NAMES = {"iuf": "real numbers", "U": "text"}


def read_npy(path: str | os.PathLike[str], max_items: int, kinds: str = "iuf") -> np.ndarray:
    """The array of the ``.npy`` file ``path``, refused before reading if too large.

    Parameters
    ----------
    path : path-like
    max_items : int
        Most numbers (elements) the array may hold.
    kinds : str
        numpy dtype kinds accepted (default: integers and floats).

    Raises
    ------
    ValueError
        If the file is not a ``.npy`` array, holds another dtype, claims more than
        ``max_items`` elements, or is shorter than its header says.
    OSError
        If the file cannot be opened.
    """
    with open(path, "rb") as fh:
        size = os.fstat(fh.fileno()).st_size
        return _read_array(fh, f"'{path}'", max_items, kinds, size)


def read_npz(path: str | os.PathLike[str], max_items: int,
             kinds: dict[str, str] | None = None, default_kinds: str = "iuf"
             ) -> dict[str, np.ndarray]:
    """Every array of the ``.npz`` file ``path``, each refused before reading if too large.

    ``kinds`` maps an array name to its accepted dtype kinds (others: ``default_kinds``).
    Each member's shape may hold at most ``max_items`` elements, and the members' declared
    uncompressed sizes at most 8 bytes per element in all (plus their headers): a
    decompression bomb is refused before it is inflated.

    Raises
    ------
    ValueError
        If the file is not a zip of ``.npy`` arrays, or a member breaks a rule above.
    OSError
        If the file cannot be opened.
    """
    kinds = kinds or {}
    out: dict[str, np.ndarray] = {}
    total = 0
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, EOFError, ValueError) as exc:
        raise ValueError(f"'{path}': not a valid .npz file ({exc})") from None
    with zf:
        for info in zf.infolist():
            name = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            where = f"array {name!r} of '{path}'"
            if name in out:
                raise ValueError(f"{where}: appears twice")
            ok = kinds.get(name, default_kinds)
            limit = 8 * max_items + _HEADER_BYTES
            if info.file_size > limit:
                raise ValueError(f"{where}: declares {info.file_size} bytes, more than "
                                 f"{max_items} elements need (refused before inflating it)")
            total += info.file_size
            if total > 8 * max_items + _HEADER_BYTES * (len(out) + 1):
                raise ValueError(f"'{path}': its arrays declare {total} bytes or more, more "
                                 f"than {max_items} elements in all (refused before reading)")
            try:
                with zf.open(info) as fh:
                    out[name] = _read_array(fh, where, max_items, ok, info.file_size)
            except (zipfile.BadZipFile, zlib.error, EOFError, OSError, NotImplementedError,
                    RuntimeError) as exc:  # a corrupt, encrypted or oddly packed member
                raise ValueError(f"{where}: cannot be read ({exc})") from None
    return out

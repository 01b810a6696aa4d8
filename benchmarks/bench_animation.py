"""Time the Section VII GIF (what ``ddr-escape demo`` writes) and print a table.

    PYTHONPATH=src python benchmarks/bench_animation.py [--repeats N]

Columns: seconds to write the GIF (best of N), frames, pixel size, file size.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

from PIL import Image  # noqa: E402

from ddr_escape.analysis._section7 import paper_play  # noqa: E402
from ddr_escape.viz._animation import animate  # noqa: E402


def main() -> None:
    """Write the demo's GIF ``--repeats`` times and print the best time."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    result = paper_play()
    best = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "section7.gif"
        for _ in range(args.repeats):
            start = time.perf_counter()
            animate(result, path)
            best = min(best, time.perf_counter() - start)
        with Image.open(path) as im:
            frames, size = im.n_frames, im.size
        kib = path.stat().st_size / 1024
    print(f"{'GIF write (s)':>14} {'frames':>7} {'pixels':>10} {'size (KiB)':>11}")
    print(f"{best:14.2f} {frames:7d} {size[0]:>4}x{size[1]:<5} {kib:11.1f}")


if __name__ == "__main__":
    main()

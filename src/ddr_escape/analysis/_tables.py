"""Tables of result rows as text: plain columns for a terminal, or Markdown for the docs."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

__all__ = ["format_number", "format_table"]


def format_number(value: object, digits: int = 6) -> str:
    """A number for people: NaN as 'n/a', 0 as '0', otherwise ``digits`` significant digits."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        try:
            value = float(value)  # numpy scalars and 0-d arrays
        except (TypeError, ValueError):
            return str(value)
    value = float(value)
    if math.isnan(value):
        return "n/a"
    if value == 0:
        return "0"
    return f"{value:.{digits}g}"


def format_table(
    rows: Sequence[Mapping[str, object]], *, markdown: bool = False, digits: int = 4
) -> str:
    """One table of ``rows``: the union of their keys is the header, in first-seen order.

    Floats are shown with ``digits`` significant digits (:func:`format_number`),
    anything else with ``str``. Plain tables pad the columns and underline the
    header with dashes; Markdown tables right-align nothing and escape nothing.
    """
    if not rows:
        return "(no rows)"
    header = list(dict.fromkeys(key for row in rows for key in row))

    def cell(value: object) -> str:
        return format_number(value, digits) if isinstance(value, float) else str(value)

    body = [[cell(row.get(key, "")) for key in header] for row in rows]
    if markdown:
        lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(r) + " |" for r in body]
        return "\n".join(lines)
    table = [header, *body]
    widths = [max(len(r[i]) for r in table) for i in range(len(header))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in table]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(line.rstrip() for line in lines)

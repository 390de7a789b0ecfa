"""CSV tables of results: one writer for trajectories, sweeps and designs.

Cells are written as they come for text, as integers for integers, and with 9 significant digits
for floats (``nan`` for a point that has no value).
"""

from __future__ import annotations

import csv
import numbers
from pathlib import Path
from typing import Iterable, Mapping, Sequence


def cell(v: object) -> str:
    """One CSV cell."""
    if isinstance(v, str):
        return v
    if isinstance(v, numbers.Integral):
        return str(int(v))
    return f"{float(v):.9g}"


def write_columns(path: str | Path, columns: Mapping[str, Sequence]) -> Path:
    """Write equal-length ``columns`` (name -> values) as CSV, one row per index."""
    return write_rows(path, list(columns), zip(*columns.values()))


def write_rows(path: str | Path, header: Sequence[str], rows: Iterable[Sequence]) -> Path:
    """Write ``header`` and ``rows`` as CSV; returns the path."""
    path = Path(path)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        for row in rows:
            w.writerow([cell(v) for v in row])
    return path

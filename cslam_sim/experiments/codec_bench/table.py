"""``codecs.csv`` of the compression benchmark (docs/codecs_benchmark.md): one row per
method × param × submap, written and read back.

The columns of docs/codecs_benchmark.md come first, then ``setting`` (each baseline's own
sweep parameter, e.g. ``quality=50``; for ``pca*``/``ido`` it repeats ``third=`` /
``orientations=``). Rows whose codec failed are left out.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

CSV_COLUMNS: tuple[str, ...] = (
    "method", "param", "submap", "packet_bytes", "cr", "cr_f64", "mse", "nmf", "fpr", "fmr",
    "meoe_deg", "encode_s", "decode_s",
)
"""``codecs.csv`` columns, in order (docs/codecs_benchmark.md)."""
EXTRA_COLUMNS: tuple[str, ...] = ("setting",)
"""Appended after the documented columns."""


def _fmt(value: Any, column: str) -> str:
    if value is None or value == "":
        return ""
    if isinstance(value, float):
        if not math.isfinite(value):
            return ""
        if column in ("packet_bytes", "nmf"):
            return str(round(value))
        return f"{value:.6g}"
    return str(value)


def write_csv(rows: Iterable[dict[str, Any]], path: Path) -> int:
    """Write ``codecs.csv`` (rows that failed are left out); returns rows written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    n = 0
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS + EXTRA_COLUMNS)
        for row in rows:
            if row.get("error"):
                continue
            meoe = row.get("meoe_deg") if row["method"] == "ido" else None
            values = [_fmt(meoe if c == "meoe_deg" else row.get(c), c) for c in CSV_COLUMNS]
            w.writerow(values + [row.get("setting", "")])
            n += 1
    return n


def read_csv(path: Path) -> list[dict[str, Any]]:
    """Read a ``codecs.csv`` back (numbers as floats, empty as NaN)."""
    out = []
    with path.open(newline="") as fh:
        for rec in csv.DictReader(fh):
            row: dict[str, Any] = {}
            for k, v in rec.items():
                if k in ("method", "param", "submap", "setting"):
                    row[k] = v
                else:
                    row[k] = float(v) if v not in ("", None) else float("nan")
            out.append(row)
    return out

"""Aggregation of the compression benchmark's rows: per ``(method, setting)`` means over
submaps (timings: medians), and the lookup the summary needs."""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

METRICS: tuple[str, ...] = ("packet_bytes", "cr", "cr_f64", "mse", "nmf", "fpr", "fmr", "meoe_deg", "encode_s",
                             "decode_s", "n_input", "n_restored")
_MEDIAN = ("encode_s", "decode_s")


def aggregate(rows: Iterable[dict[str, Any]]) -> dict[tuple[str, str], dict[str, Any]]:
    """Per ``(method, setting)``: means over submaps (NaN-aware) of PS, CR, MSE, NMF, FPR,
    FMR and MEOE (the mean of per-submap medians, as the paper's "mean median"), medians
    of the timings, and the submap count."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        if r.get("error"):
            continue
        groups.setdefault((r["method"], r["setting"]), []).append(r)
    out = {}
    for key, rs in groups.items():
        agg: dict[str, Any] = {"method": key[0], "setting": key[1], "param": rs[0]["param"], "n": len(rs)}
        for m in METRICS:
            v = np.array([float(r.get(m, np.nan)) for r in rs], dtype=float)
            v = v[np.isfinite(v)]
            agg[m] = float("nan") if v.size == 0 else float(np.median(v) if m in _MEDIAN else np.mean(v))
        out[key] = agg
    return out


def nearest_cr(agg: dict[tuple[str, str], dict[str, Any]], method: str, cr: float) -> dict[str, Any] | None:
    """The ``method`` setting whose mean CR is closest (in log) to ``cr``."""
    cands = [a for a in agg.values() if a["method"] == method and math.isfinite(a["cr"])]
    if not cands or not math.isfinite(cr):
        return None
    return min(cands, key=lambda a: abs(math.log(a["cr"] / cr)))

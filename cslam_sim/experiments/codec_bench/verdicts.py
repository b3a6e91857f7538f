"""Verdicts of the compression benchmark against the ID(O) paper's Table III, and the
Markdown of ``summary.md``: Table III-style rows, the target checks, the baselines nearest
IDO's compression ratio, every setting."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from cslam_sim.experiments.codec_bench.aggregate import nearest_cr
from cslam_sim.experiments.codec_bench.pool import TABLE3_THIRDS

def _num(v: float, digits: int = 3) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{v:.{digits}g}"


_T3_METHODS = (("pca", "PCA (paper)"), ("pca-smooth", "PCA-smooth"), ("pca-plus1", "PCA+1 (byte-matched)"),
               ("ido", "ID(O)"))


def table3_markdown(agg: dict[tuple[str, str], dict[str, Any]]) -> str:
    """Table III: PCA variants vs ID(O) at 0/10/20/30/all third elements."""
    lines = [("| third | method | PS (B) | CR | CR f64 | MSE (m²) | NMF | FPR | FMR | restored / input features "
              "| CT (s) | RT (s) | MEOE (°) | n |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for third in TABLE3_THIRDS:
        for method, name in _T3_METHODS:
            key = (method, f"{'orientations' if method == 'ido' else 'third'}={third}")
            a = agg.get(key)
            if a is None:
                continue
            meoe = _num(a["meoe_deg"], 3) if method == "ido" else "–"
            lines.append(
                f"| {third} | {name} | {a['packet_bytes']:.0f} | {_num(a['cr'])} | {_num(a.get('cr_f64', math.nan))} | "
                f"{_num(a['mse'])} | {a['nmf']:.0f} | "
                f"{_num(a['fpr'])} | {_num(a['fmr'])} | "
                f"{_num(_ratio(a.get('n_restored', math.nan), a.get('n_input', math.nan)), 2)} | "
                f"{_num(a['encode_s'], 2)} | {_num(a['decode_s'], 2)} | {meoe} | {a['n']} |")
    return "\n".join(lines)


def _ratio(a: float, b: float) -> float:
    return a / b if (math.isfinite(a) and math.isfinite(b) and b != 0) else float("nan")


def _check(value: float, op: str, bound: Any) -> str:
    if not math.isfinite(value):
        return "n/a"
    if op == "in":
        ok = bound[0] <= value <= bound[1]
    else:
        ok = value <= bound if op == "<=" else value >= bound
    return "met" if ok else "MISSED"


PAPER_TABLE3: dict[str, dict[str, dict[str, float]]] = {
    "0": {"pca": {"mse": 5.24, "fpr": 0.16, "fmr": 0.84}, "ido": {"mse": 2.14, "fpr": 0.56, "fmr": 0.39}},
    "10": {"pca": {"mse": 2.08, "fpr": 0.39, "fmr": 0.57}, "ido": {"mse": 0.78, "fpr": 0.65, "fmr": 0.26}},
    "20": {"pca": {"mse": 1.36, "fpr": 0.45, "fmr": 0.46}, "ido": {"mse": 0.63, "fpr": 0.67, "fmr": 0.23}},
    "30": {"pca": {"mse": 1.18, "fpr": 0.47, "fmr": 0.43}, "ido": {"mse": 0.58, "fpr": 0.70, "fmr": 0.21}},
    "all": {"pca": {"mse": 1.16, "fpr": 0.47, "fmr": 0.42}, "ido": {"mse": 0.56, "fpr": 0.71, "fmr": 0.20}},
}
"""The ID(O) paper's Table III (full-dataset means): PCA vs ID(O) per third-element count."""


def target_rows(agg: dict[tuple[str, str], dict[str, Any]]) -> list[dict[str, Any]]:
    """The targets against the paper's Table III — absolute FPR of PCA-F and IDO within
    2× of the paper's, FMR ratio ID(O)/PCA ≤ 0.62, FPR ratio within ±25 % of the paper's
    at 10/20/30/all third elements, MSE ratio ≤ 0.55 — plus the earlier bounds on the
    fairer PCA variants and timing: measured value, bound and verdict per row."""
    rows: list[dict[str, Any]] = []

    def add(name: str, value: float, op: str, bound: Any) -> None:
        rows.append({"target": name, "value": value, "op": op, "bound": bound, "verdict": _check(value, op, bound)})

    for method, key, label in (("pca", "third=all", "PCA-F"), ("ido", "orientations=all", "IDO")):
        a = agg.get((method, key))
        if a is not None:
            paper = PAPER_TABLE3["all"][method]["fpr"]
            add(f"{label} FPR (paper {paper})", a["fpr"], "in", (round(paper / 2, 3), round(paper * 2, 3)))
    for third in TABLE3_THIRDS:
        ido = agg.get(("ido", f"orientations={third}"))
        pca = agg.get(("pca", f"third={third}"))
        if ido is None or pca is None:
            continue
        paper = PAPER_TABLE3[third]
        add(f"ID(O) / PCA MSE at {third}", _ratio(ido["mse"], pca["mse"]), "<=", 0.55)
        add(f"ID(O) / PCA FMR at {third}", _ratio(ido["fmr"], pca["fmr"]), "<=", 0.62)
        if third != "0":
            want = paper["ido"]["fpr"] / paper["pca"]["fpr"]
            add(f"ID(O) / PCA FPR at {third} (paper {want:.2f})", _ratio(ido["fpr"], pca["fpr"]), "in",
                (round(0.75 * want, 2), round(1.25 * want, 2)))
        for method, label, bound in (("pca-smooth", "PCA-smooth", 0.75), ("pca-plus1", "PCA+1", 0.8)):
            ref = agg.get((method, f"third={third}"))
            if ref is not None:
                add(f"ID(O) / {label} MSE at {third}", _ratio(ido["mse"], ref["mse"]), "<=", bound)
    ido_all, png = agg.get(("ido", "orientations=all")), agg.get(("png", "step_m=0.1"))
    if ido_all and png:
        add("IDO packet / PNG(0.1 m) packet", _ratio(ido_all["packet_bytes"], png["packet_bytes"]), "<=", 0.12)
    if ido_all:
        add("IDO median encode (s)", ido_all["encode_s"], "<=", 0.020)
        add("IDO median decode (s)", ido_all["decode_s"], "<=", 0.010)
    id_ = agg.get(("ido", "orientations=0"))
    if id_:
        add("ID median decode (s)", id_["decode_s"], "<=", 0.3)
        add("ID MEOE (deg)", id_["meoe_deg"], "<=", 13.0)
    ido20 = agg.get(("ido", "orientations=20"))
    if ido20:
        add("ID(O)-20 MEOE (deg)", ido20["meoe_deg"], "<=", 1.0)
    return rows


def summary_markdown(agg: dict[tuple[str, str], dict[str, Any]], header: str, notes: Sequence[str] = ()) -> str:
    """``summary.md``: Table III, the target checks, the baselines near IDO's CR, notes."""
    out = [header, "", "## Table III-style comparison (means over submaps; CT/RT medians)", "",
           table3_markdown(agg), "", "## Targets (the paper's Table III)", "",
           "| target | measured | bound | verdict |", "|---|---|---|---|"]
    for r in target_rows(agg):
        bound = f"in [{r['bound'][0]}, {r['bound'][1]}]" if r["op"] == "in" else f"{r['op']} {r['bound']}"
        out.append(f"| {r['target']} | {_num(r['value'], 3)} | {bound} | {r['verdict']} |")
    ido_all = agg.get(("ido", "orientations=all"))
    if ido_all:
        out += ["", f"## Baselines at the setting nearest IDO's CR ({ido_all['cr']:.0f})", "",
                "| method | setting | CR | PS (B) | MSE (m²) | NMF | FPR | FMR | CT (s) | RT (s) |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for method in ("png", "jpeg", "jpeg2000", "sgp", "quadtree", "pca", "pca-smooth", "pca-plus1", "ido"):
            a = nearest_cr(agg, method, ido_all["cr"])
            if a is None:
                continue
            out.append(f"| {method} | {a['setting']} | {a['cr']:.0f} | {a['packet_bytes']:.0f} | {_num(a['mse'])} | "
                       f"{a['nmf']:.0f} | {_num(a['fpr'])} | {_num(a['fmr'])} | {_num(a['encode_s'], 2)} | "
                       f"{_num(a['decode_s'], 2)} |")
    out += ["", "## All settings", "",
            "| method | setting | n | CR | PS (B) | MSE (m²) | NMF | FPR | FMR | restored / input features "
            "| MEOE (°) | CT (s) | RT (s) |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for a in sorted(agg.values(), key=lambda a: (a["method"], a["cr"])):
        counts = _ratio(a.get("n_restored", math.nan), a.get("n_input", math.nan))
        out.append(f"| {a['method']} | {a['setting']} | {a['n']} | {_num(a['cr'])} | {a['packet_bytes']:.0f} | "
                   f"{_num(a['mse'])} | {a['nmf']:.0f} | {_num(a['fpr'])} | {_num(a['fmr'])} | {_num(counts, 2)} | "
                   f"{_num(a['meoe_deg'])} | {_num(a['encode_s'], 2)} | {_num(a['decode_s'], 2)} |")
    if notes:
        out += ["", "## Notes", ""] + [f"- {n}" for n in notes]
    return "\n".join(out) + "\n"

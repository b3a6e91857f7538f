"""Lay our numbers beside the ID(O) paper's headline numbers, metric for metric.

Reads the committed inputs and writes results/fidelity.md:

- the codec benchmark, ``results/codecs/summary.json``, made by
      python -m cslam_sim codecs --out results/codecs --workers 1
  (Tables II and III, §VIII-A text);
- the CSLAM runs, ``results/fidelity/cslam/runs.jsonl``, made by
      python -m cslam_sim sweep benchmarks/papers/fidelity.sweep.yaml --out results/fidelity/cslam --workers 1 --quiet
  (Tables IV, V, VII; §VIII-B..E).

    python benchmarks/papers/fidelity.py

Where absolute scales differ (our seabed, mission and DR are not the paper's), rows
compare ratios: to DR for CSLAM errors, to PCA or PNG for codecs. Each row gets a
verdict: *direction* — our ratio is on the same side of 1 as the paper's (the same
method wins); *±25 %* — our value is within 25 % of the paper's.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CODECS = ROOT / "results" / "codecs" / "summary.json"
CSLAM = ROOT / "results" / "fidelity" / "cslam" / "runs.jsonl"
OUT = ROOT / "results" / "fidelity.md"
CMD_CODECS = "python -m cslam_sim codecs --out results/codecs --workers 1"
CMD_CSLAM = ("python -m cslam_sim sweep benchmarks/papers/fidelity.sweep.yaml --out results/fidelity/cslam "
             "--workers 1 --quiet")
CMD_TABLE = "python benchmarks/papers/fidelity.py"

# The paper's Table III (full dataset, 110 submaps): per third-element count, PCA and ID(O).
T3 = {
    "0": {"pca": {"ps": 121, "mse": 5.24, "nmf": 224.52, "fpr": 0.16, "fmr": 0.84},
          "ido": {"ps": 125, "mse": 2.14, "nmf": 878.31, "fpr": 0.56, "fmr": 0.39}},
    "10": {"pca": {"ps": 131, "mse": 2.08, "nmf": 588.66, "fpr": 0.39, "fmr": 0.57},
           "ido": {"ps": 139, "mse": 0.78, "nmf": 1028.84, "fpr": 0.65, "fmr": 0.26}},
    "20": {"pca": {"ps": 141, "mse": 1.36, "nmf": 711.43, "fpr": 0.45, "fmr": 0.46},
           "ido": {"ps": 149, "mse": 0.63, "nmf": 1071.55, "fpr": 0.67, "fmr": 0.23}},
    "30": {"pca": {"ps": 150, "mse": 1.18, "nmf": 732.49, "fpr": 0.47, "fmr": 0.43},
           "ido": {"ps": 158, "mse": 0.58, "nmf": 1108.53, "fpr": 0.70, "fmr": 0.21}},
    "all": {"pca": {"ps": 157, "mse": 1.16, "nmf": 736.90, "fpr": 0.47, "fmr": 0.42},
            "ido": {"ps": 165, "mse": 0.56, "nmf": 1121.42, "fpr": 0.71, "fmr": 0.20}},
}
PNG_PS_T3 = 1659.0  # §VIII-A: PNG's average packet on the full dataset
# Table II (one submap, 100 runs): PS, MSE, NMF, FPR, FMR
T2 = {"png": {"ps": 1763, "mse": 0.01, "nmf": 1135, "fpr": 0.99, "fmr": 0.02},
      "jpeg": {"ps": 432, "mse": 10.75, "nmf": 54, "fpr": 0.05, "fmr": 0.92},
      "jpeg2000": {"ps": 216, "mse": 26.90, "nmf": 0, "fpr": 0.0, "fmr": 1.0},
      "sgp": {"ps": 191, "mse": 1.11, "nmf": 262, "fpr": 0.23, "fmr": 0.57},
      "quadtree": {"ps": 187, "mse": 2.98, "nmf": 233, "fpr": 0.20, "fmr": 0.83},
      "pca": {"ps": 177, "mse": 0.35, "nmf": 499, "fpr": 0.44, "fmr": 0.45},
      "ido": {"ps": 185, "mse": 0.16, "nmf": 846, "fpr": 0.74, "fmr": 0.22}}
# CSLAM tables
T4 = {"dr": 18.54, "png": 6.57, "sgp": 18.75, "pca-s": 17.83, "pca-f": 9.70, "id": 7.28, "ido": 6.97}
T5 = {"dr": 14.12, "id": 7.24, "ido": 6.80, "rtr_ido": 1.00, "rtr_id": 0.992}
T7 = {"dr": 753.20, "png": 143.85, "sgp": 229.29, "pca-f": 443.34, "id": 152.59, "ido": 158.27,
      "ir_png": 0.83, "ir_pca-f": 0.54, "ir_id": 0.94, "ir_ido": 0.84}


def _ratio(a: float | None, b: float | None) -> float:
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return float("nan")
    return a / b


def _fmt(v: float | None, digits: int = 3) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{v:.{digits}g}"


def verdict(paper: float, ours: float, kind: str) -> tuple[str, str]:
    """(direction, ±25 %) verdicts. ``kind`` ``ratio``: direction = same side of 1;
    ``value``: an absolute quantity (no direction)."""
    if not (math.isfinite(paper) and math.isfinite(ours)):
        return "n/a", "n/a"
    if kind == "ratio":
        same = (paper - 1) * (ours - 1) > 0 or paper == ours == 1
        direction = "yes" if same else "NO"
    else:
        direction = "–"
    if paper == 0:
        within = "yes" if abs(ours) <= 0.05 else "NO"
    else:
        within = "yes" if abs(ours / paper - 1) <= 0.25 else "NO"
    return direction, within


class Table:
    def __init__(self) -> None:
        self.rows: list[tuple[str, ...]] = []

    def add(self, source: str, quantity: str, paper: float, ours: float, kind: str, command: str,
            note: str = "") -> None:
        d, w = verdict(paper, ours, kind)
        label = {CMD_CODECS: "codecs", CMD_CSLAM: "sweep"}.get(command, f"`{command}`")
        self.rows.append((source, quantity, _fmt(paper), _fmt(ours), d, w, label, note))

    def markdown(self) -> str:
        head = ("| paper | quantity | paper | ours | direction | ±25 % | data made by | note |\n"
                "|---|---|---|---|---|---|---|---|")
        return head + "\n" + "\n".join("| " + " | ".join(r) + " |" for r in self.rows)


# -- codecs --------------------------------------------------------------------------------

def codec_rows(t: Table) -> list[str]:
    if not CODECS.exists():
        return [f"- codec rows missing: {CODECS.relative_to(ROOT)} not found (run `{CMD_CODECS}`)"]
    summary = json.loads(CODECS.read_text())
    agg = {(s["method"], s["setting"]): s for s in summary["settings"]}

    def get(method: str, third: str) -> dict | None:
        key = "orientations" if method == "ido" else "third"
        return agg.get((method, f"{key}={third}"))

    notes = [(f"- codec benchmark: {summary.get('submaps')} submaps, feature mode "
             f"`{summary.get('features', 'legacy')}`; means over submaps.")]
    for third, p in T3.items():
        ido, pca = get("ido", third), get("pca", third)
        if ido is None or pca is None:
            continue
        name = "ID" if third == "0" else ("IDO" if third == "all" else f"ID(O)-{third}")
        src = f"Table III ({third})"
        for metric, label in (("mse", "MSE"), ("fpr", "FPR"), ("fmr", "FMR"), ("nmf", "NMF"), ("ps", "PS")):
            ours_key = "packet_bytes" if metric == "ps" else metric
            t.add(src, f"{name} / PCA {label}", p["ido"][metric] / p["pca"][metric],
                  _ratio(ido[ours_key], pca[ours_key]), "ratio", CMD_CODECS)
    for method, label in (("pca", "PCA-F"), ("ido", "IDO")):
        a = get(method, "all")
        if a is None:
            continue
        t.add("Table III (all)", f"{label} FPR (absolute)", T3["all"][method]["fpr"], a["fpr"], "value", CMD_CODECS)
        p = T3["all"][method]
        n_in = p["nmf"] / p["fpr"]
        n_out = p["nmf"] / (1 - p["fmr"])
        t.add("Table III (all)", f"{label} restored / input features", n_out / n_in,
              _ratio(a.get("n_restored"), a.get("n_input")), "value", CMD_CODECS,
              "paper: NMF/(1−FMR) over NMF/FPR")
    ido, png = get("ido", "all"), agg.get(("png", "step_m=0.1"))
    if ido and png:
        t.add("§VIII-A", "IDO / PNG packet size", T3["all"]["ido"]["ps"] / PNG_PS_T3,
              _ratio(ido["packet_bytes"], png["packet_bytes"]), "ratio", CMD_CODECS, "“reduced by about 90 %”")
        t.add("§VIII-A", "CR (8 B per cell) of ID(O)-20", 150.0, get("ido", "20").get("cr_f64", float("nan"))
              if get("ido", "20") else float("nan"), "value", CMD_CODECS,
              "paper: CR ≈ 150 at 149 B; ours at 4 B per cell is half")
    # Table II: one submap in the paper; ours: full-set means at the setting nearest IDO's CR
    if ido:
        for method in ("png", "jpeg", "jpeg2000", "sgp", "quadtree", "pca"):
            cands = [a for a in agg.values() if a["method"] == method and a.get("cr")]
            if method == "pca":
                cands = [get("pca", "all")]
            if not cands or cands[0] is None:
                continue
            a = min(cands, key=lambda a: abs(math.log(a["cr"] / ido["cr"]))) if method != "png" else cands[0]
            for metric, label in (("fpr", "FPR"), ("mse", "MSE")):
                paper = T2[method][metric] / T2["ido"][metric]
                t.add("Table II", f"{method} ({a['setting']}) / IDO {label}", paper, _ratio(a[metric], ido[metric]),
                      "ratio", CMD_CODECS, "paper: one submap; ours: means over all submaps")
    return notes


# -- CSLAM --------------------------------------------------------------------------------

def load_runs() -> dict[str, list[dict]]:
    """The CSLAM sweep's run metrics by variant, each with its seed as ``_seed``."""
    from cslam_sim.experiments.sweep.runner import load_journal

    out: dict[str, list[dict]] = {}
    for rec in load_journal(CSLAM.parent).values():
        out.setdefault(rec["variant"], []).append(rec["metrics"] | {"_seed": rec["seed"]})
    return out


def _mean(vals: list[float]) -> float:
    v = [x for x in vals if x is not None and math.isfinite(x)]
    return float(np.mean(v)) if v else float("nan")


def _lc(m: dict, key: str) -> float | None:
    return (m.get("loop_closures", {}).get("inlier_rate_at") or {}).get(key)


def cslam_rows(t: Table, runs: dict[str, list[dict]]) -> list[str]:
    notes: list[str] = []
    if not runs:
        return [f"- CSLAM rows missing: {CSLAM.relative_to(ROOT)} not found (run `{CMD_CSLAM}`)"]
    for v, rs in runs.items():
        notes.append(f"- `{v}`: seeds {', '.join(str(m['_seed']) for m in rs)}")

    def per_run(variant: str, num: str, den: str) -> float:
        return _mean([_ratio(m.get(num), m.get(den)) for m in runs.get(variant, [])])

    def between(va: str, vb: str, key: str) -> float:
        """Mean over shared seeds of variant a's ``key`` over variant b's."""
        b = {m["_seed"]: m for m in runs.get(vb, [])}
        return _mean([_ratio(m.get(key), b[m["_seed"]].get(key)) for m in runs.get(va, []) if m["_seed"] in b])

    ideal = "ideal channel (5 seeds)"
    for variant, label, paper in (("ideal_ido", "IDO", T4["ido"]), ("ideal_png", "PNG", T4["png"]),
                                  ("ideal_pca-f", "PCA-F", T4["pca-f"])):
        t.add("Table IV", f"{label} / DR consistency (CBEE)", paper / T4["dr"],
              per_run(variant, "consistency_cbee_m", "dr_consistency_cbee_m"), "ratio", CMD_CSLAM, ideal)
    t.add("Table IV", "IDO / PNG consistency (CBEE)", T4["ido"] / T4["png"],
          between("ideal_ido", "ideal_png", "consistency_cbee_m"), "ratio", CMD_CSLAM, "“closely matches PNG”")
    t.add("§VIII-B", "IDO / PCA-F consistency (CBEE)", T4["ido"] / T4["pca-f"],
          between("ideal_ido", "ideal_pca-f", "consistency_cbee_m"), "ratio", CMD_CSLAM, "“28.14 % better”")
    t.add("Table IV", "IDO / DR consistency, plane fit (2005 metric)", T4["ido"] / T4["dr"],
          per_run("ideal_ido", "consistency_error_m", "dr_consistency_error_m"), "ratio", CMD_CSLAM,
          "not the paper's metric: shown to compare scales")
    t.add("Table V", "IDO / DR consistency (CBEE), 200 bps", T5["ido"] / T5["dr"],
          per_run("net_ido", "consistency_cbee_m", "dr_consistency_cbee_m"), "ratio", CMD_CSLAM,
          "“51.84 % better than DR”; our channel: 200 bps, p_det = p_dec = 0.8")
    t.add("Table V", "IDO real-time ratio, 200 bps", T5["rtr_ido"],
          _mean([m["timing"]["realtime_ratio"] for m in runs.get("net_ido", [])]), "value", CMD_CSLAM,
          "share of pings processed within the ping interval")
    t.add("§VIII-C / IX", "submap delivery rate, 200 bps", 0.8 * 0.8,
          _mean([_ratio(m["packets"].get("delivered"), m["packets"].get("offered"))
                 for m in runs.get("net_ido", [])]), "value", CMD_CSLAM,
          "paper: p_detect = p_decode = 0.8 (“about 40 % packet loss”)")
    for variant, label, paper in (("ideal_ido", "IDO", T7["ido"]), ("ideal_png", "PNG", T7["png"]),
                                  ("ideal_pca-f", "PCA-F", T7["pca-f"])):
        t.add("Table VII", f"{label} / DR mean trajectory error", paper / T7["dr"],
              per_run(variant, "mean_position_error_m", "dr_mean_position_error_m"), "ratio", CMD_CSLAM,
              "paper: Sheldrake seamount; ours: default scenario, ideal channel")
    t.add("Table VII", "IDO / PNG mean trajectory error", T7["ido"] / T7["png"],
          between("ideal_ido", "ideal_png", "mean_position_error_m"), "ratio", CMD_CSLAM)
    for variant, label, key in (("ideal_ido", "IDO", "ir_ido"), ("ideal_png", "PNG", "ir_png"),
                                ("ideal_pca-f", "PCA-F", "ir_pca-f")):
        for thr in ("2cell_2deg", "10m_2deg", "20m_5deg"):
            t.add("Table VII", f"{label} inlier rate at {thr}", T7[key],
                  _mean([_lc(m, thr) for m in runs.get(variant, [])]), "value", CMD_CSLAM,
                  "the paper's threshold is not stated; ours are ours")
    return notes


def per_seed_table(runs: dict[str, list[dict]]) -> str:
    keys = ("consistency_cbee_m", "dr_consistency_cbee_m", "truepose_consistency_cbee_m",
            "consistency_error_m", "dr_consistency_error_m", "mean_position_error_m",
            "dr_mean_position_error_m", "ate_m", "dr_ate_m")
    lines = ["| variant | seed | " + " | ".join(keys) + " | CBEE / DR | inlier rates (2 cells, 10 m, 20 m) |",
             "|" + "---|" * (len(keys) + 4)]
    for v, rs in runs.items():
        for m in rs:
            rates = ", ".join(_fmt(_lc(m, k), 2) for k in ("2cell_2deg", "10m_2deg", "20m_5deg"))
            lines.append(f"| {v} | {m['_seed']} | " + " | ".join(_fmt(m.get(k)) for k in keys)
                         + f" | {_fmt(_ratio(m.get(keys[0]), m.get(keys[1])))} | {rates} |")
    return "\n".join(lines)


def main() -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    t = Table()
    notes = codec_rows(t)
    runs = load_runs()
    notes += cslam_rows(t, runs)
    text = [
        "# Fidelity: our numbers beside the ID(O) paper's",
        "",
        (f"Regenerate this file with `{CMD_TABLE}`: it reads the committed inputs, which the *data made "
        f"by* column names — **codecs**: `{CMD_CODECS}` (writes `results/codecs/summary.json`); "
        f"**sweep**: `{CMD_CSLAM}` (writes `results/fidelity/cslam/runs.jsonl`). Verdicts: **direction** — our ratio is "
        "on the same side of 1 as the paper's (the same method wins); **±25 %** — our value is within "
        "25 % of the paper's. Ratios are to DR (CSLAM errors) or to PCA / IDO / PNG (codecs) where the "
        "absolute scales differ: our seabed, mission and DR noise are not the paper's Antarctica or "
        "Sheldrake data. Metric definitions: docs/metrics.md."),
        "",
        t.markdown(),
        "",
        "## Inputs",
        "",
        *notes,
        "",
    ]
    if runs:
        text += ["## CSLAM runs per seed", "", per_seed_table(runs), ""]
    extra = ROOT / "results" / "fidelity" / "discussion.md"
    if extra.exists():
        text += [extra.read_text().strip(), ""]
    OUT.write_text("\n".join(text))
    print(f"wrote {OUT.relative_to(ROOT)} ({len(t.rows)} rows)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Check the CSLAM targets (docs/backend.md, docs/registration.md: loop closures, ATE,
consistency and the network case study) from the sweep results in results/cslam/.

Run the sweeps first (each writes results/cslam/<name>/runs.jsonl):

    cslam-sim sweep benchmarks/papers/cslam/ideal.sweep.yaml    --out results/cslam/ideal    --workers 2
    cslam-sim sweep benchmarks/papers/cslam/codecs.sweep.yaml   --out results/cslam/codecs   --workers 2
    cslam-sim sweep benchmarks/papers/cslam/network.sweep.yaml  --out results/cslam/network  --workers 2
    cslam-sim sweep benchmarks/papers/cslam/outliers.sweep.yaml --out results/cslam/outliers --workers 2
    python benchmarks/papers/cslam_targets.py

Writes results/cslam/targets.md: the per-variant means over seeds and each target with
its measured value and verdict.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
RES = ROOT / "results" / "cslam"


def load(name: str) -> dict[str, list[dict]]:
    """Run metrics of the sweep ``results/cslam/<name>`` by variant."""
    from cslam_sim.experiments.sweep.runner import load_journal

    out: dict[str, list[dict]] = {}
    for rec in load_journal(RES / name).values():
        out.setdefault(rec["variant"], []).append(rec["metrics"])
    return out


def mean(runs: list[dict], *keys: str) -> float:
    vals = []
    for m in runs:
        v = m
        for k in keys:
            v = v.get(k) if isinstance(v, dict) else None
        if v is not None:
            vals.append(float(v))
    return float(np.mean(vals)) if vals else float("nan")


def table(sets: dict[str, list[dict]], title: str) -> list[str]:
    cols = [("consistency (m)", ("consistency_error_m",)), ("DR consistency (m)", ("dr_consistency_error_m",)),
            ("true-pose consistency (m)", ("truepose_consistency_error_m",)), ("ATE (m)", ("ate_m",)),
            ("DR ATE (m)", ("dr_ate_m",)), ("map error (m)", ("map_error_m",)),
            ("intra", ("loop_closures", "intra")), ("inter", ("loop_closures", "inter")),
            ("inlier rate", ("loop_closures", "inlier_rate")), ("GNC rejected", ("loop_closures", "gnc_rejected")),
            ("delivered/offered", None), ("mean msg bytes", ("packets", "submap_message_bytes_mean")),
            ("realtime ratio", ("timing", "realtime_ratio")), ("wall (s)", ("timing", "wall_time_s"))]
    lines = [f"### {title}", "", "| variant | seeds | " + " | ".join(c for c, _ in cols) + " |",
             "|---|---|" + "---|" * len(cols)]
    for v, runs in sets.items():
        cells = []
        for _, keys in cols:
            if keys is None:
                cells.append(f"{mean(runs, 'packets', 'delivered'):.1f}/{mean(runs, 'packets', 'offered'):.1f}")
            else:
                cells.append(f"{mean(runs, *keys):.3g}")
        lines.append(f"| {v} | {len(runs)} | " + " | ".join(cells) + " |")
    return lines + [""]


def verdict(ok: bool) -> str:
    return "met" if ok else "**missed**"


def main() -> None:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    ideal, net, outl = load("ideal"), load("network"), load("outliers")
    ideal.update(load("codecs"))
    if "ido" in ideal and "clean" not in outl:
        outl = {"clean": ideal["ido"], **outl}
    lines = ["# CSLAM targets", "",
             "Default scenario (3 AUVs, 80 min, DR noise 0.05), mean over seeds. Regenerate with the",
             "commands in `benchmarks/papers/cslam_targets.py`.", ""]
    checks = []
    if ideal:
        lines += table(ideal, "Codec alone: channel `ideal` (paper VIII-B)")
        if {"ido", "png", "dr"} <= set(ideal):
            c_ido, c_png = mean(ideal["ido"], "consistency_error_m"), mean(ideal["png"], "consistency_error_m")
            c_dr = mean(ideal["dr"], "consistency_error_m")
            a_ido, a_dr = mean(ideal["ido"], "ate_m"), mean(ideal["dr"], "ate_m")
            checks += [
                ("ideal: IDO consistency ≤ 1.10× PNG's", f"{c_ido:.3f} vs {c_png:.3f} m ({c_ido / c_png:.2f}×)", c_ido <= 1.10 * c_png),
                ("ideal: IDO consistency ≤ 0.5× DR's", f"{c_ido:.3f} vs {c_dr:.3f} m ({c_ido / c_dr:.2f}×)", c_ido <= 0.5 * c_dr),
                ("ideal: IDO ATE ≤ 0.5× DR's", f"{a_ido:.1f} vs {a_dr:.1f} m ({a_ido / a_dr:.2f}×)", a_ido <= 0.5 * a_dr),
            ]
            lc = ideal["ido"]
            acc = mean(lc, "loop_closures", "intra") + mean(lc, "loop_closures", "inter")
            checks += [
                ("ideal IDO: ≥ 10 accepted loop closures, ≥ 3 inter", f"{acc:.1f} accepted, {mean(lc, 'loop_closures', 'inter'):.1f} inter",
                 acc >= 10 and mean(lc, "loop_closures", "inter") >= 3),
                ("ideal IDO: inlier rate ≥ 0.8", f"{mean(lc, 'loop_closures', 'inlier_rate'):.2f}", mean(lc, "loop_closures", "inlier_rate") >= 0.8),
                ("ideal IDO: real-time ratio ≥ 0.99", f"{mean(lc, 'timing', 'realtime_ratio'):.4f}", mean(lc, "timing", "realtime_ratio") >= 0.99),
            ]
            if {"pca-f", "pca-s"} <= set(ideal):
                cf, cs = mean(ideal["pca-f"], "consistency_error_m"), mean(ideal["pca-s"], "consistency_error_m")
                checks.append(("ideal: PCA-F between IDO and PCA-S", f"{c_ido:.3f} < {cf:.3f} < {cs:.3f} m", c_ido < cf < cs))
            for weak in ("pca-s", "sgp-50"):
                if weak in ideal:
                    cw = mean(ideal[weak], "consistency_error_m")
                    checks.append((f"ideal: {weak} degrades visibly vs IDO", f"{cw:.3f} vs {c_ido:.3f} m; inter {mean(ideal[weak], 'loop_closures', 'inter'):.1f}", cw > c_ido))
    if net:
        lines += table(net, "Default 200 bps protocol channel (paper VIII-C)")
        if {"ido", "png", "dr"} <= set(net):
            c_ido, c_png = mean(net["ido"], "consistency_error_m"), mean(net["png"], "consistency_error_m")
            c_dr = mean(net["dr"], "consistency_error_m")
            checks += [
                ("network: IDO consistency ≤ 0.55× DR's", f"{c_ido:.3f} vs {c_dr:.3f} m ({c_ido / c_dr:.2f}×)", c_ido <= 0.55 * c_dr),
                ("network: IDO beats PNG", f"{c_ido:.3f} vs {c_png:.3f} m", c_ido < c_png),
            ]
    if outl and {"clean", "false20"} <= set(outl):
        lines += table(outl, "GNC robustness: 20 % false loop closures (ideal channel, IDO)")
        a_c, a_f = mean(outl["clean"], "ate_m"), mean(outl["false20"], "ate_m")
        checks.append(("GNC: ATE with 20 % false closures within 10 % of clean", f"{a_f:.2f} vs {a_c:.2f} m ({a_f / a_c:.3f}×)", a_f <= 1.10 * a_c))
        if "drop20" in outl:
            a_d = mean(outl["drop20"], "ate_m")
            checks.append(("GNC: ATE with 20 % false closures vs the same 20 % dropped (oracle)",
                           f"{a_f:.2f} vs {a_d:.2f} m ({a_f / a_d:.3f}×)", a_f <= 1.10 * a_d))
    lines += ["## Targets", "", "| target | measured | verdict |", "|---|---|---|"]
    lines += [f"| {t} | {m} | {verdict(ok)} |" for t, m, ok in checks]
    RES.mkdir(parents=True, exist_ok=True)
    (RES / "targets.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

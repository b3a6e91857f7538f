"""Baseline codecs on real simulated submaps: packet size, CR, MSE and timings per setting.

Run:  python benchmarks/studies/codecs_baselines.py [--submaps N] [--out DIR]

Submaps come from the default scenario's mission (``experiments.codec_bench.pool.submap_grids``,
first ``--submaps`` of a 2400 s run, 5 m cells). For each codec setting it reports the
median payload bytes, the mean CR (cells × 4 B / payload, docs/codecs.md), the mean MSE over
covered cells and the median encode / decode wall time. Writes
``results/codecs_baselines/baselines.csv`` and ``baselines.md``. The full compression
benchmark (every metric, Table I sweeps, ≥ 100 submaps) is ``cslam-sim codecs``.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec, codec_label

SETTINGS: list[dict] = [
    {"kind": "png", "step_m": 0.1},
    {"kind": "png", "step_m": 0.5},
    {"kind": "jpeg", "quality": 10},
    {"kind": "jpeg", "quality": 50},
    {"kind": "jpeg", "quality": 90},
    {"kind": "jpeg2000", "ratio": 5},
    {"kind": "jpeg2000", "ratio": 20},
    {"kind": "jpeg2000", "ratio": 40},
    {"kind": "sgp", "inducing": 20},
    {"kind": "sgp", "inducing": 50},
    {"kind": "sgp", "inducing": 100},
    {"kind": "quadtree", "threshold_m": 1},
    {"kind": "quadtree", "threshold_m": 4},
    {"kind": "quadtree", "threshold_m": 10},
    {"kind": "pca-s"},
    {"kind": "pca", "third": 10},
    {"kind": "pca-f"},
    {"kind": "pca-f", "variant": "smooth"},
    {"kind": "pca-s", "variant": "plus1"},
    {"kind": "pca-f", "variant": "plus1"},
    {"kind": "ido"},
]


def _setting(cfg: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in cfg.items() if k != "kind") or "-"


def evaluate(cfg: dict, grids: list) -> dict:
    ctx = CodecContext()
    sizes, crs, mses, enc, dec = [], [], [], [], []
    for _, grid in grids:
        codec = build_codec(cfg)
        t0 = time.perf_counter()
        data = codec.encode(grid, ctx)
        t1 = time.perf_counter()
        out = build_codec(cfg).decode(data, CodecContext(assets=ctx.assets))
        t2 = time.perf_counter()
        m = np.isfinite(grid.z)
        sizes.append(len(data))
        crs.append(grid.z.size * 4 / len(data))
        mses.append(float(np.mean((out.z[m] - grid.z[m]) ** 2)))
        enc.append(t1 - t0)
        dec.append(t2 - t1)
    return {"label": codec_label(cfg), "setting": _setting(cfg),
            "packet_bytes_median": int(np.median(sizes)), "cr_mean": float(np.mean(crs)),
            "mse_mean_m2": float(np.mean(mses)), "encode_ms_median": 1e3 * float(np.median(enc)),
            "decode_ms_median": 1e3 * float(np.median(dec))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--submaps", type=int, default=20)
    ap.add_argument("--out", type=Path, default=Path("results/codecs_baselines"))
    args = ap.parse_args(argv)
    from cslam_sim.experiments.codec_bench.pool import submap_grids

    grids = submap_grids("scenarios/default.yaml", ["duration_s=2400"], limit=args.submaps)
    cells = [g.z.size for _, g in grids]
    cover = [float(np.isfinite(g.z).mean()) for _, g in grids]
    rows = []
    for cfg in SETTINGS:
        try:
            rows.append(evaluate(cfg, grids))
        except (OSError, ValueError) as exc:  # e.g. an asset not trained yet
            print(f"skipped {cfg}: {exc}", file=sys.stderr)
            continue
        print(rows[-1], file=sys.stderr)
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "baselines.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    lines = [
        "# Baseline codecs on simulated submaps",
        "",
        ("Command: `python benchmarks/studies/codecs_baselines.py "
         f"--submaps {args.submaps}` (default scenario, 2400 s, {len(grids)} submaps of "
         f"{int(np.median(cells))} cells median at 5 m, {np.mean(cover):.0%} covered). "
         "CR = cells × 4 B / payload; MSE over covered cells; times are wall-clock medians "
         "on the shared 2-core machine (other jobs running)."),
        "",
        "| label | setting | packet B (median) | CR (mean) | MSE m² (mean) | encode ms | decode ms |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['label']} | {r['setting']} | {r['packet_bytes_median']} | {r['cr_mean']:.1f} | "
                     f"{r['mse_mean_m2']:.4g} | {r['encode_ms_median']:.1f} | {r['decode_ms_median']:.1f} |")
    (args.out / "baselines.md").write_text("\n".join(lines) + "\n")
    print((args.out / "baselines.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

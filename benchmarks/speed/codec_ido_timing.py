"""ID(O) codec benchmark against its speed and accuracy targets (docs/ido.md): per-submap IDO encode/decode time,
ID decode time, MEOE of ID and ID(O)-N, and the IDO packet size relative to a 0.1 m-step
PNG, on the submaps of real missions (``sim.engine.generate_submaps``).

    python benchmarks/speed/codec_ido_timing.py [--quick] [--vocab words.npy]

Writes ``results/ido/timing.md`` (summary vs targets) and ``results/ido/timing.csv``
(one row per mode × submap). Wall-clock numbers depend on the machine and its load; the
command line and the load average are written next to them.
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec
from cslam_sim.codecs.ido import IdoParams, make_ido, orientation_errors_deg
from cslam_sim.core.grid import Grid
from cslam_sim.testing.mission_grids import TERRAINS, mission_grids

MODES: tuple[tuple[str, int | str], ...] = (("ido", "all"), ("id", 0), ("ido-10", 10),
                                            ("ido-20", 20), ("ido-30", 30))
TARGETS = {"ido_encode_ms": 20.0, "ido_decode_ms": 10.0, "id_decode_s": 0.3,
           "id_meoe_deg": 13.0, "ido20_meoe_deg": 1.0, "ido_png_ratio": 0.12}


def timed(fn, *args):
    """Result, wall seconds and CPU seconds of this process (the codec runs one thread;
    CPU time excludes the time other jobs on the machine held the cores)."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - t0, time.process_time() - c0


def run_submap(grid: Grid, ctx: CodecContext, codecs: dict, png) -> list[dict]:
    m = np.isfinite(grid.z)
    png_bytes = len(png.encode(grid, ctx))
    rows = []
    for label, codec in codecs.items():
        enc, t_enc_a, c_enc_a = timed(codec.analyse, grid, ctx)
        data, t_pack, c_pack = timed(codec.pack, grid, enc)
        dec, t_dec, c_dec = timed(codec.decode_detailed, data, ctx)
        err = orientation_errors_deg(enc.theta, dec.theta)
        est = dec.estimated
        rows.append({
            "mode": label, "cells": grid.z.size, "covered": int(m.sum()), "blocks": enc.layout.n_active,
            "bytes": len(data), "png_bytes": png_bytes,
            "mse": float(np.mean((dec.grid.z[m].astype(float) - grid.z[m]) ** 2)),
            "meoe_deg": float(np.median(err)) if err.size else float("nan"),
            "meoe_estimated_deg": float(np.median(err[est])) if est.any() else float("nan"),
            "encode_s": t_enc_a + t_pack, "decode_s": t_dec,
            "encode_cpu_s": c_enc_a + c_pack, "decode_cpu_s": c_dec,
        })
    return rows


def _nanmedian(values: list[float]) -> float:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.median(v)) if v.size else float("nan")


def summarise(rows: list[dict]) -> dict[str, dict[str, float]]:
    out = {}
    for label, _ in MODES:
        r = [x for x in rows if x["mode"] == label]
        out[label] = {
            "submaps": len(r),
            "blocks": float(np.median([x["blocks"] for x in r])),
            "bytes": float(np.median([x["bytes"] for x in r])),
            "png_ratio": float(np.median([x["bytes"] / x["png_bytes"] for x in r])),
            "mse": float(np.median([x["mse"] for x in r])),
            "meoe_deg": _nanmedian([x["meoe_deg"] for x in r]),
            "meoe_estimated_deg": _nanmedian([x["meoe_estimated_deg"] for x in r]),
            "encode_ms": 1e3 * float(np.median([x["encode_s"] for x in r])),
            "decode_ms": 1e3 * float(np.median([x["decode_s"] for x in r])),
            "encode_cpu_ms": 1e3 * float(np.median([x["encode_cpu_s"] for x in r])),
            "decode_cpu_ms": 1e3 * float(np.median([x["decode_cpu_s"] for x in r])),
        }
    return out


def target_lines(s: dict[str, dict[str, float]]) -> list[str]:
    checks = [
        ("IDO encode, wall (median)", s["ido"]["encode_ms"], TARGETS["ido_encode_ms"], "ms"),
        ("IDO encode, CPU (median)", s["ido"]["encode_cpu_ms"], TARGETS["ido_encode_ms"], "ms"),
        ("IDO decode, wall (median)", s["ido"]["decode_ms"], TARGETS["ido_decode_ms"], "ms"),
        ("IDO decode, CPU (median)", s["ido"]["decode_cpu_ms"], TARGETS["ido_decode_ms"], "ms"),
        ("ID decode, wall (median)", s["id"]["decode_ms"] / 1e3, TARGETS["id_decode_s"], "s"),
        ("ID MEOE", s["id"]["meoe_deg"], TARGETS["id_meoe_deg"], "deg"),
        ("ID(O)-20 MEOE", s["ido-20"]["meoe_deg"], TARGETS["ido20_meoe_deg"], "deg"),
        ("IDO bytes / PNG(0.1 m) bytes", s["ido"]["png_ratio"], TARGETS["ido_png_ratio"], ""),
    ]
    lines = ["| quantity | measured | target | met |", "|---|---|---|---|"]
    for name, value, target, unit in checks:
        lines.append(f"| {name} | {value:.3g} {unit} | ≤ {target:g} {unit} | {'yes' if value <= target else 'NO'} |")
    return lines


def write_report(out_dir: Path, per_terrain: dict, args: argparse.Namespace, vocab_src: str,
                 all_rows: list[dict]) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / "timing.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["terrain", *[k for k in all_rows[0] if k != "terrain"]])
        w.writeheader()
        w.writerows(all_rows)
    cmd = " ".join(["python", *sys.argv])
    lines = [
        "# ID(O) codec: timing, MEOE and packet size vs its targets (docs/ido.md)", "",
        (f"Produced by `{cmd}` on {platform.machine()} ({os.cpu_count()} cores, load average "
         f"{os.getloadavg()[0]:.1f} at the end: other jobs shared the machine), "
         f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}."), "",
        (f"Vocabulary: {vocab_src}. Submaps: default scenario (3 AUVs, 200-ping submaps at 5 m), "
        f"{args.duration_s:g} s of mission, over each seabed below. MSE over covered cells (m²); "
        "MEOE = median over a submap's blocks of |θ_used − θ_sent| (sent blocks count with "
        "their 1.4° quantisation error, as in the paper), then the median over submaps; "
        "`meoe_est` counts estimated blocks only. Times are medians per submap (wall clock, "
        "and in brackets this process's CPU time, which excludes waiting for cores held by "
        "other jobs); encode = analyse + pack (ID(O)-N includes Algorithm 2's ID "
        "restoration). ×PNG = IDO bytes / the `png` codec's bytes at step 0.1 m."), "",
    ]
    for terrain, s in per_terrain.items():
        lines += [f"## {terrain}", "", "| mode | submaps | blocks | bytes | ×PNG | MSE | MEOE ° | meoe_est ° | encode ms (CPU) | decode ms (CPU) |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for label, v in s.items():
            lines.append(f"| {label} | {v['submaps']} | {v['blocks']:.0f} | {v['bytes']:.0f} | {v['png_ratio']:.3f} | "
                         f"{v['mse']:.3f} | {v['meoe_deg']:.2f} | {v['meoe_estimated_deg']:.2f} | "
                         f"{v['encode_ms']:.1f} ({v['encode_cpu_ms']:.1f}) | "
                         f"{v['decode_ms']:.1f} ({v['decode_cpu_ms']:.1f}) |")
        lines += ["", "Targets:", "", *target_lines(s), ""]
    (out_dir / "timing.md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorter missions (~20 submaps per seabed)")
    ap.add_argument("--duration-s", dest="duration_s", type=float, default=None)
    ap.add_argument("--terrains", nargs="+", default=list(TERRAINS), choices=list(TERRAINS))
    ap.add_argument("--vocab", type=Path, default=None,
                    help="(W, 81) .npy vocabulary instead of the shipped Shape BoW")
    ap.add_argument("--out", type=Path, default=Path("results/ido"))
    args = ap.parse_args(argv)
    if args.duration_s is None:
        args.duration_s = 1500.0 if args.quick else 4800.0
    assets = {}
    vocab_src = "shipped Shape BoW (`mapping.bow.load_vocabulary`)"
    if args.vocab is not None:
        assets["vocabulary"] = np.load(args.vocab).astype(np.float32)
        vocab_src = f"`{args.vocab}` (development vocabulary, not the shipped one)"
    ctx = CodecContext(assets=assets)
    codecs = {label: make_ido(IdoParams(orientations=o)) for label, o in MODES}
    png = build_codec({"kind": "png", "step_m": 0.1})
    per_terrain, all_rows = {}, []
    for terrain in args.terrains:
        grids = mission_grids(terrain, args.duration_s)
        run_submap(grids[0], ctx, codecs, png)  # warm-up: codebook, caches
        rows = []
        for g in grids:
            rows += run_submap(g, ctx, codecs, png)
        per_terrain[terrain] = summarise(rows)
        all_rows += [{"terrain": terrain, **r} for r in rows]
        print(terrain, {k: round(v["meoe_deg"], 2) for k, v in per_terrain[terrain].items()}, flush=True)
    write_report(args.out, per_terrain, args, vocab_src, all_rows)
    print((args.out / "timing.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Run time of sweep folders against the reference table's, run by run, and whether their
rows are the reference's.

    python benchmarks/speed/sweep_timing.py DIR [DIR ...] [--label DIR=TEXT] [--sweep-wall DIR=SECONDS]
                                      [--reference results/sweeps/packet_loss/runs.csv] [--out FILE]

For each folder (a finished ``cslam-sim sweep`` output): its runs, their summed process CPU
and wall time (``runs.jsonl``), how many replayed sensing, and the summed
``timing.wall_time_s`` of the reference table's runs with the same run ids, so

    ratio = folder's run wall / reference's run wall, on the same runs.

The reference table records each run's wall time on the machine and at the commit that
made it (its folder's README says which). A folder made here with that same commit gives
the ratio of the two machines; a folder made with newer code gives machines × code; their
quotient is the code's own ratio, measured without the reference machine. Rows are
compared timing columns aside. ``--sweep-wall`` adds the sweep command's own wall time
(measured outside, e.g. ``/usr/bin/time``) to the table.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from cslam_sim.experiments.sweep.runner import untimed_rows

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "results/sweeps/packet_loss/runs.csv"
RUN_WALL = "timing.wall_time_s"


def folder_timing(folder: Path, ref: pd.DataFrame) -> dict:
    table = pd.read_csv(folder / "runs.csv")
    recs = [json.loads(x) for x in (folder / "runs.jsonl").read_text().splitlines() if x.strip()]
    recs = [r for r in recs if r.get("status") == "ok" and r.get("cpu_s") is not None]
    ids = set(table["run_id"])
    same_ref = ref[ref["run_id"].isin(ids)]
    return {
        "runs": len(table),
        "cpu_s": sum(r["cpu_s"] for r in recs),
        "run_wall_s": float(table[RUN_WALL].sum()),
        "replayed": sum(bool((r.get("metrics") or {}).get("timing", {}).get("sensing_reused")) for r in recs),
        "ref_runs": len(same_ref),
        "ref_run_wall_s": float(same_ref[RUN_WALL].sum()),
        "same_rows": len(same_ref) == len(table) and untimed_rows(same_ref).equals(untimed_rows(table)),
        "by_loss": table.groupby("comms.map_loss")[RUN_WALL].mean().to_dict()
        if "comms.map_loss" in table else {},
    }


def pairs(items: list[str], name: str) -> dict[str, str]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"{name}: expected DIR=VALUE, got {item!r}")
        out[str(Path(key))] = value
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--reference", type=Path, default=REFERENCE)
    ap.add_argument("--label", action="append", default=[], help="DIR=TEXT: the row's name")
    ap.add_argument("--sweep-wall", action="append", default=[], help="DIR=SECONDS: the sweep command's wall time")
    ap.add_argument("--out", type=Path, default=None, help="write the table here (default: print it)")
    args = ap.parse_args(argv)
    ref = pd.read_csv(args.reference)
    labels, walls = pairs(args.label, "--label"), pairs(args.sweep_wall, "--sweep-wall")
    lines = [
        "| sweep | runs | sweep wall (s) | run CPU (s) | CPU per run (s) | run wall (s) | reference run wall, same runs (s) "
        "| ratio to reference | replayed sensing | rows = reference's |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    ok = True
    by_loss = []
    for folder in args.folders:
        t = folder_timing(folder, ref)
        key = str(Path(folder))
        name = labels.get(key, key)
        wall = f"{float(walls[key]):.0f}" if key in walls else "–"
        ratio = t["run_wall_s"] / t["ref_run_wall_s"] if t["ref_run_wall_s"] > 0 else float("nan")
        ok &= t["same_rows"]
        lines.append(
            f"| {name} | {t['runs']} | {wall} | {t['cpu_s']:.0f} | {t['cpu_s'] / max(t['runs'], 1):.1f} | "
            f"{t['run_wall_s']:.0f} | {t['ref_run_wall_s']:.0f} | {ratio:.2f} | {t['replayed']} | "
            f"{'yes' if t['same_rows'] else '**no**'} |")
        if t["by_loss"]:
            by_loss.append(f"| {name} | " + " | ".join(f"{v:.1f}" for _, v in sorted(t["by_loss"].items())) + " |")
            losses = sorted(t["by_loss"])
    if by_loss:
        lines += ["", "Mean run wall time (s) by `comms.map_loss`:", "",
                  "| sweep | " + " | ".join(f"{k:g}" for k in losses) + " |",
                  "|---|" + "---:|" * len(losses), *by_loss]
    text = "\n".join(lines) + "\n"
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    print(text, end="")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

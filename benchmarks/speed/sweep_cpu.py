"""Wall and CPU time of one seed of the packet-loss study, this checkout against an earlier
commit, and whether its rows are the reference table's.

    python benchmarks/speed/sweep_cpu.py --before ea5e80d [--seed 3] [--workers 2] [--out FILE] [--keep DIR]

Runs the 30 runs of ``scenarios/sweeps/packet_loss.yaml`` for one seed (6 codecs x 5
losses) with ``cslam-sim sweep --workers N`` from a fresh folder, first from the earlier
commit's tree (a temporary ``git worktree``), then from this checkout, one after the other
on the same machine. Wall time is the sweep command's; CPU is the runs' own process time
(``runs.jsonl``). The rows (timing columns aside) are compared between the two and with
``results/sweeps/packet_loss/runs.csv``. Writes results/speed/sweep_cpu.md (or ``--out``).
The 300-run study runs ten such seeds, so its time scales with these.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

from cslam_sim.experiments.sweep.runner import untimed_rows

ROOT = Path(__file__).resolve().parents[2]
STUDY = ROOT / "scenarios/sweeps/packet_loss.yaml"
REFERENCE = ROOT / "results/sweeps/packet_loss/runs.csv"


def one_seed_sweep(tmp: Path, seed: int) -> Path:
    """The packet-loss study with one seed (same run ids as the study's runs of it)."""
    text = STUDY.read_text().replace("scenario: ../default.yaml", f"scenario: {ROOT / 'scenarios/default.yaml'}")
    text = text.replace("seeds: {start: 1, count: 10}", f"seeds: [{seed}]")
    if f"seeds: [{seed}]" not in text:
        raise SystemExit(f"{STUDY}: its seeds line changed; update {Path(__file__).name}")
    path = tmp / f"packet_loss_seed{seed}.yaml"
    path.write_text(text)
    return path


def sweep(tree: Path, sweep_file: Path, out: Path, workers: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cslam_sim", "sweep", str(sweep_file), "--out", str(out),
                    "--workers", str(workers), "--quiet"], env=env, check=True, cwd=tempfile.gettempdir())
    wall = time.perf_counter() - t0
    recs = [json.loads(x) for x in (out / "runs.jsonl").read_text().splitlines()]
    reused = sum(bool((r["metrics"] or {}).get("timing", {}).get("sensing_reused")) for r in recs)
    return {"wall_s": wall, "cpu_s": sum(r["cpu_s"] for r in recs), "runs": len(recs), "reused": reused}


def rows(path: Path, ids: pd.Series | None = None) -> pd.DataFrame:
    df = pd.read_csv(path)
    return untimed_rows(df[df["run_id"].isin(ids)] if ids is not None else df)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--before", required=True, help="git revision to compare against")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "results/speed/sweep_cpu.md")
    ap.add_argument("--keep", type=Path, default=None,
                    help="copy both sweeps' folders here (before/, after/) for later comparison")
    args = ap.parse_args(argv)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True, check=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        sweep_file = one_seed_sweep(tmp, args.seed)
        old_tree = tmp / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old_tree), args.before],
                       check=True, capture_output=True)
        try:
            before = sweep(old_tree, sweep_file, tmp / "out_before", args.workers)
            print("before", before, flush=True)
            after = sweep(ROOT, sweep_file, tmp / "out_after", args.workers)
            print("after", after, flush=True)
            new = rows(tmp / "out_after" / "runs.csv")
            same_before = rows(tmp / "out_before" / "runs.csv").equals(new)
            same_ref = rows(REFERENCE, new["run_id"]).equals(new) if REFERENCE.exists() else None
            if args.keep is not None:
                for name in ("before", "after"):
                    shutil.copytree(tmp / f"out_{name}", args.keep / name, dirs_exist_ok=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old_tree)],
                           check=False, capture_output=True)
    yes = {True: "yes", False: "**no**", None: "n/a"}
    lines = [
        "# One seed of the packet-loss study: wall and CPU time",
        "",
        f"`python benchmarks/speed/sweep_cpu.py --before {args.before} --seed {args.seed} --workers {args.workers}`"
        f" (after = {head}): the study's {before['runs']} runs of seed {args.seed}, "
        f"`cslam-sim sweep --workers {args.workers}` from a fresh folder, before then after.",
        "",
        "| code | wall (s) | run CPU (s) | CPU per run (s) | runs that replayed sensing |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, r in ((f"before ({args.before})", before), (f"after ({head})", after)):
        lines.append(f"| {name} | {r['wall_s']:.1f} | {r['cpu_s']:.1f} | {r['cpu_s'] / r['runs']:.1f} | "
                     f"{r['reused']} of {r['runs']} |")
    lines += ["", f"After / before: wall **{after['wall_s'] / before['wall_s']:.2f}x**, "
              f"CPU {after['cpu_s'] / before['cpu_s']:.2f}x.", "",
              f"Rows (timing aside) identical before and after: {yes[same_before]}; "
              f"identical to results/sweeps/packet_loss/runs.csv: {yes[same_ref]}.", ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print(f"wrote {args.out}")
    return 0 if same_before and same_ref is not False else 1


if __name__ == "__main__":
    sys.exit(main())

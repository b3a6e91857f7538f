"""The server back-end's solve schedules side by side: ``every`` (full GNC after every
accepted closure, the default) against ``bounded`` (docs/backend.md, "Solve schedule").

    python benchmarks/speed/backend_schedule.py [--seeds 1 2 3 4 5] [--fleet-seeds 1]
        [--set KEY=VALUE ...] [--keep DIR] [--out results/backend/bounded_schedule.md]

Cases: ``scenarios/default.yaml`` at each of ``--seeds`` and ``scenarios/fleet.yaml`` with
``duration_s=7200`` (its two-hour version) at each of ``--fleet-seeds``. Each case runs
``cslam-sim run ... --no-figures --quiet`` once with ``server.backend.schedule=every`` and
once with ``bounded`` (plus the ``--set`` overrides, e.g. ``server.backend.bounded.growth=0.1``),
back to back, each in its own process on one thread (OMP/OpenBLAS/MKL = 1). From each run's
``metrics.json``: ATE, consistency CBEE, accepted closures, true inliers, GNC-rejected,
optimisations, full GNC solves, escalations, ``timing.stages_s.server_backend`` (wall s)
and the child's CPU s. From the two ``loop_closures.csv``: the accepted closures both runs
found whose final decision (GNC weight ≥ 0.5) differs ("flipped"), and those only one run
accepted (its estimates steer the front-end's candidates, so the closure sets can differ).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
SCHEDULES = ("every", "bounded")


def run(scenario: str, seed: int, sets: list[str], out: Path) -> float:
    """Run one mission in a child process; returns its CPU seconds."""
    env = {**os.environ, **ONE_THREAD, "PYTHONPATH": str(ROOT)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    args = [a for kv in sets for a in ("--set", kv)]
    subprocess.run([sys.executable, "-m", "cslam_sim", "run", str(ROOT / scenario), "--seed", str(seed),
                    "--out", str(out), "--overwrite", "--quiet", "--no-figures", *args],
                   env=env, check=True, cwd=tempfile.gettempdir())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def decisions(folder: Path) -> dict[tuple, bool]:
    """Accepted closure (vehicle/submap pair) -> kept by the final solve (weight ≥ 0.5)."""
    out = {}
    with (folder / "loop_closures.csv").open() as f:
        for row in csv.DictReader(f):
            if row["accepted"] != "True":
                continue
            key = (row["vehicle_a"], row["submap_a"], row["vehicle_b"], row["submap_b"])
            w = row["gnc_weight"]
            out[key] = w == "" or float(w) >= 0.5
    return out


def summary(folder: Path, cpu_s: float) -> dict:
    m = json.loads((folder / "metrics.json").read_text())
    lc = m["loop_closures"]
    return {"ate_m": m["ate_m"], "cbee_m": m["consistency_cbee_m"], "accepted": lc["intra"] + lc["inter"],
            "inliers": lc["inliers"], "rejected": lc["gnc_rejected"], "optimizations": lc["optimizations"],
            "full": lc.get("full_solves"), "escalations": lc.get("escalations"),
            "backend_s": m["timing"]["stages_s"]["server_backend"], "cpu_s": cpu_s}


def compare(every: Path, bounded: Path) -> dict:
    a, b = decisions(every), decisions(bounded)
    both = set(a) & set(b)
    return {"flipped": sorted(k for k in both if a[k] != b[k]), "only_every": len(set(a) - set(b)),
            "only_bounded": len(set(b) - set(a))}


def fmt(v: object, nd: int = 3) -> str:
    return f"{v:.{nd}f}" if isinstance(v, float) else str(v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3, 4, 5])
    ap.add_argument("--fleet-seeds", type=int, nargs="*", default=[1])
    ap.add_argument("--set", action="append", default=[], dest="sets",
                    help="extra override for the bounded runs (repeatable)")
    ap.add_argument("--keep", type=Path, default=None, help="keep the run folders here")
    ap.add_argument("--out", type=Path, default=ROOT / "results/backend/bounded_schedule.md")
    args = ap.parse_args()
    cases = [("default", "scenarios/default.yaml", s, []) for s in args.seeds]
    cases += [("fleet 2 h", "scenarios/fleet.yaml", s, ["duration_s=7200"]) for s in args.fleet_seeds]
    work = args.keep or Path(tempfile.mkdtemp(prefix="backend_schedule_"))
    rows = []
    for name, scenario, seed, base in cases:
        res, folders = {}, {}
        for schedule in SCHEDULES:
            sets = [*base, f"server.backend.schedule={schedule}", *(args.sets if schedule == "bounded" else [])]
            folder = work / f"{Path(scenario).stem}_s{seed}_{schedule}"
            t0 = time.perf_counter()
            cpu = run(scenario, seed, sets, folder)
            res[schedule], folders[schedule] = summary(folder, cpu), folder
            print(f"{name} seed {seed} {schedule}: {time.perf_counter() - t0:.0f} s wall", flush=True)
        rows.append((name, seed, res, compare(folders["every"], folders["bounded"])))
    lines = [
        "# Back-end solve schedule: every vs bounded",
        "",
        f"`python benchmarks/speed/backend_schedule.py --seeds {' '.join(map(str, args.seeds))} "
        f"--fleet-seeds {' '.join(map(str, args.fleet_seeds))}"
        + "".join(f" --set {kv}" for kv in args.sets) + "` (one thread per run, the two schedules back to back).",
        "",
        "Per run: ATE and consistency CBEE (m), accepted closures / true inliers / rejected by the final "
        "GNC, optimisations / full GNC solves (escalations), back-end wall s "
        "(`timing.stages_s.server_backend`), the run's CPU s. *flipped*: accepted by both runs, "
        "final decision differs; *only e/b*: accepted by one run only.",
        "",
        "| case | seed | schedule | ATE | CBEE | acc / inl / rej | opt / full (esc) | back-end s | CPU s | flipped | only e / b |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, seed, res, cmp in rows:
        for schedule in SCHEDULES:
            r = res[schedule]
            extra = (f"{len(cmp['flipped'])} | {cmp['only_every']} / {cmp['only_bounded']}"
                     if schedule == "bounded" else " | ")
            lines.append(f"| {name} | {seed} | {schedule} | {fmt(r['ate_m'])} | {fmt(r['cbee_m'])} | "
                         f"{r['accepted']} / {r['inliers']} / {r['rejected']} | {r['optimizations']} / "
                         f"{r['full']} ({r['escalations']}) | {fmt(r['backend_s'], 2)} | {fmt(r['cpu_s'], 1)} | "
                         f"{extra} |")
    lines += ["", "Flipped closures (vehicle_a, submap_a, vehicle_b, submap_b):", ""]
    lines += [f"- {name} seed {seed}: {', '.join(map(str, cmp['flipped'])) or 'none'}" for name, seed, _, cmp in rows]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

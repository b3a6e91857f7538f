"""Cost of a mission against fleet size and length: wall, CPU and peak RSS per vehicle-hour.

Runs ``scenarios/fleet.yaml`` (its hub and the first 3, 6 or 10 of its AUVs, east-west and
north-south lines alternating, so every fleet has crossing lines) for 1, 4 or 24 hours,
each mission a ``cslam-sim run --no-figures`` in its own process, one thread, one after
another (the CPU time and peak RSS are the process's own, from ``os.wait4``). A mission
whose peak RSS, projected from two shorter runs of the same fleet, exceeds ``--max-rss-gb``
is not run and is listed as such.

    python benchmarks/speed/scale.py [--vehicles 3 6 10] [--hours 1 4 24] [--max-rss-gb 20]
        [--keep DIR] [--record FILE] [--report [FILE ...]]

Writes results/scale/scale.md, scale.json and scale.png (``--report`` rewrites them from
the recorded runs, merging the records named after it: two sets of missions can run side
by side on two cores, each into its own ``--record``; ``--keep`` keeps the run folders).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from cslam_sim.testing.fleet_missions import scenario_for

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "scale"
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def run_one(vehicles: int, hours: float, folder: Path) -> dict:
    """One mission in a child process: resources and the metrics the table needs."""
    folder.mkdir(parents=True, exist_ok=True)
    yml = folder / "scenario.yaml"
    yml.write_text(yaml.safe_dump(scenario_for(vehicles, hours), sort_keys=False))
    out = folder / "run"
    cmd = [sys.executable, "-m", "cslam_sim", "run", str(yml), "--out", str(out), "--overwrite",
           "--quiet", "--no-figures"]
    print("$", " ".join(cmd[1:]), flush=True)
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, env={**os.environ, **ONE_THREAD}, cwd=ROOT)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited with status {status}")
    m = json.loads((out / "metrics.json").read_text())
    pk = m["packets"]
    return {"vehicles": vehicles, "hours": hours, "vehicle_hours": vehicles * hours, "wall_s": wall,
            "cpu_s": usage.ru_utime + usage.ru_stime, "rss_gb": usage.ru_maxrss / 1024 ** 2,
            "sim_s": m["sim_time_s"], "submaps": m["submaps"], "ate_m": m["ate_m"], "dr_ate_m": m["dr_ate_m"],
            "consistency_cbee_m": m["consistency_cbee_m"], "dr_consistency_cbee_m": m["dr_consistency_cbee_m"],
            "offered": pk["offered"], "delivered": pk["delivered"], "stages_s": m["timing"]["stages_s"]}


def projected_rss_gb(rows: list[dict], vehicles: int, hours: float) -> float | None:
    """Peak RSS of a mission projected from the recorded runs of the same fleet: the line
    through its two longest shorter runs (the growth per hour they measured); None with
    fewer than two."""
    same = sorted((r for r in rows if r["vehicles"] == vehicles and r["hours"] < hours), key=lambda r: r["hours"])
    if len(same) < 2:
        return None
    a, b = same[-2], same[-1]
    per_hour = (b["rss_gb"] - a["rss_gb"]) / (b["hours"] - a["hours"])
    return b["rss_gb"] + per_hour * (hours - b["hours"])


def report(rows: list[dict], skipped: list[dict]) -> str:
    lines = ["# Cost against fleet size and mission length", "",
             ("`python benchmarks/speed/scale.py` (shipped `scenarios/fleet.yaml`: its hub and the first 3, 6 "
             "or 10 AUVs, east-west and north-south lines alternating; IDO at 6 m over the 200 bps channel, "
             "TDMA sized to the fleet, the bounded back-end schedule). One process per mission, one thread; "
             "missions one after another, or two record sets side by side on two cores (`--record`, merged "
             "by `--report FILE`): CPU time and peak RSS are each process's own, wall time includes any "
             "wait for the core."), "",
             ("| AUVs | hours | vehicle-hours | wall (s) | CPU (s) | peak RSS (GB) | wall / veh-h (s) | "
             "CPU / veh-h (s) | RSS / veh-h (GB) | real time (sim s / CPU s) | submaps delivered / offered | "
             "ATE (m) | DR ATE (m) | CBEE est / DR (m) |"),
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---|"]
    for r in sorted(rows, key=lambda r: (r["vehicles"], r["hours"])):
        vh = r["vehicle_hours"]
        lines.append(
            f"| {r['vehicles']} | {r['hours']:g} | {vh:g} | {r['wall_s']:.0f} | {r['cpu_s']:.0f} | {r['rss_gb']:.2f} | "
            f"{r['wall_s'] / vh:.2f} | {r['cpu_s'] / vh:.2f} | {r['rss_gb'] / vh:.3f} | "
            f"{r['sim_s'] / r['cpu_s']:.0f}x | {r['delivered']} / {r['offered']} "
            f"({r['delivered'] / max(r['offered'], 1):.2f}) | {r['ate_m']:.2f} | {r['dr_ate_m']:.2f} | "
            f"{r['consistency_cbee_m']:.2f} / {r['dr_consistency_cbee_m']:.2f} |")
    if skipped:
        lines += ["", ("Not run (projected peak RSS above the budget, on the line through the two longest "
                  "shorter runs of the same fleet):"), ""]
        lines += [f"- {s['vehicles']} AUVs × {s['hours']:g} h: projected {s['projected_rss_gb']:.1f} GB "
                  f"> {s['budget_gb']:g} GB" for s in skipped]
    lines += ["", "Stage wall seconds per vehicle-hour (the run's own `timing.stages_s`):", "",
              "| AUVs | hours | sensing | submapping | server front-end | server back-end | scoring | replay |",
              "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in sorted(rows, key=lambda r: (r["vehicles"], r["hours"])):
        st, vh = r["stages_s"], r["vehicle_hours"]
        lines.append(f"| {r['vehicles']} | {r['hours']:g} | " + " | ".join(
            f"{st.get(k, 0.0) / vh:.2f}" for k in ("sensing", "submapping", "server_frontend", "server_backend",
                                                    "scoring", "replay")) + " |")
    return "\n".join(lines) + "\n"


def figure(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for vehicles in sorted({r["vehicles"] for r in rows}):
        rr = sorted((r for r in rows if r["vehicles"] == vehicles), key=lambda r: r["hours"])
        vh = [r["vehicle_hours"] for r in rr]
        for ax, key in zip(axes, ("wall_s", "cpu_s", "rss_gb")):
            ax.plot(vh, [r[key] / r["vehicle_hours"] for r in rr], "o-", label=f"{vehicles} AUVs")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ticks: list[float] = []
    for vh in sorted({r["vehicle_hours"] for r in rows}):  # labels that do not overlap
        if not ticks or vh / ticks[-1] >= 1.3:
            ticks.append(vh)
    for ax, label in zip(axes, ("wall s per vehicle-hour", "CPU s per vehicle-hour", "peak RSS GB per vehicle-hour")):
        ax.set_xscale("log")
        ax.set_xticks(ticks)
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(bottom=0)
        ax.set_xlabel("vehicle-hours")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vehicles", type=int, nargs="+", default=[3, 6, 10])
    ap.add_argument("--hours", type=float, nargs="+", default=[1, 4, 24])
    ap.add_argument("--max-rss-gb", type=float, default=20.0)
    ap.add_argument("--keep", type=Path, default=None, help="keep run folders here (reuse complete ones)")
    ap.add_argument("--record", type=Path, default=OUT / "scale.json",
                    help="the JSON record the runs are added to (default results/scale/scale.json)")
    ap.add_argument("--report", type=Path, nargs="*", default=None,
                    help="rewrite the report from the record, first merging into it the runs of these records")
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    record = args.record
    data = json.loads(record.read_text()) if record.exists() else {"runs": [], "skipped": []}
    for other in args.report or []:
        more = json.loads(other.read_text())
        done = {(r["vehicles"], r["hours"]) for r in more["runs"]} | {(r["vehicles"], r["hours"]) for r in more["skipped"]}
        for key in ("runs", "skipped"):
            data[key] = [r for r in data[key] if (r["vehicles"], r["hours"]) not in done] + more[key]
    data["runs"].sort(key=lambda r: (r["vehicles"], r["hours"]))
    if args.report is None:
        with tempfile.TemporaryDirectory() as tmp:
            where = args.keep or Path(tmp)
            for vehicles in args.vehicles:
                for hours in sorted(args.hours):
                    data["runs"] = [r for r in data["runs"] if (r["vehicles"], r["hours"]) != (vehicles, hours)]
                    data["skipped"] = [s for s in data["skipped"] if (s["vehicles"], s["hours"]) != (vehicles, hours)]
                    guess = projected_rss_gb(data["runs"], vehicles, hours)
                    if guess is not None and guess > args.max_rss_gb:
                        data["skipped"].append({"vehicles": vehicles, "hours": hours, "projected_rss_gb": guess,
                                                "budget_gb": args.max_rss_gb})
                        continue
                    data["runs"].append(run_one(vehicles, hours, where / f"{vehicles}x{hours:g}h"))
                    record.write_text(json.dumps(data, indent=1) + "\n")  # after each run: a stop keeps it
    record.write_text(json.dumps(data, indent=1) + "\n")
    (OUT / "scale.md").write_text(report(data["runs"], data["skipped"]))
    if data["runs"]:
        figure(data["runs"], OUT / "scale.png")
    print((OUT / "scale.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

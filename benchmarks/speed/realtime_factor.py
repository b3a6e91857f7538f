"""Realtime factor of the default scenario's DR + MBES + submapping.

Runs the mission engine only (no network, no server) on one core and reports simulated
seconds per wall second. Target: >= 200x.

    python benchmarks/speed/realtime_factor.py [--scenario scenarios/default.yaml] [--out results/realtime_factor.md]
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from cslam_sim.scenario import load_scenario  # noqa: E402
from cslam_sim.sim.engine import Mission  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "default.yaml"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "results" / "realtime_factor.md"))
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    rows = []
    for rep in range(args.repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        m = Mission(sc)
        t1 = time.perf_counter()
        m.run()
        t2, c2 = time.perf_counter(), time.process_time()
        pings = sum(len(p.t_s) for p in m.pings.values())
        rows.append((t1 - t0, t2 - t1, pings, len(m.submaps), m.stage_wall_s["sensing"],
                     m.stage_wall_s["submapping"], c2 - c0))
        print(f"run {rep}: setup {t1 - t0:.2f} s, mission {t2 - t1:.2f} s, CPU {c2 - c0:.2f} s, "
              f"{pings} pings, {len(m.submaps)} submaps")
    best = min(rows, key=lambda r: r[0] + r[1])
    factor = sc.duration_s / (best[0] + best[1])
    cpu_factor = sc.duration_s / min(r[6] for r in rows)
    lines = [
        "# Realtime factor: DR + MBES + submapping (default scenario)",
        "",
        f"Command: `python benchmarks/speed/realtime_factor.py --scenario {Path(args.scenario).name}` "
        f"(best of {args.repeats}, one core: OMP/OPENBLAS threads = 1)",
        f"Machine: {platform.machine()} {platform.python_implementation()} {platform.python_version()}, "
        f"{os.cpu_count()} cores (shared)",
        "",
        "| vehicles | sim time (s) | pings | submaps | setup (s) | mission (s) | sensing (s) | submapping (s) | realtime factor (wall) | per CPU second |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| {len(sc.vehicles)} | {sc.duration_s:.0f} | {best[2]} | {best[3]} | {best[0]:.2f} | {best[1]:.2f} | "
        f"{best[4]:.2f} | {best[5]:.2f} | **{factor:.0f}x** | **{cpu_factor:.0f}x** |",
        "",
        "Target: >= 200x (simulated seconds per second on one core, setup included). On a shared",
        "machine the wall figure depends on the load; the CPU-time figure (this process only) does not.",
    ]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"realtime factor {factor:.0f}x wall, {cpu_factor:.0f}x per CPU second -> {args.out}")


if __name__ == "__main__":
    main()

"""Side-scan sonar simulation speed: pings per second per core at 2 x 1000 bins with 30
objects in view (target: at least 2000).

The scene is the side-scan targets terrain (``cslam_sim.world.scenes.sidescan_targets``:
600 m x 600 m sandy bed, 30 targets and 30 clutter boulders) with the objects confined to
a strip the pass's swath covers, so every target is in view at some point of the pass; the
vehicle runs a straight line at 10 m altitude and ``measure_many`` simulates the pings
(CPU time of this process, best of ``--repeat``; the machine may be shared).

    python benchmarks/speed/sidescan_pings.py [--pings 3000] [--repeat 3] [--bins 1000] [--seed 0]

prints a table and writes it to results/sidescan/ping_speed.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from cslam_sim.sensors.sidescan import Sidescan, SidescanConfig
from cslam_sim.world.scenes import sidescan_targets
from cslam_sim.world.terrain import build_terrain

OUT = Path(__file__).resolve().parents[2] / "results" / "sidescan" / "ping_speed.md"
TRACK_Y_M = 300.0
ALTITUDE_M = 10.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pings", type=int, default=3000, help="pings per timed run (default 3000)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs; the best is kept")
    ap.add_argument("--bins", type=int, default=1000, help="bins per side (default 1000)")
    ap.add_argument("--seed", type=int, default=0, help="scenario seed of the object layout")
    args = ap.parse_args(argv)
    length_m = args.pings * 0.15  # 1.5 m/s at 10 pings per second
    x0 = 300.0 - 0.5 * length_m
    region = (max(x0, 25.0), min(x0 + length_m, 575.0), TRACK_Y_M - 70.0, TRACK_Y_M + 70.0)
    terrain = build_terrain(sidescan_targets(region_m=region), np.random.default_rng(args.seed))
    poses = np.stack([np.linspace(x0, x0 + length_m, args.pings), np.full(args.pings, TRACK_Y_M),
                      np.zeros(args.pings)], axis=1)
    depths = terrain.seabed_depth(poses[:, 0], poses[:, 1]) - ALTITUDE_M
    objs = terrain.scene.objects
    in_view = sum(1 for o in objs[:30] if abs(o.y_m - TRACK_Y_M) <= 75.0
                  and x0 <= o.x_m <= x0 + length_m)
    cfg = SidescanConfig(bins=args.bins)
    cpu, wall = [], []
    for r in range(args.repeat):
        sonar = Sidescan(cfg, terrain, np.random.default_rng(r))
        c0, w0 = time.process_time(), time.perf_counter()
        sonar.measure_many(poses, depths)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    rate_cpu, rate_wall = args.pings / min(cpu), args.pings / min(wall)
    command = "python benchmarks/speed/sidescan_pings.py " + " ".join(
        shlex.quote(a) for a in (sys.argv[1:] if argv is None else argv))
    text = "\n".join([
        "# Side-scan ping simulation speed",
        "",
        (f"Produced by `{command.strip()}` (Python {platform.python_version()}, "
         f"{platform.machine()}; 1-min load average {os.getloadavg()[0]:.1f} at the end: the "
         "machine is shared, so the CPU time of this process is the measure)."),
        "",
        (f"Scene: the side-scan targets terrain (seed {args.seed}), objects in a strip along "
         f"the track; {in_view} of the 30 targets and {len(objs) - 30} clutter boulders on "
         f"the {length_m:.0f} m pass, {ALTITUDE_M:g} m altitude, 2 x {args.bins} bins, 75 m "
         "range."),
        "",
        "| pings | best CPU s | pings/s per core (CPU) | best wall s | pings/s (wall) | target |",
        "|---|---|---|---|---|---|",
        (f"| {args.pings} | {min(cpu):.3f} | {rate_cpu:.0f} | {min(wall):.3f} | "
         f"{rate_wall:.0f} | >= 2000 |"),
        "",
    ])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Timing and grid-size sensitivity of the consistency-based error (docs/metrics.md).

Runs the default scenario (seed 1, ideal channel, IDO), places the merged clouds of the
three pose sets as the run does, and computes ``consistency_cbee`` on each with 250, 500
(the default) and 1000 cells per side, timing each call (CPU seconds) with the compiled
nearest-point search (the default) and with the numpy reference, whose errors must equal:

    python benchmarks/speed/metrics_cbee.py

Writes results/metrics/cbee_benchmark.md.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cslam_sim.core.rng import RngStreams
from cslam_sim.experiments.run.scoring import place_submaps
from cslam_sim.metrics.cbee import consistency_cbee
from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "metrics" / "cbee_benchmark.md"


def default_clouds() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The default scenario's merged clouds (seed 1, ideal channel, IDO) as the run places
    them: ``{"est"|"dr"|"true": (points, submap ids)}``."""
    scenario = load_scenario(ROOT / "scenarios" / "default.yaml", ["comms.channel.kind=ideal"], seed=1)
    mission = Mission(scenario)
    pipeline = attach_pipeline(mission)
    mission.run()
    pipeline.finalize()
    est = pipeline.trajectory_estimates()
    pings = {n: (tr.t_s, est[n]) for n, tr in mission.tracks.items() if n in est}
    return place_submaps(mission.products_of("bathy"), mission.truth, pipeline.anchor_estimates(), pings)


def main() -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    clouds = default_clouds()
    n_points = len(clouds["est"][0])
    lines = ["# Consistency-based error: timing and grid size", "",
             (f"`python benchmarks/speed/metrics_cbee.py` — default scenario, seed 1, ideal channel, IDO; "
             f"{n_points} points, {int(np.max(clouds['est'][1])) + 1} submaps. CPU seconds of one "
             "`consistency_cbee` call (single thread; the compiled search's first call, which may "
             "compile it, is not timed)."), "",
             ("| cells | estimate (m) | DR (m) | true poses (m) | estimate / DR | CPU s per pose set (max), "
              "compiled search | numpy search | same errors |"),
             "|---|---|---|---|---|---|---|---|"]
    consistency_cbee(*clouds["true"], RngStreams(1).get("metrics/cbee/true"), cells=50)  # compile
    for cells in (250, 500, 1000):
        err: dict[str, dict[str, float]] = {"compiled": {}, "numpy": {}}
        cpu: dict[str, list[float]] = {"compiled": [], "numpy": []}
        for search in ("compiled", "numpy"):
            for name in ("est", "dr", "true"):
                t0 = time.process_time()
                err[search][name] = consistency_cbee(*clouds[name], RngStreams(1).get(f"metrics/cbee/{name}"),
                                                     cells=cells, search=search).error_m
                cpu[search].append(time.process_time() - t0)
        e = err["compiled"]
        lines.append(f"| {cells} | {e['est']:.3f} | {e['dr']:.3f} | {e['true']:.3f} | "
                     f"{e['est'] / e['dr']:.3f} | {max(cpu['compiled']):.2f} | {max(cpu['numpy']):.2f} | "
                     f"{'yes' if err['compiled'] == err['numpy'] else 'NO'} |")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(OUT.read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

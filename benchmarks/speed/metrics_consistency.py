"""Timing of the Roman & Singh consistency error on large merged clouds.

Builds a synthetic lawnmower survey cloud (points in ping order, as the simulator's
submaps deliver them: 256 beams per ping, overlapping legs, one submap per 300 pings)
of 5, 10 and 20 million points over a sloped, rippled seabed and times
``cslam_sim.metrics.consistency.consistency_error`` (best of ``--repeat`` runs), plus a
worst-case run on the same points shuffled into random order.

Command that produced ``results/metrics/consistency_benchmark.md``::

    python benchmarks/speed/metrics_consistency.py --out results/metrics
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from cslam_sim.metrics.consistency import consistency_error

BEAMS_PER_PING = 256
PINGS_PER_SUBMAP = 300
SWATH_HALF_WIDTH_M = 170.0
LEG_SPACING_M = 250.0
SPEED_MPS = 1.5


def survey_cloud(n_points: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) points in ping order and their submap ids, for a lawnmower survey."""
    n_pings = n_points // BEAMS_PER_PING
    leg_len_m = 5000.0
    pings_per_leg = int(leg_len_m / SPEED_MPS)
    k = np.arange(n_pings)
    leg = k // pings_per_leg
    along = (k % pings_per_leg) * SPEED_MPS
    along = np.where(leg % 2 == 0, along, leg_len_m - along)
    track_x = along
    track_y = leg * LEG_SPACING_M
    across = np.linspace(-SWATH_HALF_WIDTH_M, SWATH_HALF_WIDTH_M, BEAMS_PER_PING)
    x = (track_x[:, None] + 0.0 * across[None, :]).ravel()
    y = (track_y[:, None] + across[None, :]).ravel()
    x = x + rng.normal(0.0, 0.3, x.size)
    depth = 100.0 + 0.02 * x + 5.0 * np.sin(x / 40.0) * np.cos(y / 55.0)
    depth = depth + rng.normal(0.0, 0.1, x.size)
    submap = np.repeat(k // PINGS_PER_SUBMAP, BEAMS_PER_PING)
    return np.column_stack([x, y, depth]), submap


def time_call(points: np.ndarray, ids: np.ndarray, repeat: int) -> tuple[float, float, float]:
    """Best wall seconds, best CPU seconds (less sensitive to a shared machine), value."""
    best_wall = best_cpu = np.inf
    value = float("nan")
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        value = consistency_error(points, ids, 5.0)
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return best_wall, best_cpu, float(value)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/metrics"))
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    rng = np.random.default_rng(20240601)
    lines = [
        "# Consistency error timing (resolution 5 m)",
        "",
        "Produced by `python benchmarks/speed/metrics_consistency.py --out results/metrics` "
        "(2-core machine shared with other jobs: wall time varies with its load, CPU time "
        "less so; best of repeats).",
        "",
        "| points | order | wall s | CPU s | consistency_error_m |",
        "|---:|---|---:|---:|---:|",
    ]
    for n in (5_000_000, 10_000_000, 20_000_000):
        points, ids = survey_cloud(n, rng)
        wall, cpu, value = time_call(points, ids, args.repeat)
        lines.append(f"| {len(points):,} | ping order | {wall:.2f} | {cpu:.2f} | {value:.4f} |")
        print(lines[-1], flush=True)
        if n == 20_000_000:
            perm = rng.permutation(len(points))
            wall, cpu, value = time_call(points[perm], ids[perm], 1)
            lines.append(f"| {len(points):,} | shuffled (worst case) | {wall:.2f} | {cpu:.2f} "
                         f"| {value:.4f} |")
            print(lines[-1], flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "consistency_benchmark.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

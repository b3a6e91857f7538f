"""Dead-reckoning error of the MSS pool runs against the MSS paper's Table 2 (dr column).

For each pool scenario (circles, S-curves, rectangles: ``scenarios/mss_pool_*.yaml``) and
each seed, the vehicle's true track and DR are built exactly as a mission builds them
(the terrain from the ``terrain`` stream, DR from ``vehicle/<name>/dr`` at ``dr.rate_hz``)
and the Euclidean DR error is averaged over the scan-line poses (the sonar's line times,
DR interpolated between its steps): the error Table 2 reports per run, and
``metrics.json``'s ``methods.dr.mean_error_m``. The table gives the mean over seeds of
each run's mean (and its spread over seeds), and the mean within-run standard deviation,
beside Table 2's ``mean ± std``; the basin (``scenarios/mss_basin.yaml``) is listed for
the same DR setting. The scenarios are read part by part (terrain, vehicle, sonar): the
DR needs no mission (benchmarks/studies/mss_methods.py runs the whole scenarios).

Writes ``results/mss/dr.md``.
"""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

import numpy as np

from cslam_sim.core.rng import RngStreams
from cslam_sim.scenario import read_yaml
from cslam_sim.sensors.mss import MssConfig, line_time_s
from cslam_sim.world.terrain import build_terrain
from cslam_sim.world.vehicles import VehicleConfig, build_track

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "mss" / "dr.md"
RUNS = {  # trajectory -> (scenario, Table 2's dr mean and std, m)
    "circles": ("scenarios/mss_pool_circles.yaml", 0.2899, 0.1986),
    "S-curves": ("scenarios/mss_pool_scurves.yaml", 0.4030, 0.2782),
    "rectangles": ("scenarios/mss_pool_rectangles.yaml", 0.3836, 0.2155),
}
BASIN = "scenarios/mss_basin.yaml"
BAND = 0.30
"""The agreement asked of the DR setting: each run's mean within ±30 % of Table 2's."""


def dr_errors(scenario: str, seed: int) -> tuple[np.ndarray, float, float]:
    """Euclidean DR errors (m) at the scan-lines of one run, its duration (s) and the DR
    noise level."""
    data = read_yaml(ROOT / scenario)
    streams = RngStreams(seed)
    terrain = build_terrain(data["terrain"], streams.get("terrain"))
    spec = data["vehicles"][0]
    vehicle = VehicleConfig(**{k: v for k, v in spec.items() if k != "sensors"})
    sonar = MssConfig(**spec["sensors"][0])
    track = build_track(0, vehicle, terrain.depth, terrain.contains, float(data["duration_s"]),
                        1.0 / vehicle.dr.rate_hz, streams.get(f"vehicle/{vehicle.name}/dr"))
    times = np.arange(track.t_s[0], track.t_s[-1], line_time_s(sonar))
    states = list(track.states_at(times))
    true = np.array([s[1][:2] for s in states])
    dr = np.array([s[2][:2] for s in states])
    return np.linalg.norm(dr - true, axis=1), float(track.t_s[-1] - track.t_s[0]), vehicle.dr.noise_level


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5],
                        help="scenario seeds (default 1 2 3 4 5)")
    parser.add_argument("--out", type=Path, default=OUT, help="Markdown table to write")
    args = parser.parse_args(argv)
    command = "python benchmarks/studies/mss_dr.py" + (
        "" if args.seeds == [1, 2, 3, 4, 5] else " --seeds " + " ".join(map(str, args.seeds)))
    if args.out != OUT:
        command += f" --out {shlex.quote(str(args.out))}"
    rows, level = [], None
    for name, (scenario, paper_mean, paper_std) in RUNS.items():
        means, stds = [], []
        for seed in args.seeds:
            err, duration, level = dr_errors(scenario, seed)
            means.append(err.mean())
            stds.append(err.std())
        mean = float(np.mean(means))
        ratio = mean / paper_mean
        rows.append(f"| {name} | {duration:.0f} | {paper_mean:.2f} ± {paper_std:.2f} | {mean:.2f} "
                    f"(sd {np.std(means, ddof=1) if len(means) > 1 else 0.0:.2f}) | "
                    f"{np.mean(stds):.2f} | {ratio:.2f} | {'yes' if abs(ratio - 1) <= BAND else 'no'} | "
                    + ", ".join(f"{m:.2f}" for m in means) + " |")
        print(rows[-1])
    basin = [dr_errors(BASIN, seed) for seed in args.seeds]
    basin_mean = float(np.mean([b[0].mean() for b in basin]))
    text = f"""# MSS pool runs: dead-reckoning error against Table 2

`{command}` (docs/mss.md).

One DR setting for every pool run and the basin, fixed before any method is scored: `dr.noise_level: {level:g}` at `dr.rate_hz: 20` (Q = L·diag(1 m², 1 m²,
0.1 deg²) per second). Error = Euclidean distance of the DR position to the truth at each
scan-line (Table 2's error), averaged per run; the table gives the mean over seeds
{", ".join(map(str, args.seeds))} of those run means (sd over seeds), the mean within-run
standard deviation, and the ratio to Table 2's mean (agreement asked: within ±{BAND:.0%}).
The gantry flies each pattern at 0.05 m/s; the run length follows from the pattern
(scenarios/mss_pool_*.yaml). A random walk's mean error grows as the square root of the
run length (≈ 0.0205 m·s^-½ · √T at this level), so the runs differ by their lengths only;
for one seed they also share the DR noise sequence (one vehicle name, hence one stream,
and a constant heading), so a shorter run's error path is the start of a longer one's.

| trajectory | run (s) | Table 2 dr (m) | ours, mean over seeds (m) | ours, within-run sd (m) | ratio | within ±{BAND:.0%} | per seed (m) |
|---|---|---|---|---|---|---|---|
""" + "\n".join(rows) + f"""

Basin (`{BASIN}`, same DR setting, {basin[0][1]:.0f} s): mean DR error {basin_mean:.2f} m over
the same seeds (the paper gives no number for it).
"""
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}")
    print(f"command: {command}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

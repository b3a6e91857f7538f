"""Accuracy of the Fourier scan registration (``cslam_sim.slam.fourier``) on simulated MSS
scans of the pool and the basin (docs/mss.md).

1. **At rest**: pairs of scans, each taken by a sonar at rest at a random pose in the
   scene (its own noise), registered without a prior and with the DR gate (prior =
   truth + noise: yaw N(0, 5°), gate ±20°; position N(0, 0.1 m) per axis, gate 0.3 m in
   the pool, N(0, 0.5 m), 2 m in the basin); errors of the relative pose against the truth.
2. **Under way** (the pool's rectangles run, scenarios/mss_pool_rectangles.yaml):
   consecutive overlapping scans (400 lines, a new one every 100 lines) formed with the
   true line poses and with DR (the scenario's DR setting), each registered onto the
   next, without a prior and gated by the DR relative pose; errors against the true
   relative pose of their reference lines. This is the
   gain synthetic scan formation is after: better line poses, better registrations.

A registration "fails" beyond 2 pixels (9.4 cm in the pool, 94 cm in the basin) or 2°. ``d²`` is the squared Mahalanobis error under
the registration's own covariance (3 on average if it were calibrated). Writes
``results/mss/registration.md``.
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.rng import RngStreams
from cslam_sim.mapping.ssf import ScanFormation, ScanGrid, form_scan
from cslam_sim.scenario import read_yaml
from cslam_sim.sensors.mss import Mss, MssConfig, line_time_s, lines_per_scan
from cslam_sim.slam.fourier import FourierParams, Registration, register_scans
from cslam_sim.world.terrain import Terrain, build_terrain
from cslam_sim.world.vehicles import VehicleConfig, build_track

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "mss" / "registration.md"
SCENES = {  # scene -> (scenario, region of poses [x0, x1, y0, y1] m, largest pair offset m,
    #                   sd of the prior's position (m), translation gate (m))
    "pool": ("scenarios/mss_pool_rectangles.yaml", (0.9, 3.7, 0.7, 1.9), 1.0, 0.1, 0.3),
    "basin": ("scenarios/mss_basin.yaml", (8.0, 48.0, 7.0, 29.0), 8.0, 0.5, 2.0),
}
PRIOR_YAW_SD_RAD = np.deg2rad(5.0)
ROTATION_GATE_RAD = np.deg2rad(20.0)
FAIL_PX, FAIL_DEG = 2.0, 2.0
"""A registration fails beyond 2 pixels or 2 degrees."""


def load(scenario: str, seed: int) -> tuple[Terrain, VehicleConfig, MssConfig, float]:
    data = read_yaml(ROOT / scenario)
    spec = data["vehicles"][0]
    terrain = build_terrain(data["terrain"], RngStreams(seed).get("terrain"))
    vehicle = VehicleConfig(**{k: v for k, v in spec.items() if k != "sensors"})
    return terrain, vehicle, MssConfig(**spec["sensors"][0]), float(data["duration_s"])


def static_scan(terrain: Terrain, cfg: MssConfig, pose: np.ndarray, depth_m: float,
                rng: np.random.Generator) -> tuple[np.ndarray, ScanGrid]:
    """One full scan by a sonar at rest at ``pose``, in its own frame."""
    k = lines_per_scan(cfg)
    lines = Mss(cfg, terrain, rng).measure_many(np.tile(pose, (k, 1)), np.full(k, depth_m))
    grid = ScanGrid(cfg.max_range_m)
    img = form_scan(np.array([ln.gamma_rad for ln in lines]), np.stack([ln.intensity for ln in lines]),
                    lines[0].bin_m, np.zeros((k, 3)), grid, beam_fill_rad=np.deg2rad(cfg.step_deg))
    return img, grid


def clear(terrain: Terrain, pose: np.ndarray, radius_m: float = 0.15) -> bool:
    """True where nothing stands within ``radius_m`` of ``pose`` (the sonar is in water)."""
    ang = np.linspace(0.0, 2 * np.pi, 17)
    x = np.r_[pose[0], pose[0] + radius_m * np.cos(ang)]
    y = np.r_[pose[1], pose[1] + radius_m * np.sin(ang)]
    return bool(np.all(terrain.depth(x, y) == terrain.seabed_depth(x, y)))


def errors(truth: np.ndarray, res: Registration) -> tuple[float, float, float]:
    """Translation error (m), rotation error (rad), squared Mahalanobis error."""
    e = se2.between(truth, res.delta)
    return float(np.hypot(e[0], e[1])), float(abs(e[2])), float(e @ np.linalg.solve(res.cov, e))


def summary(rows: list[tuple[float, float, float]], cell_m: float) -> str:
    a = np.array(rows)
    t_cm, r_deg = a[:, 0] * 100, np.rad2deg(a[:, 1])
    ok = (a[:, 0] <= FAIL_PX * cell_m) & (r_deg <= FAIL_DEG)
    fail = 1.0 - np.mean(ok)
    d2 = f"{np.mean(a[ok, 2]):.2f}" if ok.any() else "–"
    return (f"{len(a)} | {np.median(t_cm):.2f} | {np.percentile(t_cm, 95):.2f} | {np.median(r_deg):.3f} | "
            f"{np.percentile(r_deg, 95):.3f} | {fail:.0%} | {d2}")


def at_rest(scene: str, pairs: int, seed: int) -> dict[str, str]:
    scenario, (x0, x1, y0, y1), reach, prior_sd_m, gate_m = SCENES[scene]
    terrain, vehicle, cfg, _ = load(scenario, seed)
    rng = np.random.default_rng(seed)
    plain, gated = [], []
    for _ in range(pairs):
        a = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-np.pi, np.pi)])
        while not clear(terrain, a):
            a[:2] = rng.uniform(x0, x1), rng.uniform(y0, y1)
        while True:
            b = np.array([a[0] + rng.uniform(-reach, reach), a[1] + rng.uniform(-reach, reach),
                          rng.uniform(-np.pi, np.pi)])
            if x0 <= b[0] <= x1 and y0 <= b[1] <= y1 and clear(terrain, b):
                break
        img_a, grid = static_scan(terrain, cfg, a, float(vehicle.depth_m), rng)
        img_b, _ = static_scan(terrain, cfg, b, float(vehicle.depth_m), rng)
        truth = se2.between(a, b)
        plain.append(errors(truth, register_scans(img_a, img_b, grid.cell_m)))
        gate = FourierParams(rotation_gate_rad=ROTATION_GATE_RAD, translation_gate_m=gate_m)
        yaw = truth[2] + rng.normal(0.0, PRIOR_YAW_SD_RAD)
        xy = truth[:2] + rng.normal(0.0, prior_sd_m, 2)
        gated.append(errors(truth, register_scans(img_a, img_b, grid.cell_m, gate, prior_yaw_rad=yaw,
                                                  prior_xy_m=xy)))
    return {"no prior": summary(plain, grid.cell_m),
            f"DR gate (±20°, {gate_m:g} m)": summary(gated, grid.cell_m)}


def under_way(seed: int) -> dict[str, str]:
    terrain, vehicle, cfg, duration = load(SCENES["pool"][0], seed)
    streams = RngStreams(seed)
    track = build_track(0, vehicle, terrain.depth, terrain.contains, duration, 1.0 / vehicle.dr.rate_hz,
                        streams.get(f"vehicle/{vehicle.name}/dr"))
    states = list(track.states_at(np.arange(track.t_s[0], track.t_s[-1], line_time_s(cfg))))
    true = np.array([s[1] for s in states])
    dr = np.array([s[2] for s in states])
    lines = Mss(cfg, terrain, streams.get(f"vehicle/{vehicle.name}/mss")).measure_many(
        true, np.array([s[4] for s in states]))
    grid = ScanGrid(cfg.max_range_m)
    gate_m = SCENES["pool"][4]
    gate = FourierParams(rotation_gate_rad=ROTATION_GATE_RAD, translation_gate_m=gate_m)
    out = {}
    for name, poses in (("formed with true poses", true), ("formed with DR", dr)):
        f = ScanFormation(grid, lines[0].bin_m, lines_per_scan(cfg), hop=100)
        f.add_lines(lines)
        ids = f.form_new(poses)
        rows, gated = [], []
        for i, j in itertools.pairwise(ids):
            a, b = f.scans[i], f.scans[j]
            truth = se2.between(true[a.ref_index], true[b.ref_index])
            prior = se2.between(dr[a.ref_index], dr[b.ref_index])  # what the vehicle knows
            rows.append(errors(truth, register_scans(a.image, b.image, grid.cell_m)))
            gated.append(errors(truth, register_scans(a.image, b.image, grid.cell_m, gate,
                                                      prior_yaw_rad=prior[2], prior_xy_m=prior[:2])))
        out[name + ", no prior"] = summary(rows, grid.cell_m)
        out[name + f", DR gate (±20°, {gate_m:g} m)"] = summary(gated, grid.cell_m)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--pairs", type=int, default=30, help="scan pairs at rest per scene (default 30)")
    parser.add_argument("--seed", type=int, default=1, help="seed (default 1)")
    parser.add_argument("--out", type=Path, default=OUT, help="Markdown table to write")
    args = parser.parse_args(argv)
    command = "python benchmarks/studies/mss_registration.py" + "".join(
        f" --{k} {v}" for k, v, d in (("pairs", args.pairs, 30), ("seed", args.seed, 1)) if v != d)
    head = ("| case | pairs | median err (cm) | 95 % err (cm) | median err (°) | 95 % err (°) | "
            "failed (> 2 px or 2°) | mean d² (not failed) |\n|---|---|---|---|---|---|---|---|\n")
    rows = []
    for scene in SCENES:
        for case, line in at_rest(scene, args.pairs, args.seed).items():
            rows.append(f"| {scene} at rest, {case} | {line} |")
            print(rows[-1])
    for case, line in under_way(args.seed).items():
        rows.append(f"| pool rectangles under way, consecutive scans {case} | {line} |")
        print(rows[-1])
    text = f"""# MSS scan registration accuracy

`{command}` (docs/mss.md).

Fourier registration (`cslam_sim.slam.fourier`, defaults) of 128 × 128 scans
(`cslam_sim.mapping.ssf`); pool: Table 1 setting A (3 m, 0.9°, 4.7 cm pixels), basin:
setting C (30 m, 4.5°, 47 cm pixels, each line drawn over its 4.5° step). At rest: pairs
of scans by a sonar at rest at random poses (yaw uniform, the second within
{SCENES['pool'][2]:g} m (pool) / {SCENES['basin'][2]:g} m (basin) of the first). Under way:
the rectangles run's consecutive scans (a new one every 100 lines, 3/4 overlap),
registered onto the next. DR gate: the prior is the truth plus noise at rest (yaw 5°,
position {SCENES['pool'][3]:g} m / {SCENES['basin'][3]:g} m sd), the DR relative pose under
way. A registration fails beyond 2 pixels or 2°. A covariance is calibrated when the mean
d² is 3; smaller is conservative.

{head}""" + "\n".join(rows) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"command: {command}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Scoring and run-folder files of the MSS scan-lines (``mss_scan``; docs/mss.md, "Outputs").

The three methods the server ran on the same lines (``cslam_sim.slam.mss_scan``: ``dr``,
``sota``, ``ssf``) are scored against the truth side table at every scan-line: the
Euclidean error of each line's final pose, its mean and its standard deviation over the
run's lines (the MSS paper's Table 2), how much of it is one rigid motion of all the
lines (``offset_m``, ``aligned_error_m``: ``cslam_sim.metrics.trajectory.rigid_decomposition``),
per vehicle where there are several; the
registrations each made (and how many lie within 2 pixels and 2° of the truth); with
walls in the scene, the wall error: each line's strongest return above
``WALL_RETURN_MIN`` placed with the method's final line pose, its distance to the nearest
true wall face clipped at 1 m, the RMS over lines. ``scan_time_s`` is the sonar's own
time for one scan; each method's wall seconds per scan go under
``timing.methods.<method>``. Writes, with figures, ``mss/<method>_map.png`` and one
scan's Cartesian and polar images per method.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cslam_sim.core import se2
from cslam_sim.experiments.run.products.base import (
    PRODUCT_RUNS,
    ProductRun,
    ProductScore,
    ScoringInput,
    sensor_feeding,
)
from cslam_sim.experiments.run.result import RunResult
from cslam_sim.mapping.products.mss_scan import KIND
from cslam_sim.mapping.ssf import ScanGrid, form_scan, polar_image
from cslam_sim.metrics.trajectory import rigid_decomposition
from cslam_sim.metrics.walls import wall_distance_m
from cslam_sim.sensors.mss import scan_time_s
from cslam_sim.slam.mss_scan import METHODS

WALL_RETURN_MIN = 0.3
"""A line's strongest return counts as a wall echo from this intensity on (0..1)."""
MAP_PX = 512
"""Longest side of a method's map image (pixels)."""


def _true_lines(mission, vehicle: str, v) -> np.ndarray:  # noqa: ANN001
    return np.vstack([mission.truth[(vehicle, KIND, idx)].extra["line_true"] for idx, _ in v.blocks])


def _wall_points(poses: np.ndarray, gamma: np.ndarray, intensity: np.ndarray, bin_m: float) -> np.ndarray:
    """Each line's strongest return above ``WALL_RETURN_MIN``, placed with its pose."""
    k = np.argmax(intensity, axis=1)
    keep = intensity[np.arange(len(k)), k] >= WALL_RETURN_MIN
    r = (k[keep] + 0.5) * bin_m
    phi = poses[keep, 2] + gamma[keep]
    return np.column_stack([poses[keep, 0] + r * np.cos(phi), poses[keep, 1] + r * np.sin(phi)])


def _registration_counts(method, truth_of: dict[str, np.ndarray], cell_m: float) -> dict:  # noqa: ANN001
    inliers = 0
    for (va, a, vb, b), p in method.pairs.items():
        if p.delta is None or p.lc_id is None:
            continue
        sa, sb = method.vehicles[va].formation.scans[a], method.vehicles[vb].formation.scans[b]
        true = se2.between(truth_of[va][sa.ref_index], truth_of[vb][sb.ref_index])
        d = p.delta - true
        inliers += int(np.hypot(d[0], d[1]) <= 2 * cell_m and abs(se2.wrap_angle(d[2])) <= np.deg2rad(2.0))
    accepted = sum(1 for p in method.pairs.values() if p.lc_id is not None)
    return {"pairs": len(method.pairs), "accepted": accepted, "inliers": inliers,
            "registrations": method.tried, "replaced": method.replaced, "rerendered": method.rerendered}


def score_mss(si: ScoringInput) -> ProductScore:
    """The three methods' line errors, registrations and wall errors; the figures' data."""
    scenario, mission = si.scenario, si.mission
    server = si.pipeline.servers[scenario.server_vehicle]
    methods = server.state(KIND).get("methods", {})
    walls = list(getattr(scenario.terrain, "walls", None) or [])
    sensor = sensor_feeding(scenario, KIND)
    out: dict = {}
    timing: dict = {}
    maps, scans = {}, {}
    polar = None
    k = None
    for name in METHODS:
        m = methods.get(name)
        if m is None or not m.vehicles:
            continue
        truth_of, errors, per_vehicle, wall_err, placed, pairs = {}, [], {}, [], [], []
        lines_total = 0
        for vehicle, v in m.vehicles.items():
            true = truth_of[vehicle] = _true_lines(mission, vehicle, v)
            poses = m.line_poses(vehicle)
            e = np.linalg.norm(poses[:, :2] - true[:, :2], axis=1)
            errors.append(e)
            pairs.append((true[:, :2], poses[:, :2]))
            per_vehicle[vehicle] = {"mean_error_m": float(e.mean()), "error_std_m": float(e.std()),
                                    "scan_lines": int(len(e)), **rigid_decomposition(*pairs[-1])}
            f = v.formation
            gamma, inten = np.asarray(f._gamma), np.stack(f._intensity)
            if walls:
                wall_err.append(wall_distance_m(_wall_points(poses, gamma, inten, f.bin_m), walls))
            placed.append((poses, gamma, inten, f.bin_m))
            lines_total += len(e)
            k = f.lines_per_scan
        e = np.concatenate(errors)
        entry = {"mean_error_m": float(e.mean()), "error_std_m": float(e.std()), "scan_lines": int(len(e)),
                 **rigid_decomposition(*(np.concatenate(side) for side in zip(*pairs)))}
        if len(m.vehicles) > 1:
            entry["per_vehicle"] = per_vehicle
        first = next(iter(m.vehicles.values()))
        entry["registrations"] = (_registration_counts(m, truth_of, first.formation.grid.cell_m)
                                  if m.view is not None else None)
        if walls:
            w = np.concatenate(wall_err)
            entry["wall_rms_m"] = float(np.sqrt(np.mean(w**2))) if len(w) else None
            entry["wall_returns"] = int(len(w))
        out[name] = entry
        n_scans = lines_total / max(k or 1, 1)
        timing[name] = {"time_per_scan_wall_s": m.wall_s / n_scans if n_scans > 0 else None,
                        "time_per_scan_cpu_s": m.cpu_s / n_scans if n_scans > 0 else None,
                        "wall_s": m.wall_s, "cpu_s": m.cpu_s}
        maps[name] = _map_image(placed)
        scan_id = sorted(first.formation.scans)[len(first.formation.scans) // 2] if first.formation.scans else None
        if scan_id is not None:
            s = first.formation.scans[scan_id]
            hw = first.formation.grid.half_width_m
            scans[name] = {"image": s.image, "extent": [-hw, hw, -hw, hw], "scan": scan_id, "version": s.version}
            if polar is None:
                idx = slice(s.lines.start, s.lines.stop)
                polar = {"image": polar_image(np.asarray(first.formation._gamma[idx]),
                                              np.stack(first.formation._intensity[idx]), max(k or 1, 1)),
                         "max_range_m": hw, "scan": scan_id}
    metrics = {"methods": {**out, "scan_time_s": scan_time_s(sensor)}, "timing": {"methods": timing}}
    return ProductScore(metrics, {"maps": maps, "scans": scans, "polar": polar})


def _map_image(placed: list[tuple[np.ndarray, np.ndarray, np.ndarray, float]]) -> dict:
    """Every line placed with its pose into one world image (mean intensity per pixel)."""
    xy = np.vstack([p[0][:, :2] for p in placed])
    reach = max(p[3] * p[2].shape[1] for p in placed)
    lo, hi = xy.min(axis=0) - reach, xy.max(axis=0) + reach
    half = 0.5 * float(np.max(hi - lo))
    centre = np.array([*(0.5 * (lo + hi)), 0.0])
    grid = ScanGrid(half_width_m=half, size_px=MAP_PX)
    num = np.zeros((MAP_PX, MAP_PX))
    for poses, gamma, inten, bin_m in placed:
        rel = se2.between(centre[None, :], poses)
        num = np.maximum(num, form_scan(gamma, inten, bin_m, rel, grid))
    return {"image": num.astype(np.float32),
            "extent": [centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half]}


def write_mss(result: RunResult, data: dict, out: Path, figures: bool) -> list[Path]:
    """With ``figures``: each method's map and its image of one scan, polar and Cartesian."""
    if not figures:
        return []
    from cslam_sim.plots.mss import save_mss_figures

    return save_mss_figures(out, data["maps"], data["scans"], data["polar"])


PRODUCT_RUNS.register(KIND)(ProductRun(name=KIND, score=score_mss, write=write_mss))

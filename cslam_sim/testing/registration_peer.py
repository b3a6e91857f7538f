"""Our TEASER-style solver against Open3D's correspondence RANSAC on identical synthetic
correspondences (the peer test and ``benchmarks/studies/registration_peer.py``;
docs/registration.md).

Each trial draws putative matches between a source keypoint set (x, y in ±200 m, depth
80–140 m) and its image under a random planar transform (any yaw, ±300 m, depth offset
±5 m) with 1 m horizontal / 0.3 m depth noise; a share of them is replaced by random
outliers. Success = rotation error < 2° and translation error < 5 m. The ``o3d`` module is
passed in (Open3D is optional)."""

from __future__ import annotations

import time

import numpy as np

from cslam_sim.core.se2 import rot2, wrap_angle
from cslam_sim.slam.registration import RegistrationConfig, register_correspondences

SHARES = (0.5, 0.3, 0.2, 0.1, 0.05, 0.02)
NOISE_XY_M = 1.0
NOISE_DEPTH_M = 0.3
BOUND_M = 3.0  # 3 sigma for both solvers
ROT_OK_DEG = 2.0
TRANS_OK_M = 5.0


def make_problem(rng: np.random.Generator, n: int, share: float):
    """(src (n,3), dst (n,3), true 4×4 transform) with ``share`` inliers."""
    yaw = rng.uniform(-np.pi, np.pi)
    t = np.array([rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(-5, 5)])
    src = np.column_stack([rng.uniform(-200, 200, (n, 2)), rng.uniform(80, 140, n)])
    dst = np.empty_like(src)
    dst[:, :2] = src[:, :2] @ rot2(yaw).T + t[:2] + rng.normal(0, NOISE_XY_M, (n, 2))
    dst[:, 2] = src[:, 2] + t[2] + rng.normal(0, NOISE_DEPTH_M, n)
    outliers = rng.permutation(n)[round(share * n):]
    dst[outliers, :2] = rng.uniform(-500, 500, (outliers.size, 2))
    dst[outliers, 2] = rng.uniform(80, 140, outliers.size)
    true = np.eye(4)
    true[:2, :2] = rot2(yaw)
    true[:3, 3] = t
    return src, dst, true


def errors(est: np.ndarray, true: np.ndarray) -> tuple[float, float, float]:
    """(rotation error deg — full 3-D angle, yaw error deg, translation error m)."""
    r = est[:3, :3] @ true[:3, :3].T
    angle = np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0)))
    yaw = np.degrees(abs(float(wrap_angle(np.arctan2(r[1, 0], r[0, 0])))))
    return float(angle), float(yaw), float(np.linalg.norm(est[:3, 3] - true[:3, 3]))


def solve_ours(src: np.ndarray, dst: np.ndarray, bound_m: float = BOUND_M,
               depth_bound_m: float = 1.0) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    res = register_correspondences(src, dst, RegistrationConfig(
        noise_bound_m=bound_m, depth_noise_bound_m=depth_bound_m))
    est = np.eye(4)
    est[:2, :2] = rot2(res.pose[2])
    est[:3, 3] = [res.pose[0], res.pose[1], res.dz]
    return est, time.perf_counter() - t0


def solve_open3d(o3d, src: np.ndarray, dst: np.ndarray, seed: int, bound_m: float = BOUND_M
                 ) -> tuple[np.ndarray, float]:
    reg = o3d.pipelines.registration
    o3d.utility.random.seed(seed)
    a, b = o3d.geometry.PointCloud(), o3d.geometry.PointCloud()
    a.points = o3d.utility.Vector3dVector(src)
    b.points = o3d.utility.Vector3dVector(dst)
    corres = o3d.utility.Vector2iVector(np.tile(np.arange(len(src))[:, None], (1, 2)))
    t0 = time.perf_counter()
    result = reg.registration_ransac_based_on_correspondence(
        a, b, corres, bound_m, reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9),
         reg.CorrespondenceCheckerBasedOnDistance(bound_m)],
        reg.RANSACConvergenceCriteria(100000, 0.999),
    )
    return np.asarray(result.transformation), time.perf_counter() - t0


def run(o3d, n: int, trials: int, seed: int, shares: tuple[float, ...] = SHARES) -> list[dict]:
    """One row per (inlier share, trial, solver)."""
    rows = []
    for share in shares:
        rng = np.random.default_rng([seed, int(share * 1000)])
        for trial in range(trials):
            src, dst, true = make_problem(rng, n, share)
            for name, (est, dt) in (("ours", solve_ours(src, dst)),
                                    ("open3d_ransac", solve_open3d(o3d, src, dst, trial))):
                rot, yaw, trans = errors(est, true)
                rows.append({"solver": name, "inlier_share": share, "trial": trial,
                             "rot_err_deg": rot, "yaw_err_deg": yaw, "trans_err_m": trans,
                             "success": bool(rot < ROT_OK_DEG and trans < TRANS_OK_M),
                             "time_s": dt})
    return rows


def summarise(rows: list[dict]) -> list[dict]:
    """Per share and solver: success rate, median errors, mean errors of successes, time."""
    out = []
    for share in sorted({r["inlier_share"] for r in rows}, reverse=True):
        for solver in ("ours", "open3d_ransac"):
            sel = [r for r in rows if r["solver"] == solver and r["inlier_share"] == share]
            ok = [r for r in sel if r["success"]]
            out.append({
                "inlier_share": share, "solver": solver, "trials": len(sel),
                "success_rate": len(ok) / len(sel),
                "median_rot_err_deg": float(np.median([r["rot_err_deg"] for r in sel])),
                "median_yaw_err_deg": float(np.median([r["yaw_err_deg"] for r in sel])),
                "median_trans_err_m": float(np.median([r["trans_err_m"] for r in sel])),
                "mean_rot_err_ok_deg": float(np.mean([r["rot_err_deg"] for r in ok])) if ok else None,
                "mean_trans_err_ok_m": float(np.mean([r["trans_err_m"] for r in ok])) if ok else None,
                "median_time_s": float(np.median([r["time_s"] for r in sel])),
            })
    return out

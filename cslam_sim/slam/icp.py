"""Roman & Singh (2005) submap registration baseline: 2-D correlation, then point-to-plane ICP.

Section IV of "Improved vehicle based multibeam bathymetry using sub-maps and SLAM"
(Roman & Singh, IROS 2005) registers two submaps in
two steps, which this module follows with a 2-D pose plus depth offset (2.5-D maps):

1. *Coarse alignment by 2-D correlation* (eq. 17). Both point clouds (the source moved by
   the initial guess) are gridded in a common frame (mean depth per cell) and the shift
   ``Δ = [δx, δy]`` minimising the mean squared depth difference of the common nodes is
   found; the mean difference is removed first (the depth offset). All shifts are scored
   at once with FFT cross-correlations of the masks, depths and squared depths
   (``Σ(d − d̄)² = Σd² − (Σd)²/N`` with ``d = z1 − z2(Δ)``), then refined to sub-cell by
   a parabola through the minimum.
2. *Fine alignment by point-to-plane ICP* on the point clouds (Roman & Singh found it
   "converges more consistently than the point-to-point method"): nearest neighbours in
   the destination cloud (k-d tree), destination normals by local PCA, residuals
   ``n·(T(p) − q)``, Gauss-Newton steps in ``(tx, ty, yaw, dz)`` with the rotation about
   the moved source centroid; pairs further than ``max_correspondence_m`` are dropped.
   Pairs beyond ``trim_factor`` × the median pair distance are trimmed too. The clouds
   are randomly down-sampled (seeded ``Generator``), as in the paper, to cut
   cost and reduce sampling-pattern bias.

The result uses the convention of :mod:`cslam_sim.slam.registration`: ``pose`` maps
source points to destination points about the frame origin, ``depth_dst ≈ depth_src + dz``.
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field
from scipy.spatial import cKDTree

from cslam_sim.core.se2 import compose, rot2, wrap_angle
from cslam_sim.errors import ConfigError
from cslam_sim.slam.registration import RegistrationResult


class IcpConfig(BaseModel):
    """Parameters of the correlation + point-to-plane ICP registration."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["icp"] = Field("icp", description="Registration method.")
    correlation: bool = Field(True, description="Run the 2-D correlation coarse step first.")
    resolution_m: float = Field(5.0, gt=0, description="Cell size of the correlation grids, m.")
    max_shift_m: float = Field(
        150.0, gt=0, description="Largest coarse shift searched by the correlation, metres."
    )
    min_overlap_cells: int = Field(
        50, ge=1, description="Fewest common grid nodes for a correlation shift to count."
    )
    max_points: int = Field(
        4000, ge=10, description="Random down-sampling of the source cloud to at most this many "
        "points (the moving side of ICP).",
    )
    max_dst_points: int = Field(
        30000, ge=10,
        description="Random down-sampling of the destination cloud (kept denser: its local "
        "planes are what the source points are matched to).",
    )
    normal_neighbours: int = Field(
        10, ge=3, description="Neighbours used to fit each destination normal (PCA)."
    )
    max_iterations: int = Field(50, ge=1, description="ICP iteration cap.")
    max_correspondence_m: float = Field(
        15.0, gt=0, description="Nearest-neighbour pairs further apart than this are dropped, m."
    )
    trim_factor: float = Field(
        2.5, gt=1,
        description="Each iteration also drops pairs further apart than this multiple of the "
        "median pair distance (points beyond the overlap pair with its edge).",
    )
    tolerance_m: float = Field(
        1e-3, gt=0, description="Stop when a step moves the points by less than this, metres."
    )
    max_rms_m: float = Field(
        1.0, gt=0, description="Success needs a final point-to-plane RMS residual below this, m."
    )
    min_inlier_fraction: float = Field(
        0.2, ge=0, le=1,
        description="Success needs this share of the source points matched at the end.",
    )


def _mean_grid(xy: np.ndarray, z: np.ndarray, x0: float, y0: float, shape: tuple[int, int],
               res: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean depth per cell and validity mask (Roman & Singh's gridding step)."""
    j = np.floor((xy[:, 0] - x0) / res).astype(np.int64)
    i = np.floor((xy[:, 1] - y0) / res).astype(np.int64)
    ok = (i >= 0) & (i < shape[0]) & (j >= 0) & (j < shape[1])
    flat = i[ok] * shape[1] + j[ok]
    total = np.bincount(flat, weights=z[ok], minlength=shape[0] * shape[1])
    count = np.bincount(flat, minlength=shape[0] * shape[1])
    mask = (count > 0).reshape(shape)
    grid = np.where(mask, total.reshape(shape) / np.maximum(count.reshape(shape), 1), 0.0)
    return grid, mask.astype(float)


def _xcorr(f: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``h[Δ] = Σ_x f(x)·g(x − Δ)`` for all shifts (full size, Δ = k − (n − 1))."""
    from scipy.signal import fftconvolve  # here: scipy.signal pulls in scipy.stats (slow import)

    return fftconvolve(f, g[::-1, ::-1], mode="full")


def _parabola_offset(m: float, c: float, p: float) -> float:
    den = m - 2.0 * c + p
    return float(np.clip(0.5 * (m - p) / den, -0.5, 0.5)) if den > 1e-12 else 0.0


def correlation_shift(src_xyz: np.ndarray, dst_xyz: np.ndarray, cfg: IcpConfig
                      ) -> tuple[np.ndarray, float, float, int] | None:
    """Coarse 2-D shift of the source onto the destination by eq. 17.

    Returns ``(shift_xy_m, dz_m, mse_m2, overlap_cells)`` or None without enough overlap."""
    res = cfg.resolution_m
    both = np.vstack([src_xyz[:, :2], dst_xyz[:, :2]])
    x0, y0 = both.min(axis=0) - res
    shape = (int(np.ceil((both[:, 1].max() - y0) / res)) + 2,
             int(np.ceil((both[:, 0].max() - x0) / res)) + 2)
    ref = float(np.mean(dst_xyz[:, 2]))
    z1, m1 = _mean_grid(dst_xyz[:, :2], dst_xyz[:, 2] - ref, x0, y0, shape, res)
    z2, m2 = _mean_grid(src_xyz[:, :2], src_xyz[:, 2] - ref, x0, y0, shape, res)
    n = _xcorr(m1, m2)
    s1 = _xcorr(m1 * z1, m2)
    s2 = _xcorr(m1, m2 * z2)
    sq = _xcorr(m1 * z1 * z1, m2) + _xcorr(m1, m2 * z2 * z2) - 2.0 * _xcorr(m1 * z1, m2 * z2)
    n = np.rint(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        mse = (sq - (s1 - s2) ** 2 / n) / n
    di = np.arange(n.shape[0])[:, None] - (shape[0] - 1)
    dj = np.arange(n.shape[1])[None, :] - (shape[1] - 1)
    allowed = (n >= cfg.min_overlap_cells) & (np.hypot(di, dj) * res <= cfg.max_shift_m)
    mse = np.where(allowed & np.isfinite(mse), mse, np.inf)
    if not np.isfinite(mse).any():
        return None
    k = np.unravel_index(int(np.argmin(mse)), mse.shape)
    sub = [0.0, 0.0]
    for axis in (0, 1):
        lo, hi = list(k), list(k)
        lo[axis] -= 1
        hi[axis] += 1
        if lo[axis] >= 0 and hi[axis] < mse.shape[axis]:
            vals = mse[tuple(lo)], mse[k], mse[tuple(hi)]
            if np.all(np.isfinite(vals)):
                sub[axis] = _parabola_offset(*vals)
    shift = np.array([(dj[0, k[1]] + sub[1]) * res, (di[k[0], 0] + sub[0]) * res])
    dz = float((s1[k] - s2[k]) / n[k])
    return shift, dz, float(mse[k]), int(n[k])


def _normals(points: np.ndarray, tree: cKDTree, k: int) -> np.ndarray:
    """Unit normals (PCA smallest axis) of the destination cloud, oriented +depth."""
    _, idx = tree.query(points, k=min(k, points.shape[0]))
    nb = points[idx]  # (N, k, 3)
    centred = nb - nb.mean(axis=1, keepdims=True)
    cov = np.einsum("nki,nkj->nij", centred, centred)
    _, vecs = np.linalg.eigh(cov)
    normals = vecs[:, :, 0]
    return normals * np.where(normals[:, 2:3] < 0, -1.0, 1.0)


def _apply(pose: np.ndarray, dz: float, pts: np.ndarray) -> np.ndarray:
    out = pts.copy()
    out[:, :2] = pts[:, :2] @ rot2(float(pose[2])).T + pose[:2]
    out[:, 2] = pts[:, 2] + dz
    return out


def _icp(src: np.ndarray, dst: np.ndarray, pose: np.ndarray, dz: float, cfg: IcpConfig
         ) -> tuple[np.ndarray, float, float, np.ndarray, int]:
    """Point-to-plane ICP: (pose, dz, rms, matched mask, iterations)."""
    tree = cKDTree(dst)
    normals = _normals(dst, tree, cfg.normal_neighbours)
    matched = np.zeros(src.shape[0], dtype=bool)
    rms = float("inf")
    it = 0
    for it in range(1, cfg.max_iterations + 1):
        moved = _apply(pose, dz, src)
        dist, idx = tree.query(moved, distance_upper_bound=cfg.max_correspondence_m)
        matched = np.isfinite(dist)
        if matched.any():  # trim pairs far beyond the typical one (edges of the overlap)
            matched &= dist <= cfg.trim_factor * float(np.median(dist[matched]))
        if matched.sum() < 10:
            break
        p, q, nrm = moved[matched], dst[idx[matched]], normals[idx[matched]]
        r = np.einsum("ij,ij->i", nrm, p - q)
        rms = float(np.sqrt(np.mean(r * r)))
        c = p[:, :2].mean(axis=0)
        arm = p[:, :2] - c
        jac = np.column_stack([nrm[:, 0], nrm[:, 1],
                               -nrm[:, 0] * arm[:, 1] + nrm[:, 1] * arm[:, 0], nrm[:, 2]])
        step = -np.linalg.solve(jac.T @ jac + 1e-9 * np.eye(4), jac.T @ r)
        t_new = rot2(step[2]) @ (pose[:2] - c) + c + step[:2]
        pose = np.array([t_new[0], t_new[1], float(wrap_angle(pose[2] + step[2]))])
        dz += float(step[3])
        radius = float(np.sqrt(np.mean(np.sum(arm * arm, axis=1))))
        if np.hypot(step[0], step[1]) + abs(step[2]) * radius + abs(step[3]) < cfg.tolerance_m:
            break
    return pose, dz, rms, matched, it


def _downsample(pts: np.ndarray, n: int, rng: np.random.Generator | None) -> np.ndarray:
    if pts.shape[0] <= n:
        return np.arange(pts.shape[0])
    if rng is None:  # deterministic stride when no generator is given
        return np.linspace(0, pts.shape[0] - 1, n).astype(np.int64)
    return np.sort(rng.choice(pts.shape[0], n, replace=False))


def register_icp(
    src_points: np.ndarray,
    dst_points: np.ndarray,
    init_pose: np.ndarray | None = None,
    cfg: IcpConfig | None = None,
    rng: np.random.Generator | None = None,
) -> RegistrationResult:
    """Register source points (N, 3: x, y, depth in the source frame) onto destination
    points (M, 3) by correlation + point-to-plane ICP, from ``init_pose`` (default
    identity). ``rng`` drives the random down-sampling (a stride without it)."""
    cfg = cfg or IcpConfig()
    t0 = time.perf_counter()
    src = np.asarray(src_points, dtype=float)
    dst = np.asarray(dst_points, dtype=float)
    for name, pts in (("src_points", src), ("dst_points", dst)):
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 10:
            raise ConfigError(f"register_icp.{name}", f"needs (N >= 10, 3) points, got {pts.shape}")
    src_valid = np.flatnonzero(np.isfinite(src).all(axis=1))
    src = src[src_valid]
    dst = dst[np.isfinite(dst).all(axis=1)]
    src_idx = _downsample(src, cfg.max_points, rng)
    dst = dst[_downsample(dst, cfg.max_dst_points, rng)]
    src_s = src[src_idx]
    pose = np.zeros(3) if init_pose is None else np.asarray(init_pose, dtype=float).copy()
    dz = 0.0
    timing: dict[str, float] = {}
    if cfg.correlation:
        coarse = correlation_shift(_apply(pose, 0.0, src_s), dst, cfg)
        timing["correlation"] = time.perf_counter() - t0
        if coarse is None:
            timing["total"] = time.perf_counter() - t0
            return RegistrationResult(pose, 0.0, np.zeros(0, np.int64), 0, False, timing,
                                      "icp", float("nan"), message="no correlation overlap")
        shift, dz, _, _ = coarse
        pose = compose(np.array([shift[0], shift[1], 0.0]), pose)
    t1 = time.perf_counter()
    pose, dz, rms, matched, iters = _icp(src_s, dst, pose, dz, cfg)
    timing["icp"] = time.perf_counter() - t1
    timing["total"] = time.perf_counter() - t0
    frac = float(matched.mean()) if matched.size else 0.0
    ok = bool(rms <= cfg.max_rms_m and frac >= cfg.min_inlier_fraction)
    msg = "" if ok else f"rms {rms:.2f} m, matched {frac:.2f} after {iters} iterations"
    return RegistrationResult(
        pose=pose, dz=float(dz), inliers=src_valid[src_idx[matched]], clique_size=0, success=ok,
        timing_s=timing, method="icp", cost=rms, message=msg,
    )

"""Verification of a registered pair of submap grids and the loop-closure covariance.

TTT CSLAM (ID(O) paper section VII) adds a loop closure only "if the MSE between the
registered map and the target map is below a threshold"; GA CSLAM (section VIII-D) uses
the same overlap MSE as its fitness. Here:

* the source grid's valid cell centres ``x_k`` are moved by the registration transform
  (``T(x) = R(dyaw)·x + [dx, dy]``, about the frame origin — the convention of
  :func:`cslam_sim.slam.registration.register_correspondences`) and the destination grid
  is sampled there (bilinear); residuals ``r_k = z_dst(T(x_k)) − (z_src(x_k) + dz)``;
* overlap = cells where both are defined; ``overlap_fraction`` = overlap cells / valid
  cells of the smaller grid;
* accepted when the overlap is large enough, the overlapping terrain has relief about its
  best-fit plane (a flat or merely tilted seabed cannot confirm a registration: it
  slides along its contours), the MSE is below ``max_mse_m2`` and below
  ``max_mse_fraction`` of that relief's variance, and the alignment is distinct: no
  translation of 2-6 cells fits almost as well (``min_distinctiveness``; this catches
  seabed that is nearly invariant along one direction, where a wrong shift along it has a
  small MSE too);
* covariance: Gauss-Newton on the same cost, ``Σ = σ²·(JᵀJ)⁻¹`` over
  ``(t_c, yaw, dz)`` with the rotation about the overlap centroid ``c`` (well
  conditioned), ``σ²`` = residual MSE (floored), inflated for the spatial correlation of
  gridded residuals, ``dz`` marginalised, then floored per axis and mapped to the world
  parametrisation ``[dx, dy, dyaw]``. :func:`relative_pose_covariance` turns it into the
  anchor-to-anchor loop-closure measurement of the pose graph.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cslam_sim.core.grid import Grid
from cslam_sim.core.se2 import between, compose, inverse, rot2


class VerifyConfig(BaseModel):
    """Acceptance test of a registered submap pair and its covariance model."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["overlap_mse"] = Field("overlap_mse", description="Verification method.")
    max_mse_m2: float = Field(
        1.0, gt=0, description="Accept only if the overlap depth MSE is below this, m² (1 m RMSE)."
    )
    max_mse_fraction: float = Field(
        0.15, gt=0,
        description="Accept only if the overlap MSE is below this fraction of the depth "
        "variance of the overlapping terrain (guards gentle terrain).",
    )
    min_overlap_cells: int = Field(
        100, ge=1, description="Fewest overlapping cells for acceptance."
    )
    min_overlap_fraction: float = Field(
        0.2, ge=0, le=1,
        description="Smallest overlap as a fraction of the valid cells of the smaller grid.",
    )
    min_relief_std_m: float = Field(
        1.5, ge=0,
        description="Smallest depth standard deviation of the overlapping terrain about its "
        "best-fit plane, metres: flatter (or merely tilted) overlaps are refused.",
    )
    min_residual_std_m: float = Field(
        0.1, gt=0, description="Floor of the residual standard deviation in the covariance, m."
    )
    residual_correlation_cells: float = Field(
        2.0, ge=1,
        description="Correlation length of gridded residuals, cells: the covariance is "
        "inflated by its square (effective number of independent cells).",
    )
    min_sigma_xy_m: float = Field(
        0.5, gt=0, description="Floor of the loop closure's x and y standard deviations, m."
    )
    min_sigma_yaw_deg: float = Field(
        0.2, gt=0, description="Floor of the loop closure's yaw standard deviation, degrees."
    )
    max_cells: int = Field(
        20000, ge=10,
        description="At most this many source cells are compared (deterministic stride).",
    )
    min_distinctiveness: float = Field(
        2.0, ge=0,
        description="Refuse when some translation of the pose by distinct_inner_cells to "
        "distinct_outer_cells cells fits with less than this many times the residual "
        "variance of the pose itself (the terrain is ambiguous along some direction, e.g. a "
        "straight canyon wall); 0 disables the check.",
    )
    distinct_inner_cells: float = Field(
        2.0, gt=0, description="Inner radius of the distinctiveness ring, cells."
    )
    distinct_outer_cells: float = Field(
        6.0, gt=0, description="Outer radius of the distinctiveness ring, cells."
    )
    distinct_max_cells: int = Field(
        1500, ge=10, description="Source cells used by the distinctiveness check (stride)."
    )
    refine_iterations: int = Field(
        10, ge=0,
        description="Gauss-Newton iterations refining the pose and dz on the overlap MSE before "
        "the test (0 = test the given pose as is). Keypoints sit on cell centres, so the "
        "correspondence registration is good to about a cell; the refinement makes it "
        "sub-cell.",
    )
    refine_max_step_m: float = Field(
        5.0, gt=0,
        description="Largest translation step of one refinement iteration, metres (the "
        "rotation step is limited to the same arc length at the overlap radius).",
    )


@dataclass(frozen=True)
class Verification:
    """Outcome of :func:`verify_alignment`."""

    accepted: bool
    pose: np.ndarray
    """The (refined) registration ``[dx, dy, dyaw]`` that was tested: use this one."""
    dz: float
    """The (refined) depth offset, metres."""
    overlap_cells: int
    overlap_fraction: float
    mse_m2: float
    """Mean squared depth residual over the overlap, m² (NaN without overlap)."""
    rmse_m: float
    bias_m: float
    """Mean residual ``z_dst − z_src − dz``, m: a depth-offset error."""
    distinctiveness: float
    """Smallest residual variance over the translations in the ring divided by the pose's
    own (inf when not evaluated or nothing overlaps in the ring)."""
    relief_std_m: float
    """Depth standard deviation of the destination over the overlap about its best-fit
    plane, m."""
    covariance: np.ndarray
    """(3, 3) covariance of the registration ``[dx, dy, dyaw]`` (world parametrisation)."""
    covariance_centroid: np.ndarray
    """(3, 3) covariance of ``[tx, ty, yaw]`` with the rotation about ``centroid_xy``."""
    centroid_xy: np.ndarray
    """Overlap centroid in the source frame, m."""
    reason: str
    """Why it was refused ('' when accepted)."""


def source_cells(grid: Grid, max_cells: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """At most ``max_cells`` valid cells of ``grid`` on a regular stride (row-major order):
    their centres (K, 2), depths (K,) and flat cell indices ``i·cols + j`` (K,)."""
    xs, ys = grid.cell_centers()
    flat = np.flatnonzero(grid.valid.ravel())
    if flat.size > max_cells:
        flat = flat[np.linspace(0, flat.size - 1, max_cells).astype(np.int64)]
    ii, jj = np.divmod(flat, grid.shape[1])
    return np.stack([xs[jj], ys[ii]], axis=1), np.asarray(grid.z[ii, jj], dtype=float), flat


def transform_xy(pose: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """``R(yaw)·xy + t`` for (N, 2) points."""
    return xy @ rot2(float(pose[2])).T + np.asarray(pose[:2], dtype=float)


def overlap_residuals(
    src_grid: Grid, dst_grid: Grid, pose: np.ndarray, dz: float, max_cells: int = 20000
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Source cell centres in the overlap, their moved positions and residuals
    ``z_dst(T(x)) − z_src(x) − dz``."""
    xy, z_src, _ = source_cells(src_grid, max_cells)
    moved = transform_xy(pose, xy)
    z_dst = dst_grid.sample(moved[:, 0], moved[:, 1])
    ok = np.isfinite(z_dst)
    return xy[ok], moved[ok], z_dst[ok] - z_src[ok] - dz


def _dst_gradient(dst_grid: Grid, moved: np.ndarray) -> np.ndarray:
    gy, gx = np.gradient(np.asarray(dst_grid.z, dtype=float), dst_grid.resolution_m)
    sx = dst_grid.with_z(gx).sample(moved[:, 0], moved[:, 1])
    sy = dst_grid.with_z(gy).sample(moved[:, 0], moved[:, 1])
    return np.stack([sx, sy], axis=1)


def _jacobian(moved: np.ndarray, xy: np.ndarray, grad: np.ndarray, yaw: float,
              centroid: np.ndarray) -> np.ndarray:
    """(N, 4) Jacobian of the residuals w.r.t. ``(t_cx, t_cy, yaw, dz)``, rotation about
    ``centroid`` (source frame)."""
    arm = (xy - centroid) @ rot2(yaw).T  # rotated lever arms
    return np.stack([grad[:, 0], grad[:, 1], grad[:, 0] * -arm[:, 1] + grad[:, 1] * arm[:, 0],
                     -np.ones(grad.shape[0])], axis=1)


def refine_alignment(
    src_grid: Grid, dst_grid: Grid, pose: np.ndarray, dz: float, cfg: VerifyConfig
) -> tuple[np.ndarray, float]:
    """Gauss-Newton refinement of ``(pose, dz)`` on the overlap MSE (robust: residuals
    beyond 3 median absolute deviations are down-weighted to zero each iteration)."""
    pose = np.asarray(pose, dtype=float).copy()
    for _ in range(cfg.refine_iterations):
        xy, moved, res = overlap_residuals(src_grid, dst_grid, pose, dz, cfg.max_cells)
        if res.size < 10:
            break
        grad = _dst_gradient(dst_grid, moved)
        ok = np.isfinite(grad).all(axis=1)
        mad = float(np.median(np.abs(res[ok] - np.median(res[ok])))) if ok.any() else 0.0
        ok &= np.abs(res - np.median(res)) <= max(3.0 * 1.4826 * mad, cfg.min_residual_std_m)
        if ok.sum() < 10:
            break
        centroid = xy[ok].mean(axis=0)
        jac = _jacobian(moved[ok], xy[ok], grad[ok], float(pose[2]), centroid)
        h = jac.T @ jac + 1e-9 * np.eye(4)
        step = -np.linalg.solve(h, jac.T @ res[ok])
        radius = max(float(np.sqrt(np.mean(np.sum((xy[ok] - centroid) ** 2, 1)))), 1.0)
        scale = min(1.0, cfg.refine_max_step_m / max(np.hypot(step[0], step[1]), 1e-12),
                    cfg.refine_max_step_m / radius / max(abs(step[2]), 1e-12))
        step *= scale
        # compose: T'(x) = R(δ)(T(x) − c') + c' + δt with c' = T(centroid)
        c_moved = transform_xy(pose, centroid[None])[0]
        new_t = rot2(step[2]) @ (pose[:2] - c_moved) + c_moved + step[:2]
        pose = np.array([new_t[0], new_t[1], pose[2] + step[2]])
        dz = dz + float(step[3])
        if np.hypot(step[0], step[1]) < 1e-3 and abs(step[2]) * radius < 1e-3:
            break
    return pose, float(dz)


def overlap_covariance(
    src_grid: Grid, dst_grid: Grid, pose: np.ndarray, dz: float, cfg: VerifyConfig
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Covariances of the registration (world and centroid parametrisations) and the
    centroid, from the Gauss-Newton Hessian of the overlap MSE cost."""
    floor = np.diag([cfg.min_sigma_xy_m**2, cfg.min_sigma_xy_m**2,
                     np.radians(cfg.min_sigma_yaw_deg) ** 2])
    xy, moved, res = overlap_residuals(src_grid, dst_grid, pose, dz, cfg.max_cells)
    grad = _dst_gradient(dst_grid, moved) if xy.shape[0] else np.zeros((0, 2))
    ok = np.isfinite(grad).all(axis=1)
    centroid = xy.mean(axis=0) if xy.shape[0] else np.zeros(2)
    cov_c = np.diag([1e6, 1e6, 1.0])  # uninformative when there is nothing to measure
    if ok.sum() >= 4:
        jac = _jacobian(moved[ok], xy[ok], grad[ok], float(pose[2]), centroid)
        sigma2 = max(float(np.mean(res[ok] ** 2)), cfg.min_residual_std_m**2)
        info = jac.T @ jac / (sigma2 * cfg.residual_correlation_cells**2)
        try:
            cov_c = np.linalg.inv(info)[:3, :3]
        except np.linalg.LinAlgError:
            pass
    cov_c = 0.5 * (cov_c + cov_c.T) + floor
    # world parametrisation: t = t_c + c − R c  →  ∂t/∂yaw = −(dR/dyaw)·c
    c, s = np.cos(pose[2]), np.sin(pose[2])
    d_rc = np.array([-s * centroid[0] - c * centroid[1], c * centroid[0] - s * centroid[1]])
    m = np.eye(3)
    m[:2, 2] = -d_rc
    cov_w = m @ cov_c @ m.T
    return 0.5 * (cov_w + cov_w.T), cov_c, centroid


def detrended_std(xy: np.ndarray, z: np.ndarray) -> float:
    """Standard deviation of ``z`` about its least-squares plane over ``xy``, metres.

    A tilted plane has a large plain standard deviation but cannot fix a 2-D registration
    (it slides along its contours), so relief is measured after removing the plane."""
    if z.size < 3:
        return 0.0
    centred = xy - xy.mean(axis=0)
    design = np.column_stack([np.ones(z.size), centred])
    coef, *_ = np.linalg.lstsq(design, z, rcond=None)
    return float(np.std(z - design @ coef))


def distinctiveness(
    src_grid: Grid, dst_grid: Grid, pose: np.ndarray, dz: float, cfg: VerifyConfig
) -> float:
    """How much worse the best nearby translation fits: ``min_ring var / var(pose)``.

    Translations of the pose on the cell lattice with radius between
    ``distinct_inner_cells`` and ``distinct_outer_cells`` are scored by the variance of the
    depth residuals (dz re-fitted), all in one vectorised sampling; a ring pose counts only
    if it keeps at least half of the overlap. A unique alignment has a ring far worse
    than the pose; a seabed that slides along some direction (aperture problem) has a
    ring pose about as good."""
    _, moved, res = overlap_residuals(src_grid, dst_grid, pose, dz, cfg.distinct_max_cells)
    if res.size < 10:
        return float("inf")
    base = max(float(np.var(res)), cfg.min_residual_std_m**2)
    r = dst_grid.resolution_m
    k = np.arange(-np.floor(cfg.distinct_outer_cells), np.floor(cfg.distinct_outer_cells) + 1)
    di, dj = np.meshgrid(k, k, indexing="ij")
    rad = np.hypot(di, dj)
    ring = (rad >= cfg.distinct_inner_cells) & (rad <= cfg.distinct_outer_cells)
    offsets = np.column_stack([dj[ring], di[ring]]) * r  # (K, 2) metres
    z_src = dst_grid.sample(moved[:, 0], moved[:, 1]) - res - dz  # source depths
    px = moved[None, :, 0] + offsets[:, 0:1]
    py = moved[None, :, 1] + offsets[:, 1:2]
    d = dst_grid.sample(px.ravel(), py.ravel()).reshape(px.shape) - z_src[None, :]
    ok = np.isfinite(d)
    n = ok.sum(axis=1)
    mean = np.where(ok, d, 0.0).sum(axis=1) / np.maximum(n, 1)
    var = np.where(ok, (d - mean[:, None]) ** 2, 0.0).sum(axis=1) / np.maximum(n, 1)
    var = np.where(n >= 0.5 * res.size, var, np.inf)
    return float(var.min() / base)


def _refusal(cfg: VerifyConfig, n: int, frac: float, mse: float, relief: float,
             distinct: float) -> str:
    if n < cfg.min_overlap_cells:
        return f"overlap {n} cells < {cfg.min_overlap_cells}"
    if frac < cfg.min_overlap_fraction:
        return f"overlap fraction {frac:.2f} < {cfg.min_overlap_fraction}"
    if relief < cfg.min_relief_std_m:
        return f"overlap relief {relief:.2f} m < {cfg.min_relief_std_m} m (flat)"
    if not mse < cfg.max_mse_m2:
        return f"MSE {mse:.2f} m² >= {cfg.max_mse_m2}"
    if not mse < cfg.max_mse_fraction * relief**2:
        return f"MSE {mse:.2f} m² >= {cfg.max_mse_fraction} of the relief variance"
    if distinct < cfg.min_distinctiveness:
        return (f"ambiguous: a translation of {cfg.distinct_inner_cells:g}-"
                f"{cfg.distinct_outer_cells:g} cells fits within {distinct:.2f}x the variance")
    return ""


def verify_alignment(
    src_grid: Grid, dst_grid: Grid, pose: np.ndarray, dz: float, cfg: VerifyConfig | None = None
) -> Verification:
    """Check a registration of ``src_grid`` onto ``dst_grid`` by their overlap MSE."""
    cfg = cfg or VerifyConfig()
    pose = np.asarray(pose, dtype=float)
    if cfg.refine_iterations:
        pose, dz = refine_alignment(src_grid, dst_grid, pose, float(dz), cfg)
    _, moved, res = overlap_residuals(src_grid, dst_grid, pose, float(dz), cfg.max_cells)
    n = int(res.size)
    n_src = min(int(src_grid.valid.sum()), cfg.max_cells)
    n_dst = int(dst_grid.valid.sum())
    frac = n / max(min(n_src, n_dst), 1)
    if n:
        mse = float(np.mean(res**2))
        bias = float(np.mean(res))
        relief = detrended_std(moved, dst_grid.sample(moved[:, 0], moved[:, 1]))
    else:
        mse, bias, relief = float("nan"), float("nan"), 0.0
    distinct = (distinctiveness(src_grid, dst_grid, pose, float(dz), cfg)
                if cfg.min_distinctiveness > 0 and n else float("inf"))
    reason = _refusal(cfg, n, frac, mse, relief, distinct)
    cov_w, cov_c, centroid = overlap_covariance(src_grid, dst_grid, pose, float(dz), cfg)
    return Verification(
        accepted=reason == "", pose=pose, dz=float(dz), overlap_cells=n, overlap_fraction=float(frac), mse_m2=mse,
        rmse_m=float(np.sqrt(mse)) if n else float("nan"), bias_m=bias,
        distinctiveness=distinct, relief_std_m=relief,
        covariance=cov_w, covariance_centroid=cov_c, centroid_xy=centroid, reason=reason,
    )


def relative_pose_covariance(
    pose: np.ndarray, cov: np.ndarray, anchor_src: np.ndarray, anchor_dst: np.ndarray,
    step: float = 1e-6,
) -> tuple[np.ndarray, np.ndarray]:
    """Loop-closure measurement between two submap anchors and its covariance.

    ``pose`` (world parametrisation, covariance ``cov``) maps the source submap's DR world
    frame onto the destination's; the anchors are the submaps' DR anchor poses. The
    measurement is the source anchor seen from the destination anchor,
    ``Z = anchor_dst⁻¹ ⊕ T ⊕ anchor_src`` (a ``BetweenFactorPose2(dst, src, Z)``), its
    covariance ``J·cov·Jᵀ`` in Z's local coordinates (numerical Jacobian)."""
    pose = np.asarray(pose, dtype=float)

    def measure(p: np.ndarray) -> np.ndarray:
        return compose(compose(inverse(anchor_dst), p), anchor_src)

    z = measure(pose)
    jac = np.zeros((3, 3))
    for k in range(3):
        d = np.zeros(3)
        d[k] = step
        jac[:, k] = (between(z, measure(pose + d)) - between(z, measure(pose - d))) / (2 * step)
    cov_z = jac @ np.asarray(cov, dtype=float) @ jac.T
    return z, 0.5 * (cov_z + cov_z.T)

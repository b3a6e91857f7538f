"""Single-correspondence pose hypotheses ranked by the dense overlap fit.

The TEASER-style solver (:mod:`cslam_sim.slam.registration`) needs at least
``min_inliers`` mutually consistent correspondences among the putative matches. On maps
restored from lossy codecs (ID(O), PCA, SGP) the keypoints are less repeatable and a
truly overlapping pair often keeps only one or two correct matches: the clique is then too
small although the pair is registrable. Each terrain gradient feature carries a main
orientation (ID(O) paper §III-A), so *one* correspondence already fixes a planar pose:

    yaw = θ_dst − θ_src,    t = p_dst − R(yaw)·p_src

(``θ`` in the map frame, :mod:`cslam_sim.mapping.orientation`; the descriptor is the patch
rotated by ``−θ``, so a map rotated by ``yaw`` has its orientations advanced by ``yaw``).
Every putative match gives one hypothesis; each is scored by the depth MSE over the
overlap of the two grids (source cells moved into the destination, bilinear samples,
median depth offset removed) and the best few go to the full verification of
:func:`cslam_sim.slam.verify.verify_alignment`, whose Gauss-Newton refinement absorbs the
cell-level position and few-degree orientation errors of a single keypoint. The
hypotheses use no initial guess either; the verification's thresholds (MSE, overlap,
relief, distinctiveness) remain the guard against chance fits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.core.se2 import rot2, wrap_angle
from cslam_sim.mapping.features import Features
from cslam_sim.slam.verify import source_cells


@dataclass(frozen=True)
class Hypothesis:
    """One single-correspondence pose with its coarse overlap score."""

    pose: np.ndarray
    """``[x, y, yaw]`` taking source-frame points to the destination frame."""
    dz: float
    """Median depth offset ``z_dst − z_src`` over the overlap, metres."""
    mse_m2: float
    """Depth MSE over the overlap after removing ``dz``."""
    overlap_fraction: float
    """Scored source cells that land on valid destination cells."""


def oriented_poses(src: Features, dst: Features, matches: np.ndarray) -> np.ndarray:
    """(M, 3) poses, one per match ``[i_src, i_dst]``, from the keypoint positions and
    main orientations."""
    m = np.asarray(matches, dtype=np.int64).reshape(-1, 2)
    yaw = wrap_angle(dst.orientation[m[:, 1]] - src.orientation[m[:, 0]])
    c, s = np.cos(yaw), np.sin(yaw)
    ps, pd = src.xy[m[:, 0]], dst.xy[m[:, 1]]
    tx = pd[:, 0] - (c * ps[:, 0] - s * ps[:, 1])
    ty = pd[:, 1] - (s * ps[:, 0] + c * ps[:, 1])
    return np.column_stack([tx, ty, yaw])


def rank_hypotheses(
    src_grid: Grid, dst_grid: Grid, poses: np.ndarray, *, cells: int = 600,
    min_overlap_fraction: float = 0.2,
) -> list[Hypothesis]:
    """Score each pose by the overlap depth MSE on ``cells`` source cells; the hypotheses
    whose overlap is at least ``min_overlap_fraction`` of them, best (lowest MSE) first.
    Duplicates (same pose to a tenth of a cell and degree) are scored once.

    All distinct poses are scored at once: the cells are moved and sampled as one
    (poses × cells) array, and each overlap's median offset is read from the sorted
    residuals (the two middle values averaged for an even count, as ``np.median``)."""
    xy, z_src, _ = source_cells(src_grid, cells)
    if len(xy) == 0 or len(poses) == 0:
        return []
    r = src_grid.resolution_m
    poses = np.asarray(poses, dtype=float)
    seen: set[tuple[int, int, int]] = set()
    first: list[int] = []
    for k, pose in enumerate(poses):
        key = (round(pose[0] / (0.1 * r)), round(pose[1] / (0.1 * r)), round(np.degrees(pose[2]) * 10))
        if key not in seen:
            seen.add(key)
            first.append(k)
    uniq = poses[first]
    # transform_xy of every pose: R(yaw)·xy + t, one (cells × 2) product per pose
    moved = np.matmul(xy[None], np.stack([rot2(float(p[2])).T for p in uniq])) + uniq[:, None, :2]
    z_dst = dst_grid.sample(moved[..., 0], moved[..., 1])  # (poses, cells)
    ok = np.isfinite(z_dst)
    n_ok = ok.sum(axis=1)
    frac = n_ok / ok.shape[1]  # the share of cells in the overlap (ok.mean, exactly)
    keep = np.flatnonzero((frac >= min_overlap_fraction) & (n_ok >= 3))
    if keep.size == 0:
        return []
    res_all = z_dst[keep] - z_src[None, :]
    ok = ok[keep]
    n = n_ok[keep]
    srt = np.sort(np.where(ok, res_all, np.inf), axis=1)  # the overlap's residuals first
    h, rows = n // 2, np.arange(len(keep))
    median = np.where(n % 2 == 1, srt[rows, h], (srt[rows, h - 1] + srt[rows, h]) / 2)
    out: list[Hypothesis] = []
    for q, k in enumerate(keep):
        res = res_all[q][ok[q]]
        dz = float(median[q])
        out.append(Hypothesis(uniq[k].copy(), dz, float(np.add.reduce((res - dz) ** 2) / n[q]),
                              float(frac[k])))
    out.sort(key=lambda h: h.mse_m2)
    return out

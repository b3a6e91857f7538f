"""Map quality against ground truth: the fused DEM, its error and its coverage
(docs/outputs.md: ``map_error_m``, ``dr_map_error_m``, ``truepose_map_error_m``,
``map_coverage``).

- ``merged_cloud``: the points of all submaps in the world frame, each submap moved
  rigidly to a given anchor pose (estimate, DR, or true anchor; docs/outputs.md), with
  the submap id of every point — the input of ``fuse_points`` and of the consistency
  error.
- ``fuse_points``: the merged point cloud of all submaps (each placed at its estimated,
  DR or true anchor pose) regridded into one DEM by inverse-distance weighting
  (``cslam_sim.mapping.gridding.idw_grid``: the same IDW the submaps use, ID(O) paper
  §VII), on the lattice snapped to multiples of the resolution or on a given grid.
- ``map_error``: mean absolute depth error (m) of the DEM against the true seabed,
  sampled at the centres of the DEM's covered cells (cells where the truth is NaN —
  holes, outside the terrain — are left out).
- ``error_grid``: the signed error ``DEM - truth`` per cell (positive: the map is deeper
  than the seabed), for figures.
- ``map_coverage``: covered fraction of the *surveyed area*. The surveyed area is the
  union of the true swath footprints, taken as the covered cells of the true-pose DEM
  (the map built from the same points placed at the true poses). Coverage is
  ``|surveyed cells whose centre falls in a covered cell of this DEM| / |surveyed cells|``:
  1 for the true-pose map itself, less where drift moved data off the surveyed area or
  where submaps never arrived.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.core.submap import Submap
from cslam_sim.mapping.gridding import idw_grid, idw_rows
from cslam_sim.metrics.tiles import SubmapCloud, row_bands

DepthFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""Vectorised true-depth query ``depth(x, y)`` (m, positive down), e.g. ``Terrain.depth``."""


def merged_cloud(
    submaps: Sequence[Submap],
    anchors: Mapping[tuple[str, int], np.ndarray] | str | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(N, 3) world points of all submaps and the (N,) int64 index of each point's submap
    in ``submaps``.

    ``anchors``: ``None`` or ``"dr"`` places each submap at its DR anchor, a mapping
    ``{submap.key: [x, y, yaw]}`` at those poses (e.g. the true anchors from the truth
    side table; submaps missing from it — e.g. never received by the server — are left
    out). Moving a submap is the rigid correction ``anchor ⊖ dr_anchor`` (docs/outputs.md,
    "Frames and grids"); note that the true anchor removes the anchor's drift only, not the
    DR drift inside the submap."""
    clouds: list[np.ndarray] = []
    ids: list[np.ndarray] = []
    for k, sm in enumerate(submaps):
        if anchors is None or anchors == "dr":
            pose = sm.anchor_dr
        elif isinstance(anchors, Mapping):
            if sm.key not in anchors:
                continue
            pose = anchors[sm.key]
        else:
            raise ValueError(f"anchors must be None, 'dr' or a mapping, got {anchors!r}")
        clouds.append(sm.points_world(np.asarray(pose, dtype=float)))
        ids.append(np.full(len(sm.points_anchor), k, dtype=np.int64))
    if not clouds:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    return np.vstack(clouds), np.concatenate(ids)


def fuse_points(
    points_xyz: np.ndarray,
    resolution_m: float,
    like: Grid | None = None,
    *,
    radius_cells: float = 1.0,
) -> Grid:
    """Regrid a merged (N, 3) ``[x, y, depth]`` cloud into a DEM by IDW.

    Without ``like`` the grid is the points' bounding box snapped to multiples of
    ``resolution_m``; with ``like`` it has ``like``'s origin, shape and resolution (so
    maps of one run can be compared cell by cell). Cells with no point within
    ``radius_cells`` cells of their centre are NaN."""
    pts = np.asarray(points_xyz, dtype=float)
    if like is not None:
        return idw_grid(pts, like.resolution_m, x0=like.x0, y0=like.y0, shape=like.shape,
                        radius_cells=radius_cells)
    if not np.isfinite(pts).all(axis=1).any():
        raise ValueError("cannot fuse an empty point cloud without a reference grid (like=)")
    return idw_grid(pts, resolution_m, radius_cells=radius_cells)


def fuse_cloud(cloud: SubmapCloud, like: Grid, *, radius_cells: float = 1.0,
               band_points: int | None = None) -> Grid:
    """``fuse_points`` of a merged cloud given submap by submap, on ``like``'s lattice, a
    band of rows at a time: each band's rows from the submaps reaching them (the points
    in their order), so the DEM is ``fuse_points(whole cloud, like=like)``'s bit for bit
    while only one band's points are in memory."""
    r, (rows, cols) = like.resolution_m, like.shape
    reach = int(np.floor(radius_cells + 0.5))
    z = np.empty((rows, cols), dtype=np.float64)
    for i0, i1 in row_bands(cloud, like.y0, r, rows, band_points):
        # generous: a point reaches rows round((y - y0)/r - 0.5) ± reach only
        y_lo, y_hi = like.y0 + (i0 - reach - 1) * r, like.y0 + (i1 + reach + 1) * r
        parts = [pts.take(keep, axis=0) for _, pts, keep in  # take: a faster row gather
                 cloud.gather(y_lo, y_hi, lambda y: (y >= y_lo) & (y <= y_hi))]
        pts = np.concatenate(parts) if parts else np.zeros((0, 3))
        del parts
        z[i0:i1] = idw_rows(pts, like.x0, like.y0, r, (i0, i1), cols, radius_cells=radius_cells)
    return Grid(z=z, x0=float(like.x0), y0=float(like.y0), resolution_m=r)


def error_grid(dem: Grid, truth_depth_fn: DepthFn) -> Grid:
    """Signed per-cell error ``DEM - truth`` (m) at cell centres; NaN where either is NaN."""
    xs, ys = dem.cell_centers()
    xx, yy = np.meshgrid(xs, ys)
    truth = np.asarray(truth_depth_fn(xx.ravel(), yy.ravel()), dtype=float).reshape(dem.shape)
    err = np.asarray(dem.z, dtype=float) - truth
    return dem.with_z(err)


def map_error(dem: Grid, truth_depth_fn: DepthFn) -> float:
    """Mean |depth error| (m) over the DEM's covered cells with a finite truth; NaN if none."""
    return mean_abs_error(error_grid(dem, truth_depth_fn))


def mean_abs_error(error: Grid) -> float:
    """Mean |value| (m) over the finite cells of an error grid; NaN if none."""
    err = error.z
    ok = np.isfinite(err)
    return float(np.mean(np.abs(err[ok]))) if ok.any() else float("nan")


def map_coverage(dem: Grid, surveyed: Grid | np.ndarray) -> float:
    """Covered fraction of the surveyed area (0–1; NaN if the surveyed area is empty).

    ``surveyed`` is the true-pose DEM (its covered cells are the surveyed area; it may
    have another extent or resolution than ``dem``) or a boolean mask of ``dem``'s shape.
    A surveyed cell counts as covered when its centre lies in a covered cell of ``dem``."""
    if isinstance(surveyed, Grid):
        mask = surveyed.valid
        xs, ys = surveyed.cell_centers()
        cx, cy = np.meshgrid(xs, ys)
        covered = _covered_at(dem, cx[mask], cy[mask])
        n = int(mask.sum())
        return float(covered.sum() / n) if n else float("nan")
    mask = np.asarray(surveyed, dtype=bool)
    if mask.shape != dem.shape:
        raise ValueError(f"surveyed mask shape {mask.shape} differs from the DEM's {dem.shape}")
    n = int(mask.sum())
    return float((dem.valid & mask).sum() / n) if n else float("nan")


def _covered_at(dem: Grid, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """True where the DEM cell containing (x, y) holds data (False outside the DEM)."""
    r = dem.resolution_m
    j = np.floor((x - dem.x0) / r).astype(np.int64)
    i = np.floor((y - dem.y0) / r).astype(np.int64)
    rows, cols = dem.shape
    inside = (i >= 0) & (i < rows) & (j >= 0) & (j < cols)
    out = np.zeros(x.shape, dtype=bool)
    out[inside] = dem.valid[i[inside], j[inside]]
    return out

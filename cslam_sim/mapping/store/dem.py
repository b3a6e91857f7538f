"""The map a store holds: its bathymetry grids fused at their anchor estimates, and the
slope layer for path planning (docs/store.md, "Export").

``store_dem`` moves each stored grid rigidly by its correction ``anchor ⊖ anchor_dr``
(the valid cell centres ``[x, y, depth]`` through ``se2.transform_points``) and fuses
all of them on one lattice with the project's IDW (``mapping.gridding.idw_grid``,
ID(O) paper §VII), snapped to multiples of the resolution. The search radius is
``COVER_RADIUS_CELLS`` of the stored spacing: a rigidly moved square lattice leaves
every point of the plane within √2/2 of a spacing from one of its points, so rotated
grids fuse without holes, while at zero correction each output cell sees exactly its
own source cell and the stored depths come back unchanged.

``slope_deg``: ``arctan |∇z|`` in degrees from ``np.gradient`` on the fused grid — the
traversability layer the multi-submap navigation-map paper's occupancy grid gives ground
vehicles (§3), here for vehicles that follow the seabed.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.grid import Grid
from cslam_sim.mapping.gridding import idw_grid
from cslam_sim.mapping.store.base import StoredSubmap, SubmapKey, SubmapStore, correction

COVER_RADIUS_CELLS = 0.71
"""IDW radius in stored cells: just over √2/2, the covering radius of a unit square
lattice, and under 1, the distance to the next lattice point."""


def placed_cells(grid: Grid, anchor_dr: np.ndarray, anchor: np.ndarray) -> np.ndarray:
    """(N, 3) ``[x, y, depth]`` of a grid's valid cell centres moved by the rigid
    correction ``anchor ⊖ anchor_dr`` (unmoved when the two are equal)."""
    ii, jj = np.nonzero(grid.valid)
    xs, ys = grid.cell_centers()
    pts = np.column_stack([xs[jj], ys[ii], np.asarray(grid.z[ii, jj], dtype=float)])
    if not np.array_equal(anchor, anchor_dr):
        pts = se2.transform_points(correction(anchor_dr, anchor), pts)
    return pts


def submap_cloud(sm: StoredSubmap) -> np.ndarray:
    """(N, 3) ``[x, y, depth]`` of one submap's valid cell centres placed at its anchor
    estimate."""
    return placed_cells(sm.grid, sm.anchor_dr, sm.anchor)


def store_dem(store: SubmapStore, mission: str | None = None,
              resolution_m: float | None = None, keys: list[SubmapKey] | None = None) -> Grid:
    """Fuse the store's ``bathy`` submaps (of ``mission``, or just ``keys``) at their
    anchor estimates into one DEM (depth positive down, NaN = no data): :func:`fuse_grids`
    without the count of rows left out."""
    return fuse_grids(store, mission, resolution_m, keys)[0]


def fuse_grids(store: SubmapStore, mission: str | None = None, resolution_m: float | None = None,
               keys: list[SubmapKey] | None = None) -> tuple[Grid, int]:
    """``(DEM, skipped)``: the depth grids (``bathy`` rows) fused at their anchor
    estimates, and how many rows of other products (landmarks, scans, mosaics: no depth
    grid) were left out. ``resolution_m`` defaults to the finest stored resolution.
    ``ValueError`` if there is no bathymetry cell to fuse."""
    if resolution_m is not None and not (math.isfinite(resolution_m) and resolution_m > 0):
        raise ValueError(f"resolution must be > 0, got {resolution_m}")
    chosen = store.keys(mission) if keys is None else list(keys)
    clouds: list[np.ndarray] = []
    spacings: list[float] = []
    skipped = 0
    for key in chosen:
        sm = store.get(key)
        if not sm.has_depth_grid:
            skipped += 1
            continue
        pts = submap_cloud(sm)
        if len(pts):
            clouds.append(pts)
            spacings.append(float(sm.grid.resolution_m))
    if not clouds:
        raise ValueError("no bathymetry cells to fuse"
                         + (f" ({skipped} rows of other products skipped)" if skipped else ""))
    r_out = float(resolution_m) if resolution_m is not None else min(spacings)
    radius = COVER_RADIUS_CELLS * max(1.0, max(spacings) / r_out)
    return idw_grid(np.vstack(clouds), r_out, radius_cells=radius), skipped


def slope_deg(dem: Grid) -> Grid:
    """Seabed slope in degrees, ``arctan(hypot(∂z/∂x, ∂z/∂y))`` (central differences
    inside, one-sided at the edges; NaN where a neighbour needed is NaN)."""
    z = np.asarray(dem.z, dtype=float)
    if z.shape[0] < 2 or z.shape[1] < 2:
        return dem.with_z(np.full(z.shape, np.nan))
    dz_dy, dz_dx = np.gradient(z, dem.resolution_m)
    return dem.with_z(np.degrees(np.arctan(np.hypot(dz_dx, dz_dy))))


def store_crs(store: SubmapStore) -> dict[str, Any] | None:
    """The georeferencing stored under ``meta.crs`` (JSON of the GeoTIFF writer's
    ``crs_info``), or ``None`` (local frame)."""
    text = store.get_meta("crs")
    if not text:
        return None
    try:
        info = json.loads(text)
    except ValueError:
        return None
    return info if isinstance(info, dict) else None

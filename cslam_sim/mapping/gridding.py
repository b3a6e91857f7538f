"""Inverse-distance-weighted gridding of scattered depth points (ID(O) paper §VII:
"After gridding the submap using inverse distance weighting interpolation").

Each point contributes to the cells whose centres lie within ``radius_cells`` cells of
it, with weight ``1 / (d + eps)^power`` (``d`` and ``eps = IDW_EPS_CELLS`` in cells).
Cells with no contribution are NaN. The implementation is vectorised (``np.bincount`` over a small stencil), so a 300-ping
submap (~75k points) grids in a few milliseconds; with numba loaded (or for large
inputs, ``cslam_sim.core.compiled``) a compiled loop adds the same terms in the same
order (inverse-square weights), bit for bit the same grid.
"""

from __future__ import annotations

import numpy as np

from cslam_sim.core import compiled
from cslam_sim.core.arrays import finite_rows
from cslam_sim.core.grid import Grid


def grid_bounds(xy: np.ndarray, resolution_m: float, pad_cells: int = 0) -> tuple[float, float, int, int]:
    """South-west corner snapped to multiples of the resolution, and the grid shape
    (rows, cols) covering all points."""
    r = float(resolution_m)
    x0 = np.floor(xy[:, 0].min() / r) * r - pad_cells * r
    y0 = np.floor(xy[:, 1].min() / r) * r - pad_cells * r
    cols = int(np.floor((xy[:, 0].max() - x0) / r)) + 1 + pad_cells
    rows = int(np.floor((xy[:, 1].max() - y0) / r)) + 1 + pad_cells
    return float(x0), float(y0), rows, cols


IDW_EPS_CELLS = 0.05
"""``eps`` of the weight ``1 / (d + eps)^power``, ``d`` in cells: a point at a cell's
centre weighs much, but finitely."""
IDW_CHUNK_POINTS = 1 << 18
"""Points per chunk of ``idw_grid``'s per-point arithmetic (its working memory; the sums
are the same for any chunk size)."""


def _idw_offset(pts: np.ndarray, x0: float, y0: float, r: float, rows: tuple[int, int], cols: int, di: int,
                dj: int, radius_cells: float, power: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(flat cell, w, w · depth)`` of the points' cell centre at offset ``(di, dj)`` from
    the nearest one, among the lattice rows ``rows = (i0, i1)`` (flat cells counted from
    row ``i0``); weight 0 beyond ``radius_cells`` or off those rows."""
    fj = (pts[:, 0] - x0) / r - 0.5
    fi = (pts[:, 1] - y0) / r - 0.5
    ii = np.round(fi).astype(np.int64) + di
    jj = np.round(fj).astype(np.int64) + dj
    di_f = fi - ii
    dj_f = fj - jj
    d = np.sqrt(di_f * di_f + dj_f * dj_f)
    i0, i1 = rows
    ok = (d <= radius_cells) & (ii >= i0) & (ii < i1) & (jj >= 0) & (jj < cols)
    # zero weights instead of masked copies
    t = d + IDW_EPS_CELLS
    wt = 1.0 / (t * t) if power == 2.0 else t ** -power
    wt[~ok] = 0.0
    return (np.clip(ii, i0, i1 - 1) - i0) * cols + np.clip(jj, 0, cols - 1), wt, wt * pts[:, 2]


def _idw_offset_loop(pts, x0, y0, r, i0, i1, cols, di, dj, radius_cells, part_num, part_den):
    """:func:`_idw_offset` for ``power`` 2 as one loop, each point's terms added into
    ``part_num`` / ``part_den`` in point order (what ``np.add.at`` adds; a point beyond the
    radius or off the rows adds nothing, where numpy adds a zero weight: the same sums)."""
    for k in range(pts.shape[0]):
        fj = (pts[k, 0] - x0) / r - 0.5
        fi = (pts[k, 1] - y0) / r - 0.5
        ii = np.int64(np.rint(fi)) + di
        jj = np.int64(np.rint(fj)) + dj
        di_f = fi - ii
        dj_f = fj - jj
        d = np.sqrt(di_f * di_f + dj_f * dj_f)
        if d <= radius_cells and ii >= i0 and ii < i1 and jj >= 0 and jj < cols:
            t = d + IDW_EPS_CELLS
            wt = 1.0 / (t * t)
            flat = (ii - i0) * cols + jj
            part_num[flat] += wt * pts[k, 2]
            part_den[flat] += wt


_idw_kernel = compiled.Kernel(_idw_offset_loop)


def idw_grid(
    points: np.ndarray,
    resolution_m: float,
    *,
    x0: float | None = None,
    y0: float | None = None,
    shape: tuple[int, int] | None = None,
    radius_cells: float = 1.0,
    power: float = 2.0,
) -> Grid:
    """Grid (N, 3) points ``[x, y, depth]`` by IDW onto square cells of ``resolution_m``.

    Without ``x0/y0/shape`` the grid is the snapped bounding box of the points. A cell is
    filled when at least one point lies within ``radius_cells·r`` of its centre."""
    pts = np.asarray(points, dtype=float)
    pts = finite_rows(pts)
    r = float(resolution_m)
    if x0 is None or y0 is None or shape is None:
        if len(pts) == 0:
            raise ValueError("cannot grid an empty point set without an explicit grid")
        x0, y0, rows, cols = grid_bounds(pts[:, :2], r)
    else:
        rows, cols = shape
    z = idw_rows(pts, x0, y0, r, (0, rows), cols, radius_cells=radius_cells, power=power)
    return Grid(z=z, x0=float(x0), y0=float(y0), resolution_m=r)


def idw_rows(pts: np.ndarray, x0: float, y0: float, r: float, rows: tuple[int, int], cols: int, *,
             radius_cells: float = 1.0, power: float = 2.0) -> np.ndarray:
    """(i1 - i0, cols) float64: the IDW depths of rows ``rows = (i0, i1)`` of the lattice
    with south-west corner ``(x0, y0)`` and cell ``r`` (NaN where no point reaches), from
    finite (N, 3) points ``pts``. Points that reach none of those rows add nothing, so the
    rows of a band come out as the whole grid's rows do, bit for bit, from any superset of
    the points reaching them given in the same order (``metrics.mapping.fuse_cloud``)."""
    i0, i1 = rows
    n_cells = (i1 - i0) * cols
    num = np.zeros(n_cells)
    den = np.zeros(n_cells)
    if len(pts):
        # a point can reach centre ci + di only if |di| <= radius + 0.5
        reach = int(np.floor(radius_cells + 0.5))
        n = len(pts)
        # per offset: each chunk of points' cells and weights (bounded temporaries), added
        # point by point in point order (np.add.at: the sums a bincount over all points
        # gives), then the offset's sums added to the totals
        part_num, part_den = np.empty(n_cells), np.empty(n_cells)
        fast = power == 2.0 and compiled.wanted(n)  # a compiled loop, the same sums
        for di in range(-reach, reach + 1):
            for dj in range(-reach, reach + 1):
                part_num.fill(0.0)
                part_den.fill(0.0)
                if fast:
                    _idw_kernel(pts, float(x0), float(y0), r, i0, i1, cols, di, dj,
                                float(radius_cells), part_num, part_den)
                else:
                    for start in range(0, n, IDW_CHUNK_POINTS):
                        flat, w, wz = _idw_offset(pts[start:start + IDW_CHUNK_POINTS], x0, y0, r, rows,
                                                  cols, di, dj, radius_cells, power)
                        np.add.at(part_num, flat, wz)
                        np.add.at(part_den, flat, w)
                num += part_num
                den += part_den
    with np.errstate(invalid="ignore", divide="ignore"):
        z = np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)
    return z.reshape(i1 - i0, cols)

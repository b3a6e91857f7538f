"""Roman & Singh consistency (surface-variance) error of a merged point cloud
(Roman & Singh 2005, section IV-C; docs/metrics.md).

"By locally fitting planes to small sections of the surface which have been binned in x
and y and calculating the standard deviation of the orthogonal projection errors to this
plane we get an estimate of the local error." Ideally the merged cloud has zero
thickness; misregistered submaps over sloped or rough terrain thicken it.

Definition used here:

1. Bin the points ``[x, y, depth]`` in x–y cells of side ``resolution_m`` snapped to
   multiples of the resolution (cell ``(⌊y/r⌋, ⌊x/r⌋)``), so every map of a run uses the
   same bins whatever its extent.
2. Keep the bins that hold points of **at least two submaps** and at least
   ``min_points`` (default 3) points — where registration can be judged at all.
3. In each kept bin fit a plane by total least squares (orthogonal regression): the
   plane passes through the centroid and its normal is the eigenvector of the smallest
   eigenvalue ``λ_min`` of the 3×3 point covariance. The orthogonal residuals have mean
   zero, so their (population, ddof = 0) standard deviation is ``sqrt(λ_min)``.
4. The error is the mean of the per-bin standard deviations, metres.

The computation is vectorised: per-bin moments with ``np.bincount`` in one streaming pass
over chunks of points, accumulated about a reference point of each bin (so they stay
exact at depths of kilometres), then one batched ``np.linalg.eigvalsh`` over the kept
bins. Ten to
twenty million points take a few seconds (``benchmarks/speed/metrics_consistency.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cslam_sim.core import compiled as core_compiled
from cslam_sim.core.grid import Grid
from cslam_sim.metrics import moments_kernel
from cslam_sim.metrics.tiles import SubmapCloud, row_bands

_CHUNK_POINTS = 2_000_000
"""Points per streaming chunk: bounds the temporaries to ~100 MB whatever the cloud size."""


@dataclass(frozen=True)
class ConsistencyResult:
    """Per-bin outcome of the consistency metric."""

    error_m: float
    """Mean per-bin orthogonal-residual std over the kept bins (NaN if none qualifies)."""
    bin_errors_m: np.ndarray
    """(M,) residual std of each kept bin, metres — the histogram data."""
    bin_points: np.ndarray
    """(M,) number of points in each kept bin."""
    bin_rows: np.ndarray
    """(M,) row index (northwards) of each kept bin in ``grid``."""
    bin_cols: np.ndarray
    """(M,) column index (eastwards) of each kept bin in ``grid``."""
    x0: float
    """South-west corner of the bin lattice (a multiple of the resolution), metres."""
    y0: float
    shape: tuple[int, int]
    """(rows, cols) of the bin lattice covering all points."""
    resolution_m: float

    @property
    def n_bins(self) -> int:
        """Number of bins that qualified (≥ 2 submaps, ≥ ``min_points`` points)."""
        return int(self.bin_errors_m.size)

    def grid(self, max_cells: int = 200_000_000) -> Grid:
        """Per-bin error map: a ``Grid`` over the bounding box of the kept bins (cells on
        multiples of the resolution) with each kept bin's std, NaN elsewhere."""
        r = self.resolution_m
        if self.n_bins == 0:
            return Grid(z=np.full((1, 1), np.nan, dtype=np.float32), x0=self.x0, y0=self.y0,
                        resolution_m=r)
        i0, j0 = int(self.bin_rows.min()), int(self.bin_cols.min())
        rows = int(self.bin_rows.max()) - i0 + 1
        cols = int(self.bin_cols.max()) - j0 + 1
        if rows * cols > max_cells:
            raise ValueError(f"consistency map of {rows} x {cols} cells is too large; use "
                             "bin_rows/bin_cols/bin_errors_m instead")
        z = np.full((rows, cols), np.nan, dtype=np.float32)
        z[self.bin_rows - i0, self.bin_cols - j0] = self.bin_errors_m
        return Grid(z=z, x0=self.x0 + j0 * r, y0=self.y0 + i0 * r, resolution_m=r)


def consistency_error(
    points_xyz: np.ndarray,
    submap_ids: np.ndarray,
    resolution_m: float,
    *,
    return_map: bool = False,
    min_points: int = 3,
) -> float | tuple[float, Grid]:
    """Roman & Singh consistency error (m) of a merged cloud; see the module docstring.

    ``points_xyz`` is (N, 3) ``[x, y, depth]`` in the world frame, ``submap_ids`` (N,)
    says which submap each point came from (any integer or hashable dtype; integers are
    fastest). Returns ``nan`` when no bin qualifies (``jsonsafe`` writes it as null).
    With ``return_map`` also returns the per-bin error ``Grid`` (NaN elsewhere; it spans
    the kept bins' bounding box)."""
    result = consistency_bins(points_xyz, submap_ids, resolution_m, min_points=min_points)
    if return_map:
        return result.error_m, result.grid()
    return result.error_m


def consistency_bins(
    points_xyz: np.ndarray,
    submap_ids: np.ndarray,
    resolution_m: float,
    *,
    min_points: int = 3,
    chunk_points: int = _CHUNK_POINTS,
) -> ConsistencyResult:
    """Full per-bin result of the consistency metric (histogram data and error map)."""
    pts, codes = clean_point_inputs(points_xyz, submap_ids)
    r = float(resolution_m)
    if not r > 0:
        raise ValueError("resolution_m must be > 0")
    if min_points < 3:
        raise ValueError("min_points must be >= 3 (a plane needs three points)")
    if len(pts) == 0:
        return _empty_result(r)
    xyz = [pts[:, k] for k in range(3)]  # column views: read chunk by chunk below
    occupied, bins, (rows, cols), (col0, row0) = _bin_points(xyz[0], xyz[1], r, chunk_points)
    count, mixed, scatter = _bin_moments(xyz, codes, bins, len(occupied), _chunks(len(bins), chunk_points))
    kept = _kept_bins(count, mixed, scatter, occupied, min_points)
    return _assemble([kept], r, (rows, cols), (col0, row0))


def consistency_bins_banded(
    cloud: SubmapCloud,
    resolution_m: float,
    *,
    min_points: int = 3,
    chunk_points: int = _CHUNK_POINTS,
    band_points: int | None = None,
) -> ConsistencyResult:
    """:func:`consistency_bins` of a merged cloud given submap by submap
    (``metrics.tiles.SubmapCloud``), a band of bin rows at a time, holding one band's
    points: bit for bit the whole-array result. Each band's bins get the same points in
    the same order, and their sums are split where the whole-array pass splits its
    chunks of ``chunk_points`` points (a chunk's partial sum of a bin, then the partial
    sums in chunk order), so every bin's moments, its plane fit and the mean over the
    kept bins (in lattice order) come out the same."""
    r = float(resolution_m)
    if not r > 0:
        raise ValueError("resolution_m must be > 0")
    if min_points < 3:
        raise ValueError("min_points must be >= 3 (a plane needs three points)")
    if cloud.n_points == 0:
        return _empty_result(r)
    x_min, x_max, y_min, y_max = cloud.bbox()
    # the lattice of _bin_points: the extreme cells are those of the extreme coordinates
    col0, row0 = int(np.floor(x_min / r)), int(np.floor(y_min / r))
    cols = int(np.floor(x_max / r)) - col0 + 1
    rows = int(np.floor(y_max / r)) - row0 + 1
    offsets = cloud.offsets
    kept = []
    for i0, i1 in row_bands(cloud, row0 * r, r, rows, band_points):
        y_lo, y_hi = (row0 + i0 - 1) * r, (row0 + i1 + 1) * r  # generous; rows are exact below

        def in_band(y: np.ndarray, i0: int = i0, i1: int = i1) -> np.ndarray:
            frow = np.floor(np.divide(y, r)) - row0
            return (frow >= i0) & (frow < i1)

        parts, part_codes, part_index = [], [], []
        for s, pts, keep in cloud.gather(y_lo, y_hi, in_band):
            parts.append(pts.take(keep, axis=0))  # take: a faster row gather than [keep]
            part_codes.append(np.full(len(keep), cloud.ids[s], dtype=np.int64))
            part_index.append(offsets[s] + keep)  # the point's place in the merged cloud
        if not parts:
            continue
        pts = np.concatenate(parts)
        codes = np.concatenate(part_codes)
        chunk_of = np.concatenate(part_index) // max(int(chunk_points), 1)
        del parts, part_codes, part_index
        xyz = [pts[:, k] for k in range(3)]
        flat = _flat_bins(xyz[0], xyz[1], r, col0, row0, cols)
        occupied, bins = _number_cells(flat, (i1 - i0) * cols, base=i0 * cols)
        del flat
        # the whole-array pass's chunks, as they fall in this band (points are in order)
        cut = np.flatnonzero(np.r_[True, chunk_of[1:] != chunk_of[:-1], True])
        slices = [slice(int(a), int(b)) for a, b in zip(cut[:-1], cut[1:])]
        count, mixed, scatter = _bin_moments(xyz, codes, bins, len(occupied), slices)
        kept.append(_kept_bins(count, mixed, scatter, occupied, min_points))
    return _assemble(kept, r, (rows, cols), (col0, row0))


def _kept_bins(count: np.ndarray, mixed: np.ndarray, scatter: np.ndarray, occupied: np.ndarray,
               min_points: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(residual std, points, lattice index)`` of the bins that qualify, in lattice order."""
    kept = np.flatnonzero((count >= min_points) & mixed)
    errors = _plane_residual_std(scatter[kept] / count[kept, None, None])
    return errors, count[kept].astype(np.int64), occupied[kept]


def _assemble(parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]], r: float, shape: tuple[int, int],
              origin: tuple[int, int]) -> ConsistencyResult:
    """The result from the kept bins of consecutive parts of the lattice (in order)."""
    errors = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0)
    points = np.concatenate([p[1] for p in parts]) if parts else np.zeros(0, dtype=np.int64)
    lattice_idx = np.concatenate([p[2] for p in parts]) if parts else np.zeros(0, dtype=np.int64)
    (rows, cols), (col0, row0) = shape, origin
    return ConsistencyResult(
        error_m=float(errors.mean()) if errors.size else float("nan"),
        bin_errors_m=errors,
        bin_points=points,
        bin_rows=lattice_idx // cols,
        bin_cols=lattice_idx % cols,
        x0=col0 * r,
        y0=row0 * r,
        shape=(rows, cols),
        resolution_m=r,
    )


def clean_point_inputs(points_xyz: np.ndarray, submap_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop non-finite points; map submap ids to integer codes (equal id ⇔ equal code):
    int32 and int64 ids as they are (no copy), other ids as int64."""
    pts = np.asarray(points_xyz, dtype=float)
    ids = np.asarray(submap_ids)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points_xyz must be (N, 3), got shape {pts.shape}")
    if ids.shape != (pts.shape[0],):
        raise ValueError(f"submap_ids must be ({pts.shape[0]},), got shape {ids.shape}")
    if not np.isfinite(pts).all():
        ok = np.isfinite(pts).all(axis=1)
        pts, ids = pts[ok], ids[ok]
    if ids.dtype in (np.int32, np.int64):
        codes = ids
    elif np.issubdtype(ids.dtype, np.integer) or ids.dtype == bool:
        codes = ids.astype(np.int64)
    else:
        codes = np.unique(ids, return_inverse=True)[1].astype(np.int64).ravel()
    return pts, codes


def _bin_points(
    x: np.ndarray, y: np.ndarray, r: float, chunk: int = 1 << 20
) -> tuple[np.ndarray, np.ndarray, tuple[int, int], tuple[int, int]]:
    """Snap points to the lattice of cells ``(⌊y/r⌋, ⌊x/r⌋)`` and number the occupied
    cells 0..K-1. Returns (lattice index of each occupied cell, bin of each point,
    lattice shape, lattice origin (col0, row0) in cells). Moments are held for occupied
    cells only, so a sparse cloud over a huge extent allocates nothing for empty cells."""
    # division by r > 0 and floor are monotone: the extreme cells are those of the
    # extreme coordinates
    col0, row0 = int(np.floor(x.min() / r)), int(np.floor(y.min() / r))
    cols = int(np.floor(x.max() / r)) - col0 + 1
    rows = int(np.floor(y.max() / r)) - row0 + 1
    flat = np.empty(len(x), dtype=np.int64)
    for sl in _chunks(len(x), chunk):
        flat[sl] = _flat_bins(x[sl], y[sl], r, col0, row0, cols)
    occupied, bins = _number_cells(flat, rows * cols)
    return occupied, bins, (rows, cols), (col0, row0)


def _number_cells(flat: np.ndarray, n_lattice: int, base: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(ascending lattice index of each occupied cell, its number 0..K-1 for each point) of
    points in cells ``flat`` of the lattice cells ``base .. base + n_lattice - 1``: by a
    count over the cells when they are not many more than the points, else by a sort."""
    if n_lattice <= max(8 * len(flat), 1 << 22):
        local = flat - base if base else flat
        occupied_mask = np.bincount(local, minlength=n_lattice) > 0
        renumber = np.cumsum(occupied_mask) - 1
        if len(flat) < (1 << 31):  # bin numbers as int32: the same values in half the memory
            renumber = renumber.astype(np.int32)
        return np.flatnonzero(occupied_mask) + base, renumber[local]
    occupied, inverse = np.unique(flat, return_inverse=True)
    return occupied, inverse.ravel()


def _flat_bins(x: np.ndarray, y: np.ndarray, r: float, col0: int, row0: int, cols: int) -> np.ndarray:
    """Flat lattice index ``(⌊y/r⌋ - row0)·cols + ⌊x/r⌋ - col0`` of each point (float64
    arithmetic: integer-valued floats are exact below 2**53, so one cast gives it)."""
    fcol = np.floor(np.divide(x, r))
    frow = np.floor(np.divide(y, r))
    frow -= row0
    frow *= cols
    frow += fcol
    frow -= col0
    return frow.astype(np.int64)


def _bin_moments(
    xyz: list[np.ndarray], codes: np.ndarray, bins: np.ndarray, n_bins: int, slices: list[slice],
    compiled: bool | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One streaming pass: per-bin point count, the "holds ≥ 2 submaps" flag, and the
    (K, 3, 3) centred scatter matrices Σ (p - p̄)(p - p̄)ᵀ.

    Moments are accumulated about one reference point of each bin (shifted data), so
    the values summed are bin-sized, not kilometres of depth: the cancellation in
    ``S2 - S1²/n`` then costs ~eps·(bin spread)², far below any residual of interest.
    The same reference point's submap decides "≥ 2 submaps": a bin is mixed when any of
    its points has a different submap. ``compiled``: sum with the compiled loop
    (``moments_kernel``, the same numbers) or numpy's ``bincount``; by default as
    ``cslam_sim.core.compiled.wanted`` decides."""
    ref = np.empty(n_bins, dtype=np.int64)
    for sl in slices:  # one point index per occupied bin: the last of it
        ref[bins[sl]] = np.arange(sl.start, sl.stop)
    ref_xyz = [c[ref] for c in xyz]
    ref_code = codes[ref]
    count = np.zeros(n_bins)
    mixed = np.zeros(n_bins, dtype=bool)
    s1 = np.zeros((3, n_bins))
    pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
    s2 = np.zeros((len(pairs), n_bins))
    compiled = core_compiled.wanted(len(bins)) if compiled is None else compiled
    for sl in slices:  # each slice's partial sums, added in order
        if compiled:  # the same sums in one compiled pass (moments_kernel)
            part = moments_kernel.slice_moments(xyz, codes, bins, ref_xyz, ref_code, sl, n_bins)
            count += part[0]
            mixed |= part[1]
            s1 += part[2]
            s2 += part[3]
            continue
        b = bins[sl]
        count += np.bincount(b, minlength=n_bins)
        mixed[b[codes[sl] != ref_code[b]]] = True
        d = [xyz[k][sl] - ref_xyz[k][b] for k in range(3)]
        for k in range(3):
            s1[k] += np.bincount(b, weights=d[k], minlength=n_bins)
        for p, (a, c) in enumerate(pairs):
            s2[p] += np.bincount(b, weights=d[a] * d[c], minlength=n_bins)
    scatter = np.empty((n_bins, 3, 3))
    safe_n = np.where(count > 0, count, 1.0)
    for p, (a, c) in enumerate(pairs):
        scatter[:, a, c] = s2[p] - s1[a] * s1[c] / safe_n
        scatter[:, c, a] = scatter[:, a, c]
    return count, mixed, scatter


def _chunks(n: int, chunk: int) -> list[slice]:
    return [slice(i, min(i + chunk, n)) for i in range(0, n, max(int(chunk), 1))]


def _plane_residual_std(cov: np.ndarray) -> np.ndarray:
    """Std of orthogonal residuals to the TLS plane = sqrt of the smallest eigenvalue of
    each (M, 3, 3) population covariance (eigvalsh returns ascending eigenvalues)."""
    if cov.shape[0] == 0:
        return np.zeros(0)
    lam_min = np.linalg.eigvalsh(cov)[:, 0]
    return np.sqrt(np.clip(lam_min, 0.0, None))


def _empty_result(r: float) -> ConsistencyResult:
    empty = np.zeros(0, dtype=np.int64)
    return ConsistencyResult(
        error_m=float("nan"), bin_errors_m=np.zeros(0), bin_points=empty, bin_rows=empty,
        bin_cols=empty, x0=0.0, y0=0.0, shape=(1, 1), resolution_m=r,
    )

"""Main orientation of a map block and block rotation (paper §III-A, eqs. 2–4 and 10).

Conventions (shared by the features, the Shape BoW and the ID(O) codec):

* Blocks are depth rasters indexed like :class:`cslam_sim.core.grid.Grid`: ``block[i, j]``
  with row ``i`` running **north** (+y) and column ``j`` running **east** (+x); depth is
  positive down.
* The *orientation of a cell* is the azimuth of the horizontal part of the seabed's
  upward surface normal, i.e. of the depth gradient ``(∂z/∂x, ∂z/∂y)``: the direction the
  slope *faces* / runs downhill (towards increasing depth). Angles are radians,
  counter-clockwise from +x (east), in ``[0, 2π)``. Its weight is the slope magnitude
  ``|∇z|`` (metres of depth per metre).
* The *main orientation* of a block is the peak of a 36-bin (10°) histogram of its cell
  orientations weighted by slope (each cell votes linearly into its two nearest bins),
  refined by a parabola through the peak bin and its two (circular) neighbours. A flat or all-NaN block has main orientation ``0.0``.
* ``rotate_block(b, a)`` rotates the block's content counter-clockwise by ``a`` in the ENU
  x/y plane about the block centre (a feature at azimuth φ moves to φ + a).
  **Aligning** a block means ``rotate_block(block, -theta)`` (its main orientation becomes
  ≈ 0); **restoring** means ``rotate_block(aligned, +theta)``. Cells whose source falls
  outside the block (the corners) are NaN.
"""

from __future__ import annotations

import numpy as np

from cslam_sim.core import compiled

N_BINS = 36
"""Histogram bins of the main-orientation estimate (10° each, paper §III-A)."""

_BIN_RAD = 2.0 * np.pi / N_BINS
_TWO_PI = 2.0 * np.pi


def cell_orientations(z: np.ndarray, resolution_m: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Per-cell facing azimuth (rad, CCW from +x, downslope) and slope weight ``|∇z|``.

    Works on a 2-D raster or a stack ``(..., rows, cols)``. Central differences inside,
    one-sided at the edges; cells whose gradient involves NaN get weight 0 and angle 0.
    """
    z = np.asarray(z, dtype=np.float64)
    if z.shape[-1] < 2 or z.shape[-2] < 2:
        zeros = np.zeros(z.shape)
        return zeros, zeros.copy()
    dz_dy, dz_dx = np.gradient(z, resolution_m, axis=(-2, -1))
    weight = np.hypot(dz_dx, dz_dy)
    bad = ~np.isfinite(weight)
    weight[bad] = 0.0
    dz_dx[bad] = 0.0
    dz_dy[bad] = 0.0
    azimuth = np.mod(np.arctan2(dz_dy, dz_dx), _TWO_PI)
    return azimuth, weight


def _peak_angles(hist: np.ndarray) -> np.ndarray:
    """Parabolic refinement of the peak of each (N, 36) circular histogram -> (N,) rad."""
    n = hist.shape[0]
    k = np.argmax(hist, axis=1)
    rows = np.arange(n)
    h_c = hist[rows, k]
    h_l = hist[rows, (k - 1) % N_BINS]
    h_r = hist[rows, (k + 1) % N_BINS]
    denom = h_l - 2.0 * h_c + h_r
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(denom < 0.0, 0.5 * (h_l - h_r) / denom, 0.0)
    offset = np.clip(offset, -0.5, 0.5)
    angle = np.mod((k + 0.5 + offset) * _BIN_RAD, _TWO_PI)
    return np.where(h_c > 0.0, angle, 0.0)


def main_orientations(
    blocks: np.ndarray, resolution_m: float = 1.0, *, mask: np.ndarray | None = None
) -> np.ndarray:
    """Main orientation (rad in ``[0, 2π)``) of every block of an ``(N, J, J)`` stack.

    ``mask`` (optional ``(J, J)`` bool) restricts the histogram to some cells, e.g. a disc
    so the estimate is rotation invariant; gradients still use the whole block."""
    blocks = np.asarray(blocks, dtype=np.float64)
    if blocks.ndim != 3:
        raise ValueError(f"blocks must be (N, J, J), got shape {blocks.shape}")
    n = blocks.shape[0]
    if n == 0:
        return np.zeros(0)
    azimuth, weight = cell_orientations(blocks, resolution_m)
    if mask is not None:
        keep = np.asarray(mask, dtype=bool).ravel()
        return orientations_from_cells(azimuth.reshape(n, -1)[:, keep], weight.reshape(n, -1)[:, keep])
    return orientations_from_cells(azimuth.reshape(n, -1), weight.reshape(n, -1))


def orientations_from_cells(azimuth: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """Main orientation of each row of ``(N, K)`` cell azimuths (rad) and slope weights."""
    n = azimuth.shape[0]
    if n == 0:
        return np.zeros(0)
    # Soft (linear) voting between the two nearest bin centres, so a single-slope block
    # is located to ~1-2 deg instead of the bin width.
    u = azimuth / _BIN_RAD - 0.5
    lower = np.floor(u)
    frac = u - lower
    lower_bin = lower.astype(np.int64) % N_BINS
    upper_bin = (lower_bin + 1) % N_BINS
    offset = N_BINS * np.arange(n)[:, None]
    index = np.concatenate([(lower_bin + offset).ravel(), (upper_bin + offset).ravel()])
    votes = np.concatenate([(weight * (1.0 - frac)).ravel(), (weight * frac).ravel()])
    hist = np.bincount(index, weights=votes, minlength=n * N_BINS)
    return _peak_angles(hist.reshape(n, N_BINS))


def main_orientation(block: np.ndarray, resolution_m: float = 1.0) -> float:
    """Main orientation (rad in ``[0, 2π)``) of one 2-D block; flat / all-NaN -> 0.0."""
    block = np.asarray(block, dtype=np.float64)
    if block.ndim != 2:
        raise ValueError(f"block must be 2-D, got shape {block.shape}")
    return float(main_orientations(block[None], resolution_m)[0])


def _source_coords(
    shape: tuple[int, int], angles: np.ndarray, out_shape: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """Fractional source (row, col) of every output cell for each angle: (N, R', C') each.
    The output window is centred on the source block's centre."""
    rows, cols = shape
    ci = (rows - 1) / 2.0
    cj = (cols - 1) / 2.0
    dy, dx = _window_offsets(out_shape)
    dy, dx = dy[:, None], dx[None, :]  # rows run north: +y
    c = np.cos(angles)[:, None, None]
    s = np.sin(angles)[:, None, None]
    # Output content at p comes from R(-a)·p in the source.
    src_x = c * dx + s * dy
    src_y = -s * dx + c * dy
    return ci + src_y, cj + src_x


def _window_offsets(out_shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Cell offsets (rows, columns) of an output window from its centre."""
    dy = np.arange(out_shape[0]) - (out_shape[0] - 1) / 2.0
    dx = np.arange(out_shape[1]) - (out_shape[1] - 1) / 2.0
    return dy, dx


def _rotate_loop(blocks, cos_a, sin_a, dy, dx, out):
    """:func:`rotate_blocks`' bilinear numpy arithmetic (``order=1``) cell by cell, in the
    same order. Its NaN-aware sums equal the plain ones when every source cell is finite
    (a zero weight's ``+ 0.0`` included), so this one loop gives both paths' numbers."""
    n, rows, cols = blocks.shape
    ci = (rows - 1) / 2.0
    cj = (cols - 1) / 2.0
    eps = 1e-6
    i_max = max(rows - 2, 0)
    j_max = max(cols - 2, 0)
    di = 1 if rows > 1 else 0
    dj = 1 if cols > 1 else 0
    for m in range(n):
        c = cos_a[m]
        s = sin_a[m]
        for r in range(dy.shape[0]):
            for q in range(dx.shape[0]):
                si = ci + (-s * dx[q] + c * dy[r])
                sj = cj + (c * dx[q] + s * dy[r])
                inside = (si >= -eps) and (si <= rows - 1 + eps) and (sj >= -eps) and (sj <= cols - 1 + eps)
                si = min(max(si, 0.0), rows - 1.0)
                sj = min(max(sj, 0.0), cols - 1.0)
                i0 = min(np.int64(si), i_max)
                j0 = min(np.int64(sj), j_max)
                fi = si - i0
                fj = sj - j0
                total, bad = _add_corner(blocks[m, i0, j0], (1 - fi) * (1 - fj), 0.0, 0.0)
                total, bad = _add_corner(blocks[m, i0, j0 + dj], (1 - fi) * fj, total, bad)
                total, bad = _add_corner(blocks[m, i0 + di, j0], fi * (1 - fj), total, bad)
                total, bad = _add_corner(blocks[m, i0 + di, j0 + dj], fi * fj, total, bad)
                out[m, r, q] = total if inside and bad < 1e-9 else np.nan


def _add_corner(v: float, w: float, total: float, bad: float) -> tuple[float, float]:
    """One corner of the NaN-aware bilinear sums: its weighted value (0 where not finite)
    added to ``total``, its weight where not finite (else 0) to ``bad``."""
    if np.isfinite(v):
        return total + w * v, bad + w * 0.0
    return total + w * 0.0, bad + w * 1.0


_rotate_kernel = compiled.Kernel(_rotate_loop, calls=(_add_corner,))


def rotate_blocks(
    blocks: np.ndarray, angles: np.ndarray, order: int = 1, *, out_size: int | None = None
) -> np.ndarray:
    """Rotate each block of an ``(N, R, C)`` stack CCW (ENU) by ``angles[n]`` radians.

    ``order`` 1 = bilinear (NaN-aware: a NaN source neighbour with non-zero weight makes
    the output NaN), 0 = nearest neighbour. Output cells whose source lies outside the
    block are NaN. ``out_size`` (optional) returns only the centred ``out_size²`` window
    of the rotated block (same centre), e.g. to crop a wide patch after rotation.
    Bilinear rotation takes a compiled loop once numba is loaded
    (``cslam_sim.core.compiled``): the same numbers.
    """
    blocks = np.asarray(blocks, dtype=np.float64)
    angles = np.asarray(angles, dtype=np.float64).reshape(-1)
    if blocks.ndim != 3 or angles.shape[0] != blocks.shape[0]:
        raise ValueError(f"need (N, R, C) blocks and N angles, got {blocks.shape}, {angles.shape}")
    if order not in (0, 1):
        raise ValueError(f"order must be 0 or 1, got {order}")
    n, rows, cols = blocks.shape
    out_shape = (rows, cols) if out_size is None else (int(out_size), int(out_size))
    if n == 0:
        return np.zeros((0, *out_shape))
    if order == 1 and compiled.wanted(n * out_shape[0] * out_shape[1]):
        dy, dx = _window_offsets(out_shape)
        out = np.empty((n, *out_shape))
        _rotate_kernel(np.ascontiguousarray(blocks), np.cos(angles), np.sin(angles), dy, dx, out)
        return out
    si, sj = _source_coords((rows, cols), angles, out_shape)
    eps = 1e-6
    inside = (si >= -eps) & (si <= rows - 1 + eps) & (sj >= -eps) & (sj <= cols - 1 + eps)
    si = np.clip(si, 0.0, rows - 1.0)
    sj = np.clip(sj, 0.0, cols - 1.0)
    flat = blocks.reshape(-1)
    base = (np.arange(n) * rows * cols)[:, None, None]
    if order == 0:
        out = flat[base + np.rint(si).astype(np.int64) * cols + np.rint(sj).astype(np.int64)]
        return np.where(inside, out, np.nan)
    i0 = np.minimum(si.astype(np.int64), max(rows - 2, 0))  # si >= 0: truncation = floor
    j0 = np.minimum(sj.astype(np.int64), max(cols - 2, 0))
    fi = si - i0
    fj = sj - j0
    k00 = base + i0 * cols + j0
    di = 1 if rows > 1 else 0
    dj = 1 if cols > 1 else 0
    corners = (k00, k00 + dj, k00 + di * cols, k00 + di * cols + dj)
    weights = ((1 - fi) * (1 - fj), (1 - fi) * fj, fi * (1 - fj), fi * fj)
    if np.isfinite(flat).all():
        total = sum(w * flat[k] for k, w in zip(corners, weights))
        return np.where(inside, total, np.nan)
    valid = np.isfinite(flat)
    filled = np.where(valid, flat, 0.0)
    total = np.zeros(si.shape)
    bad_weight = np.zeros(si.shape)
    for k, w in zip(corners, weights):
        total += w * filled[k]
        bad_weight += w * ~valid[k]
    ok = inside & (bad_weight < 1e-9)
    return np.where(ok, total, np.nan)


def rotate_block(block: np.ndarray, angle_rad: float, order: int = 1) -> np.ndarray:
    """Rotate one 2-D block CCW (ENU) by ``angle_rad`` about its centre; NaN outside."""
    block = np.asarray(block, dtype=np.float64)
    if block.ndim != 2:
        raise ValueError(f"block must be 2-D, got shape {block.shape}")
    return rotate_blocks(block[None], np.array([angle_rad]), order)[0]

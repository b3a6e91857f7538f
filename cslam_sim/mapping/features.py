"""Terrain gradient features: TSD keypoints and orientation-aligned depth-patch
descriptors, plus descriptor matching (ID(O) paper §III-A; TTT CSLAM front end §VII).

* **Keypoints** are cells where the terrain standard deviation (TSD: the standard deviation
  of depth in a sliding ``window_cells × window_cells`` window) is at least ``tsd_min_m``
  and is the maximum within ``nms_radius_cells`` (non-maximum suppression). Dense
  keypoints — a 5×5 window and suppression radius 2 — work well for registration.
* **Descriptors** are the ``J × J`` (``descriptor_cells``) depth patch around each keypoint,
  aligned to the patch's main orientation (:mod:`cslam_sim.mapping.orientation`,
  histogram taken over the inscribed disc, so it is rotation invariant). A wider patch
  is rotated and its centre cropped, so aligned descriptors have no missing corners.
  Each descriptor keeps its **shape** (aligned patch minus the centre depth, metres) and
  its **absolute depth** (the centre depth, metres, positive down).
* Keypoints whose (wider) patch holds NaN inside the disc the rotation reads are skipped,
  as are keypoints too close to the grid edge.
* **Matching**: L2 distance between shapes, Lowe's ratio test, optional mutual-nearest-
  neighbour check and optional absolute-depth gate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from pydantic import BaseModel, ConfigDict, Field, field_validator
from scipy import ndimage

from cslam_sim.core.grid import Grid
from cslam_sim.mapping.orientation import cell_orientations, orientations_from_cells, rotate_blocks


class FeatureConfig(BaseModel):
    """Parameters of terrain gradient feature extraction."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["tsd"] = Field("tsd", description="Feature detector: terrain-standard-deviation keypoints.")
    window_cells: int = Field(5, ge=3, le=31, description="Side of the sliding TSD window, cells (odd).")
    tsd_min_m: float = Field(
        0.5, ge=0.0, description="Minimum terrain standard deviation of a keypoint, metres."
    )
    nms_radius_cells: int = Field(
        2, ge=0, le=20, description="Non-maximum suppression radius, cells (square neighbourhood)."
    )
    descriptor_cells: int = Field(9, ge=3, le=31, description="Descriptor side J, cells (odd).")
    max_keypoints: int | None = Field(
        None, ge=1, description="Keep at most this many keypoints (highest TSD first); None = all."
    )

    @field_validator("window_cells", "descriptor_cells")
    @classmethod
    def _odd(cls, value: int) -> int:
        if value % 2 == 0:
            raise ValueError(f"must be odd, got {value}")
        return value


@dataclass(frozen=True)
class Features:
    """Terrain gradient features of one grid (N keypoints, descriptor side J)."""

    xy: np.ndarray
    """(N, 2) world coordinates (m) of the keypoint cell centres."""
    ij: np.ndarray
    """(N, 2) int cell indices (row, col) of the keypoints."""
    orientation: np.ndarray
    """(N,) main orientation of each descriptor, rad in [0, 2π) (orientation.py convention)."""
    shape: np.ndarray
    """(N, J*J) float32 aligned patches minus their centre depth, metres."""
    depth: np.ndarray
    """(N,) absolute centre depth, metres positive down."""
    tsd: np.ndarray
    """(N,) terrain standard deviation at the keypoint, metres."""

    def __len__(self) -> int:
        return int(self.xy.shape[0])

    @property
    def descriptor_cells(self) -> int:
        return math.isqrt(self.shape.shape[1]) if self.shape.ndim == 2 else 0

    def subset(self, index: np.ndarray) -> Features:
        return Features(
            self.xy[index], self.ij[index], self.orientation[index],
            self.shape[index], self.depth[index], self.tsd[index],
        )


def empty_features(descriptor_cells: int = 9) -> Features:
    j2 = descriptor_cells * descriptor_cells
    return Features(
        np.zeros((0, 2)), np.zeros((0, 2), dtype=np.int64), np.zeros(0),
        np.zeros((0, j2), dtype=np.float32), np.zeros(0), np.zeros(0),
    )


def terrain_std(z: np.ndarray, window_cells: int = 5, min_valid_fraction: float = 0.8) -> np.ndarray:
    """TSD map: std of the valid depths in a ``window × window`` window centred on each
    cell; NaN where fewer than ``min_valid_fraction`` of the window is valid or the
    cell itself is NaN."""
    z = np.asarray(z, dtype=np.float64)
    valid = np.isfinite(z)
    filled = np.where(valid, z, 0.0)
    ref = float(np.mean(filled[valid])) if valid.any() else 0.0
    centred = np.where(valid, filled - ref, 0.0)  # reduces cancellation in E[z²] − E[z]²
    size = window_cells
    count = ndimage.uniform_filter(valid.astype(np.float64), size, mode="constant")
    s1 = ndimage.uniform_filter(centred, size, mode="constant")
    s2 = ndimage.uniform_filter(centred * centred, size, mode="constant")
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = s1 / count
        var = s2 / count - mean * mean
    tsd = np.sqrt(np.maximum(var, 0.0))
    ok = valid & (count >= min_valid_fraction - 1e-9)
    return np.where(ok, tsd, np.nan)


def _disc(size: int, radius: float) -> np.ndarray:
    c = (size - 1) / 2.0
    yy, xx = np.mgrid[0:size, 0:size] - c
    return xx * xx + yy * yy <= radius * radius + 1e-9


def _outer_half(half: int) -> int:
    """Half-size of the patch that still covers the J×J crop after any rotation."""
    return int(np.ceil(half * np.sqrt(2.0))) + 1


def detect_keypoints(z: np.ndarray, cfg: FeatureConfig) -> tuple[np.ndarray, np.ndarray]:
    """(K, 2) int (row, col) keypoints and their TSD, highest TSD first."""
    tsd = terrain_std(z, cfg.window_cells)
    score = np.where(np.isfinite(tsd), tsd, -np.inf)
    size = 2 * cfg.nms_radius_cells + 1
    peak = ndimage.maximum_filter(score, size=size, mode="constant", cval=-np.inf)
    keep = np.isfinite(score) & (score >= cfg.tsd_min_m) & (score >= peak)
    margin = _outer_half(cfg.descriptor_cells // 2)
    keep[:margin] = False
    keep[-margin:] = False
    keep[:, :margin] = False
    keep[:, -margin:] = False
    rows, cols = np.nonzero(keep)
    values = score[rows, cols]
    order = np.argsort(-values, kind="stable")
    return np.stack([rows[order], cols[order]], axis=1), values[order]


def describe(
    z: np.ndarray, ij: np.ndarray, descriptor_cells: int, resolution_m: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Aligned descriptors at keypoints ``ij``.

    Returns ``(keep, orientation, shape, depth)``: ``keep`` flags keypoints whose patch is
    complete; the other arrays hold the kept keypoints only. Cell orientations come from
    the gradient of the whole grid (central differences: identical to the patch's own
    inside the disc), and the histogram uses the disc inscribed in the J×J patch."""
    half = descriptor_cells // 2
    outer = _outer_half(half)
    size = 2 * outer + 1
    z = np.asarray(z, dtype=np.float64)
    j2 = descriptor_cells * descriptor_cells
    if len(ij) == 0 or min(z.shape) < size:
        return np.zeros(len(ij), bool), np.zeros(0), np.zeros((0, j2), np.float32), np.zeros(0)
    windows = sliding_window_view(z, (size, size))
    patches = windows[ij[:, 0] - outer, ij[:, 1] - outer]  # (K, size, size)
    # Bilinear samples of the crop's corners reach one cell beyond them in x and y.
    read_disc = _disc(size, (half + 1) * np.sqrt(2.0))
    keep = np.isfinite(patches[:, read_disc]).all(axis=1)
    patches = patches[keep]
    kept = ij[keep]
    azimuth, weight = cell_orientations(z, resolution_m)
    dy, dx = np.nonzero(_disc(descriptor_cells, half + 0.5))
    rows = kept[:, 0:1] + (dy - half)[None, :]
    cols = kept[:, 1:2] + (dx - half)[None, :]
    theta = orientations_from_cells(azimuth[rows, cols], weight[rows, cols])
    crop = rotate_blocks(patches, -theta, out_size=descriptor_cells)
    depth = patches[:, outer, outer].copy()
    shape = (crop - depth[:, None, None]).reshape(len(depth), j2)
    # Rotation reads only inside the checked disc, so the crop is complete.
    return keep, theta, shape.astype(np.float32), depth


def extract_features(grid: Grid, cfg: FeatureConfig | None = None) -> Features:
    """Terrain gradient features of ``grid`` (NaN-aware; see the module docstring)."""
    cfg = cfg or FeatureConfig()
    ij, tsd = detect_keypoints(grid.z, cfg)
    keep, theta, shape, depth = describe(grid.z, ij, cfg.descriptor_cells, grid.resolution_m)
    ij = ij[keep]
    tsd = tsd[keep]
    if cfg.max_keypoints is not None:
        n = cfg.max_keypoints
        ij, tsd, theta, shape, depth = ij[:n], tsd[:n], theta[:n], shape[:n], depth[:n]
    r = grid.resolution_m
    xy = np.stack([grid.x0 + (ij[:, 1] + 0.5) * r, grid.y0 + (ij[:, 0] + 0.5) * r], axis=1)
    return Features(xy.astype(np.float64), ij.astype(np.int64), theta, shape, depth, tsd)


def pairwise_sq_dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(Na, Nb) float32 squared L2 distances between descriptor rows (≥ 0; ``inf`` where
    a row holds NaN)."""
    a = np.asarray(a, dtype=np.float32)
    b = np.asarray(b, dtype=np.float32)
    d = a @ b.T
    d *= -2.0
    d += (a * a).sum(1)[:, None]
    d += (b * b).sum(1)[None, :]
    np.maximum(d, 0.0, out=d)
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        d[np.isnan(d)] = np.inf
    return d


def match_features(
    a: Features,
    b: Features,
    ratio: float | None = 0.8,
    mutual: bool = True,
    use_depth: bool = False,
    *,
    depth_gate_m: float = 10.0,
) -> np.ndarray:
    """Match descriptors of ``a`` to ``b``: (M, 2) int index pairs ``[ia, ib]``.

    Nearest neighbour in shape L2 distance; kept when it passes Lowe's ratio test
    (``d1 < ratio · d2``; ``None`` disables it), when ``mutual`` also a's feature is b's
    nearest neighbour, and when ``use_depth`` the absolute depths differ by at most
    ``depth_gate_m`` (pairs outside the gate are excluded before the nearest-neighbour
    search)."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    d = pairwise_sq_dist(a.shape, b.shape)
    if use_depth:
        gate = np.abs(a.depth[:, None] - b.depth[None, :]) > depth_gate_m
        d = np.where(gate, np.inf, d)
    ia = np.arange(len(a))
    nn = np.argmin(d, axis=1)
    d1 = d[ia, nn]
    ok = np.isfinite(d1)
    if ratio is not None and len(b) > 1:
        second = np.partition(d, 1, axis=1)[:, 1]
        ok &= d1 < (ratio * ratio) * second  # squared distances
    if mutual:
        back = np.argmin(d, axis=0)
        ok &= back[nn] == ia
    return np.stack([ia[ok], nn[ok]], axis=1).astype(np.int64)


def knn_correspondences(a: Features, b: Features, k: int) -> np.ndarray:
    """Each feature of ``a`` paired with its ``k`` nearest descriptors in ``b`` (shape L2),
    best pairs first: (M, 2) index pairs. ``k == 1`` is mutual nearest neighbours."""
    if k == 1:
        return match_features(a, b, ratio=None, mutual=True)
    if len(a) == 0 or len(b) == 0:
        return np.zeros((0, 2), dtype=np.int64)
    d = pairwise_sq_dist(a.shape, b.shape)
    k = min(k, d.shape[1])
    nn = np.argpartition(d, k - 1, axis=1)[:, :k]
    ia = np.repeat(np.arange(len(a)), k)
    ib = nn.ravel()
    order = np.argsort(d[ia, ib], kind="stable")
    return np.stack([ia[order], ib[order]], axis=1).astype(np.int64)

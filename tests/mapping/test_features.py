"""Terrain gradient features (paper §III-A): keypoints, aligned descriptors, matching."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from cslam_sim.core.grid import Grid
from cslam_sim.mapping.features import (
    FeatureConfig,
    Features,
    extract_features,
    match_features,
    terrain_std,
)

RES_M = 5.0


def _surface(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """A smooth, non-repetitive synthetic seabed (depth, m)."""
    rng = np.random.default_rng(42)
    z = 100.0 + 0.02 * x
    for _ in range(25):
        k = rng.uniform(0.03, 0.15)
        a = rng.uniform(0, 2 * np.pi)
        z = z + rng.uniform(0.5, 2.5) * np.sin(k * (np.cos(a) * x + np.sin(a) * y) + rng.uniform(0, 6.3))
    return z


def _grid(x0: float, y0: float, n: int, angle: float = 0.0, centre=(0.0, 0.0), noise_m: float = 0.0,
          seed: int = 0) -> Grid:
    """Sample the surface on an n×n lattice rotated by ``angle`` about ``centre``."""
    xs = x0 + (np.arange(n) + 0.5) * RES_M
    ys = y0 + (np.arange(n) + 0.5) * RES_M
    X, Y = np.meshgrid(xs, ys)
    dx, dy = X - centre[0], Y - centre[1]
    wx = np.cos(angle) * dx - np.sin(angle) * dy + centre[0]
    wy = np.sin(angle) * dx + np.cos(angle) * dy + centre[1]
    z = _surface(wx, wy) + noise_m * np.random.default_rng(seed).normal(size=X.shape)
    return Grid(z=z, x0=x0, y0=y0, resolution_m=RES_M)


def test_terrain_std_matches_direct_computation() -> None:
    z = _grid(0, 0, 30).z
    z[3, 4] = np.nan
    tsd = terrain_std(z, 5)
    i, j = 10, 12
    assert tsd[i, j] == pytest.approx(np.std(z[i - 2:i + 3, j - 2:j + 3]), rel=1e-6)
    assert tsd[4, 5] == pytest.approx(np.nanstd(z[2:7, 3:8]), rel=1e-6)
    assert np.isnan(tsd[3, 4])
    assert np.nanmin(terrain_std(np.full((10, 10), 7.0))) == pytest.approx(0.0, abs=1e-6)


def test_keypoints_are_suppressed_maxima_above_threshold() -> None:
    grid = _grid(0, 0, 80)
    cfg = FeatureConfig(tsd_min_m=0.3)
    f = extract_features(grid, cfg)
    assert len(f) > 20
    tsd = terrain_std(grid.z, 5)
    assert np.all(f.tsd >= 0.3)
    for (i, j), s in zip(f.ij, f.tsd):
        assert s == pytest.approx(tsd[i, j])
        assert s >= np.nanmax(tsd[i - 2:i + 3, j - 2:j + 3]) - 1e-12
    # No two keypoints closer than the suppression radius (ties aside, none here).
    d = np.abs(f.ij[:, None, :] - f.ij[None, :, :]).max(axis=2) + np.eye(len(f), dtype=int) * 99
    assert d.min() > 2
    assert np.allclose(f.xy[:, 0], grid.x0 + (f.ij[:, 1] + 0.5) * RES_M)
    assert np.allclose(f.xy[:, 1], grid.y0 + (f.ij[:, 0] + 0.5) * RES_M)


def test_descriptor_keeps_shape_and_absolute_depth() -> None:
    grid = _grid(0, 0, 60)
    f = extract_features(grid)
    assert f.shape.shape == (len(f), 81)
    assert f.shape.dtype == np.float32
    assert np.all(np.isfinite(f.shape))
    assert np.allclose(f.shape[:, 40], 0.0, atol=1e-5)  # centre of the shape is 0
    assert np.allclose(f.depth, grid.z[f.ij[:, 0], f.ij[:, 1]])
    # Deeper copy of the same seabed: identical shapes, depths offset.
    deeper = extract_features(grid.with_z(grid.z + 50.0))
    assert np.array_equal(deeper.ij, f.ij)
    assert np.allclose(deeper.shape, f.shape, atol=1e-3)
    assert np.allclose(deeper.depth, f.depth + 50.0)


def test_descriptors_are_rotation_invariant() -> None:
    """A keypoint seen on a lattice rotated by 90° has (nearly) the same aligned shape."""
    n = 60
    c = (n * RES_M / 2, n * RES_M / 2)
    a = extract_features(_grid(0, 0, n))
    b = extract_features(_grid(0, 0, n, angle=np.pi / 2, centre=c))
    # Map b's keypoints to the world and pair them with a's keypoints at the same cell.
    p = b.xy - c
    world = np.stack([-p[:, 1], p[:, 0]], axis=1) + c
    d = np.linalg.norm(world[:, None, :] - a.xy[None, :, :], axis=2)
    ib, ia = np.nonzero(d < 1e-6)
    assert len(ia) > 10
    err = np.abs(a.shape[ia] - b.shape[ib]).max(axis=1)
    assert np.median(err) < 0.05 * np.abs(a.shape).max()
    dtheta = np.angle(np.exp(1j * (b.orientation[ib] + np.pi / 2 - a.orientation[ia])))
    assert np.median(np.abs(np.degrees(dtheta))) < 1.0


def test_nan_patches_are_skipped() -> None:
    grid = _grid(0, 0, 60)
    z = grid.z.copy()
    z[:, 30:] = np.nan
    f = extract_features(grid.with_z(z))
    assert len(f) > 0
    assert np.all(np.isfinite(f.shape)) and np.all(np.isfinite(f.depth))
    assert f.ij[:, 1].max() < 30 - 5  # patch must not reach the hole
    assert len(extract_features(grid.with_z(np.full((40, 40), np.nan)))) == 0
    assert len(extract_features(grid.with_z(np.full((40, 40), 30.0)))) == 0  # flat: no TSD


def test_matching_recovers_correspondences_under_shift_rotation_noise() -> None:
    a = extract_features(_grid(0, 0, 80))
    centre = (220.0, 200.0)
    angle = 0.6
    b_grid = _grid(25.0, 15.0, 80, angle=angle, centre=centre, noise_m=0.05, seed=3)
    b = extract_features(b_grid)
    pairs = match_features(a, b)
    assert len(pairs) >= 10
    p = b.xy[pairs[:, 1]] - centre
    world = np.stack([np.cos(angle) * p[:, 0] - np.sin(angle) * p[:, 1],
                      np.sin(angle) * p[:, 0] + np.cos(angle) * p[:, 1]], axis=1) + centre
    correct = np.linalg.norm(world - a.xy[pairs[:, 0]], axis=1) <= 1.5 * RES_M
    assert correct.mean() >= 0.6
    # Mutual + ratio: each index at most once.
    assert len(np.unique(pairs[:, 0])) == len(pairs) == len(np.unique(pairs[:, 1]))


def test_depth_gate_rejects_other_depths() -> None:
    grid = _grid(0, 0, 60)
    a = extract_features(grid)
    assert len(match_features(a, a)) == len(a)  # self-matching is perfect
    b = extract_features(grid.with_z(grid.z + 100.0))
    assert len(match_features(a, b, use_depth=False)) == len(a)
    assert len(match_features(a, b, use_depth=True, depth_gate_m=10.0)) == 0


def test_config_validation() -> None:
    with pytest.raises(ValidationError):
        FeatureConfig(window_cells=4)
    with pytest.raises(ValidationError):
        FeatureConfig(descriptor_cells=9, bogus=1)
    small = extract_features(_grid(0, 0, 60), FeatureConfig(max_keypoints=5))
    assert len(small) == 5
    assert np.all(np.diff(small.tsd) <= 0)


def test_scattered_holes_never_leak_into_descriptors() -> None:
    """Random NaN holes: every kept descriptor is complete, and a single bad feature
    cannot poison matching (NaN distances count as no match)."""
    grid = _grid(0, 0, 70)
    rng = np.random.default_rng(7)
    z = grid.z.copy()
    z[rng.random(z.shape) < 0.01] = np.nan
    f = extract_features(grid.with_z(z))
    assert len(f) > 0 and np.isfinite(f.shape).all()
    dense = extract_features(grid.with_z(z), FeatureConfig(nms_radius_cells=0, tsd_min_m=0.25))
    assert len(dense) > 100 and np.isfinite(dense.shape).all()
    poisoned = Features(dense.xy, dense.ij, dense.orientation, dense.shape.copy(), dense.depth, dense.tsd)
    poisoned.shape[0, 0] = np.nan
    assert len(match_features(dense, poisoned, ratio=None)) >= len(dense) - 1


def test_keypoints_whose_patches_all_hit_holes_give_empty_features() -> None:
    """TSD keypoints exist but every patch touches a hole: empty, well-shaped output."""
    grid = _grid(0, 0, 40)
    z = grid.z.copy()
    z[::4, :] = np.nan  # stripes: TSD is defined between them, no complete patch
    f = extract_features(grid.with_z(z), FeatureConfig(nms_radius_cells=0, tsd_min_m=0.0))
    assert len(f) == 0 and f.shape.shape == (0, 81)

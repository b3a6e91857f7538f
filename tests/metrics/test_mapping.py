"""Fused DEM scores (docs/outputs.md): map error vs truth, signed error grid, coverage."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.core.submap import Submap
from cslam_sim.metrics.mapping import (
    error_grid,
    fuse_points,
    map_coverage,
    map_error,
    merged_cloud,
)


def _plane(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return 120.0 + 0.2 * np.asarray(x) - 0.1 * np.asarray(y)


def test_dem_from_exact_plane_points_has_zero_error() -> None:
    """A symmetric lattice of exact plane points, gridded by IDW, recovers the plane."""
    r = 5.0
    s = np.arange(-20.0, 220.0, r / 4) + r / 8  # 4 points per cell, symmetric about centres
    xx, yy = np.meshgrid(s, s)
    pts = np.column_stack([xx.ravel(), yy.ravel(), _plane(xx.ravel(), yy.ravel())])
    like = Grid(z=np.zeros((40, 40)), x0=0.0, y0=0.0, resolution_m=r)
    dem = fuse_points(pts, r, like=like)
    assert dem.valid.all()
    assert map_error(dem, _plane) < 1e-9


def test_dem_from_random_plane_points_is_close() -> None:
    """Random dense exact points: error limited by the IDW centroid offset, small."""
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 200, (40000, 2))
    pts = np.column_stack([xy, _plane(xy[:, 0], xy[:, 1])])
    dem = fuse_points(pts, 5.0)
    assert dem.x0 == 0.0 and dem.y0 == 0.0
    assert map_error(dem, _plane) < 0.05


def test_error_grid_is_signed_and_map_error_is_mean_abs() -> None:
    z = np.full((2, 4), 10.0)
    z[0, 0] = np.nan
    z[1, :] = 12.0
    dem = Grid(z=z, x0=0.0, y0=0.0, resolution_m=1.0)
    truth = lambda x, y: np.full(np.shape(x), 11.0)  # noqa: E731
    err = error_grid(dem, truth)
    assert np.isnan(err.z[0, 0])
    assert np.allclose(err.z[0, 1:], -1.0) and np.allclose(err.z[1, :], 1.0)
    assert map_error(dem, truth) == pytest.approx(1.0)
    # truth NaN (outside the terrain) is left out, not counted as zero error
    holes = lambda x, y: np.where(np.asarray(x) < 2, np.nan, 12.0)  # noqa: E731
    assert map_error(dem, holes) == pytest.approx((2 * 2.0 + 0.0 * 2) / 4)


def test_coverage_against_true_pose_map() -> None:
    """Coverage counts surveyed (true-pose) cells covered by the DEM, across extents."""
    surveyed = Grid(z=np.ones((10, 10)), x0=0.0, y0=0.0, resolution_m=5.0)
    assert map_coverage(surveyed, surveyed) == 1.0
    half = surveyed.z.copy()
    half[:, 5:] = np.nan
    assert map_coverage(surveyed.with_z(half), surveyed) == pytest.approx(0.5)
    # a DEM shifted 25 m east on its own lattice covers the eastern half only
    shifted = Grid(z=np.ones((10, 10)), x0=25.0, y0=0.0, resolution_m=5.0)
    assert map_coverage(shifted, surveyed) == pytest.approx(0.5)
    # a boolean mask of the DEM's own shape
    mask = np.zeros((10, 10), dtype=bool)
    mask[:2] = True
    assert map_coverage(surveyed.with_z(half), mask) == pytest.approx(0.5)
    assert np.isnan(map_coverage(surveyed, np.zeros((10, 10), dtype=bool)))


def _submap(vehicle: str, index: int, anchor_dr, pts) -> Submap:
    grid = Grid(z=np.zeros((1, 1)), x0=0.0, y0=0.0, resolution_m=1.0)
    return Submap(
        vehicle=vehicle, index=index, t_start_s=0.0, t_end_s=1.0,
        points_anchor=np.asarray(pts, dtype=float), ping_times_s=np.zeros(1),
        ping_poses_rel=np.zeros((1, 3)), point_ping=np.zeros(len(pts), dtype=int),
        anchor_dr=np.asarray(anchor_dr, dtype=float), anchor_cov=np.eye(3), grid=grid,
    )


def test_merged_cloud_places_submaps_rigidly() -> None:
    """Points move with the chosen anchor; ids index the submap list; unknown keys dropped."""
    pts = [[1.0, 0.0, 50.0], [0.0, 2.0, 51.0]]
    a = _submap("auv1", 0, [10.0, 0.0, 0.0], pts)
    b = _submap("auv2", 0, [0.0, 5.0, 0.0], pts[:1])
    true_anchors = {a.key: np.array([12.0, 0.0, np.pi / 2]), b.key: np.array([0.0, 5.0, 0.0])}
    cloud, ids = merged_cloud([a, b])
    assert ids.tolist() == [0, 0, 1]
    assert np.allclose(cloud[0], [11.0, 0.0, 50.0]) and np.allclose(cloud[2], [1.0, 5.0, 50.0])
    true_cloud, _ = merged_cloud([a, b], true_anchors)
    assert np.allclose(true_cloud[:2], [[12.0, 1.0, 50.0], [10.0, 0.0, 51.0]])
    est, est_ids = merged_cloud([a, b], {("auv2", 0): np.array([1.0, 1.0, 0.0])})
    assert est_ids.tolist() == [1] and np.allclose(est, [[2.0, 1.0, 50.0]])
    with pytest.raises(ValueError):
        merged_cloud([a], "bogus")

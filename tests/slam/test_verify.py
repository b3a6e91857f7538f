"""Overlap-MSE verification of registered submap grids, its Gauss-Newton refinement and
the loop-closure covariance."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.core.se2 import between, compose, inverse, transform_points
from cslam_sim.slam.verify import (
    VerifyConfig,
    detrended_std,
    relative_pose_covariance,
    verify_alignment,
)
from cslam_sim.world.terrain import build_terrain

CELL_M = 5.0


@pytest.fixture(scope="module")
def terrain():
    return build_terrain({"kind": "fractal", "extent_m": [1500, 1500], "seed": 8},
                         np.random.default_rng(0))


def _grid(terrain, frame: np.ndarray, x0: float, y0: float, n: int, rng, dz: float = 0.0,
          noise: float = 0.2) -> Grid:
    c = (np.arange(n) + 0.5) * CELL_M
    gx, gy = np.meshgrid(x0 + c, y0 + c)
    w = transform_points(frame, np.column_stack([gx.ravel(), gy.ravel()]))
    z = terrain.depth(w[:, 0], w[:, 1]).reshape(n, n)
    return Grid(z + rng.normal(0, noise, z.shape) - dz, x0, y0, CELL_M)


@pytest.fixture(scope="module")
def pair(terrain):
    """dst: world crop; src: a crop in a frame off by ``pose`` (about the world origin)."""
    rng = np.random.default_rng(1)
    pose = np.array([40.0, -25.0, np.radians(12.0)])
    dst = _grid(terrain, np.zeros(3), 500.0, 500.0, 70, rng)
    centre = transform_points(inverse(pose), np.array([[740.0, 700.0]]))[0]
    src = _grid(terrain, pose, centre[0] - 175.0, centre[1] - 175.0, 70, rng, dz=1.5)
    return src, dst, pose, 1.5


def test_true_pose_is_accepted_with_noise_level_rmse(pair) -> None:
    """At the true transform the RMSE is near the two grids' noise (0.2 m each) and the
    pair is accepted; the refinement stays put."""
    src, dst, pose, dz = pair
    v = verify_alignment(src, dst, pose, dz)
    assert v.accepted, v.reason
    assert v.rmse_m < 0.6 and abs(v.bias_m) < 0.1
    assert 0.3 < v.overlap_fraction < 0.9 and v.overlap_cells > 1000
    assert np.allclose(v.pose, pose, atol=[0.5, 0.5, np.radians(0.1)])


def test_wrong_pose_is_refused_without_refinement(pair) -> None:
    """Two cells or 3° off, the unrefined MSE is above the threshold."""
    src, dst, pose, dz = pair
    cfg = VerifyConfig(refine_iterations=0)
    for delta in ([10.0, 0.0, 0.0], [0.0, 0.0, np.radians(3.0)]):
        v = verify_alignment(src, dst, pose + np.array(delta), dz, cfg)
        assert not v.accepted and "MSE" in v.reason


def test_refinement_recovers_a_cell_level_error(pair) -> None:
    """From 1.5 cells, 1.5° and 1 m depth off (what cell-centre keypoints give), the
    Gauss-Newton refinement reaches the truth to a fraction of a cell."""
    src, dst, pose, dz = pair
    start = pose + np.array([7.0, -5.0, np.radians(1.5)])
    v = verify_alignment(src, dst, start, dz + 1.0)
    assert v.accepted
    c = np.array([[src.x0 + src.width_m / 2, src.y0 + src.height_m / 2]])
    err = np.linalg.norm(transform_points(v.pose, c) - transform_points(pose, c))
    assert err < 0.5 and abs(v.pose[2] - pose[2]) < np.radians(0.2) and abs(v.dz - dz) < 0.1


def test_no_overlap_and_flat_overlap_are_refused(terrain, pair) -> None:
    """A transform moving the source off the destination, or a flat seabed, is refused
    with the reason named."""
    src, dst, pose, dz = pair
    v = verify_alignment(src, dst, pose + np.array([3000.0, 0.0, 0.0]), dz)
    assert not v.accepted and "overlap" in v.reason and np.isnan(v.mse_m2)
    flat = build_terrain({"kind": "plane", "extent_m": [1500, 1500], "slope_deg": 5.0},
                         np.random.default_rng(0))
    rng = np.random.default_rng(2)
    a = _grid(flat, np.zeros(3), 500.0, 500.0, 60, rng)
    b = _grid(flat, np.zeros(3), 600.0, 520.0, 60, rng)
    v = verify_alignment(b, a, np.zeros(3), 0.0)
    assert not v.accepted and "flat" in v.reason


def test_detrended_std_ignores_planes() -> None:
    """A tilted plane has zero detrended relief; added bumps are measured."""
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 300, (500, 2))
    plane = 3.0 + 0.1 * xy[:, 0] - 0.05 * xy[:, 1]
    assert detrended_std(xy, plane) < 1e-9
    bumps = rng.normal(0, 2.0, 500)
    assert abs(detrended_std(xy, plane + bumps) - 2.0) < 0.2


def test_covariance_is_floored_psd_and_shrinks_with_relief(terrain) -> None:
    """The covariance is symmetric positive definite, not below the floors, and smaller on
    rougher terrain than on gentler terrain (same grids, relief scaled by 1/4)."""
    rng = np.random.default_rng(3)
    dst = _grid(terrain, np.zeros(3), 400.0, 400.0, 60, rng, noise=0.1)
    src = _grid(terrain, np.zeros(3), 500.0, 450.0, 60, rng, noise=0.1)
    cfg = VerifyConfig(refine_iterations=0, min_sigma_xy_m=0.01, min_sigma_yaw_deg=0.001)
    rough = verify_alignment(src, dst, np.zeros(3), 0.0, cfg)
    mean = np.nanmean(dst.z)
    gentle = verify_alignment(src.with_z(mean + (src.z - mean) / 4),
                              dst.with_z(mean + (dst.z - mean) / 4), np.zeros(3), 0.0, cfg)
    for cov in (rough.covariance, rough.covariance_centroid):
        assert np.allclose(cov, cov.T) and np.all(np.linalg.eigvalsh(cov) > 0)
    assert np.all(np.diag(rough.covariance_centroid) < np.diag(gentle.covariance_centroid))
    floored = verify_alignment(src, dst, np.zeros(3), 0.0, VerifyConfig(refine_iterations=0))
    d = np.diag(floored.covariance_centroid)
    assert d[0] >= 0.25 and d[1] >= 0.25 and d[2] >= np.radians(0.2) ** 2


def test_relative_pose_covariance_maps_to_anchor_frames() -> None:
    """With the registration ``T``, the measurement is ``A_dst⁻¹ ⊕ T ⊕ A_src``; for a
    pure yaw covariance the yaw variance is unchanged, and it is symmetric PSD."""
    t = np.array([3.0, -2.0, 0.05])
    a_src = np.array([400.0, 300.0, 0.4])
    a_dst = np.array([420.0, 310.0, -1.0])
    cov = np.diag([0.5, 0.5, 1e-4])
    z, cov_z = relative_pose_covariance(t, cov, a_src, a_dst)
    assert np.allclose(z, between(a_dst, compose(t, a_src)))
    assert np.allclose(cov_z, cov_z.T) and np.all(np.linalg.eigvalsh(cov_z) > 0)
    assert cov_z[2, 2] == pytest.approx(1e-4, rel=1e-4)
    _, cov_yaw = relative_pose_covariance(t, np.diag([0.0, 0.0, 1e-4]), a_src, a_dst)
    assert cov_yaw[2, 2] == pytest.approx(1e-4, rel=1e-4)


def test_direction_invariant_seabed_is_refused_as_ambiguous() -> None:
    """Straight sine ridges (5 m amplitude: plenty of relief) slide along their crests: a
    pose 20 m off along the crests has a noise-level MSE, yet it is refused by the
    distinctiveness check (and would be accepted without it)."""
    ridges = build_terrain({"kind": "sine", "extent_m": [1500, 1500], "wavelength_m": 150.0,
                            "amplitude_m": 5.0, "direction_deg": 0.0},
                           np.random.default_rng(0))
    rng = np.random.default_rng(4)
    dst = _grid(ridges, np.zeros(3), 500.0, 500.0, 60, rng)
    src = _grid(ridges, np.zeros(3), 560.0, 540.0, 60, rng)
    off_along_crests = np.array([0.0, 20.0, 0.0])  # crests run north (wave vector east)
    blind = verify_alignment(src, dst, off_along_crests, 0.0,
                             VerifyConfig(min_distinctiveness=0.0, refine_iterations=0))
    assert blind.accepted and blind.rmse_m < 0.5
    v = verify_alignment(src, dst, off_along_crests, 0.0)
    assert not v.accepted and "ambiguous" in v.reason and v.distinctiveness < 2.0
    truth = verify_alignment(src, dst, np.zeros(3), 0.0)
    assert not truth.accepted  # the true pose is just as ambiguous on such a seabed

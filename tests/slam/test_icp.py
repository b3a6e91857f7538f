"""Roman & Singh baseline: 2-D correlation coarse shift + point-to-plane ICP."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.se2 import inverse, transform_points, wrap_angle
from cslam_sim.errors import ConfigError
from cslam_sim.slam.icp import IcpConfig, correlation_shift, register_icp
from cslam_sim.world.terrain import build_terrain

TRUE_POSE = np.array([30.0, -20.0, np.radians(10.0)])
TRUE_DZ = 1.5


@pytest.fixture(scope="module")
def clouds():
    """dst: world points; src: an overlapping patch expressed in a frame off by TRUE_POSE,
    depths offset by TRUE_DZ; both with 0.2 m depth noise (MBES-like density)."""
    terrain = build_terrain({"kind": "fractal", "extent_m": [1500, 1500], "seed": 8},
                            np.random.default_rng(0))
    rng = np.random.default_rng(1)
    dst_xy = rng.uniform(500, 850, (25000, 2))
    dst = np.column_stack([dst_xy, terrain.depth(dst_xy[:, 0], dst_xy[:, 1])
                           + rng.normal(0, 0.2, 25000)])
    world = rng.uniform(600, 950, (25000, 2))
    src_xy = transform_points(inverse(TRUE_POSE), world)
    src = np.column_stack([src_xy, terrain.depth(world[:, 0], world[:, 1])
                           + rng.normal(0, 0.2, 25000) - TRUE_DZ])
    return src, dst


def _errors(pose: np.ndarray, src: np.ndarray) -> tuple[float, float]:
    c = src[:, :2].mean(axis=0)[None]
    shift = float(np.linalg.norm(transform_points(pose, c) - transform_points(TRUE_POSE, c)))
    return shift, float(np.degrees(abs(wrap_angle(pose[2] - TRUE_POSE[2]))))


@pytest.mark.parametrize("offset", [[12.0, -8.0, 2.0], [40.0, 30.0, 1.0], [-25.0, 5.0, -2.5]],
                         ids=["24m-2deg", "50m-1deg", "26m-minus2.5deg"])
def test_icp_converges_from_perturbed_start(clouds, offset: list[float]) -> None:
    """From a start tens of metres and a few degrees off, correlation + ICP reaches the
    true transform to a few centimetres and 0.05°, with the depth offset."""
    src, dst = clouds
    init = TRUE_POSE + np.array([offset[0], offset[1], np.radians(offset[2])])
    res = register_icp(src, dst, init, rng=np.random.default_rng(0))
    shift, yaw = _errors(res.pose, src)
    assert res.success, res.message
    assert shift < 0.3 and yaw < 0.05 and abs(res.dz - TRUE_DZ) < 0.1
    assert res.method == "icp" and res.cost < 0.6 and res.inliers.size > 1000


def test_correlation_recovers_a_pure_shift(clouds) -> None:
    """With the yaw right and the translation 40 m off, the coarse step alone gets within
    a cell, and the depth offset within 0.5 m."""
    src, dst = clouds
    start = TRUE_POSE + np.array([-35.0, 20.0, 0.0])
    moved = src.copy()
    moved[:, :2] = transform_points(start, src[:, :2])
    shift, dz, mse, overlap = correlation_shift(moved, dst, IcpConfig())
    err = np.linalg.norm((start[:2] + shift) - TRUE_POSE[:2])
    assert err < 5.0 and abs(dz - TRUE_DZ) < 0.5 and overlap > 500 and mse < 2.0


def test_icp_alone_from_small_error(clouds) -> None:
    """Without the correlation step ICP still converges from a few metres off."""
    src, dst = clouds
    init = TRUE_POSE + np.array([3.0, -2.0, np.radians(0.5)])
    res = register_icp(src, dst, init, IcpConfig(correlation=False), np.random.default_rng(1))
    shift, yaw = _errors(res.pose, src)
    assert res.success and shift < 0.3 and yaw < 0.05


def test_icp_fails_on_non_overlapping_clouds(clouds) -> None:
    """Clouds of different places do not give a successful registration."""
    src, dst = clouds
    far = src.copy()
    far[:, 0] += 2000.0
    res = register_icp(far, dst, TRUE_POSE, rng=np.random.default_rng(0))
    assert not res.success


def test_icp_is_deterministic_and_checks_input(clouds) -> None:
    """Same generator seed, same result; malformed input raises ConfigError."""
    src, dst = clouds
    init = TRUE_POSE + np.array([10.0, 10.0, 0.01])
    a = register_icp(src, dst, init, rng=np.random.default_rng(5))
    b = register_icp(src, dst, init, rng=np.random.default_rng(5))
    assert np.array_equal(a.pose, b.pose) and a.dz == b.dz
    with pytest.raises(ConfigError):
        register_icp(src[:, :2], dst)

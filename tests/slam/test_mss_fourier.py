"""Fourier-based registration of scan images: known shifts and rotations recovered
(near 180° too), the DR gate, and a covariance that grows as the match weakens."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from cslam_sim.core import se2
from cslam_sim.mapping.ssf import ScanGrid, form_scan
from cslam_sim.sensors.mss import Mss
from cslam_sim.slam.fourier import FourierParams, register_scans, rotate_image

GRID = ScanGrid(half_width_m=3.0)
CENTRE = np.array([2.3, 1.3, 0.4])


def _static_scan(terrain, cfg, pose: np.ndarray, seed: int) -> np.ndarray:
    lines = Mss(cfg, terrain, np.random.default_rng(seed)).measure_many(np.tile(pose, (400, 1)), np.full(400, 0.75))
    return form_scan(np.array([ln.gamma_rad for ln in lines]), np.stack([ln.intensity for ln in lines]),
                     lines[0].bin_m, np.zeros((400, 3)), GRID)


def _warp(img: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Scan b of the same scene from the pose ``delta`` (in a's frame): b(q) = a(R q + t)."""
    n = img.shape[0]
    c, s = np.cos(delta[2]), np.sin(delta[2])
    m = np.array([[c, s], [-s, c]])  # R in (row = y, col = x) order
    centre = np.full(2, 0.5 * n - 0.5)
    t_px = np.array([delta[1], delta[0]]) / GRID.cell_m
    return ndimage.affine_transform(img.astype(float), m, offset=centre - m @ centre + t_px, order=3)


@pytest.fixture(scope="module")
def scan_a(mss_pool) -> np.ndarray:
    terrain, _, cfg = mss_pool
    return _static_scan(terrain, cfg, CENTRE, 1)


@pytest.mark.parametrize("delta", [[0.3, -0.2, np.deg2rad(30.0)], [-0.25, 0.1, np.deg2rad(178.0)],
                                   [0.1, 0.35, np.deg2rad(-120.0)], [0.0, 0.0, np.deg2rad(-179.5)]],
                         ids=["30deg", "178deg", "-120deg", "-179.5deg"])
def test_recovers_a_known_shift_and_rotation_of_a_rendered_scan(scan_a, delta) -> None:
    """Scan b = scan a seen from a pose ``delta`` in a's frame (warped): the registration
    returns ``delta`` within 1 cm and 0.3°, the 180° candidate scoring lower."""
    delta = np.asarray(delta)
    res = register_scans(scan_a, _warp(scan_a, delta), GRID.cell_m)
    err = se2.between(delta, res.delta)
    assert np.hypot(err[0], err[1]) < 0.01 and abs(err[2]) < np.deg2rad(0.3)
    assert res.peak > res.other_peak


@pytest.mark.parametrize("offset", [[0.45, -0.25, np.deg2rad(178.0)], [-0.5, 0.3, np.deg2rad(-75.0)],
                                    [0.2, 0.4, np.deg2rad(100.0)]], ids=["178deg", "-75deg", "100deg"])
def test_recovers_the_relative_pose_of_two_scans_taken_apart(mss_pool, scan_a, offset) -> None:
    """The sonar scanned again from another pose (its own noise, its own view of the tank,
    walls and objects seen from elsewhere): the relative pose of the two scan poses comes
    back within 2 cm and 0.5°, also when b is turned round (178°)."""
    terrain, _, cfg = mss_pool
    pose_b = se2.compose(CENTRE, np.asarray(offset))
    res = register_scans(scan_a, _static_scan(terrain, cfg, pose_b, 7), GRID.cell_m)
    err = se2.between(se2.between(CENTRE, pose_b), res.delta)
    assert np.hypot(err[0], err[1]) < 0.02 and abs(err[2]) < np.deg2rad(0.5)
    assert res.peak > res.other_peak and res.rotation_peak > 0.7


def test_dr_gate_keeps_the_rotation_near_the_prior(scan_a) -> None:
    """With a prior yaw and a 20° gate only rotations within the gate are searched: the
    true one (8° from the prior) is found, the 180° candidate is not even scored; a prior
    that is 90° off forces an answer inside its gate, whatever the images say. The same
    for the translation gate around a prior position."""
    delta = np.array([0.2, -0.1, np.deg2rad(160.0)])
    b = _warp(scan_a, delta)
    gate = FourierParams(rotation_gate_rad=np.deg2rad(20.0))
    res = register_scans(scan_a, b, GRID.cell_m, gate, prior_yaw_rad=delta[2] + np.deg2rad(8.0))
    assert abs(se2.wrap_angle(res.delta[2] - delta[2])) < np.deg2rad(0.3) and np.isnan(res.other_peak)
    wrong = register_scans(scan_a, b, GRID.cell_m, gate, prior_yaw_rad=delta[2] + np.pi / 2)
    assert abs(se2.wrap_angle(wrong.delta[2] - delta[2] - np.pi / 2)) <= np.deg2rad(20.0) + 1e-9
    assert wrong.peak < res.peak
    # the translation gate: a prior 0.1 m off finds the true shift; one 0.6 m off with a
    # 0.3 m gate keeps the shift inside its gate
    both = FourierParams(rotation_gate_rad=np.deg2rad(20.0), translation_gate_m=0.3)
    near = register_scans(scan_a, b, GRID.cell_m, both, delta[2], delta[:2] + [0.1, 0.0])
    assert np.hypot(*(near.delta[:2] - delta[:2])) < 0.01
    far = register_scans(scan_a, b, GRID.cell_m, both, delta[2], delta[:2] + [0.6, 0.0])
    assert np.hypot(*(far.delta[:2] - delta[:2] - [0.6, 0.0])) <= 0.3 + GRID.cell_m
    with pytest.raises(ValueError, match="outside the image"):
        register_scans(scan_a, b, GRID.cell_m, both, delta[2], np.array([9.0, 0.0]))


def test_covariance_is_a_tangent_frame_spd_matrix_that_grows_as_the_match_weakens(scan_a) -> None:
    """Noise on scan b lowers the translation peak and widens it: the translation
    covariance grows (the rotation's variance follows the shape of the angular correlation
    peak, which noise lowers but hardly widens: it stays between 0.5° and 3°, squared).
    The covariance is symmetric positive definite; b turned by 90° swaps the translation's
    axes, as the tangent frame of b must."""
    rng = np.random.default_rng(0)
    delta = np.array([0.1, 0.05, 0.0])
    b = _warp(scan_a, delta)
    clean = register_scans(scan_a, b + 0.01 * rng.standard_normal(b.shape), GRID.cell_m)
    noisy = register_scans(scan_a, b + 0.08 * rng.standard_normal(b.shape), GRID.cell_m)
    for res in (clean, noisy):
        assert np.allclose(res.cov, res.cov.T) and np.all(np.linalg.eigvalsh(res.cov) > 0)
    assert noisy.peak < clean.peak
    assert np.trace(noisy.cov[:2, :2]) > 1.5 * np.trace(clean.cov[:2, :2])
    assert all(np.deg2rad(0.5) < np.sqrt(r.cov[2, 2]) < np.deg2rad(3.0) for r in (clean, noisy))
    # a scene stretched along a's x: its peak is wider along x; seen from b turned by 90
    # degrees, that is b's y
    stretched = ndimage.gaussian_filter(scan_a.astype(float), sigma=(0.0, 3.0))
    straight = register_scans(stretched, stretched, GRID.cell_m)
    turned = register_scans(stretched, rotate_image(stretched, -np.pi / 2), GRID.cell_m)
    assert abs(se2.wrap_angle(turned.delta[2] - np.pi / 2)) < np.deg2rad(0.5)
    assert straight.cov[0, 0] > 2 * straight.cov[1, 1] and turned.cov[1, 1] > 2 * turned.cov[0, 0]


def test_images_must_be_equal_squares(scan_a) -> None:
    with pytest.raises(ValueError, match="equal square"):
        register_scans(scan_a, scan_a[:, :100], GRID.cell_m)

"""Orientation estimation of ID / ID(O)-N (cslam_sim.codecs.ido_orient, Algorithm 1–2):
known rotations of synthetic blocks are recovered; fixed (sent) angles are kept; the
one-matmul rotation operator equals ``orientation.rotate_blocks``."""

from __future__ import annotations

import numpy as np
from tests.codecs.conftest import smooth_surface

from cslam_sim.codecs.ido import BlockLayout, orientation_errors_deg, sample_aligned
from cslam_sim.codecs.ido_orient import (
    SearchBudget,
    estimate_orientations,
    rotation_operator,
    select_essential,
)
from cslam_sim.mapping.orientation import main_orientations, rotate_blocks

J = 9


def _exact_blocks(seed: int, nb: tuple[int, int] = (8, 8), margin: int = 3):
    """Aligned blocks of a smooth field at known angles (the codeword is exact: no VQ
    error), so Algorithm 1 should recover the angles. Returns (aligned + centre depth
    i.e. M̌_i, block_rc, depth, true angles)."""
    rows, cols = nb[0] * J, nb[1] * J
    z = smooth_surface((rows + 2 * margin, cols + 2 * margin), seed, relief_m=30.0)
    layout = BlockLayout.from_mask(np.ones((rows, cols), bool), J)
    centres = layout.centres(margin)
    half = J // 2
    blocks = np.stack([z[r - half:r + half + 1, c - half:c + half + 1] for r, c in centres])
    theta = main_orientations(blocks, 5.0)
    aligned = sample_aligned(z, centres.astype(float), theta, J)
    depth = z[centres[:, 0], centres[:, 1]]
    return aligned, layout.block_rc(), depth, theta


def test_recovers_known_rotations_of_synthetic_blocks() -> None:
    """With exact codewords the median angle error is < 2° and 90 % are within 10°."""
    errs = []
    for seed in (1, 2, 3):
        aligned, rc, depth, theta = _exact_blocks(seed)
        est = estimate_orientations(aligned, rc, (8, 8), depth)
        errs.append(orientation_errors_deg(theta, est))
    e = np.concatenate(errs)
    assert np.median(e) < 2.0
    assert np.quantile(e, 0.9) < 10.0


def test_rotated_field_rotates_estimates() -> None:
    """Blocks whose content is a pure plane at a known azimuth get that azimuth back
    (inner blocks to < 0.5°; border blocks to < 3°: the DCT-PLS coarse map has
    reflective boundaries, so near the edges it bends away from the plane)."""
    n = 16
    rc = np.stack(np.divmod(np.arange(n), 4), axis=1)
    az = np.radians(37.0)
    off = np.arange(J) - J // 2
    _dy, dx = np.meshgrid(off, off, indexing="ij")
    # the aligned shape of a plane facing az is a plane facing 0 (east)
    aligned_shape = 0.3 * dx * 5.0
    centres = rc * J + J // 2
    depth = 100 + 0.3 * 5.0 * (centres[:, 1] * np.cos(az) + centres[:, 0] * np.sin(az))
    blocks = aligned_shape[None] + depth[:, None, None]
    est = estimate_orientations(blocks, rc, (4, 4), depth)
    err = orientation_errors_deg(np.full(n, az), est)
    inner = (rc[:, 0] % 3 != 0) & (rc[:, 1] % 3 != 0)
    assert np.all(err[inner] < 0.5) and np.all(err < 3.0)


def test_fixed_angles_are_kept_and_help() -> None:
    """Fixed (sent) orientations come back unchanged; the others do at least as well on
    average as without them."""
    aligned, rc, depth, theta = _exact_blocks(4)
    fixed = np.full(theta.shape, np.nan)
    sent = np.arange(0, theta.size, 3)
    fixed[sent] = theta[sent]
    est = estimate_orientations(aligned, rc, (8, 8), depth, fixed)
    np.testing.assert_allclose(est[sent], np.mod(theta[sent], 2 * np.pi), atol=1e-12)
    free = np.setdiff1d(np.arange(theta.size), sent)
    base = estimate_orientations(aligned, rc, (8, 8), depth)
    assert orientation_errors_deg(theta[free], est[free]).mean() <= \
        orientation_errors_deg(theta[free], base[free]).mean() + 1.0


def test_estimation_is_deterministic_and_budgeted() -> None:
    aligned, rc, depth, _ = _exact_blocks(5, nb=(4, 5))
    a = estimate_orientations(aligned, rc, (4, 5), depth, budget=SearchBudget(36, 2, 3))
    b = estimate_orientations(aligned, rc, (4, 5), depth, budget=SearchBudget(36, 2, 3))
    np.testing.assert_array_equal(a, b)
    assert a.shape == (20,) and np.all((a >= 0) & (a < 2 * np.pi))


def test_rotation_operator_equals_rotate_blocks() -> None:
    rng = np.random.default_rng(0)
    blocks = rng.normal(size=(3, 11, 11))
    op, valid = rotation_operator(11, 24)
    angles = np.arange(24) * 2 * np.pi / 24
    for b in blocks:
        ref = rotate_blocks(np.repeat(b[None], 24, axis=0), angles)
        got = (op @ b.ravel()).reshape(24, 11, 11)
        got[~valid.reshape(24, 11, 11)] = np.nan
        np.testing.assert_array_equal(np.isnan(got), np.isnan(ref))
        np.testing.assert_allclose(got[~np.isnan(got)], ref[~np.isnan(ref)], atol=1e-5)


def test_select_essential_takes_the_worst() -> None:
    err = np.array([0.1, 5.0, 0.3, 5.0, 2.0, 0.0])
    np.testing.assert_array_equal(select_essential(err, 3), [1, 3, 4])
    assert select_essential(err, 0).size == 0 and select_essential(err, 99).size == 6

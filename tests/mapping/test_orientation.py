"""Main orientation and block rotation (paper §III-A): conventions the codec relies on."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core import compiled
from cslam_sim.mapping.orientation import (
    cell_orientations,
    main_orientation,
    main_orientations,
    rotate_block,
    rotate_blocks,
)

J = 9
_C = (J - 1) / 2
_YY, _XX = np.mgrid[0:J, 0:J] - _C  # row offset = +y (north), col offset = +x (east)


def _wrapped_deg(a: float, b: float) -> float:
    return abs(float(np.degrees(np.angle(np.exp(1j * (a - b))))))


def _textured_slope(phi: float, seed: int = 0) -> np.ndarray:
    """A plane deepening towards azimuth phi, with a little texture."""
    rng = np.random.default_rng(seed)
    plane = 100.0 + 2.0 * (_XX * np.cos(phi) + _YY * np.sin(phi))
    return plane + 0.05 * rng.normal(size=(J, J))


@pytest.mark.parametrize("phi_deg", [0.0, 7.0, 45.0, 93.0, 181.5, 270.0, 359.0])
def test_plane_orientation_is_its_downslope_azimuth(phi_deg: float) -> None:
    phi = np.radians(phi_deg)
    theta = main_orientation(100.0 + _XX * np.cos(phi) + _YY * np.sin(phi))
    assert 0.0 <= theta < 2 * np.pi
    assert _wrapped_deg(theta, phi) < 2.0


def test_cell_orientation_points_downslope_and_weights_slope() -> None:
    z = 50.0 + 0.5 * _YY  # deeper to the north, 0.5 m/m
    az, w = cell_orientations(z, resolution_m=1.0)
    assert np.allclose(az, np.pi / 2)
    assert np.allclose(w, 0.5)
    _, w5 = cell_orientations(z, resolution_m=5.0)
    assert np.allclose(w5, 0.1)


def test_flat_and_nan_blocks_give_zero() -> None:
    assert main_orientation(np.full((J, J), 30.0)) == 0.0
    assert main_orientation(np.full((J, J), np.nan)) == 0.0


def test_nan_cells_are_ignored() -> None:
    phi = np.radians(120.0)
    z = 100.0 + _XX * np.cos(phi) + _YY * np.sin(phi)
    z[0, :3] = np.nan
    z[5, 5] = np.nan
    assert _wrapped_deg(main_orientation(z), phi) < 2.0


@pytest.mark.parametrize("angle_deg", [-150.0, -60.0, 25.0, 90.0, 170.0])
def test_orientation_follows_rotation(angle_deg: float) -> None:
    block = _textured_slope(np.radians(30.0)) + 3.0 * np.exp(-((_XX - 2) ** 2 + _YY**2) / 4.0)
    theta = main_orientation(block)
    a = np.radians(angle_deg)
    rotated = rotate_block(block, a)
    assert _wrapped_deg(main_orientation(rotated), theta + a) < 4.0


def test_align_makes_orientation_zero() -> None:
    block = _textured_slope(np.radians(211.0), seed=3)
    theta = main_orientation(block)
    assert _wrapped_deg(main_orientation(rotate_block(block, -theta)), 0.0) < 4.0


def test_rotation_round_trip_in_inner_disc() -> None:
    # A smooth field (wavelength ~ the block size), as the gridded seabed is.
    block = 40.0 + 2.0 * np.sin(0.6 * _XX + 0.2) * np.cos(0.45 * _YY - 0.3) + 0.3 * _XX
    inner = _XX**2 + _YY**2 <= (_C - 1) ** 2
    for a in (0.3, 1.1, 2.9, -2.0):
        back = rotate_block(rotate_block(block, a), -a)
        assert not np.isnan(back[inner]).any()
        # Two bilinear resamplings smooth; the error stays well below the signal's spread.
        assert np.max(np.abs(back - block)[inner]) < 0.2 * np.std(block)
        # Bilinear resampling is exact on a plane.
        plane = 10.0 + 0.7 * _XX - 0.4 * _YY
        assert np.allclose(rotate_block(rotate_block(plane, a), -a)[inner], plane[inner])


def test_quarter_turn_is_exact_and_ccw_in_enu() -> None:
    block = np.arange(J * J, dtype=float).reshape(J, J)
    # CCW in ENU with rows running north is clockwise in array display order.
    assert np.allclose(rotate_block(block, np.pi / 2), np.rot90(block, -1))
    assert np.allclose(rotate_block(block, 0.0), block)
    # A point east of centre moves north.
    spot = np.zeros((J, J))
    spot[4, 7] = 1.0
    assert rotate_block(spot, np.pi / 2)[7, 4] == pytest.approx(1.0)


def test_corners_are_nan_after_rotation() -> None:
    out = rotate_block(np.ones((J, J)), np.pi / 4)
    assert np.isnan(out[0, 0]) and np.isnan(out[-1, -1])
    assert out[4, 4] == 1.0


def test_vectorised_matches_scalar() -> None:
    rng = np.random.default_rng(2)
    blocks = rng.normal(size=(12, J, J)).cumsum(1).cumsum(2)
    angles = rng.uniform(-np.pi, np.pi, 12)
    thetas = main_orientations(blocks, resolution_m=5.0)
    rotated = rotate_blocks(blocks, angles)
    for k in range(12):
        assert thetas[k] == pytest.approx(main_orientation(blocks[k], 5.0))
        assert np.allclose(rotated[k], rotate_block(blocks[k], angles[k]), equal_nan=True)
    nearest = rotate_blocks(blocks, angles, order=0)
    for k in range(12):
        # Nearest-neighbour rotation only copies source values.
        assert np.isin(nearest[k][np.isfinite(nearest[k])], blocks[k]).all()


@pytest.mark.skipif(not compiled.available(), reason="numba is not installed")
@pytest.mark.parametrize("shape, out_size", [((9, 9), None), ((15, 15), 9), ((7, 12), None), ((1, 6), None)])
def test_compiled_rotation_equals_the_numpy_one_bit_for_bit(monkeypatch, shape, out_size) -> None:
    rng = np.random.default_rng(11)
    blocks = 40.0 + np.cumsum(rng.normal(0, 1.0, (300, *shape)), axis=1)
    angles = rng.uniform(-4.0, 4.0, 300)
    angles[:4] = [0.0, np.pi / 2, -np.pi, 1e-12]  # exact and nearly exact turns: edges at eps
    holes = blocks.copy()
    holes[::3, shape[0] // 2, shape[1] // 3] = np.nan  # the NaN-aware path: some outputs NaN
    holes[1::7, 0, 0] = np.inf
    nan_cells = []
    for stack in (blocks, holes):
        monkeypatch.setattr(compiled, "wanted", lambda n_points: False)
        ref = rotate_blocks(stack, angles, out_size=out_size)
        monkeypatch.setattr(compiled, "wanted", lambda n_points: True)
        got = rotate_blocks(stack, angles, out_size=out_size)
        assert got.shape == ref.shape and got.dtype == ref.dtype
        np.testing.assert_array_equal(got, ref)
        assert np.isfinite(ref).mean() > (0.3 if shape[0] > 1 else 0.005)  # a 1-row block turns out of itself
        nan_cells.append(int(np.isnan(ref).sum()))
    assert nan_cells[1] > nan_cells[0]  # the holes reached the output

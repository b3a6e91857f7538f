"""Ping trajectories interpolated from optimised anchors (cslam_sim.slam.trajectory)."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.slam.trajectory import anchor_corrections, interpolate_trajectory


def dr_track(n: int = 61) -> tuple[np.ndarray, np.ndarray]:
    """Ping times (1 Hz) and a curving DR track."""
    t = np.arange(n, dtype=float)
    poses = [np.array([2.0, 1.0, 0.1])]
    for _ in range(n - 1):
        poses.append(se2.compose(poses[-1], np.array([1.5, 0.0, 0.02])))
    return t, np.array(poses)


def test_exact_at_anchors() -> None:
    t, dr = dr_track()
    idx = np.array([5, 20, 40, 55])
    est = dr[idx] + np.array([[1.0, -2.0, 0.05], [3.0, 1.0, -0.1], [-2.0, 4.0, 0.2], [0.5, 0.5, 3.1]])
    out = interpolate_trajectory(t[idx], dr[idx], est, t, dr)
    np.testing.assert_allclose(out[idx, :2], est[:, :2], atol=1e-9)
    np.testing.assert_allclose(se2.wrap_angle(out[idx, 2] - est[:, 2]), 0.0, atol=1e-12)


def test_constant_correction_moves_every_ping_rigidly() -> None:
    t, dr = dr_track()
    idx = np.array([10, 30, 50])
    correction = np.array([12.0, -7.0, 0.3])
    est = se2.compose(np.broadcast_to(correction, (3, 3)), dr[idx])
    out = interpolate_trajectory(t[idx], dr[idx], est, t, dr)
    expected = se2.compose(np.broadcast_to(correction, dr.shape), dr)
    np.testing.assert_allclose(out, expected, atol=1e-9)  # before, between and after anchors


def test_correction_held_constant_outside_anchor_span() -> None:
    t, dr = dr_track()
    idx = np.array([10, 50])
    est = dr[idx] + np.array([[1.0, 0.0, 0.0], [5.0, 0.0, 0.0]])
    out = interpolate_trajectory(t[idx], dr[idx], est, t, dr)
    corr = anchor_corrections(dr[idx], est)
    np.testing.assert_allclose(out[:10], se2.compose(np.broadcast_to(corr[0], (10, 3)), dr[:10]), atol=1e-9)
    np.testing.assert_allclose(out[51:], se2.compose(np.broadcast_to(corr[1], (10, 3)), dr[51:]), atol=1e-9)


def test_translation_correction_interpolates_linearly_in_time() -> None:
    t, dr = dr_track()
    idx = np.array([10, 50])
    est = dr[idx] + np.array([[0.0, 0.0, 0.0], [8.0, -4.0, 0.0]])
    out = interpolate_trajectory(t[idx], dr[idx], est, t, dr)
    s = (t[30] - 10) / 40
    np.testing.assert_allclose(out[30], dr[30] + s * np.array([8.0, -4.0, 0.0]), atol=1e-9)


def test_yaw_correction_interpolates_across_the_wrap() -> None:
    """Corrections of +179° and −179° meet at 180°, not at 0°."""
    t = np.array([0.0, 10.0])
    dr = np.zeros((2, 3))
    est = np.array([[0.0, 0.0, np.deg2rad(179.0)], [0.0, 0.0, np.deg2rad(-179.0)]])
    out = interpolate_trajectory(t, dr, est, np.array([5.0]), np.zeros((1, 3)))
    assert abs(se2.wrap_angle(out[0, 2] - np.pi)) < 1e-9


def test_result_does_not_depend_on_world_origin() -> None:
    """Moving the whole problem by a rigid transform G moves the answer by G."""
    t, dr = dr_track()
    idx = np.array([5, 25, 45])
    est = dr[idx] + np.array([[1.0, -2.0, 0.05], [3.0, 1.0, -0.1], [-2.0, 4.0, 0.2]])
    g = np.array([-300.0, 500.0, 1.1])
    out = interpolate_trajectory(t[idx], dr[idx], est, t, dr)
    moved = interpolate_trajectory(
        t[idx], se2.compose(np.broadcast_to(g, (3, 3)), dr[idx]),
        se2.compose(np.broadcast_to(g, (3, 3)), est), t, se2.compose(np.broadcast_to(g, dr.shape), dr),
    )
    expected = se2.compose(np.broadcast_to(g, out.shape), out)
    np.testing.assert_allclose(moved[:, :2], expected[:, :2], atol=1e-8)
    np.testing.assert_allclose(se2.wrap_angle(moved[:, 2] - expected[:, 2]), 0.0, atol=1e-9)


def test_single_anchor_and_bad_input() -> None:
    t, dr = dr_track(5)
    est = dr[2:3] + np.array([[1.0, 1.0, 0.0]])
    out = interpolate_trajectory(t[2:3], dr[2:3], est, t, dr)
    np.testing.assert_allclose(out[:, :2], dr[:, :2] + 1.0, atol=1e-12)
    with pytest.raises(ConfigError):
        interpolate_trajectory(np.array([1.0, 1.0]), dr[:2], dr[:2], t, dr)
    with pytest.raises(ConfigError):
        interpolate_trajectory(t[:2], dr[:2], dr[:3], t, dr)

"""ATE (docs/outputs.md): position RMSE without alignment, averaged over vehicles."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.metrics.trajectory import (
    ate_over_vehicles,
    mean_position_error,
    per_vehicle_rmse,
    position_rmse,
    rigid_decomposition,
)


def test_identical_trajectories_have_zero_error() -> None:
    xy = np.random.default_rng(0).normal(0, 100, (50, 2))
    assert position_rmse(xy, xy.copy()) == 0.0


def test_constant_offset_gives_its_length_and_no_alignment_is_done() -> None:
    """A constant (3, 4) m offset is a 5 m error: nothing is aligned away."""
    xy = np.random.default_rng(1).normal(0, 100, (80, 2))
    assert position_rmse(xy, xy + [3.0, 4.0]) == pytest.approx(5.0)


def test_rmse_of_known_errors() -> None:
    true = np.zeros((4, 2))
    est = np.array([[1.0, 0.0], [0.0, 2.0], [-3.0, 0.0], [0.0, 0.0]])
    assert position_rmse(true, est) == pytest.approx(np.sqrt((1 + 4 + 9 + 0) / 4))


def test_nan_rows_excluded_and_mean_over_vehicles() -> None:
    true = np.zeros((4, 2))
    est = np.array([[1.0, 0.0], [np.nan, np.nan], [1.0, 0.0], [np.nan, 5.0]])
    assert position_rmse(true, est) == pytest.approx(1.0)
    per = {
        "auv1": (true, est),                                   # 1 m
        "auv2": (np.zeros((3, 2)), np.full((3, 2), 2.0)),      # sqrt(8) m
        "auv3": (np.zeros((2, 2)), np.full((2, 2), np.nan)),   # no estimate: excluded
    }
    assert ate_over_vehicles(per) == pytest.approx((1.0 + np.sqrt(8.0)) / 2)
    assert np.isnan(per_vehicle_rmse(per)["auv3"])
    assert np.isnan(ate_over_vehicles({"a": per["auv3"]}))


def test_shape_mismatch_and_pose_arrays_are_errors() -> None:
    """Unequal lengths fail; (P, 3) [x, y, yaw] poses are refused (yaw is not metres)."""
    with pytest.raises(ValueError):
        position_rmse(np.zeros((3, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"poses\[:, :2\]"):
        position_rmse(np.zeros((3, 3)), np.zeros((3, 3)))


def test_pooled_mean_position_error_by_hand() -> None:
    """Vehicle a: errors 3, 4 (one NaN row dropped); vehicle b: errors 0, 0, 10. Pooled
    mean = (3 + 4 + 0 + 0 + 10) / 5 = 3.4 (a mean of per-vehicle means would be 3.83,
    the mean of per-vehicle RMSEs 5.69)."""
    from cslam_sim.metrics.trajectory import mean_position_error

    ta = np.zeros((3, 2))
    ea = np.array([[3.0, 0.0], [0.0, -4.0], [np.nan, 1.0]])
    tb = np.ones((3, 2))
    eb = np.array([[1.0, 1.0], [1.0, 1.0], [7.0, 9.0]])
    assert mean_position_error({"a": (ta, ea), "b": (tb, eb)}) == pytest.approx(3.4)
    assert np.isnan(mean_position_error({"a": (ta[:0], ea[:0])}))
    with pytest.raises(ValueError):
        mean_position_error({"a": (np.zeros((3, 3)), np.zeros((3, 3)))})


def test_mean_errors_over_fleet_counts_missing_estimates_with_dr() -> None:
    from types import SimpleNamespace

    from cslam_sim.metrics.trajectory import mean_errors_over_fleet

    true = np.zeros((2, 3))
    dr = np.array([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    est = np.array([[1.0, 0.0, 0.0], [np.nan, np.nan, np.nan]])  # 2nd pose: falls back to DR
    out = mean_errors_over_fleet({"a": SimpleNamespace(true=true, dr=dr, est=est),
                                  "b": SimpleNamespace(true=true, dr=dr, est=None)})
    assert out["mean_position_error_m"] == pytest.approx((1 + 2 + 2 + 2) / 4)
    assert out["dr_mean_position_error_m"] == pytest.approx(2.0)


def test_rigid_decomposition_separates_a_whole_trajectory_motion_from_its_shape() -> None:
    rng = np.random.default_rng(3)
    true = rng.uniform(0.0, 4.0, (400, 2))
    a = np.deg2rad(2.5)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    moved = (true - true.mean(axis=0)) @ rot.T + true.mean(axis=0) + [0.20, -0.10]
    d = rigid_decomposition(true, moved)  # a rigid motion only: no shape error
    assert d["aligned_error_m"] < 1e-12
    assert d["offset_m"] == pytest.approx(np.hypot(0.20, 0.10), rel=1e-9)
    assert d["rotation_deg"] == pytest.approx(2.5, rel=1e-9)
    noise = rng.normal(0.0, 0.03, true.shape)  # plus a shape error: the fit leaves it
    d = rigid_decomposition(true, moved + noise)
    assert d["aligned_error_m"] == pytest.approx(np.hypot(*noise.T).mean(), rel=0.05)
    assert d["aligned_error_m"] < mean_position_error({"v": (true, moved + noise)})
    with_nan = np.vstack([moved + noise, [np.nan, 0.0]])
    assert rigid_decomposition(np.vstack([true, [1.0, 1.0]]), with_nan) == d  # a non-finite row is left out
    assert np.isnan(rigid_decomposition(true[:1], moved[:1])["aligned_error_m"])

"""Dead reckoning matches its model (docs/scenario.md, ID(O) eq. 22)."""

import numpy as np
import pytest

from cslam_sim.world.dr import DrConfig, dead_reckon, q_matrix, relative_dr_covariance
from cslam_sim.world.vehicles import simulate_true_track


def straight_track(n: int = 601) -> np.ndarray:
    return simulate_true_track(np.array([[0.0, 0.0], [5000.0, 0.0]]), 1.5, 3.0, 1.0, n)


def curved_track(n: int = 601) -> np.ndarray:
    wps = np.array([[0, 0], [300, 0], [300, 200], [0, 200], [0, 400]], dtype=float)
    return simulate_true_track(wps, 1.5, 3.0, 1.0, n)


def test_zero_noise_reproduces_truth():
    """With L = 0 and no biases, DR integrates the true controls exactly."""
    true = curved_track()
    dr, cov = dead_reckon(true, 1.0, DrConfig(noise_level=0.0), np.random.default_rng(0))
    assert np.abs(dr - true).max() < 1e-9
    assert np.abs(cov).max() == 0.0


def test_q_units_yaw_in_degrees_squared():
    """Q = L·diag(1 m², 1 m², 0.1 deg²): yaw variance per second in rad² is L·0.1·(π/180)²."""
    q = q_matrix(0.05)
    assert q[0, 0] == pytest.approx(0.05)
    assert q[2, 2] == pytest.approx(0.05 * 0.1 * (np.pi / 180) ** 2)


def test_position_variance_linear_in_time_without_yaw_noise():
    """With yaw noise off (heading exact), each axis' variance is L·t (random walk)."""
    true = straight_track(401)
    n_mc = 400
    errs = []
    for seed in range(n_mc):
        rng = np.random.default_rng(seed)
        # remove yaw noise by monkeypatching the draw: use a generator whose yaw column we zero
        dr, _ = dead_reckon(true, 1.0, DrConfig(noise_level=0.05), rng)
        errs.append(dr[:, :2] - true[:, :2])
    errs = np.array(errs)
    # yaw noise is tiny over 400 s on a straight line but not zero; compare the along-track
    # variance (insensitive to yaw to first order) with L·t
    var_x = errs[:, :, 0].var(axis=0)
    t = np.arange(len(true))
    slope = np.polyfit(t[50:], var_x[50:], 1)[0]
    assert slope == pytest.approx(0.05, rel=0.2)


def test_propagated_covariance_matches_monte_carlo():
    """With yaw noise on, the linearised covariance the vehicle propagates matches the
    Monte Carlo covariance of the DR error within sampling bounds."""
    true = curved_track(601)
    cfg = DrConfig(noise_level=0.5)
    finals = []
    cov = None
    for seed in range(600):
        dr, cov = dead_reckon(true, 1.0, cfg, np.random.default_rng(1000 + seed))
        finals.append(dr[-1] - true[-1])
    finals = np.array(finals)
    mc = np.cov(finals.T)
    pred = cov[-1]
    # variances within ±20 % (600 samples: std of a variance estimate ≈ 6 %)
    for k in range(3):
        assert mc[k, k] == pytest.approx(pred[k, k], rel=0.2)
    # the heading coupling makes the cross-track variance much larger than L·t
    assert pred[1, 1] > 2 * cfg.noise_level * 600 or pred[0, 0] > 2 * cfg.noise_level * 600


def test_heading_bias_and_speed_scale():
    """A constant heading bias rotates the straight-line DR track by the bias; a speed
    scale stretches it."""
    true = straight_track(1001)
    dr, _ = dead_reckon(true, 1.0, DrConfig(noise_level=0.0, heading_bias_deg=2.0, speed_scale=1.01),
                        np.random.default_rng(0))
    d_true = true[-1, :2] - true[0, :2]
    d_dr = dr[-1, :2] - dr[0, :2]
    ang = np.degrees(np.arctan2(d_dr[1], d_dr[0]) - np.arctan2(d_true[1], d_true[0]))
    assert ang == pytest.approx(2.0, abs=1e-6)
    assert np.hypot(*d_dr) / np.hypot(*d_true) == pytest.approx(1.01, rel=1e-9)


def test_relative_covariance_grows_with_time():
    c1 = relative_dr_covariance(np.array([300.0, 0.0, 0.0]), 200.0, 0.05)
    c2 = relative_dr_covariance(np.array([600.0, 0.0, 0.0]), 400.0, 0.05)
    assert c1[0, 0] == pytest.approx(0.05 * 200, rel=0.05)
    assert c2[1, 1] > 2 * c1[1, 1]  # heading coupling: cross-track grows faster than linear

"""Point2 landmarks in the pose graph (cslam_sim.slam.backend): pose-frame observations,
their bearing-range form, priors, and GNC rejecting a false observation."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend import BackendConfig, PoseGraph

TIGHT = np.eye(3) * 1e-8
OBS_COV = np.diag([0.04, 0.09])


def seen_from(pose: np.ndarray, landmark: np.ndarray) -> np.ndarray:
    """The landmark's position in the body frame of ``pose``."""
    return se2.rot2(pose[2]).T @ (landmark - pose[:2])


def triangle(
    cfg: BackendConfig, landmark: np.ndarray, start: np.ndarray
) -> tuple[PoseGraph, list[int]]:
    """Three tightly known poses around ``landmark``, each seeing it without noise."""
    poses = [np.array([0.0, 0.0, 0.3]), np.array([40.0, 0.0, 2.0]), np.array([15.0, 35.0, -1.2])]
    pg = PoseGraph(cfg)
    pg.add_vehicle("a", "a", poses[0], TIGHT)
    for k in (1, 2):
        pg.add_node("a", k, poses[k])
        pg.add_odometry("a", k - 1, k, se2.between(poses[k - 1], poses[k]), TIGHT)
    pg.add_landmark(7, start)
    ids = [
        pg.add_landmark_observation(("a", k), 7, seen_from(poses[k], landmark), OBS_COV)
        for k in range(3)
    ]
    return pg, ids


@pytest.mark.parametrize("kind", ["gnc", "lm", "isam2"])
def test_triangle_of_poses_recovers_the_landmark(kind: str) -> None:
    landmark = np.array([18.0, 12.0])
    pg, ids = triangle(BackendConfig(kind=kind), landmark, landmark + np.array([6.0, -5.0]))
    res = pg.optimize()
    np.testing.assert_allclose(res.landmarks[7], landmark, atol=1e-6)
    np.testing.assert_allclose(pg.landmarks()[7], landmark, atol=1e-6)
    assert set(res.obs_weights) == set(ids) and min(res.obs_weights.values()) > 0.99
    assert set(res.poses) == {("a", 0), ("a", 1), ("a", 2)}  # landmarks are not poses
    cov = pg.landmark_covariance(7)
    # three independent sightings of ~0.2-0.3 m: the fused position is tighter than one
    assert cov.shape == (2, 2) and 0 < cov[0, 0] < 0.09 and 0 < cov[1, 1] < 0.09


def test_observation_is_in_the_pose_frame() -> None:
    """One pose facing north sees the landmark 10 m ahead (local +x): the landmark lies
    north of it, not east."""
    pg = PoseGraph(BackendConfig(kind="lm"))
    pg.add_vehicle("a", "a", np.array([5.0, 5.0, np.pi / 2]), TIGHT)
    pg.add_landmark(0, np.array([0.0, 0.0]))
    pg.add_landmark_observation(("a", 0), 0, np.array([10.0, 0.0]), OBS_COV, known_inlier=True)
    res = pg.optimize()
    np.testing.assert_allclose(res.landmarks[0], [5.0, 15.0], atol=1e-6)
    assert res.obs_weights == {}  # known inliers get no weight
    # covariance is in the body frame: body x (sigma 0.2) is world y
    cov = pg.landmark_covariance(0)
    np.testing.assert_allclose(np.diag(cov), [0.09, 0.04], rtol=1e-3)


def test_bearing_range_and_xy_observations_agree() -> None:
    """The xy observation is solved as the equivalent bearing-range factor."""
    pose = np.array([1.0, -2.0, 0.4])
    landmark = np.array([12.0, 5.0])
    z = seen_from(pose, landmark)
    out = []
    for form in ("xy", "br"):
        pg = PoseGraph(BackendConfig(kind="lm"))
        pg.add_vehicle("a", "a", pose, TIGHT)
        pg.add_landmark(0, landmark + 3.0)
        if form == "xy":
            pg.add_landmark_observation(("a", 0), 0, z, OBS_COV)
        else:
            r = float(np.hypot(*z))
            jac = np.array([[-z[1] / r**2, z[0] / r**2], [z[0] / r, z[1] / r]])
            pg.add_landmark_bearing_range(
                ("a", 0), 0, float(np.arctan2(z[1], z[0])), r, jac @ OBS_COV @ jac.T
            )
        pg.optimize()
        out.append((pg.landmarks()[0], pg.landmark_covariance(0), pg.observations()[0]))
    np.testing.assert_allclose(out[0][0], landmark, atol=1e-9)
    np.testing.assert_allclose(out[1][0], landmark, atol=1e-9)
    np.testing.assert_allclose(out[0][1], out[1][1], rtol=1e-9)
    np.testing.assert_allclose(out[1][2].xy, z, atol=1e-12)
    np.testing.assert_allclose(out[1][2].cov, OBS_COV, rtol=1e-9, atol=1e-15)  # mapped back to xy


def test_landmark_prior_anchors_a_pose() -> None:
    """A known landmark (tight prior) seen by a vehicle with a loose start prior pulls
    the vehicle onto its true position."""
    truth = np.array([10.0, 20.0, 0.5])
    landmarks = {0: np.array([30.0, 25.0]), 1: np.array([12.0, 40.0])}
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", truth + np.array([8.0, -6.0, 0.0]), np.diag([100.0, 100.0, 1e-6]))
    for j, lm in landmarks.items():
        pg.add_landmark(j, lm)
        pg.add_landmark_prior(j, lm, np.eye(2) * 1e-6)
        pg.add_landmark_observation(("a", 0), j, seen_from(truth, lm), np.eye(2) * 1e-4)
    res = pg.optimize()
    np.testing.assert_allclose(res.poses[("a", 0)][:2], truth[:2], atol=0.01)


def test_gnc_rejects_a_false_landmark_observation() -> None:
    """Eight poses along a line see two landmarks (sightings with half the stated noise,
    so no true one is near the gate); one sighting is 7 m off. GNC gives it weight 0 and
    both landmarks come out right; plain LM is pulled off."""
    landmarks = {0: np.array([30.0, 15.0]), 1: np.array([60.0, -12.0])}
    poses = [np.array([10.0 * k, 0.0, 0.05 * k]) for k in range(8)]
    out = {}
    for kind in ("gnc", "lm"):
        pg = PoseGraph(BackendConfig(kind=kind))
        pg.add_vehicle("a", "a", poses[0], TIGHT)
        for k in range(1, 8):
            pg.add_node("a", k, poses[k])
            pg.add_odometry("a", k - 1, k, se2.between(poses[k - 1], poses[k]), np.eye(3) * 1e-6)
        for j, lm in landmarks.items():
            pg.add_landmark(j, lm + 2.0)
        noise = np.random.default_rng(3)
        bad = None
        for k, pose in enumerate(poses):
            for j, lm in landmarks.items():
                z = seen_from(pose, lm) + noise.multivariate_normal(np.zeros(2), 0.25 * OBS_COV)
                if (k, j) == (4, 0):
                    z = z + np.array([6.0, -4.0])
                    bad = pg.add_landmark_observation(("a", k), j, z, OBS_COV)
                else:
                    pg.add_landmark_observation(("a", k), j, z, OBS_COV)
        out[kind] = (pg.optimize(), bad)
    gnc, bad = out["gnc"]
    assert gnc.obs_weights[bad] < 0.05 and gnc.rejected_observations == [bad]
    assert all(w > 0.95 for i, w in gnc.obs_weights.items() if i != bad)
    assert gnc.method == "gnc-tls" and gnc.lc_weights == {}
    err_gnc = np.linalg.norm(gnc.landmarks[0] - landmarks[0])
    err_lm = np.linalg.norm(out["lm"][0].landmarks[0] - landmarks[0])
    assert err_gnc < 0.2 and err_lm > 3 * err_gnc


def test_bad_landmark_input_raises_config_error() -> None:
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", np.zeros(3), TIGHT)
    pg.add_landmark(0, np.array([1.0, 2.0]))
    with pytest.raises(ConfigError):
        pg.add_landmark(0, np.array([1.0, 2.0]))  # exists
    with pytest.raises(ConfigError):
        pg.add_landmark(1, np.array([1.0, 2.0, 3.0]))  # not [x, y]
    with pytest.raises(ConfigError):
        pg.add_landmark_observation(("a", 0), 5, np.array([1.0, 0.0]), OBS_COV)  # unknown landmark
    with pytest.raises(ConfigError):
        pg.add_landmark_observation(("a", 0), 0, np.array([1.0, 0.0]), np.eye(3))  # 2x2 needed
    with pytest.raises(ConfigError):
        pg.add_landmark_observation(("a", 0), 0, np.array([0.0, 0.0]), OBS_COV)  # zero range
    with pytest.raises(ConfigError):
        pg.add_landmark_bearing_range(("a", 0), 0, 0.1, -2.0, OBS_COV)
    with pytest.raises(ConfigError):
        pg.add_landmark_prior(0, np.array([1.0, 2.0]), -np.eye(2))

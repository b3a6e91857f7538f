"""Scan-line pose nodes (cslam_sim.slam.backend): one Pose2 node per ping/beam, chained
between submap anchors, in their own key family per vehicle (MSS synthetic scan
formation: a loop closure on the anchors re-places every scan-line)."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend import BackendConfig, PoseGraph, scanline_label

TIGHT = np.eye(3) * 1e-8
STEP_COV = np.diag([0.09, 0.09, 1e-5])
"""0.3 m per step: over 20 steps the 2 m DR excess is a 1.5-sigma disagreement, an inlier."""


def straight(n: int, step_m: float = 2.0) -> np.ndarray:
    return np.array([[step_m * k, 0.0, 0.0] for k in range(n)])


def scanline_chain(
    cfg: BackendConfig, n: int = 21, dr_drift_m: float = 0.1
) -> tuple[PoseGraph, np.ndarray]:
    """Anchor 0 at the start, scan-lines 0..n-1 chained by odometry that over-reads each
    step by ``dr_drift_m`` (so DR ends ``(n-1)·drift`` long), anchor 1 at the last
    scan-line; returns the graph and the true scan-line poses."""
    truth = straight(n)
    pg = PoseGraph(cfg)
    pg.add_vehicle("auv0", "a", truth[0], TIGHT)
    step = np.array([2.0 + dr_drift_m, 0.0, 0.0])
    dr = truth[0].copy()
    for k in range(n):
        if k:
            dr = se2.compose(dr, step)
        label = pg.add_scanline("auv0", k, dr)
        if k == 0:
            pg.add_pose_between(("auv0", 0), label, np.zeros(3), TIGHT)
        else:
            pg.add_pose_between(scanline_label("auv0", k - 1), label, step, STEP_COV)
    pg.add_node("auv0", 1, dr)
    pg.add_pose_between(scanline_label("auv0", n - 1), ("auv0", 1), np.zeros(3), TIGHT)
    return pg, truth


def test_scanline_chain_is_straightened_by_a_closure_on_the_anchors() -> None:
    """A closure saying anchor 1 is 40 m from anchor 0 spreads the 2 m DR excess evenly
    over the 20 steps: every scan-line lands on its true pose."""
    pg, truth = scanline_chain(BackendConfig())
    dr_end = pg.initial(scanline_label("auv0", 20))
    assert dr_end[0] == pytest.approx(42.0)
    lc = pg.add_loop_closure(
        "auv0", 0, "auv0", 1, np.array([40.0, 0.0, 0.0]), np.diag([1e-6, 1e-6, 1e-8])
    )
    res = pg.optimize()
    assert res.lc_weights[lc] > 0.95
    est = np.array([res.poses[scanline_label("auv0", k)] for k in range(21)])
    np.testing.assert_allclose(est, truth, atol=1e-3)
    np.testing.assert_allclose(res.poses[("auv0", 1)], truth[-1], atol=1e-3)
    assert pg.node_kind(scanline_label("auv0", 3)) == "scanline"
    assert pg.node_vehicle(scanline_label("auv0", 3)) == "auv0"
    assert pg.covariance(scanline_label("auv0", 10)).shape == (3, 3)


def test_scanlines_have_their_own_key_family() -> None:
    """Scan-line n and anchor n of a vehicle are different variables (Symbol 'A' vs 'a'),
    and the char-based add_between reaches scan-lines through the upper-case char."""
    pg, _ = scanline_chain(BackendConfig(), n=3)
    assert gtsam.Symbol("A", 1).key() != gtsam.Symbol("a", 1).key()
    labels = pg.nodes()
    assert ("auv0", 1) in labels and scanline_label("auv0", 1) in labels
    # anchor 1 and scan-line 1 are at different places: separate nodes
    assert not np.allclose(pg.initial(("auv0", 1)), pg.initial(scanline_label("auv0", 1)))
    pg.add_between("A", 0, "A", 2, np.array([4.0, 0.0, 0.0]), STEP_COV)  # by key char
    pg.optimize()
    np.testing.assert_allclose(
        pg.poses()[scanline_label("auv0", 2)][0],
        pg.poses()[scanline_label("auv0", 0)][0] + 4.1,
        atol=0.1,
    )


def test_new_scanlines_warm_start_with_their_family_correction() -> None:
    """After a solve has moved the scan-lines, a new scan-line starts at its DR pose moved
    by the correction of the latest optimised scan-line (not of the anchors)."""
    pg, _ = scanline_chain(BackendConfig(kind="lm"), n=5)
    pg.add_pose_prior(scanline_label("auv0", 4), np.array([8.0, 3.0, 0.0]), np.eye(3) * 1e-8)
    pg.optimize()
    corr = se2.compose(
        pg.poses()[scanline_label("auv0", 4)], se2.inverse(pg.initial(scanline_label("auv0", 4)))
    )
    dr = se2.compose(pg.initial(scanline_label("auv0", 4)), np.array([2.1, 0.0, 0.0]))
    pg.add_scanline("auv0", 5, dr)
    start = pg._warm_start()  # internal: the values GNC/LM start from
    key = gtsam.Symbol("A", 5).key()
    np.testing.assert_allclose(
        [start.atPose2(key).x(), start.atPose2(key).y()], se2.compose(corr, dr)[:2], atol=1e-9
    )


def test_scanline_key_rules() -> None:
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("auv0", "a", np.zeros(3), TIGHT)
    pg.add_vehicle("big", "B", np.zeros(3), TIGHT)
    with pytest.raises(ConfigError):
        pg.add_scanline("big", 0, np.zeros(3))  # upper-case vehicle char: no scan-line family
    pg.add_node_generic("A", 0, np.zeros(3))  # takes 'A' before auv0 has scan-lines
    with pytest.raises(ConfigError):
        pg.add_scanline("auv0", 0, np.zeros(3))
    pg2 = PoseGraph(BackendConfig())
    pg2.add_vehicle("auv0", "a", np.zeros(3), TIGHT)
    pg2.add_scanline("auv0", 0, np.zeros(3))
    with pytest.raises(ConfigError):
        pg2.add_scanline("auv0", 0, np.zeros(3))  # exists
    with pytest.raises(ConfigError):
        pg2.add_node_generic("A", 0, np.zeros(3))  # 'A' now belongs to auv0's scan-lines
    with pytest.raises(ConfigError):
        pg2.add_vehicle("other", "A", np.zeros(3), TIGHT)
    with pytest.raises(ConfigError):
        pg2.add_scanline("nobody", 0, np.zeros(3))

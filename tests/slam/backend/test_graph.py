"""Pose-graph back-end (cslam_sim.slam.backend): GNC-TLS outlier rejection, chain
connectivity across a lost submap, inter-vehicle closures, priors, frame conventions."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from pydantic import ValidationError

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend import BackendConfig, LoopClosureFactor, PoseGraph
from tests.slam.backend.conftest import LC_COV, ODO_COV, TIGHT, chain_graph, square_loop  # noqa: E402


def rmse_xy(poses: dict, truth: np.ndarray, vehicle: str = "a") -> float:
    est = np.array([poses[(vehicle, k)][:2] for k in range(len(truth))])
    return float(np.sqrt(np.mean(np.sum((est - truth[:, :2]) ** 2, axis=1))))


def add_closures(pg: PoseGraph, truth: np.ndarray, rng: np.random.Generator) -> tuple[list[int], list[int]]:
    """10 true closures and 4 gross outliers; returns (true ids, outlier ids)."""
    n = len(truth)
    true_ids, false_ids = [], []
    for k in range(10):
        i, j = k, n - 1 - k
        delta = se2.between(truth[i], truth[j]) + rng.multivariate_normal(np.zeros(3), LC_COV * 0.1)
        true_ids.append(pg.add_loop_closure("a", i, "a", j, delta, LC_COV))
    for i, j in [(3, 25), (8, 30), (12, 37), (15, 21)]:
        delta = np.array([rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(-np.pi, np.pi)])
        false_ids.append(pg.add_loop_closure("a", i, "a", j, delta, LC_COV))
    return true_ids, false_ids


def test_gnc_rejects_injected_outliers_while_lm_is_pulled_away() -> None:
    """Outlier weights ≈ 0, inlier weights ≈ 1, GNC close to truth, plain LM far off."""
    truth = square_loop()
    results = {}
    for kind in ("gnc", "lm"):
        rng = np.random.default_rng(7)
        pg = chain_graph(BackendConfig(kind=kind), truth, rng)
        dr_rmse = rmse_xy({lab: pg.initial(lab) for lab in pg.nodes()}, truth)
        true_ids, false_ids = add_closures(pg, truth, rng)
        results[kind] = (pg.optimize(), true_ids, false_ids)
    gnc, true_ids, false_ids = results["gnc"]
    lm = results["lm"][0]
    assert all(gnc.lc_weights[i] < 0.05 for i in false_ids)
    assert all(gnc.lc_weights[i] > 0.95 for i in true_ids)
    assert set(gnc.rejected) == set(false_ids)
    assert gnc.method == "gnc-tls" and gnc.iterations > 0
    assert rmse_xy(gnc.poses, truth) < 0.5 * dr_rmse  # the closures correct the drift
    assert rmse_xy(lm.poses, truth) > 10 * rmse_xy(gnc.poses, truth)
    assert all(w == 1.0 for w in lm.lc_weights.values())


def test_gm_loss_also_downweights_outliers() -> None:
    truth = square_loop()
    rng = np.random.default_rng(7)
    pg = chain_graph(BackendConfig(loss="gm"), truth, rng)
    dr_rmse = rmse_xy({lab: pg.initial(lab) for lab in pg.nodes()}, truth)
    _, false_ids = add_closures(pg, truth, rng)
    res = pg.optimize()
    assert res.method == "gnc-gm"
    assert max(res.lc_weights[i] for i in false_ids) < 0.1
    assert rmse_xy(res.poses, truth) < 0.5 * dr_rmse


def test_gnc_matches_outlier_free_solution() -> None:
    """With every outlier rejected, GNC's optimum is the LM optimum without them."""
    truth = square_loop()
    rng = np.random.default_rng(3)
    pg = chain_graph(BackendConfig(), truth, rng)
    state = rng.bit_generator.state
    add_closures(pg, truth, rng)
    rng_clean = np.random.default_rng(3)
    clean = chain_graph(BackendConfig(kind="lm"), truth, rng_clean)
    rng_clean.bit_generator.state = state
    for k in range(10):  # same true closures, no outliers
        i, j = k, len(truth) - 1 - k
        delta = se2.between(truth[i], truth[j]) + rng_clean.multivariate_normal(np.zeros(3), LC_COV * 0.1)
        clean.add_loop_closure("a", i, "a", j, delta, LC_COV)
    a, b = pg.optimize().poses, clean.optimize().poses
    assert max(np.max(np.abs(a[k] - b[k])) for k in b) < 1e-4


def test_skipped_submap_keeps_chain_and_equals_composed_odometry() -> None:
    """Submap 2 lost: odometry 1→3 connects the chain; without closures the optimum is
    the composition of the odometry, exactly."""
    pg = PoseGraph(BackendConfig())
    start = np.array([5.0, -3.0, 0.3])
    pg.add_vehicle("a", "a", start, TIGHT)
    deltas = {(0, 1): np.array([10.0, 1.0, 0.1]), (1, 3): np.array([20.0, -2.0, -0.4]),
              (3, 4): np.array([9.0, 0.5, 0.2])}
    expected = {0: start}
    for (i, j), d in deltas.items():
        expected[j] = se2.compose(expected[i], d)
        pg.add_node("a", j, expected[j] + np.array([3.0, -2.0, 0.05]))  # DR-ish initial, off
        pg.add_odometry("a", i, j, d, ODO_COV)
    res = pg.optimize()
    assert res.method == "lm" and res.lc_weights == {}
    assert set(res.poses) == {("a", k) for k in (0, 1, 3, 4)}
    for k, pose in expected.items():
        np.testing.assert_allclose(res.poses[("a", k)], pose, atol=1e-6)


def test_two_vehicles_linked_by_inter_vehicle_closure() -> None:
    """Vehicle b starts with a badly offset, loose prior; one inter-vehicle closure to
    a's tightly known chain pulls b onto its true poses."""
    truth_a = np.array([[0, 0, 0], [10, 0, 0], [20, 0, 0]], float)
    truth_b = np.array([[20, 10, -np.pi / 2], [20, 0, -np.pi / 2], [20, -10, -np.pi / 2]], float)
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", truth_a[0], TIGHT)
    pg.add_vehicle("b", "b", truth_b[0] + np.array([15.0, -8.0, 0.2]), np.diag([400.0, 400.0, 1.0]))
    for name, truth in (("a", truth_a), ("b", truth_b)):
        for k in (1, 2):
            pg.add_node(name, k, truth[k] + np.array([1.0, 1.0, 0.0]))
            pg.add_odometry(name, k - 1, k, se2.between(truth[k - 1], truth[k]), ODO_COV * 1e-4)
    lc = pg.add_loop_closure("a", 2, "b", 1, se2.between(truth_a[2], truth_b[1]), LC_COV * 1e-4)
    closures = pg.loop_closures()
    assert isinstance(closures[0], LoopClosureFactor) and closures[0].kind == "inter"
    res = pg.optimize()
    assert res.lc_weights[lc] > 0.95
    for name, truth in (("a", truth_a), ("b", truth_b)):
        for k in range(3):
            np.testing.assert_allclose(res.poses[(name, k)][:2], truth[k][:2], atol=0.05)
    # Symbol key families are per vehicle: b's node 1 is a different variable from a's
    assert gtsam.Symbol("a", 1).key() != gtsam.Symbol("b", 1).key()


def test_tight_prior_is_respected_against_closures() -> None:
    truth = square_loop()
    rng = np.random.default_rng(1)
    pg = chain_graph(BackendConfig(), truth, rng)
    add_closures(pg, truth, rng)
    res = pg.optimize()
    np.testing.assert_allclose(res.poses[("a", 0)], truth[0], atol=1e-3)


def test_covariance_is_in_local_frame_x_y_theta_order() -> None:
    """Node 0 faces north; the 10 m between-measurement is loose only along its local y
    (= world west/east). A unit prior pulling node 1 3 m east moves it east by
    3·4/(4+1) = 2.4 m and not north: so the covariance is (x, y, θ) in a's frame."""
    firm = np.eye(3) * 1e-4  # firm, not extreme: keeps LM well conditioned
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", np.array([0.0, 0.0, np.pi / 2]), firm)
    pg.add_node_generic("p", 0, np.array([0.0, 10.0, np.pi / 2]))
    pg.add_node("a", 1, np.array([0.0, 10.0, np.pi / 2]))
    pg.add_odometry("a", 0, 1, np.array([10.0, 0.0, 0.0]), np.diag([1e-4, 4.0, 1e-4]))
    pg.add_between("a", 1, "p", 0, np.zeros(3), firm)
    pg.add_prior_generic("p", 0, np.array([3.0, 10.0, np.pi / 2]), np.diag([1.0, 1.0, 1e-4]))
    pose = pg.optimize().poses[("a", 1)]
    np.testing.assert_allclose(pose[:2], [2.4, 10.0], atol=0.01)  # world-frame cov would give x ≈ 0
    # and GTSAM's retract is right-perturbation in (x, y, θ): local x of a north-facing pose is north
    moved = gtsam.Pose2(0.0, 0.0, np.pi / 2).retract(np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose([moved.x(), moved.y()], [0.0, 1.0], atol=1e-12)


def test_marginal_covariance_of_prior_only_node_is_prior_cov() -> None:
    cov = np.array([[0.5, 0.1, 0.0], [0.1, 0.3, 0.01], [0.0, 0.01, 0.02]])
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", np.array([1.0, 2.0, 0.7]), cov)
    pg.add_node("a", 1, np.array([11.0, 2.0, 0.7]))
    pg.add_odometry("a", 0, 1, np.array([10.0, 0.0, 0.0]), ODO_COV)
    pg.optimize()
    np.testing.assert_allclose(pg.marginal_covariance("a", 0), cov, atol=1e-9)
    assert pg.marginal_covariance("a", 1)[0, 0] > cov[0, 0]  # uncertainty grows along the chain


def test_generic_nodes_and_robust_generic_between() -> None:
    """Scan-line nodes ride between anchors; a robust generic between is weighted."""
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", np.zeros(3), TIGHT)
    pg.add_node("a", 1, np.array([10.0, 0.0, 0.0]))
    pg.add_odometry("a", 0, 1, np.array([10.0, 0.0, 0.0]), ODO_COV)
    pg.add_node_generic("s", 0, np.array([5.0, 0.5, 0.0]))
    pg.add_between("a", 0, "s", 0, np.array([5.0, 0.0, 0.0]), ODO_COV)
    bad = pg.add_between("s", 0, "a", 1, np.array([-30.0, 40.0, 2.0]), LC_COV, known_inlier=False)
    res = pg.optimize()
    np.testing.assert_allclose(res.poses[("s", 0)], [5.0, 0.0, 0.0], atol=1e-2)
    assert res.lc_weights[bad] < 0.05
    assert pg.loop_closures()[0].kind == "generic"


def test_incremental_use_warm_starts_and_reports_dr_for_new_nodes() -> None:
    truth = square_loop()
    rng = np.random.default_rng(5)
    pg = chain_graph(BackendConfig(), truth[:30], rng)
    pg.add_loop_closure("a", 0, "a", 29, se2.between(truth[0], truth[29]), LC_COV)
    first = pg.optimize()
    dr_new = np.array([123.0, 45.0, 0.3])
    pg.add_node("a", 30, dr_new)
    assert np.array_equal(pg.poses()[("a", 30)], dr_new)  # never optimised: DR initial
    np.testing.assert_array_equal(pg.poses()[("a", 5)], first.poses[("a", 5)])
    pg.add_odometry("a", 29, 30, se2.between(truth[29], truth[30]), ODO_COV)
    pg.add_loop_closure("a", 2, "a", 30, se2.between(truth[2], truth[30]), LC_COV)
    second = pg.optimize()
    assert second.lc_weights[0] > 0.95 and second.lc_weights[1] > 0.95
    assert np.linalg.norm(second.poses[("a", 30)][:2] - truth[30][:2]) < 1.0


def test_repeated_optimize_is_deterministic() -> None:
    truth = square_loop()
    out = []
    for _ in range(2):
        rng = np.random.default_rng(11)
        pg = chain_graph(BackendConfig(), truth, rng)
        add_closures(pg, truth, rng)
        out.append(pg.optimize())
    assert out[0].lc_weights == out[1].lc_weights
    for k in out[0].poses:
        assert np.array_equal(out[0].poses[k], out[1].poses[k])


def test_config_rejects_unknown_and_invalid_fields() -> None:
    with pytest.raises(ValidationError):
        BackendConfig(kind="isam")  # type: ignore[arg-type]
    with pytest.raises(ValidationError):
        BackendConfig(inlier_threshold=0.0)
    with pytest.raises(ValidationError):
        BackendConfig.model_validate({"kind": "gnc", "threshold": 3})
    assert BackendConfig().inlier_threshold == pytest.approx(11.3449, abs=1e-3)


def test_bad_graph_input_raises_config_error() -> None:
    pg = PoseGraph(BackendConfig())
    pg.add_vehicle("a", "a", np.zeros(3), TIGHT)
    with pytest.raises(ConfigError):
        pg.add_vehicle("b", "a", np.zeros(3), TIGHT)  # key char reused
    with pytest.raises(ConfigError):
        pg.add_node("nobody", 1, np.zeros(3))
    with pytest.raises(ConfigError):
        pg.add_node("a", 0, np.zeros(3))  # node 0 exists (prior node)
    pg.add_node("a", 1, np.ones(3))
    with pytest.raises(ConfigError):
        pg.add_odometry("a", 1, 1, np.zeros(3), ODO_COV)  # one node twice
    with pytest.raises(ConfigError):
        pg.add_loop_closure("a", 0, "a", 1, np.zeros(3), -np.eye(3))
    with pytest.raises(ConfigError):
        pg.add_loop_closure("a", 0, "a", 7, np.zeros(3), LC_COV)

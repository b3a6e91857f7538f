"""Incremental iSAM2 back-end (``server.backend.kind: isam2``): same optimum as batch LM
on an outlier-free graph, incremental updates as factors arrive, M-estimator robust
closures in place of GNC."""

from __future__ import annotations

import numpy as np
import pytest
from tests.slam.backend.conftest import LC_COV, ODO_COV, TIGHT, square_loop

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig, Isam2Config, PoseGraph

TRUTH = square_loop()
OUTLIER = (3, 35, np.array([30.0, -40.0, 1.0]))


def survey(
    cfg: BackendConfig, optimize_every_node: bool, outlier: bool = False
) -> tuple[PoseGraph, list[int]]:
    """The square loop driven node by node: odometry as it comes, a closure back to the
    first side once the vehicle is on the last side (and optionally one false closure);
    ``optimize()`` after every node or once at the end. Returns the graph and the
    optimize-call iteration counts."""
    rng = np.random.default_rng(4)
    pg = PoseGraph(cfg)
    pg.add_vehicle("a", "a", TRUTH[0], TIGHT)
    dr, n, iterations = TRUTH[0], len(TRUTH), []
    for k in range(1, n):
        delta = se2.between(TRUTH[k - 1], TRUTH[k]) + rng.multivariate_normal(np.zeros(3), ODO_COV)
        dr = se2.compose(dr, delta)
        pg.add_node("a", k, dr)
        pg.add_odometry("a", k - 1, k, delta, ODO_COV)
        j = n - 1 - k
        if k >= 30 and j < 10:
            z = se2.between(TRUTH[j], TRUTH[k]) + rng.multivariate_normal(np.zeros(3), LC_COV * 0.1)
            pg.add_loop_closure("a", j, "a", k, z, LC_COV)
        if outlier and k == OUTLIER[1]:
            pg.add_loop_closure("a", OUTLIER[0], "a", OUTLIER[1], OUTLIER[2], LC_COV)
        if optimize_every_node or k == n - 1:
            iterations.append(pg.optimize().iterations)
    return pg, iterations


def max_abs_diff(a: dict, b: dict) -> float:
    assert a.keys() == b.keys()
    return max(float(np.max(np.abs(se2.between(a[k], b[k])))) for k in a)


def plain() -> BackendConfig:
    return BackendConfig(kind="isam2", isam2=Isam2Config(robust_loss="none"))


def test_incremental_isam2_reaches_the_batch_lm_optimum() -> None:
    """Updated after every one of 39 nodes, iSAM2 ends within 1e-5 of batch LM on the
    final graph (and of one iSAM2 update with everything)."""
    batch, _ = survey(BackendConfig(kind="lm"), optimize_every_node=False)
    inc, iterations = survey(plain(), optimize_every_node=True)
    once, _ = survey(plain(), optimize_every_node=False)
    assert len(iterations) == len(TRUTH) - 1 and set(iterations) == {
        1 + Isam2Config().extra_updates
    }
    assert inc.last_result is not None and inc.last_result.method == "isam2"
    assert max_abs_diff(inc.poses(), batch.poses()) < 1e-5
    assert max_abs_diff(once.poses(), batch.poses()) < 1e-4
    assert inc.last_result.error == pytest.approx(batch.last_result.error, rel=1e-6)
    # marginals from the Bayes tree match batch Marginals
    for k in (0, 20, 39):
        np.testing.assert_allclose(
            inc.marginal_covariance("a", k), batch.marginal_covariance("a", k), rtol=1e-3, atol=1e-9
        )


def test_isam2_state_grows_incrementally() -> None:
    """Each optimize() feeds only what arrived since the last one; nodes added after it
    report their DR pose until the next update."""
    pg = PoseGraph(plain())
    pg.add_vehicle("a", "a", TRUTH[0], TIGHT)
    pg.add_node("a", 1, TRUTH[1] + 1.0)
    pg.add_odometry("a", 0, 1, se2.between(TRUTH[0], TRUTH[1]), ODO_COV)
    pg.optimize()
    assert pg._isam is not None and pg._isam.fed_factors == 2 and len(pg._isam.fed_keys) == 2
    np.testing.assert_allclose(pg.poses()[("a", 1)], TRUTH[1], atol=1e-9)
    dr2 = TRUTH[2] + np.array([0.5, 0.5, 0.0])
    pg.add_node("a", 2, dr2)
    assert np.array_equal(pg.poses()[("a", 2)], dr2)  # not yet optimised
    pg.add_odometry("a", 1, 2, se2.between(TRUTH[1], TRUTH[2]), ODO_COV)
    pg.optimize()
    assert pg._isam.fed_factors == 3 and len(pg._isam.fed_keys) == 3
    np.testing.assert_allclose(pg.poses()[("a", 2)], TRUTH[2], atol=1e-9)


def test_isam2_cauchy_closures_resist_a_false_closure() -> None:
    """Without GNC, the Cauchy kernel (width sqrt(χ²₃(0.99))) drives a false closure's
    weight to ~0 and keeps the trajectory within a few cm of the outlier-free solve,
    where trusting the front-end (robust_loss: none) is wrecked. On the outlier-free
    graph the kernel's down-weighting of true closures costs ~1 cm against LM."""
    clean, _ = survey(BackendConfig(kind="isam2"), optimize_every_node=True)
    robust, _ = survey(BackendConfig(kind="isam2"), optimize_every_node=True, outlier=True)
    trusting, _ = survey(plain(), optimize_every_node=True, outlier=True)
    batch, _ = survey(BackendConfig(kind="lm"), optimize_every_node=False)
    res = robust.last_result
    assert res is not None
    false_id = 6  # added right after the true closure at node 35
    assert robust.loop_closures()[false_id].node_a == ("a", OUTLIER[0])
    assert res.lc_weights[false_id] < 1e-3 and res.rejected == [false_id]
    assert all(w > 0.8 for i, w in res.lc_weights.items() if i != false_id)

    def xy_err(a: PoseGraph, b: PoseGraph) -> float:
        pa, pb = a.poses(), b.poses()
        return max(float(np.linalg.norm(pa[k][:2] - pb[k][:2])) for k in pb)

    assert xy_err(robust, clean) < 0.05
    assert xy_err(trusting, clean) > 10.0
    assert xy_err(clean, batch) < 0.05


def test_isam2_huber_weight_follows_its_kernel() -> None:
    """Huber's weight is 1 inside sqrt(gate) and k/d beyond: the false closure is
    down-weighted but, being linear rather than redescending, not to zero."""
    cfg = BackendConfig(kind="isam2", isam2=Isam2Config(robust_loss="huber"))
    pg, _ = survey(cfg, optimize_every_node=True, outlier=True)
    res = pg.last_result
    assert res is not None and 0 < res.lc_weights[6] < 0.5
    assert max(res.lc_weights[i] for i in res.lc_weights if i != 6) == 1.0

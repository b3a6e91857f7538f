"""Every marginal in one Bayes-tree pass (cslam_sim.slam.backend.marginals) against GTSAM's
one-key-at-a-time ``Marginals``, and ``PoseGraph`` reading its covariances from it."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig
from cslam_sim.slam.backend.marginals import all_marginal_covariances
from tests.slam.backend.conftest import LC_COV, chain_graph


def loopy_graph(n: int, loops: int, landmarks: int, rng: np.random.Generator):
    """A drifting chain of ``n`` poses with ``loops`` random closures and ``landmarks``
    bearing-range landmarks seen twice each (a Bayes tree with wide separators)."""
    graph, values, dims = gtsam.NonlinearFactorGraph(), gtsam.Values(), {}
    odo = gtsam.noiseModel.Diagonal.Sigmas(np.array([0.1, 0.1, 0.01]))
    graph.add(gtsam.PriorFactorPose2(0, gtsam.Pose2(), odo))
    poses = [gtsam.Pose2()]
    values.insert(0, poses[0])
    dims[0] = 3
    for i in range(1, n):
        poses.append(poses[-1].compose(gtsam.Pose2(1.0, 0.0, rng.normal(0.0, 0.3))))
        graph.add(gtsam.BetweenFactorPose2(i - 1, i, poses[i - 1].between(poses[i]), odo))
        # perturbed initial values: the linearisation point is not the optimum
        values.insert(i, poses[i].retract(rng.normal(0.0, 0.05, 3)))
        dims[i] = 3
    lc = gtsam.noiseModel.Diagonal.Sigmas(np.array([0.3, 0.2, 0.05]))
    for _ in range(loops):
        a, b = (int(k) for k in rng.choice(n, 2, replace=False))
        graph.add(gtsam.BetweenFactorPose2(a, b, poses[a].between(poses[b]), lc))
    br = gtsam.noiseModel.Diagonal.Sigmas(np.array([0.01, 0.1]))
    for j in range(landmarks):
        key, i = gtsam.symbol("l", j), int(rng.integers(n - 1))
        point = poses[i].transformFrom(np.array([3.0, 1.0]))
        values.insert(key, point + rng.normal(0.0, 0.1, 2))
        dims[key] = 2
        for k in (i, i + 1):
            graph.add(gtsam.BearingRangeFactor2D(k, key, poses[k].bearing(point), poses[k].range(point), br))
    return graph, values, dims


@pytest.mark.parametrize(("n", "loops", "landmarks"), [(2, 0, 0), (40, 12, 0), (150, 60, 6)])
def test_every_marginal_equals_gtsams_one_key_marginal(n: int, loops: int, landmarks: int) -> None:
    graph, values, dims = loopy_graph(n, loops, landmarks, np.random.default_rng(n))
    fast = all_marginal_covariances(graph, values, dims)
    ref = gtsam.Marginals(graph, values)
    assert set(fast) == set(dims)
    for key, cov in fast.items():
        expect = ref.marginalCovariance(key)
        assert cov.shape == (dims[key], dims[key])
        np.testing.assert_allclose(cov, expect, rtol=1e-8, atol=1e-12 * np.abs(expect).max())
        np.testing.assert_array_equal(cov, cov.T)


def test_a_variable_in_no_factor_has_no_marginal() -> None:
    graph, values, dims = loopy_graph(5, 0, 0, np.random.default_rng(1))
    values.insert(99, gtsam.Pose2())
    out = all_marginal_covariances(graph, values, {**dims, 99: 3})
    assert set(out) == set(dims)


def test_indeterminant_system_raises() -> None:
    graph, values, dims = loopy_graph(4, 0, 0, np.random.default_rng(2))
    values.insert(7, gtsam.Pose2())
    # one range-only factor cannot fix a pose's position and heading
    graph.add(gtsam.RangeFactor2D(3, 7, 1.0, gtsam.noiseModel.Isotropic.Sigma(1, 0.1)))
    with pytest.raises(RuntimeError):
        all_marginal_covariances(graph, values, {**dims, 7: 3})


def test_pose_graph_covariances_are_the_weighted_graphs_marginals() -> None:
    """``PoseGraph.marginal_covariance`` after a GNC solve with an outlier: the marginals of
    the graph with each closure at its weight, as GTSAM's ``Marginals`` gives them."""
    rng = np.random.default_rng(3)
    truth = np.array([[10.0 * np.cos(a), 10.0 * np.sin(a), a + np.pi / 2]
                      for a in np.linspace(0, 2 * np.pi, 24, endpoint=False)])
    pg = chain_graph(BackendConfig(), truth, rng)
    for i, j in [(0, 20), (2, 22), (5, 17)]:
        pg.add_loop_closure("a", i, "a", j, se2.between(truth[i], truth[j]), LC_COV)
    bad = pg.add_loop_closure("a", 3, "a", 12, np.array([30.0, -4.0, 2.0]), LC_COV)
    res = pg.optimize()
    assert bad in res.rejected
    ref = gtsam.Marginals(pg._weighted_graph(), pg._values(pg._estimate))  # the reference
    for k in range(len(truth)):
        expect = ref.marginalCovariance(pg._key(("a", k)))
        np.testing.assert_allclose(pg.marginal_covariance("a", k), expect, rtol=1e-8, atol=1e-14)
    # the outlier is out of the weighted graph: the far side of the circle stays loose
    assert pg.marginal_covariance("a", 12)[0, 0] > pg.marginal_covariance("a", 1)[0, 0]

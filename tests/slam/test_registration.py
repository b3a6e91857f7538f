"""TEASER-style correspondence registration and its parts: maximum clique (exact vs brute
force), adaptive-voting TLS, GNC-TLS yaw, the whole solver on synthetic correspondences
with up to 95 % outliers."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_sim.core.se2 import transform_points, wrap_angle
from cslam_sim.errors import ConfigError
from cslam_sim.slam.maxclique import core_numbers, max_clique
from cslam_sim.slam.registration import (
    RegistrationConfig,
    consistency_graph,
    gnc_tls_yaw,
    register_correspondences,
    tls_scalar,
)


def _random_graph(rng: np.random.Generator, n: int, p: float) -> np.ndarray:
    a = np.triu(rng.random((n, n)) < p, 1)
    return a | a.T


def _brute_force_clique_size(adj: np.ndarray) -> int:
    n = adj.shape[0]
    for k in range(n, 0, -1):
        for c in itertools.combinations(range(n), k):
            if all(adj[a, b] for a, b in itertools.combinations(c, 2)):
                return k
    return 0


def _is_clique(adj: np.ndarray, vertices: np.ndarray) -> bool:
    return all(adj[a, b] for a, b in itertools.combinations(vertices.tolist(), 2))


@settings(derandomize=True, deadline=None, max_examples=150)
@given(st.integers(1, 13), st.floats(0.05, 0.95), st.integers(0, 2**31 - 1))
def test_max_clique_matches_brute_force(n: int, p: float, seed: int) -> None:
    """On small random graphs the clique is a clique, flagged exact, of brute-force size."""
    adj = _random_graph(np.random.default_rng(seed), n, p)
    res = max_clique(adj)
    assert res.exact
    assert _is_clique(adj, res.vertices)
    assert res.vertices.size == _brute_force_clique_size(adj)


def test_max_clique_finds_planted_clique_in_large_sparse_graph() -> None:
    """A 40-clique planted in an 800-vertex sparse random graph is found exactly, fast."""
    rng = np.random.default_rng(3)
    adj = _random_graph(rng, 800, 0.05)
    planted = rng.choice(800, 40, replace=False)
    adj[np.ix_(planted, planted)] = True
    np.fill_diagonal(adj, False)
    res = max_clique(adj)
    assert res.exact and res.elapsed_s < 2.0
    assert set(res.vertices.tolist()) == set(planted.tolist())


def test_max_clique_caps_return_a_clique_flagged_inexact() -> None:
    """With a tiny time or node budget on a hard dense graph the result is still a clique,
    not claimed exact (the node-capped one reproducibly); with no exact budget the
    heuristic is used."""
    adj = _random_graph(np.random.default_rng(4), 300, 0.6)
    res = max_clique(adj, time_limit_s=1e-4)
    assert not res.exact and _is_clique(adj, res.vertices) and res.vertices.size >= 5
    budget = max_clique(adj, max_nodes=2000)
    again = max_clique(adj, max_nodes=2000)
    assert not budget.exact and budget.nodes_expanded <= 2001
    assert np.array_equal(budget.vertices, again.vertices)  # the node cap is deterministic
    heur = max_clique(adj, exact_max_vertices=10)
    assert not heur.exact and _is_clique(adj, heur.vertices)


def test_core_numbers_of_known_graph() -> None:
    """A 4-clique with a pendant path: core 3 for the clique, 1 for the path."""
    adj = np.zeros((6, 6), dtype=bool)
    for a, b in itertools.combinations(range(4), 2):
        adj[a, b] = adj[b, a] = True
    for a, b in [(3, 4), (4, 5)]:
        adj[a, b] = adj[b, a] = True
    assert core_numbers(adj).tolist() == [3, 3, 3, 3, 1, 1]


@settings(derandomize=True, deadline=None, max_examples=60)
@given(st.lists(st.floats(-50, 50), min_size=1, max_size=25), st.floats(0.2, 5.0))
def test_tls_scalar_is_the_global_minimum(values: list[float], bound: float) -> None:
    """Adaptive voting reaches the TLS minimum (no point of a dense scan does better)."""
    v = np.array(values)
    x, inl = tls_scalar(v, bound)

    def cost(x0: np.ndarray) -> np.ndarray:
        return np.minimum((v[None, :] - x0[:, None]) ** 2 / bound**2, 1.0).sum(axis=1)

    scan = np.linspace(v.min() - bound, v.max() + bound, 4001)
    assert cost(np.array([x]))[0] <= cost(scan).min() + 1e-9
    assert np.array_equal(inl, np.abs(v - x) <= bound)


def test_gnc_tls_yaw_rejects_outlier_vectors() -> None:
    """70 % of the vector pairs rotated arbitrarily: GNC-TLS recovers the true yaw."""
    rng = np.random.default_rng(5)
    yaw = 0.7
    a = rng.normal(0, 50, (200, 2))
    c, s = np.cos(yaw), np.sin(yaw)
    b = a @ np.array([[c, -s], [s, c]]).T + rng.normal(0, 0.5, (200, 2))
    bad = rng.random(200) < 0.7
    b[bad] = rng.normal(0, 50, (bad.sum(), 2))
    est, w = gnc_tls_yaw(a, b, bound=3.0)
    assert abs(float(wrap_angle(est - yaw))) < np.radians(0.3)
    assert w[~bad].mean() > 0.95 and w[bad].mean() < 0.1


def _make_correspondences(
    rng: np.random.Generator, n: int, inlier_share: float, noise_m: float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray]:
    pose = np.array([rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(-np.pi, np.pi)])
    dz = rng.uniform(-5, 5)
    src = np.column_stack([rng.uniform(0, 400, (n, 2)), rng.uniform(80, 140, n)])
    dst = transform_points(pose, src)
    dst[:, 2] += dz
    dst[:, :2] += rng.normal(0, noise_m, (n, 2))
    dst[:, 2] += rng.normal(0, 0.3, n)
    k = max(round(n * inlier_share), 0)
    out = rng.permutation(n)[k:]
    dst[out, :2] = rng.uniform(-400, 800, (out.size, 2))
    dst[out, 2] = rng.uniform(80, 140, out.size)
    return src, dst, pose, dz, np.setdiff1d(np.arange(n), out)


def _pose_error(est: np.ndarray, true: np.ndarray, at_xy: np.ndarray) -> tuple[float, float]:
    """Displacement error at a point (m) and yaw error (deg) of two transforms."""
    d = transform_points(est, at_xy[None]) - transform_points(true, at_xy[None])
    return float(np.linalg.norm(d)), float(np.degrees(abs(wrap_angle(est[2] - true[2]))))


@pytest.mark.parametrize("n, share", [(200, 0.10), (400, 0.10), (400, 0.05)], ids=str)
def test_solver_exact_with_90_percent_outliers(n: int, share: float) -> None:
    """With 90-95 % outliers the solver returns the ground-truth inliers (no outlier among
    them) and a transform accurate to the noise level, with no initial guess."""
    cfg = RegistrationConfig(noise_bound_m=3.0)
    for seed in range(5):
        src, dst, pose, dz, gt = _make_correspondences(np.random.default_rng(seed), n, share)
        res = register_correspondences(src, dst, cfg)
        assert res.success, res.message
        assert set(res.inliers.tolist()) <= set(gt.tolist())
        assert res.inliers.size >= 0.9 * gt.size
        e_xy, e_yaw = _pose_error(res.pose, pose, np.array([200.0, 200.0]))
        assert e_xy < 1.0 and e_yaw < 0.5
        assert abs(res.dz - dz) < 0.3
        assert res.clique_exact and res.timing_s["total"] > 0


def test_solver_noise_free_is_exact_and_permutation_invariant() -> None:
    """Noise-free inliers: the pose is exact; shuffling the correspondences changes nothing."""
    rng = np.random.default_rng(9)
    src, dst, pose, dz, gt = _make_correspondences(rng, 120, 0.3, noise_m=0.0)
    dst[gt, 2] = src[gt, 2] + dz
    res = register_correspondences(src, dst)
    assert np.allclose(res.pose, pose, atol=1e-6) and abs(res.dz - dz) < 1e-6
    perm = rng.permutation(120)
    res2 = register_correspondences(src[perm], dst[perm])
    assert np.allclose(res2.pose, res.pose, atol=1e-9)
    assert sorted(perm[res2.inliers].tolist()) == res.inliers.tolist()


def test_consistency_graph_keeps_inlier_pairs_and_uses_depth() -> None:
    """Every inlier pair is consistent; a depth-difference violation removes an edge."""
    rng = np.random.default_rng(2)
    src, dst, _, _, gt = _make_correspondences(rng, 60, 0.5, noise_m=1.0)
    cfg = RegistrationConfig(noise_bound_m=3.0)
    adj = consistency_graph(src, dst, cfg)
    sub = adj[np.ix_(gt, gt)]
    assert sub[~np.eye(gt.size, dtype=bool)].all()
    dst2 = dst.copy()
    dst2[gt[0], 2] += 10.0  # depth no longer consistent with the other inliers
    adj2 = consistency_graph(src, dst2, cfg)
    assert not adj2[gt[0], gt[1:]].any()


def test_solver_refuses_outliers_only_and_degenerate_input() -> None:
    """Pure outliers, too few correspondences, or a point-like inlier set give failure."""
    rng = np.random.default_rng(4)
    src, dst, *_ = _make_correspondences(rng, 100, 0.0)
    assert not register_correspondences(src, dst).success
    assert not register_correspondences(src[:2], dst[:2]).success
    tight = np.column_stack([rng.normal(0, 1.0, (10, 2)), np.full(10, 100.0)])
    moved = transform_points(np.array([5.0, 5.0, 0.3]), tight)
    res = register_correspondences(tight, moved)
    assert not res.success and "spread" in res.message


def test_solver_rejects_bad_shapes() -> None:
    """Mismatched or non-(M,3) arrays raise ConfigError."""
    with pytest.raises(ConfigError):
        register_correspondences(np.zeros((5, 2)), np.zeros((5, 2)))
    with pytest.raises(ConfigError):
        register_correspondences(np.zeros((5, 3)), np.zeros((4, 3)))
    with pytest.raises(ConfigError):
        register_correspondences(np.full((5, 3), np.nan), np.zeros((5, 3)))


def test_config_forbids_unknown_fields() -> None:
    """Typos in the registration section are rejected."""
    with pytest.raises(ValueError):
        RegistrationConfig(noise_bound=3.0)  # type: ignore[call-arg]

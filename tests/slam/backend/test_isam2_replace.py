"""Replacing a between factor (a re-rendered scan registered again, synthetic scan
formation): every solver then sees the final factor set, iSAM2 swaps the factor it holds
instead of holding two, and graphs that never replace solve bit for bit as before."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend import BackendConfig, Isam2Config, PoseGraph, scanline_label

STEP_COV = np.diag([1e-4, 1e-4, 1e-6])
REG_COV = np.diag([4e-4, 4e-4, 3e-5])
N_LINES = 60


def truth() -> np.ndarray:
    """Scan-line poses of a vehicle creeping round a slow left turn (0.05 m per line)."""
    poses = [np.array([1.0, 0.5, 0.2])]
    for _ in range(1, N_LINES):
        poses.append(se2.compose(poses[-1], np.array([0.05, 0.0, 0.04])))
    return np.array(poses)


TRUTH = truth()
# registrations (line a, line b): a first, wrong measurement, later replaced by the true one
PAIRS = [(5, 30), (20, 45), (10, 55)]
WRONG = np.array([0.3, -0.2, 0.08])


def chain(cfg: BackendConfig, seed: int = 3) -> tuple[PoseGraph, np.random.Generator]:
    rng = np.random.default_rng(seed)
    pg = PoseGraph(cfg)
    pg.add_vehicle("auv", "a", TRUTH[0], np.eye(3) * 1e-8)
    pg.add_scanline("auv", 0, TRUTH[0])
    pg.add_pose_between(("auv", 0), scanline_label("auv", 0), np.zeros(3), np.eye(3) * 1e-8)
    return pg, rng


def step(pg: PoseGraph, rng: np.random.Generator, k: int, dr: np.ndarray) -> np.ndarray:
    delta = se2.between(TRUTH[k - 1], TRUTH[k]) + rng.multivariate_normal(np.zeros(3), STEP_COV)
    dr = se2.compose(dr, delta)
    pg.add_scanline("auv", k, dr)
    pg.add_pose_between(scanline_label("auv", k - 1), scanline_label("auv", k), delta, STEP_COV)
    return dr


def true_reg(a: int, b: int) -> np.ndarray:
    return se2.between(TRUTH[a], TRUTH[b])


def build(cfg: BackendConfig, robust: bool, replace: bool, optimize_every: int = 5) -> PoseGraph:
    """The chain built line by line; each registration arrives at its later line, first
    wrong; with ``replace`` it is replaced by the true one 7 lines later (the scan was
    re-rendered), else the true one is added directly (the final factor set)."""
    pg, rng = chain(cfg)
    dr, ids = TRUTH[0], {}
    for k in range(1, N_LINES):
        dr = step(pg, rng, k, dr)
        for a, b in PAIRS:
            if k == b:
                z = WRONG if replace else true_reg(a, b)
                ids[a, b] = pg.add_pose_between(scanline_label("auv", a), scanline_label("auv", b),
                                                z, REG_COV, known_inlier=not robust)
            if replace and k == min(b + 7, N_LINES - 1):
                got = pg.add_pose_between(scanline_label("auv", a), scanline_label("auv", b),
                                          true_reg(a, b), REG_COV, known_inlier=not robust,
                                          replaces=ids[a, b])
                assert got == ids[a, b]
        if k % optimize_every == 0 or k == N_LINES - 1:
            pg.optimize()
    return pg


def max_diff(a: dict, b: dict) -> float:
    assert a.keys() == b.keys()
    return max(float(np.max(np.abs(se2.between(a[k], b[k])))) for k in a)


def held_factors(pg: PoseGraph) -> int:
    return int(pg._isam.isam.getFactorsUnsafe().nrFactors())  # what iSAM2 holds (not public)


@pytest.mark.parametrize("robust", [False, True], ids=["known-inlier", "robust"])
def test_replaced_factor_leaves_isam2_at_the_batch_solve_of_the_final_factors(robust: bool) -> None:
    """Three registrations, each replaced after more lines and several optimize() calls
    (factors added after a replacement, too): iSAM2 ends within 1e-6 of batch LM on the
    final factor set, holds exactly as many factors as that set, and the wrong
    measurements are gone (they were 0.3 m off: keeping one would move the estimate)."""
    plain = BackendConfig(kind="isam2", isam2=Isam2Config(robust_loss="none"))
    inc = build(plain, robust, replace=True)
    batch = build(BackendConfig(kind="lm"), robust, replace=False)
    assert held_factors(inc) == inc._graph.size() == batch._graph.size()
    assert max_diff(inc.poses(), batch.poses()) < 1e-6
    # the replaced graph's records are the final ones
    edges = [e for e in inc.between_edges() if e.node_a[0].endswith("/scan") and e.node_b[1] - e.node_a[1] > 1]
    assert len(edges) == 3 and all(np.allclose(e.delta, true_reg(e.node_a[1], e.node_b[1])) for e in edges)
    if robust:
        assert [lc.delta.tolist() for lc in inc.loop_closures()] == [true_reg(a, b).tolist() for a, b in PAIRS]
    # keeping the wrong factors as well moves the estimate by centimetres
    pg, rng = chain(plain)
    dr = TRUTH[0]
    for k in range(1, N_LINES):
        dr = step(pg, rng, k, dr)
        for a, b in PAIRS:
            if k == b:
                for z in (WRONG, true_reg(a, b)):
                    pg.add_pose_between(scanline_label("auv", a), scanline_label("auv", b), z, REG_COV)
    pg.optimize()
    assert max_diff(pg.poses(), batch.poses()) > 0.02


def test_replacement_under_cauchy_isam2_and_gnc_equals_the_final_graph() -> None:
    """With M-estimator iSAM2 the replaced graph ends within 1 mm of one built with the
    final factors (same kernels; 0.5 mm measured: iSAM2 re-weights a robust factor only
    where it relinearises, so its path leaves a trace that Gaussian factors do not); GNC, warm-started from the wrong closures' optimum,
    reaches the same optimum as GNC on the final graph, and the replaced closures' weights
    are those of the final graph."""
    cauchy = BackendConfig(kind="isam2")
    a, b = build(cauchy, True, replace=True), build(cauchy, True, replace=False)
    assert held_factors(a) == a._graph.size()
    assert max_diff(a.poses(), b.poses()) < 1e-3
    gnc_r, gnc_f = build(BackendConfig(), True, replace=True), build(BackendConfig(), True, replace=False)
    assert max_diff(gnc_r.poses(), gnc_f.poses()) < 1e-6
    assert gnc_r.last_result is not None and gnc_f.last_result is not None
    assert np.allclose(list(gnc_r.last_result.lc_weights.values()),
                       list(gnc_f.last_result.lc_weights.values()), atol=1e-6)


def test_replacing_before_the_first_solve_and_twice() -> None:
    """A factor replaced before iSAM2 ever saw it is fed once, as replaced; a factor
    replaced twice leaves only the last one."""
    cfg = BackendConfig(kind="isam2", isam2=Isam2Config(robust_loss="none"))
    pg, rng = chain(cfg)
    dr = TRUTH[0]
    for k in range(1, 20):
        dr = step(pg, rng, k, dr)
    la, lb = scanline_label("auv", 2), scanline_label("auv", 17)
    idx = pg.add_pose_between(la, lb, WRONG, REG_COV)
    pg.add_pose_between(la, lb, WRONG * 2, REG_COV, replaces=idx)
    pg.optimize()
    assert held_factors(pg) == pg._graph.size()
    pg.add_pose_between(la, lb, WRONG * 3, REG_COV, replaces=idx)
    pg.optimize()
    pg.add_pose_between(la, lb, true_reg(2, 17), REG_COV, replaces=idx)
    pg.optimize()
    assert held_factors(pg) == pg._graph.size()
    ref, rng = chain(BackendConfig(kind="lm"))
    dr = TRUTH[0]
    for k in range(1, 20):
        dr = step(ref, rng, k, dr)
    ref.add_pose_between(la, lb, true_reg(2, 17), REG_COV)
    ref.optimize()
    assert max_diff(pg.poses(), ref.poses()) < 1e-6


def test_replaces_must_name_a_between_of_the_same_kind() -> None:
    pg, rng = chain(BackendConfig(kind="isam2"))
    step(pg, rng, 1, TRUTH[0])
    s0, s1 = scanline_label("auv", 0), scanline_label("auv", 1)
    lc = pg.add_pose_between(s0, s1, np.zeros(3), REG_COV, known_inlier=False)
    with pytest.raises(ConfigError, match="not a known-inlier between"):
        pg.add_pose_between(s0, s1, np.zeros(3), REG_COV, replaces=0)  # 0: the vehicle prior
    with pytest.raises(ConfigError, match="not a robust edge"):
        pg.add_pose_between(s0, s1, np.zeros(3), REG_COV, known_inlier=False, replaces=lc + 1)
    with pytest.raises(ConfigError, match="not a robust edge"):
        pg.add_pose_between(s0, s1, np.zeros(3), REG_COV, known_inlier=False, replaces=2)


# sha256 (first 16 hex digits) of the poses (and, for robust edges, the weights) of graphs
# built without ``replaces``, computed with the back-end before replacement existed.
PINNED = {
    ("isam2", False): "70adf3460fea1526",
    ("isam2", True): "8c13a7ee940c196d",
    ("gnc", True): "8757e741b757466f",
}


@pytest.mark.parametrize(("kind", "robust"), list(PINNED), ids=[f"{k}-{'robust' if r else 'inlier'}" for k, r in PINNED])
def test_graphs_without_replacement_solve_bit_for_bit_as_before(kind: str, robust: bool) -> None:
    pg = build(BackendConfig(kind=kind), robust, replace=False)
    h = hashlib.sha256()
    for label, pose in sorted(pg.poses().items()):
        h.update(repr(label).encode() + pose.tobytes())
    assert pg.last_result is not None
    h.update(np.array(list(pg.last_result.lc_weights.values())).tobytes())
    assert h.hexdigest()[:16] == PINNED[(kind, robust)]

"""Helpers shared by the back-end tests: the covariances of a well-posed survey, a
square loop of true poses and a drifting chain along true poses."""

import numpy as np

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig, PoseGraph

TIGHT = np.eye(3) * 1e-8
ODO_COV = np.diag([0.2, 0.2, 1e-4])
LC_COV = np.diag([0.1, 0.1, 1e-4])


def square_loop(n_per_side: int = 10, step_m: float = 10.0) -> np.ndarray:
    """True poses around a square, turning left at each corner."""
    poses = [np.zeros(3)]
    for k in range(1, 4 * n_per_side):
        turn = np.pi / 2 if k % n_per_side == 0 else 0.0
        poses.append(se2.compose(poses[-1], np.array([step_m, 0.0, turn])))
    return np.array(poses)


def chain_graph(cfg: BackendConfig, truth: np.ndarray, rng: np.random.Generator) -> PoseGraph:
    """One vehicle, prior at truth[0], noisy odometry along ``truth``."""
    pg = PoseGraph(cfg)
    pg.add_vehicle("a", "a", truth[0], TIGHT)
    dr = truth[0]
    for k in range(1, len(truth)):
        delta = se2.between(truth[k - 1], truth[k]) + rng.multivariate_normal(np.zeros(3), ODO_COV)
        dr = se2.compose(dr, delta)
        pg.add_node("a", k, dr)
        pg.add_odometry("a", k - 1, k, delta, ODO_COV)
    return pg

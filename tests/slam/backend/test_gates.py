"""Per-dimension chi-square inlier gates of the robust back-end
(cslam_sim.slam.backend.config and .solvers): a 2-dof landmark observation is judged at
χ²₂, a 3-dof Pose2 closure at χ²₃, in one GNC solve."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError
from scipy.stats import chi2

from cslam_sim.core import se2
from cslam_sim.slam.backend import CHI2_3DOF_99, BackendConfig, PoseGraph

TIGHT = np.eye(3) * 1e-10
SIGMA = 0.1


def test_gates_per_dimension_from_threshold_or_probability() -> None:
    cfg = BackendConfig()
    assert cfg.gate(3) == CHI2_3DOF_99  # exactly the configured 3-dof threshold
    assert cfg.gate(2) == pytest.approx(chi2.ppf(0.99, 2), rel=1e-9)  # 9.2103
    assert cfg.gate(1) == pytest.approx(chi2.ppf(0.99, 1), rel=1e-9)
    # a custom 3-dof threshold fixes the probability of every other gate
    loose = BackendConfig(inlier_threshold=0.05)
    p = chi2.cdf(0.05, 3)
    assert loose.gate(3) == 0.05 and loose.gate(2) == pytest.approx(chi2.ppf(p, 2), rel=1e-9)
    assert loose.gate_probability() == pytest.approx(p, rel=1e-9)
    # far tail: still finite and ordered (computed through the survival function)
    far = BackendConfig(inlier_threshold=200.0)
    assert np.isfinite(far.gate(2)) and far.gate(2) < 200.0
    prob = BackendConfig(inlier_probability=0.95)
    assert prob.gate(3) == pytest.approx(7.8147, abs=1e-4) and prob.gate(2) == pytest.approx(
        5.9915, abs=1e-4
    )
    with pytest.raises(ValidationError):
        BackendConfig(inlier_threshold=11.0, inlier_probability=0.95)  # one spelling only
    with pytest.raises(ValidationError):
        BackendConfig(inlier_probability=1.0)


def gated_graph(
    cfg: BackendConfig, d2_closure: float | None, d2_obs: float | None
) -> tuple[PoseGraph, int | None, int | None]:
    """Poses and a landmark nailed down by tight priors; one Pose2 closure and/or one
    landmark sighting whose squared Mahalanobis residual is ``d2`` (offset along one axis
    of a diagonal covariance), so the gate alone decides."""
    a0, a1 = np.zeros(3), np.array([20.0, 0.0, 0.0])
    landmark = np.array([10.0, 10.0])
    pg = PoseGraph(cfg)
    pg.add_vehicle("a", "a", a0, TIGHT)
    pg.add_node("a", 1, a1)
    pg.add_pose_prior(("a", 1), a1, TIGHT)
    pg.add_odometry("a", 0, 1, se2.between(a0, a1), np.eye(3))
    pg.add_landmark(0, landmark)
    pg.add_landmark_prior(0, landmark, np.eye(2) * 1e-10)
    lc = obs = None
    if d2_closure is not None:
        delta = se2.between(a0, a1) + np.array([np.sqrt(d2_closure) * SIGMA, 0.0, 0.0])
        lc = pg.add_loop_closure("a", 0, "a", 1, delta, np.diag([SIGMA**2, SIGMA**2, 1e-4]))
    if d2_obs is not None:
        bearing, range_m = np.pi / 4, np.hypot(10.0, 10.0) + np.sqrt(d2_obs) * SIGMA
        obs = pg.add_landmark_bearing_range(
            ("a", 0), 0, bearing, range_m, np.diag([1e-4, SIGMA**2])
        )
    return pg, lc, obs


@pytest.mark.parametrize(
    ("d2", "closure_kept", "obs_kept"),
    [(8.0, True, True), (10.0, True, False), (12.5, False, False)],
    ids=["below-both", "between-chi2_2-and-chi2_3", "above-both"],
)
def test_mixed_graph_judges_each_factor_at_its_own_dimension(
    d2: float, closure_kept: bool, obs_kept: bool
) -> None:
    """χ²₂(0.99) = 9.21 < d² = 10 < χ²₃(0.99) = 11.34: the sighting is rejected, the
    closure with the same d² kept."""
    pg, lc, obs = gated_graph(BackendConfig(), d2, d2)
    res = pg.optimize()
    assert res.method == "gnc-tls"
    assert (res.lc_weights[lc] > 0.5) == closure_kept
    assert (res.obs_weights[obs] > 0.5) == obs_kept
    for w in (res.lc_weights[lc], res.obs_weights[obs]):
        assert w < 1e-3 or w > 1 - 1e-3  # TLS ends binary here


@pytest.mark.parametrize("d2", [8.5, 10.0])
def test_single_dimension_graphs_use_that_dimension_gate(d2: float) -> None:
    """Only sightings: the scalar 2-dof gate (9.21); only closures: the 3-dof one."""
    pg, _, obs = gated_graph(BackendConfig(), None, d2)
    assert (pg.optimize().obs_weights[obs] > 0.5) == (d2 < chi2.ppf(0.99, 2))
    pg, lc, _ = gated_graph(BackendConfig(), d2, None)
    assert pg.optimize().lc_weights[lc] > 0.5  # both below 11.34


def test_probability_setting_moves_both_gates() -> None:
    """At p = 0.95 (gates 5.99 and 7.81) d² = 7 keeps the closure, rejects the sighting;
    at p = 0.999 (13.8 and 16.3) both are kept."""
    res = gated_graph(BackendConfig(inlier_probability=0.95), 7.0, 7.0)[0].optimize()
    assert res.lc_weights[0] > 0.5 and res.obs_weights[0] < 0.5
    res = gated_graph(BackendConfig(inlier_probability=0.999), 7.0, 7.0)[0].optimize()
    assert res.lc_weights[0] > 0.5 and res.obs_weights[0] > 0.5

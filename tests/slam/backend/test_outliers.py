"""Outlier-robustness mechanics (cslam_sim.testing.outliers): 20 % of a multi-vehicle
graph's true closures replaced by random false ones."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.slam.backend import BackendConfig
from cslam_sim.testing.outliers import (
    outlier_robustness,
    position_rmse,
    replace_with_false_closures,
    spec_from_pose_graph,
    synthetic_multi_vehicle,
)


@pytest.fixture(scope="module")
def survey() -> tuple:
    return synthetic_multi_vehicle(np.random.default_rng(1), n_vehicles=3, lc_radius_m=40.0)


def test_synthetic_survey_has_inter_vehicle_closures_and_a_lost_submap(survey: tuple) -> None:
    spec, truth = survey
    assert len(spec.vehicles) == 3 and len(spec.closures) == 40
    assert all(c.node_a[0] != c.node_b[0] for c in spec.closures)  # legs cross between vehicles
    for v in spec.vehicles:
        assert (v.name, 3) not in spec.nodes  # lost submap
        assert any(o[0] == v.name and (o[1], o[2]) == (2, 4) for o in spec.odometry)
    assert set(truth) == set(spec.nodes)


def test_replacement_is_seeded_counts_and_flags(survey: tuple) -> None:
    spec, _ = survey
    a = replace_with_false_closures(spec, 0.2, np.random.default_rng(5))
    b = replace_with_false_closures(spec, 0.2, np.random.default_rng(5))
    flags = [c.is_false for c in a.closures]
    assert sum(flags) == 8 and len(a.closures) == len(spec.closures)
    assert [c.node_a for c in a.closures] == [c.node_a for c in b.closures]
    assert all(np.array_equal(x.delta, y.delta) for x, y in zip(a.closures, b.closures))
    kept = [c for c in a.closures if not c.is_false]
    assert all(any(c is o for o in spec.closures) for c in kept)  # true ones untouched
    assert not any(c.is_false for c in spec.closures)  # input not mutated


def test_gnc_keeps_ate_with_20_percent_false_closures(survey: tuple) -> None:
    """All false closures rejected; ATE within 10 % of the run with the false closures
    simply removed (the oracle: the best any rejection can do) and still far below DR;
    plain LM is wrecked. (Against the run with all 40 true closures the ratio here is
    ~1.2: losing 8 true closures costs that much on its own, whatever the back-end.)"""
    spec, truth = survey
    rep = outlier_robustness(spec, truth, BackendConfig(), np.random.default_rng(101), fraction=0.2)
    assert rep.n_false == 8
    assert rep.false_rejected_share == 1.0
    assert rep.true_kept_share >= 0.9
    assert rep.ate_clean_m < 0.5 * rep.ate_dr_m
    assert rep.ate_ratio_vs_oracle <= 1.10
    assert rep.ate_corrupted_m < 0.5 * rep.ate_dr_m
    assert rep.ate_corrupted_lm_m > 5 * rep.ate_corrupted_m


def test_spec_round_trips_through_pose_graph(survey: tuple) -> None:
    spec, truth = survey
    pg, ids = spec.build(BackendConfig())
    back = spec_from_pose_graph(pg)
    assert [v.name for v in back.vehicles] == [v.name for v in spec.vehicles]
    assert back.nodes.keys() == spec.nodes.keys()
    assert len(back.odometry) == len(spec.odometry) and len(back.closures) == len(ids)
    res_a = pg.optimize()
    res_b = back.build(BackendConfig())[0].optimize()
    assert position_rmse(res_a.poses, truth) == pytest.approx(position_rmse(res_b.poses, truth), abs=1e-9)

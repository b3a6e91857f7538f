"""End-to-end CSLAM on a short two-vehicle mission."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.scenario import load_scenario


@pytest.mark.parametrize("codec", ["ido", "png"])
def test_two_vehicle_ttt_beats_dead_reckoning(small_scenario, codec):
    """Loop closures found by the TTT front-end on decoded submaps pull the estimate below
    DR: lower ATE and a more consistent map; every accepted closure is a true inlier."""
    small_scenario["codec"] = {"kind": codec}
    small_scenario["comms"] = {"channel": {"kind": "ideal"}}
    res = run_scenario(load_scenario(small_scenario))
    m = res.metrics
    lc = m["loop_closures"]
    assert lc["intra"] + lc["inter"] >= 1
    assert lc["inlier_rate"] is not None and lc["inlier_rate"] >= 0.8
    assert m["ate_m"] < m["dr_ate_m"]
    assert m["consistency_error_m"] < m["dr_consistency_error_m"]
    # the estimate exists for every ping of every vehicle
    for tr in res.trajectories.values():
        assert tr.est is not None and np.isfinite(tr.est).all()
    rows = res.loop_closure_rows
    assert rows and {"true_inlier", "gnc_weight"} <= set(rows[0])


def test_network_losses_leave_the_server_consistent(small_scenario):
    """Over the lossy default channel some submaps are lost; the server still fuses the
    rest with odometry chained across the gaps and never decodes a corrupted map."""
    small_scenario["codec"] = {"kind": "ido"}
    small_scenario["comms"] = {"mac": {"kind": "csma", "initial_backoff_max_s": 20}}
    small_scenario["server"] = {"vehicle": "a"}
    res = run_scenario(load_scenario(small_scenario))
    m = res.metrics
    pk = m["packets"]
    assert 0 < pk["delivered"] < pk["offered"]
    own = sum(1 for o in res.products["bathy"]["submap_outlines"] if o["vehicle"] == "a")
    # the server fuses its own submaps and exactly the messages that arrived whole
    assert pk["submaps_fused"] == own + pk["delivered"]
    assert m["loop_closures"]["decode_failures"] == 0
    assert m["ate_m"] <= m["dr_ate_m"] * 1.05


def test_hypothesis_fallback_adds_true_closures_on_ido_maps(small_scenario):
    """On IDO-restored submaps the oriented-hypothesis fallback finds at least as many true
    loop closures as the TEASER chain alone, more in total, and keeps the inlier rate."""
    small_scenario["codec"] = {"kind": "ido"}
    small_scenario["comms"] = {"channel": {"kind": "ideal"}}
    true_closures = {}
    for on in (False, True):
        small_scenario["server"] = {"frontend": {"hypotheses": on}}
        res = run_scenario(load_scenario(small_scenario))
        accepted = [r for r in res.loop_closure_rows if r["accepted"]]
        true_closures[on] = sum(bool(r["true_inlier"]) for r in accepted)
        if on:
            assert res.metrics["loop_closures"]["inlier_rate"] >= 0.8
    assert true_closures[True] > true_closures[False]

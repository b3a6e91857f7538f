"""A mission's closed submaps keep their soundings in its spill file: the submaps and
their truth rows hold handles, and the run scores exactly as with the arrays in memory."""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from cslam_sim.core.spill import SpilledArray
from cslam_sim.core.truth import TruthTable
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.experiments.run.scoring import POSE_SETS, place_pose_set
from cslam_sim.io.jsonsafe import to_jsonable
from cslam_sim.metrics.mapping import merged_cloud
from cslam_sim.scenario import scenario_from_dict
from cslam_sim.sim import engine
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline
from tests.scenarios.conftest import TINY

SPILLED = ("points_anchor", "point_ping")


def _untimed(metrics: dict) -> str:
    """The metrics but their timing, as text (a NaN equals a NaN there)."""
    return json.dumps(to_jsonable({k: v for k, v in metrics.items() if k != "timing"}), sort_keys=True)


def test_a_missions_submaps_hold_handles_and_place_as_arrays_do():
    mission = Mission(scenario_from_dict(TINY))
    pipeline = attach_pipeline(mission)
    mission.run()
    pipeline.finalize()
    submaps = mission.submaps
    assert len(submaps) >= 2
    plain_truth = TruthTable()
    plain = []
    for sm in submaps:
        row = mission.truth[sm.product_key]
        for name in SPILLED:
            assert isinstance(getattr(sm, name), SpilledArray)
        assert isinstance(row.points_true_world, SpilledArray)
        assert sm.points_anchor.dtype == np.float32 and sm.point_ping.dtype == np.int16
        plain.append(dataclasses.replace(sm, **{n: np.asarray(getattr(sm, n)) for n in SPILLED}))
        plain_truth.record(sm.product_key, dataclasses.replace(
            row, points_true_world=np.asarray(row.points_true_world)))
    assert all(type(p.points_anchor) is np.ndarray for p in plain)
    est_anchor = pipeline.anchor_estimates()
    # an estimated trajectory: each submap re-rendered ping by ping (or moved rigidly)
    shifted = {n: (tr.t_s, tr.dr + np.array([1.5, -2.0, 0.01])) for n, tr in mission.tracks.items()}
    for est_pings in (shifted, None):
        for name in POSE_SETS:
            a = place_pose_set(submaps, mission.truth, name, est_anchor, est_pings)
            b = place_pose_set(plain, plain_truth, name, est_anchor, est_pings)
            assert a.dtype == b.dtype and len(a) > 1000 and a.tobytes() == b.tobytes()
    for anchors in ("dr", est_anchor):
        (pa, ia), (pb, ib) = merged_cloud(submaps, anchors), merged_cloud(plain, anchors)
        assert pa.tobytes() == pb.tobytes() and np.array_equal(ia, ib)


def test_the_run_scores_as_with_the_soundings_in_memory(monkeypatch):
    spilled = run_scenario(scenario_from_dict(TINY))
    monkeypatch.setattr(engine, "SpillFile", lambda: None)  # the builders keep the arrays
    mission = Mission(scenario_from_dict(TINY))
    mission.run()
    assert mission.submaps and all(type(sm.points_anchor) is np.ndarray for sm in mission.submaps)
    in_memory = run_scenario(scenario_from_dict(TINY))
    assert spilled.metrics["submaps"] == in_memory.metrics["submaps"]
    assert _untimed(spilled.metrics) == _untimed(in_memory.metrics)
    for name, traj in in_memory.trajectories.items():
        for f in dataclasses.fields(traj):
            np.testing.assert_array_equal(getattr(spilled.trajectories[name], f.name), getattr(traj, f.name))

"""The ID(O)-paper-scale scores of a run (docs/metrics.md): consistency-based error,
pooled mean position error and inlier rates at three thresholds, beside the older keys."""

from __future__ import annotations

from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.scenario import load_scenario


def test_dr_only_run_has_the_paper_scale_keys(small_scenario):
    """Without loop closures the estimate is DR: its CBEE and pooled mean error equal DR's
    up to the draws (each pose set has its own stream) and the float32 anchors; the
    true-pose map is more consistent; no accepted closure, so every inlier rate is null."""
    small_scenario["duration_s"] = 900
    small_scenario["server"] = {"frontend": {"kind": "none"}}
    small_scenario["comms"] = {"channel": {"kind": "ideal"}}
    m = run_scenario(load_scenario(small_scenario)).metrics
    for key in ("consistency_cbee_m", "dr_consistency_cbee_m", "truepose_consistency_cbee_m",
                "mean_position_error_m", "dr_mean_position_error_m"):
        assert m[key] is not None and m[key] > 0, key
    assert abs(m["consistency_cbee_m"] - m["dr_consistency_cbee_m"]) < 0.1 * m["dr_consistency_cbee_m"]
    assert m["truepose_consistency_cbee_m"] < m["dr_consistency_cbee_m"]
    assert abs(m["mean_position_error_m"] - m["dr_mean_position_error_m"]) < 1e-3
    # both tracks have the same number of poses here, and a mean never exceeds an RMSE
    assert m["dr_mean_position_error_m"] <= m["dr_ate_m"] + 1e-9
    assert m["loop_closures"]["inlier_rate_at"] == {"2cell_2deg": None, "10m_2deg": None, "20m_5deg": None}

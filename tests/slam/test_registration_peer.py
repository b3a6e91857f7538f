"""Peer comparison smoke test: on identical correspondences our TEASER-style solver is at
least as accurate and at least as successful as Open3D's correspondence RANSAC (skipped
when open3d is not installed; the full table is ``benchmarks/studies/registration_peer.py``)."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.testing import registration_peer as bench

o3d = pytest.importorskip("open3d")


def test_ours_at_least_as_accurate_and_successful_as_open3d() -> None:
    """At 30 % and 5 % inliers (150 correspondences, 4 trials each) our success rate is not
    lower and our median rotation and translation errors are not larger."""
    rows = bench.run(o3d, 150, 4, 1, shares=(0.3, 0.05))
    for s_ours, s_o3d in zip(*[[s for s in bench.summarise(rows) if s["solver"] == name]
                               for name in ("ours", "open3d_ransac")]):
        assert s_ours["inlier_share"] == s_o3d["inlier_share"]
        assert s_ours["success_rate"] >= s_o3d["success_rate"]
        assert s_ours["median_rot_err_deg"] <= s_o3d["median_rot_err_deg"]
        assert s_ours["median_trans_err_m"] <= s_o3d["median_trans_err_m"]
        assert np.isfinite(s_ours["median_time_s"])

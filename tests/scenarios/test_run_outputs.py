"""End-to-end run: the files and keys of docs/outputs.md, exit codes, determinism."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.io.raster import read_geotiff
from cslam_sim.io.tables import LOOP_CLOSURE_COLUMNS, PACKET_COLUMNS, TRAJECTORY_COLUMNS
from cslam_sim.io.tum import read_tum
from cslam_sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
METRIC_KEYS = {
    "scenario", "seed", "codec", "submaps", "ate_m", "dr_ate_m", "consistency_error_m",
    "dr_consistency_error_m", "truepose_consistency_error_m", "map_error_m", "dr_map_error_m",
    "truepose_map_error_m", "map_coverage", "loop_closures", "packets", "sim_time_s", "timing",
}


def header(path: Path) -> list[str]:
    with open(path, newline="") as f:
        return next(csv.reader(f))


def test_cli_run_writes_contract_files(tmp_path, small_scenario):
    small_scenario["server"] = {"frontend": {"kind": "none"}}
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(small_scenario))
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "cslam_sim", "run", str(f), "--out", str(out), "--quiet",
                          "--set", "duration_s=900"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert METRIC_KEYS <= set(m)
    assert {"candidates", "intra", "inter", "inliers", "inlier_rate", "gnc_rejected"} <= set(m["loop_closures"])
    assert {"offered", "delivered", "lost", "bytes_delivered", "latency_s", "frames_sent",
            "frames_delivered", "energy_j"} <= set(m["packets"])
    assert {"wall_time_s", "realtime_factor", "realtime_ratio"} <= set(m["timing"])
    mem = m["timing"]["resident_gb"]
    if sys.platform.startswith("linux"):  # read from /proc: the resident set and its peaks
        assert 0.05 < mem["mission_end"] <= mem["peak_mission"] <= mem["peak_scored"] < 8.0
    assert header(out / "trajectories.csv") == list(TRAJECTORY_COLUMNS)
    assert header(out / "packets.csv") == list(PACKET_COLUMNS)
    assert header(out / "loop_closures.csv") == list(LOOP_CLOSURE_COLUMNS)
    for v in ("a", "b"):
        for k in ("truth", "dr", "est"):
            assert (out / "tum" / f"{v}_{k}.tum").exists()
    truth = read_tum(out / "tum" / "a_truth.tum")
    assert len(truth.t_s) == 901
    dem = read_geotiff(out / "map.tif")
    assert np.isfinite(dem.z).mean() > 0.3
    for png in ("trajectories.png", "map.png", "map_error.png", "consistency_hist.png", "server_map_error.png"):
        assert (out / png).stat().st_size > 1000
    # the server's own map, its store and its graph
    assert {"submaps", "map_error_m", "consistency_error_m", "map_coverage"} <= set(m["server_map"])
    assert np.isfinite(read_geotiff(out / "server_map.tif").z).mean() > 0.3
    from cslam_sim.mapping.store import open_store

    store = open_store(out / "map.sqlite")
    try:
        assert len(store.keys()) == m["server_map"]["submaps"] == m["packets"]["submaps_fused"]
    finally:
        store.close()
    import gtsam

    _graph, values = gtsam.readG2o(str(out / "graph.g2o"), False)
    # every vehicle's start node plus one anchor node per fused submap
    assert values.size() == 2 + m["packets"]["submaps_fused"]
    # the ATE in metrics.json is the mean of per-vehicle RMSEs of the TUM files
    rmses = []
    for v in ("a", "b"):
        t = read_tum(out / "tum" / f"{v}_truth.tum")
        e = read_tum(out / "tum" / f"{v}_dr.tum")
        rmses.append(np.sqrt(np.mean((t.x - e.x) ** 2 + (t.y - e.y) ** 2)))
    assert abs(np.mean(rmses) - m["dr_ate_m"]) < 1e-6


def test_bad_output_folder_exits_2(tmp_path, small_scenario):
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(small_scenario))
    blocker = tmp_path / "file"
    blocker.write_text("x")
    res = subprocess.run([sys.executable, "-m", "cslam_sim", "run", str(f), "--out", str(blocker / "sub")],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 2 and "Traceback" not in res.stderr


def test_same_seed_same_results_bit_for_bit(small_scenario):
    small_scenario["duration_s"] = 700
    small_scenario["server"] = {"frontend": {"kind": "none"}}
    a = run_scenario(load_scenario(small_scenario))
    b = run_scenario(load_scenario(small_scenario))
    strip = lambda m: {k: v for k, v in m.items() if k != "timing"}  # noqa: E731
    assert json.dumps(strip(a.metrics), sort_keys=True) == json.dumps(strip(b.metrics), sort_keys=True)
    for name in a.trajectories:
        assert np.array_equal(a.trajectories[name].dr, b.trajectories[name].dr)
    assert a.packet_rows == b.packet_rows
    c = run_scenario(load_scenario({**small_scenario, "seed": 4}))
    assert not np.array_equal(a.trajectories["a"].dr, c.trajectories["a"].dr)


def test_dr_only_estimate_is_dr(small_scenario):
    """Without loop closures the estimate is DR (up to the float32 anchors of the navigation
    header): consistency and ATE equal DR's, and the true-pose map is the better ceiling."""
    small_scenario["duration_s"] = 900
    small_scenario["server"] = {"frontend": {"kind": "none"}}
    small_scenario["comms"] = {"channel": {"kind": "ideal"}}
    m = run_scenario(load_scenario(small_scenario)).metrics
    assert abs(m["consistency_error_m"] - m["dr_consistency_error_m"]) < 0.01 * m["dr_consistency_error_m"]
    assert abs(m["ate_m"] - m["dr_ate_m"]) < 1e-3
    assert m["truepose_consistency_error_m"] < m["dr_consistency_error_m"]
    assert m["truepose_map_error_m"] < m["dr_map_error_m"]

"""The ``mss_scan`` product on the product path: scan-line blocks built on the vehicle,
their message, every line a scan-line node, the three methods (dr, sota, ssf) on the same
lines in their own graphs, and their scores and figures in the run folder."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.errors import DecodeError
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.experiments.run.outputs import save_run
from cslam_sim.mapping.products import PRODUCTS, MessageContext
from cslam_sim.mapping.products.mss_scan import KIND, ScanLines
from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES
from cslam_sim.scenario import load_scenario, read_yaml
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline
from cslam_sim.slam import mss_scan
from cslam_sim.slam.backend.factors import SCANLINE_SUFFIX
from cslam_sim.slam.mss_scan import METHODS

ROOT = Path(__file__).resolve().parents[2]
POOL = ROOT / "scenarios" / "mss_pool_rectangles.yaml"


def _short_pool(duration_s: float, seed: int = 1) -> dict:
    data = read_yaml(POOL)
    data["duration_s"] = duration_s
    data["seed"] = seed
    return data


def _block(rng: np.random.Generator, n: int = 12, bins: int = 40) -> ScanLines:
    dr = np.cumsum(rng.normal(0.0, [0.01, 0.01, 0.001], (n, 3)), axis=0) + [2.0, 1.0, 0.3]
    return ScanLines("rov", 7, 84, 10.0 + 0.05 * np.arange(n), dr, se2.wrap_angle(0.1 + 0.0157 * np.arange(n)),
                     rng.random((n, bins)).astype(np.float32), 0.015, 400, 6e-4, np.diag([1e-3, 2e-3, 1e-6]))


def test_a_block_message_carries_its_lines_and_refuses_bad_bytes() -> None:
    kind = PRODUCTS.get(KIND)
    b = _block(np.random.default_rng(3))
    msg = kind.encode(b, MessageContext(None, None, 1))
    assert len(msg) == NAV_HEADER_BYTES + 20 + b.n_lines * (20 + b.intensity.shape[1])
    rx = kind.decode(msg, MessageContext(None, None))
    got = rx.content
    assert rx.nav.vehicle_index == 1 and rx.nav.index == 7 and got.first_line == 84
    assert np.allclose(got.dr, b.dr, atol=1e-5) and np.allclose(got.t_s, b.t_s, atol=1e-5)
    assert np.allclose(se2.wrap_angle(got.gamma_rad - b.gamma_rad), 0.0, atol=1e-4)
    assert np.max(np.abs(got.intensity - b.intensity)) <= 0.5 / 255 + 1e-6  # 8-bit intensities
    assert (got.lines_per_scan, got.bin_m, got.noise_level) == (400, pytest.approx(0.015), pytest.approx(6e-4))
    with pytest.raises(DecodeError):
        kind.decode(msg[:-1], MessageContext(None, None))
    assert kind.own(b, 0).content is b and kind.own(b, 0).payload is None


@pytest.fixture(scope="module")
def pool_mission():
    """65 s of the rectangles run (13 blocks, 10 scans) and the server's methods."""
    mission = Mission(load_scenario(_short_pool(65.0)))
    pipeline = attach_pipeline(mission)
    mission.run()
    pipeline.finalize()
    return mission, pipeline


def test_every_line_is_a_scan_line_node_in_each_methods_own_graph(pool_mission) -> None:
    mission, pipeline = pool_mission
    server = pipeline.server
    methods = server.state(KIND)["methods"]
    lines = sum(p.n_lines for p in mission.products_of(KIND))
    assert lines > 1200 and all(m.vehicles["rov"].poses.shape == (lines, 3) for m in methods.values())
    ssf, sota = methods["ssf"], methods["sota"]
    assert ssf.view is server and sota.view is not server and methods["dr"].view is None
    for m in (ssf, sota):
        graph = m.view.graph
        nodes = [lb for lb in graph.poses() if lb[0] == "rov" + SCANLINE_SUFFIX]
        assert len(nodes) == lines  # one node per line, in its own graph
    assert ssf.view.graph is not sota.view.graph
    # the same lines, the same registration rule: sota formed each scan once, ssf re-rendered
    assert set(ssf.vehicles["rov"].formation.scans) == set(sota.vehicles["rov"].formation.scans)
    assert all(s.version == 0 for s in sota.vehicles["rov"].formation.scans.values())
    assert ssf.rerendered > 0 and any(s.version > 0 for s in ssf.vehicles["rov"].formation.scans.values())
    assert sota.accepted > 0 and ssf.accepted > 0
    # a re-rendered scan registered again replaces its factor: never two factors for a pair
    robust = [e for e in ssf.view.graph.between_edges() if e.lc_id is not None]
    pairs = {(e.node_a, e.node_b) for e in robust}
    assert len(pairs) == len(robust) == sum(1 for p in ssf.pairs.values() if p.lc_id is not None)
    # dr keeps the navigation: its lines are the DR poses the blocks carry
    dr_lines = np.vstack([p.dr for p in mission.products_of(KIND)])
    assert np.array_equal(methods["dr"].line_poses("rov"), dr_lines)


def test_sota_scans_are_formed_from_navigation_alone(pool_mission) -> None:
    """A sota scan's lines sit where DR puts them relative to its reference line, however
    the graph moved them since; an ssf scan's where its latest rendering put them."""
    _, pipeline = pool_mission
    methods = pipeline.server.state(KIND)["methods"]
    for name in ("sota", "ssf"):
        v = methods[name].vehicles["rov"]
        dr = v.dr_array()
        for scan in v.formation.scans.values():
            rel_dr = se2.between(dr[scan.ref_index][None, :], dr[scan.lines.start:scan.lines.stop])
            same = np.allclose(scan.rel_poses, rel_dr, atol=1e-9)
            assert same if name == "sota" else True
    ssf = methods["ssf"].vehicles["rov"]
    moved = [s for s in ssf.formation.scans.values() if s.version > 0]
    assert any(not np.allclose(s.rel_poses, se2.between(ssf.dr_array()[s.ref_index][None, :],
                                                         ssf.dr_array()[s.lines.start:s.lines.stop]), atol=1e-6)
               for s in moved)


def test_local_candidates_are_scans_of_the_previous_rotation(pool_mission, monkeypatch) -> None:
    """The newest scan's local candidates are the LOCAL_SCANS scans of the previous
    rotation, newest first; no candidate shares a line with it, and global ones are at
    least GLOBAL_MIN_GAP rotations older."""
    _, pipeline = pool_mission
    method = pipeline.server.state(KIND)["methods"]["sota"]
    f = method.vehicles["rov"].formation
    b = max(f.scans)
    per_rotation = f.lines_per_scan // f.hop
    assert per_rotation == 4 and b >= 2 * per_rotation - 1
    for n in (1, per_rotation, per_rotation + 3):
        monkeypatch.setattr(mss_scan, "LOCAL_SCANS", n)
        candidates = method._candidates("rov", b)
        local = [sid for _, sid, kind in candidates if kind == "local"]
        assert local == [b - per_rotation - j for j in range(min(n, per_rotation))]
        for _, sid, kind in candidates:
            assert not set(f.scans[sid].lines) & set(f.scans[b].lines)
            if kind == "global":
                assert sid <= b - mss_scan.GLOBAL_MIN_GAP * per_rotation and sid not in local


def test_a_run_folder_reports_the_three_methods(tmp_path) -> None:
    result = run_scenario(load_scenario(_short_pool(45.0, seed=2)))
    save_run(result, tmp_path, figures=True)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    m = metrics["methods"]
    assert m["scan_time_s"] == pytest.approx(19.9, abs=0.01)
    for name in METHODS:
        assert m[name]["mean_error_m"] > 0 and m[name]["error_std_m"] > 0 and m[name]["scan_lines"] > 900
        # the mean error vector is never longer than the mean error; the rigid fit leaves some of it
        assert 0 <= m[name]["offset_m"] <= m[name]["mean_error_m"]
        assert 0 < m[name]["aligned_error_m"] and abs(m[name]["rotation_deg"]) < 10
        assert metrics["timing"]["methods"][name]["time_per_scan_wall_s"] > 0
        assert 0 <= m[name]["wall_rms_m"] <= 1.0  # the tank's walls
        assert (tmp_path / "mss" / f"{name}_map.png").exists()
        assert len(list((tmp_path / "mss").glob(f"{name}_scan*_cartesian.png"))) == 1
        assert len(list((tmp_path / "mss").glob(f"{name}_scan*_polar.png"))) == 1
    assert m["dr"]["registrations"] is None and m["ssf"]["registrations"]["pairs"] > 0
    # the run's estimated trajectory is SSF's: its lines' final poses at the block anchors
    tr = result.trajectories["rov"]
    assert tr.est is not None and np.all(np.isfinite(tr.est))
    assert metrics["timing"]["methods"].keys() == set(METHODS)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="an unmet target: SSF won 0 of 3 paired seeds on 140 s rectangle runs "
                   "(docs/mss.md, \"Results\"); strict, so it fails the day SSF wins")
def test_ssf_beats_sota_on_short_rectangle_runs_in_two_of_three_seeds() -> None:
    wins = 0
    for seed in (1, 2, 3):
        m = run_scenario(load_scenario(_short_pool(140.0, seed=seed))).metrics["methods"]
        wins += m["ssf"]["mean_error_m"] < m["sota"]["mean_error_m"]
    assert wins >= 2

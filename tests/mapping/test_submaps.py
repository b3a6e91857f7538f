"""Submap building: anchors, frames, break criteria (Roman & Singh §IV-B)."""

from __future__ import annotations

import numpy as np

from cslam_sim.core import se2
from cslam_sim.mapping.submaps import SubmapBuilder, SubmapConfig
from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission, generate_submaps


def scenario(terrain: dict, criteria: dict | None = None, pings: int = 150, duration: float = 1200):
    return load_scenario({
        "duration_s": duration, "seed": 5,
        "terrain": {"extent_m": [1800, 1800], "mean_depth_m": 120, **terrain},
        "vehicles": [{"name": "a", "plan": {"kind": "lawnmower", "origin": [300, 300], "leg_length_m": 1200,
                                            "spacing_m": 200, "legs": 3}, "altitude_m": 60}],
        "submaps": {"pings": pings, "criteria": criteria or {"kind": "count"}, "min_final_pings": 20},
    })


def test_count_criterion_and_anchor_frame():
    """Count breaking gives `pings`-ping submaps; points in the anchor frame map back to the
    DR-projected points; the anchor is the middle ping; the grid covers the points."""
    m = Mission(scenario({"kind": "fractal"}))
    m.run()
    subs = m.submaps
    assert all(s.n_pings == 150 for s in subs[:-1])
    for s in subs[:3]:
        assert s.anchor_ping == s.n_pings // 2
        assert np.allclose(s.ping_poses_rel[s.anchor_ping], 0.0)
        world = s.points_world()
        # the grid (made from the float64 points) covers the points kept as float32 to 1e-4 m
        x0, x1, y0, y1 = s.grid.extent
        assert (world[:, 0] > x0 - 1e-4).all() and (world[:, 0] < x1 + 1e-4).all()
        assert (world[:, 1] > y0 - 1e-4).all() and (world[:, 1] < y1 + 1e-4).all()
        # moving by the identity correction changes nothing; by a pure shift, shifts all points
        moved = s.points_world(se2.compose(np.array([10.0, -5.0, 0.0]), s.anchor_dr))
        assert np.allclose(moved[:, :2] - world[:, :2], [10.0, -5.0])
        true_pts = m.truth[s.product_key].points_true_world
        assert true_pts.shape == world.shape
    # consecutive submaps: time spans tile the mission
    assert all(b.t_start_s == a.t_end_s + 1.0 for a, b in zip(subs, subs[1:]))


def test_roman_singh_flat_terrain_grows_until_dr_limit():
    """On a flat plane the point cloud is planar (ill-conditioned): submaps are not broken at
    `pings` but only when DR uncertainty since the submap origin passes max_dr_std_m."""
    crit = {"kind": "roman_singh", "max_condition": 2000, "max_dr_std_m": 12.0, "min_pings": 50, "max_pings": 2000}
    flat = generate_submaps(scenario({"kind": "plane", "slope_deg": 0.0}, crit, pings=100))
    rough = generate_submaps(scenario({"kind": "fractal", "relief_m": 60}, crit, pings=100))
    assert np.mean([s.n_pings for s in flat[:-1]]) > 1.5 * np.mean([s.n_pings for s in rough[:-1]])
    assert all(s.meta["relative_std_m"] >= 12.0 for s in flat[:-1])
    assert all(s.n_pings >= 100 for s in rough[:-1])


def test_builder_relative_covariance_matches_batch_propagation():
    """The builder's incremental covariance since the submap origin equals the batch
    linearised propagation of dr.propagate_covariance over the same motion (a gentle arc)."""
    from cslam_sim.world.dr import propagate_covariance, q_matrix

    b = SubmapBuilder("v", SubmapConfig(pings=10_000), noise_level=0.05)
    poses = [np.array([0.0, 0.0, 0.2])]
    for _ in range(399):
        poses.append(se2.compose(poses[-1], np.array([1.5, 0.0, 0.002])))
    for k, p in enumerate(poses):
        b.add_ping(float(k), p, np.zeros(3), np.zeros((3, 3)), np.zeros((0, 3)), 1.0)
    rel = se2.between(np.broadcast_to(poses[0], (400, 3)), np.array(poses))
    u = se2.between(np.array(poses[:-1]), np.array(poses[1:]))
    batch = propagate_covariance(rel[:-1, 2], u[:, :2], q_matrix(0.05))[-1]
    assert np.allclose(b.p_rel, batch, rtol=1e-9, atol=1e-12)
    # heading coupling: far more than the L·t random walk alone
    assert b.relative_std_m() > 1.5 * np.sqrt(2 * 0.05 * 399)


def test_relative_covariance_read_late_equals_growing_it_ping_by_ping():
    """The covariance grows when it is read: read once at the end or after every ping, it
    equals, bit for bit, the recursion applied ping by ping as each arrives."""
    from cslam_sim.world.dr import q_matrix

    rng = np.random.default_rng(2)
    poses = [np.array([10.0, -4.0, 0.7])]
    for _ in range(299):
        poses.append(se2.compose(poses[-1], np.array([1.5, rng.normal(0, 0.05), rng.normal(0, 0.01)])))
    dts = rng.uniform(0.5, 1.5, 300)
    late = SubmapBuilder("v", SubmapConfig(pings=10_000), noise_level=0.05)
    each = SubmapBuilder("v", SubmapConfig(pings=10_000), noise_level=0.05)
    ref, qd = np.zeros((3, 3)), q_matrix(0.05)
    for k, p in enumerate(poses):
        for b in (late, each):
            b.add_ping(float(k), p, np.zeros(3), np.zeros((3, 3)), np.zeros((0, 3)), float(dts[k]))
        each.relative_std_m()
        if k:  # the per-ping recursion, as the builder once ran it
            u = se2.between(poses[k - 1], p)
            h = float(poses[k - 1][2] - poses[0][2])
            c, s = np.cos(h), np.sin(h)
            f = np.eye(3)
            f[0, 2] = -(s * u[0] + c * u[1])
            f[1, 2] = c * u[0] - s * u[1]
            g = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            ref = f @ ref @ f.T + g @ (qd * float(dts[k])) @ g.T
    assert np.array_equal(late.p_rel, ref)
    assert np.array_equal(each.p_rel, ref)


def test_position_query_is_continuous():
    m = Mission(scenario({"kind": "fractal"}))
    p0 = m.position("a", 100.0)
    p1 = m.position("a", 100.5)
    assert 0.5 < np.linalg.norm(p1[:2] - p0[:2]) < 1.0 and p0[2] < 0


def test_rerender_with_dr_pings_reproduces_the_dr_map():
    """Re-rendering a submap ping by ping from its DR ping poses gives exactly its DR-projected
    points; from the true ping poses, its true-pose points."""
    from cslam_sim.experiments.run.scoring import rerender

    m = Mission(scenario({"kind": "fractal"}, duration=400))
    m.run()
    sm = m.submaps[0]
    tr = m.tracks[sm.vehicle]
    k = np.searchsorted(tr.t_s, sm.ping_times_s)
    assert np.allclose(rerender(sm, tr.dr[k]), sm.points_world(), atol=1e-9)
    assert np.allclose(rerender(sm, tr.true[k]), m.truth[sm.product_key].points_true_world, atol=1e-3)


def test_compiled_rerender_equals_the_numpy_one_bit_for_bit(monkeypatch) -> None:
    """The compiled placement of a submap's points (taken once numba is loaded) gives the
    numpy placement's coordinates exactly, for pose sets far from the DR one."""
    import pytest

    from cslam_sim.core import compiled
    from cslam_sim.experiments.run.scoring import rerender

    if not compiled.available():
        pytest.skip("numba is not installed")
    m = Mission(scenario({"kind": "fractal"}, duration=400))
    m.run()
    sm = m.submaps[0]
    tr = m.tracks[sm.vehicle]
    poses = tr.dr[np.searchsorted(tr.t_s, sm.ping_times_s)]
    moved = se2.compose(np.array([350.0, -20.0, 2.5]), poses)
    moved[:, 2] += np.linspace(0.0, 0.3, len(moved))  # a different turn for every ping
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: False)
    ref = [rerender(sm, p) for p in (poses, moved)]
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: True)
    for p, want in zip((poses, moved), ref):
        got = rerender(sm, p)
        assert got.dtype == want.dtype == np.float64
        np.testing.assert_array_equal(got, want)
    assert np.abs(ref[1] - ref[0]).max() > 100.0


def test_soundings_are_kept_as_float32_in_the_anchor_frame_within_1e4_m() -> None:
    """The builder keeps each sounding as float32 anchor-frame coordinates and a 16-bit ping
    number (14 bytes instead of 32); placed again they are within 1e-4 m of the float64
    projection with the DR ping poses, kilometres from the origin, and the submap's grid
    is the one made from the float64 points."""
    from cslam_sim.mapping.gridding import idw_grid

    rng = np.random.default_rng(4)
    cfg = SubmapConfig(pings=120, resolution_m=2.0)
    b = SubmapBuilder("v", cfg, noise_level=0.05)
    pose = np.array([3250.0, -4180.0, 0.7])
    poses, bodies = [], []
    for k in range(120):
        pose = se2.compose(pose, np.array([1.5, 0.0, 0.003]))
        body = np.column_stack([rng.uniform(-1, 1, 60), rng.uniform(-90, 90, 60), rng.uniform(140, 160, 60)])
        poses.append(pose)
        bodies.append(body)
        sm = b.add_ping(float(k), pose, pose, np.zeros((3, 3)), body, 1.0)
    assert sm is not None
    assert sm.points_anchor.dtype == np.float32 and sm.point_ping.dtype == np.int16
    exact = np.concatenate([se2.transform_points(p, body) for p, body in zip(poses, bodies)])
    placed = sm.points_world()
    assert placed.dtype == np.float64
    assert np.abs(placed - exact).max() < 1e-4
    from_exact = idw_grid(exact, 2.0, radius_cells=cfg.idw_radius_cells, power=cfg.idw_power)
    assert (sm.grid.x0, sm.grid.y0) == (from_exact.x0, from_exact.y0)
    assert np.allclose(sm.grid.z, from_exact.z, rtol=0, atol=1e-9, equal_nan=True)

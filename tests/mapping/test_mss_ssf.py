"""Synthetic scan formation (Algorithm 2 of the MSS paper): scans drawn with their lines'
poses, sharper with true poses than with DR, and re-rendered exactly where lines moved."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.mapping.ssf import (
    ScanFormation,
    ScanGrid,
    form_scan,
    image_entropy,
    line_displacement_m,
    polar_image,
    reference_index,
    scan_windows,
)
from cslam_sim.sensors.mss import Mss, line_time_s
from cslam_sim.slam.fourier import register_scans
from cslam_sim.world.vehicles import build_track

GRID = ScanGrid(half_width_m=3.0)
CENTRE = np.array([2.3, 1.3, 0.4])


@pytest.fixture(scope="module")
def pool_run(mss_pool):
    """130 s of the rectangles run: true and DR poses at each scan-line, and the lines."""
    terrain, vehicle, cfg = mss_pool
    track = build_track(0, vehicle, terrain.depth, terrain.contains, 130.0, 1.0 / vehicle.dr.rate_hz,
                        np.random.default_rng(2))
    states = list(track.states_at(np.arange(0.0, track.t_s[-1], line_time_s(cfg))))
    true = np.array([s[1] for s in states])
    dr = np.array([s[2] for s in states])
    lines = Mss(cfg, terrain, np.random.default_rng(2)).measure_many(true, np.array([s[4] for s in states]))
    return terrain, cfg, true, dr, lines


def _formation(lines, hop: int = 200) -> ScanFormation:
    f = ScanFormation(GRID, lines[0].bin_m, lines_per_scan=400, hop=hop)
    f.add_lines(lines)
    return f


def _static_scan(terrain, cfg, pose: np.ndarray, seed: int) -> np.ndarray:
    lines = Mss(cfg, terrain, np.random.default_rng(seed)).measure_many(np.tile(pose, (400, 1)), np.full(400, 0.75))
    return form_scan(np.array([ln.gamma_rad for ln in lines]), np.stack([ln.intensity for ln in lines]),
                     lines[0].bin_m, np.zeros((400, 3)), GRID)


def test_windows_and_reference_lines() -> None:
    assert scan_windows(1000, 400, 100) == [range(s, s + 400) for s in range(0, 601, 100)]
    assert scan_windows(399, 400, 100) == []
    w = range(400, 800)
    assert (reference_index(w, "first"), reference_index(w, "middle"), reference_index(w, "last")) == (400, 600, 799)


def test_a_scan_at_rest_draws_the_tank_where_it_is(mss_pool) -> None:
    """A sensor at rest at yaw 0.4 rad in the tank's centre: in its scan (its own frame)
    the east wall's echo lies on the line 2 m ahead along world east, i.e. at bearing
    -0.4 rad; the polar image holds that wall at 2 m in the row of gamma = 0."""
    terrain, _, cfg = mss_pool
    img = _static_scan(terrain, cfg, CENTRE, 1)
    assert img.shape == (128, 128) and img.dtype == np.float32
    # pixel centres in the scan frame -> world
    c = (np.arange(128) - 63.5) * GRID.cell_m
    x, y = np.meshgrid(c, c)
    world = se2.transform_points(CENTRE, np.column_stack([x.ravel(), y.ravel()]))
    bright = img.ravel() > np.quantile(img, 0.99)  # the brightest 1 %
    near_wall = (np.abs(world[:, 0] - 4.3) < 2 * GRID.cell_m) | (np.abs(world[:, 0] - 0.3) < 2 * GRID.cell_m) | (
        np.abs(world[:, 1] - 0.3) < 2 * GRID.cell_m) | (np.abs(world[:, 1] - 2.3) < 2 * GRID.cell_m)
    near_object = np.min([np.hypot(world[:, 0] - ox, world[:, 1] - oy) for ox, oy in
                          ((0.55, 2.05), (4.0, 0.5), (2.9, 2.15))], axis=0) < 0.35
    assert bright.sum() > 50 and np.mean(near_wall[bright] | near_object[bright]) > 0.97
    lines = Mss(cfg, terrain, np.random.default_rng(1)).measure_many(np.tile(CENTRE, (400, 1)), np.full(400, 0.75))
    polar = polar_image(np.array([ln.gamma_rad for ln in lines]), np.stack([ln.intensity for ln in lines]), 400)
    east = np.round((-0.4 + np.pi) / (2 * np.pi) * 400).astype(int)  # gamma pointing world east
    r_peak = (np.argmax(polar[east]) + 0.5) * lines[0].bin_m
    assert r_peak == pytest.approx(2.0 / np.cos(0.0), abs=0.05)


def test_true_poses_give_sharper_scans_than_dr(pool_run) -> None:
    """The same lines formed with the true poses and with DR (the scenario's DR setting,
    6e-4 at 20 Hz): every true-pose scan registers onto a scan taken at rest at its
    reference pose with a higher phase-correlation peak, and on average has a lower image
    entropy (0.08 nats lower over the run's 12 scans, lower in 11 of them: DR's drift
    inside a 20 s scan smears walls over 1-2 pixels)."""
    terrain, cfg, true, dr, lines = pool_run
    by_truth, by_dr = _formation(lines), _formation(lines)
    ids = by_truth.form_new(true)
    assert ids == by_dr.form_new(dr) and len(ids) == 12
    h_true = np.array([image_entropy(by_truth.scans[i].image) for i in ids])
    h_dr = np.array([image_entropy(by_dr.scans[i].image) for i in ids])
    assert h_true.mean() < h_dr.mean() - 0.05 and np.mean(h_true < h_dr) >= 0.75
    for i in ids[::2]:
        ref = _static_scan(terrain, cfg, by_truth.scans[i].ref_pose, 100 + i)
        sharp = register_scans(ref, by_truth.scans[i].image, GRID.cell_m)
        smeared = register_scans(ref, by_dr.scans[i].image, GRID.cell_m)
        assert sharp.peak > smeared.peak
        assert np.hypot(*sharp.delta[:2]) < 0.02 and abs(sharp.delta[2]) < np.deg2rad(0.5)


def test_rerendering_moves_exactly_the_affected_lines(pool_run) -> None:
    """Lines 450-470 move by 3 cm (2 bins) and line 1000 by 2 mm (below a quarter bin,
    3.75 mm): exactly the scans holding lines 450-470 are re-rendered, each equal to a
    fresh formation with the new poses and changed only in pixels those lines reach; the
    others keep their images. A rigid move of everything re-renders nothing."""
    _, _, true, _, lines = pool_run
    f = _formation(lines)
    f.form_new(true)
    before = {i: s.image.copy() for i, s in f.scans.items()}
    moved = true.copy()
    moved[450:471, :2] += np.array([0.03, -0.01])
    moved[1000, 0] += 0.002
    affected = sorted(i for i, s in f.scans.items() if set(s.lines) & set(range(450, 471)))
    assert affected == [1, 2] and 450 not in (f.scans[1].ref_index, f.scans[2].ref_index)
    assert f.stale(moved) == affected
    assert f.rerender(moved) == affected
    fresh = _formation(lines)
    for i, scan in f.scans.items():
        if i not in affected:
            assert scan.version == 0 and np.array_equal(scan.image, before[i])
            continue
        assert scan.version == 1
        assert np.array_equal(scan.image, fresh.render(i, moved).image)
        # pixels reached by the moved lines, drawn where they were and where they are
        gam = np.array([ln.gamma_rad for ln in lines[450:471]])
        inten = np.ones((21, lines[0].intensity.size))
        reach = [form_scan(gam, inten, lines[0].bin_m, se2.between(p[scan.ref_index][None], p[450:471]), GRID) > 0
                 for p in (true, moved)]
        changed = scan.image != before[i]
        assert changed.any() and not np.any(changed & ~(reach[0] | reach[1]))
    assert f.rerender(moved) == []  # nothing moved since
    shift = np.array([0.4, -0.2, 0.3])
    rigid = se2.compose(np.broadcast_to(shift, moved.shape), moved)
    assert f.stale(rigid) == []


def test_line_displacement_is_largest_at_an_end_of_the_line() -> None:
    old = np.zeros((3, 3))
    new = np.array([[0.01, 0.0, 0.0], [0.0, 0.0, 0.001], [0.0, 0.0, 0.0]])
    d = line_displacement_m(old, new, np.zeros(3), 3.0)
    assert d == pytest.approx([0.01, 3.0 * 2 * np.sin(0.0005), 0.0])
    ranges = np.linspace(0, 3.0, 301)[:, None]
    pts = lambda p: p[:2] + ranges * np.array([np.cos(p[2]), np.sin(p[2])])
    a, b = np.array([0.0, 0.0, 0.2]), np.array([0.003, -0.004, 0.2013])
    assert line_displacement_m(a[None], b[None], np.zeros(1), 3.0)[0] == pytest.approx(
        np.linalg.norm(pts(b) - pts(a), axis=1).max())

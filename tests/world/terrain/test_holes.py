"""Real DEMs with holes: a no-data cell under a track is not "leaves the terrain" — the
sonar gets no return there, an altitude-keeping vehicle holds its depth over it, a plan
outside the grid is still refused, and a mission over a grid that is half holes runs and
scores against the cells that have data."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError
from cslam_sim.metrics.mapping import map_error
from cslam_sim.sensors.config import MbesConfig
from cslam_sim.sensors.mbes import Mbes
from cslam_sim.world.terrain import Terrain, build_terrain
from cslam_sim.world.vehicles import VehicleConfig, build_track, depth_profile


def _flat_with_strip(x_lo: float, x_hi: float) -> Terrain:
    """A flat 100 m seabed, 2 km square, with a no-data strip x_lo <= x <= x_hi."""
    t = build_terrain({"kind": "plane", "slope_deg": 0.0, "extent_m": [2000, 2000],
                       "resolution_m": 5.0, "mean_depth_m": 100.0}, np.random.default_rng(0))
    xs, _ = t.grid.cell_centers()
    z = t.grid.z.copy()
    z[:, (xs >= x_lo) & (xs <= x_hi)] = np.nan
    return Terrain(grid=t.grid.with_z(z), name="plane")


def test_beams_landing_in_a_hole_return_nothing_but_rays_pass_over_it():
    """No return from beams that land in the hole; beams that cross over it at altitude
    and land on data beyond it still return; from right above the hole the outer beams
    reach the data on both sides."""
    t = _flat_with_strip(1040.0, 1080.0)
    cfg = MbesConfig(range_noise_frac=0.0, dropout_prob=0.0, beams=201, swath_deg=120)
    m = Mbes(cfg, t, np.random.default_rng(0))
    pose = np.array([1000.0, 1000.0, np.pi / 2])  # heading north: starboard is +x
    s = m.slant_ranges(pose, 40.0)  # 60 m altitude: the swath spans x 896..1104
    x_land = pose[0] - s * np.sin(m.angles)  # port is -x
    x_flat = pose[0] - 60.0 * np.tan(m.angles)
    # bilinear depth is NaN within half a cell of the no-data cells: 1037.5 < x < 1082.5
    in_hole = (x_flat > 1037.6) & (x_flat < 1082.4)
    assert in_hole.sum() >= 8 and np.all(np.isnan(s[in_hole]))
    beyond = x_flat > 1082.6  # passed over the hole
    assert beyond.sum() >= 3 and np.all(np.isfinite(s[beyond]))
    assert np.allclose(s[beyond], 60.0 / np.cos(m.angles[beyond]), rtol=1e-6)
    assert np.all(np.isfinite(s[(x_flat < 1037.4) | beyond]))
    assert np.nanmax(np.abs(x_land - x_flat)) < 1e-3
    above = m.slant_ranges(np.array([1060.0, 1000.0, np.pi / 2]), 40.0)
    assert np.isnan(above[m.angles.size // 2])  # nadir: in the hole
    assert np.isfinite(above[0]) and np.isfinite(above[-1])


def test_plan_over_holes_is_allowed_and_outside_the_grid_is_named():
    t = _flat_with_strip(900.0, 1100.0)
    vc = VehicleConfig(name="a", plan={"kind": "waypoints", "points": [[500, 1000], [1500, 1000]]},
                       altitude_m=50.0)
    track = build_track(0, vc, t.depth, t.in_extent, 900.0, 1.0, np.random.default_rng(0))
    over_hole = ~t.contains(track.true[:, 0], track.true[:, 1])
    assert over_hole.sum() > 100  # it crossed the strip
    # the terrain's "contains" (what the mission passes) also means its grid's extent
    again = build_track(0, vc, t.depth, t.contains, 900.0, 1.0, np.random.default_rng(0))
    assert np.array_equal(again.true, track.true) and np.array_equal(again.depth_m, track.depth_m)
    outside = VehicleConfig(name="a", plan={"kind": "waypoints",
                                            "points": [[500, 1000], [2500, 1000]]})
    with pytest.raises(ConfigError) as err:
        build_track(0, outside, t.depth, t.in_extent, 900.0, 1.0, np.random.default_rng(0))
    assert err.value.where == "vehicles.0.plan"
    assert "waypoint 1" in str(err.value) and "outside the terrain's grid" in str(err.value)


def test_altitude_keeping_holds_depth_over_a_hole():
    """Over a sloping seabed the vehicle follows the slope, holds the depth it had at the
    hole's entry while over the hole, then eases back to its altitude."""
    t = build_terrain({"kind": "plane", "slope_deg": 3.0, "extent_m": [2000, 500],
                       "resolution_m": 5.0, "mean_depth_m": 150.0}, np.random.default_rng(0))
    xs, _ = t.grid.cell_centers()
    z = t.grid.z.copy()
    z[:, (xs >= 800) & (xs <= 1000)] = np.nan
    holed = Terrain(grid=t.grid.with_z(z), name="plane")
    vc = VehicleConfig(name="a", plan={"kind": "waypoints", "points": [[100, 250], [1900, 250]]},
                       altitude_m=40.0)
    xy = np.stack([np.arange(100.0, 1900.0, 1.5), np.full(1200, 250.0)], axis=1)
    depth = depth_profile(xy, holed.depth, vc, 1.0)
    gap = ~holed.contains(xy[:, 0], xy[:, 1])
    k = np.flatnonzero(gap)
    assert k.size > 100 and np.ptp(depth[gap]) == 0.0
    assert depth[k[0]] == depth[k[0] - 1]  # the depth at entry, held
    after = k[-1] + 1 + 60  # 30 s after the exit the vehicle is back at its altitude
    assert depth[after] == pytest.approx(t.depth(xy[after, 0], 250.0) - 40.0, abs=1.5)
    assert np.all(np.abs(np.diff(depth)) < 1.0)  # no jump at the exit (eased back)
    full = depth_profile(xy, t.depth, vc, 1.0)  # without the hole: the same away from it
    far = xy[:, 0] < 700
    assert np.array_equal(depth[far], full[far])


def test_map_error_skips_no_data_truth_cells():
    """Cells whose truth is no-data do not count: an arbitrarily wrong DEM there changes
    nothing."""
    truth = Grid(z=np.full((20, 20), 50.0), x0=0.0, y0=0.0, resolution_m=5.0)
    z = truth.z.copy()
    z[5:10, 5:10] = np.nan
    holed = Terrain(grid=truth.with_z(z), name="t")
    dem = truth.with_z(np.full((20, 20), 50.5))
    wrong = dem.z.copy()
    wrong[6:9, 6:9] = 1000.0  # inside the truth's hole (away from its bilinear margin)
    assert map_error(dem, holed.depth) == pytest.approx(0.5)
    assert map_error(dem.with_z(wrong), holed.depth) == pytest.approx(0.5)



def test_chunked_march_equals_one_pass_over_every_sample() -> None:
    """The march evaluates a few samples at a time and drops rays once they crossed; its
    brackets equal those of one pass over every sample (holes, no crossing, a crossing at
    the first sample and after the last above one all included)."""
    from cslam_sim.world import raycast

    rng = np.random.default_rng(3)
    n, rays = 16, 4000
    s_grid = np.cumsum(rng.uniform(0.5, 2.0, (n, rays)), axis=0)
    table = rng.uniform(5.0, 30.0, rays)[None, :] - s_grid + 0.3 * np.sin(7.0 * s_grid)
    table[rng.random((n, rays)) < 0.15] = np.nan  # holes
    table[:, :50] = -1.0  # below at the first sample
    table[:, 50:100] = 1.0  # never crossing
    samples = {"n": 0}

    def gap(s: np.ndarray, cols) -> np.ndarray:
        """The table's value at each asked range (s holds rows of s_grid for rays cols)."""
        idx = np.arange(rays)[cols]
        out = np.empty(s.shape)
        for j, c in enumerate(idx):
            out[:, j] = table[np.searchsorted(s_grid[:, c], s[:, j]), c]
        samples["n"] += s.size
        return out

    first, crossed, has, last_above = raycast._march(gap, s_grid)
    below = table <= 0
    ref_first = np.argmax(below, axis=0)
    ref_crossed = below[ref_first, np.arange(rays)]
    above_before = (table > 0) & (np.arange(n)[:, None] < ref_first[None, :])
    ref_last = n - 1 - np.argmax(above_before[::-1], axis=0)
    assert np.array_equal(first, ref_first)
    assert np.array_equal(crossed, ref_crossed)
    assert np.array_equal(has, above_before.any(axis=0))
    assert np.array_equal(last_above, ref_last)
    assert samples["n"] < n * rays  # samples past a crossing were skipped

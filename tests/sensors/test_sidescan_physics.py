"""Side-scan sonar physics (cslam_sim.sensors.sidescan, sidescan_physics): shadow
geometry against the closed form and a brute-force ray march, slant-to-ground conversion,
the noise floor in shadows, determinism, batching, the along-track footprint and what a
ping carries."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.sensors import SENSORS, sidescan
from cslam_sim.sensors.sidescan import Sidescan, SidescanConfig, SidescanPing
from cslam_sim.sensors.sidescan_physics import (
    dequantise_db,
    ground_to_slant_flat,
    line_of_sight,
    quantise_db,
    slant_to_ground_flat,
)
from cslam_sim.world.raycast import cast_rays
from cslam_sim.world.terrain import Terrain, build_terrain

SEABED_M = 30.0
FLAT = {"kind": "plane", "slope_deg": 0.0, "extent_m": [200, 200], "resolution_m": 0.25,
        "mean_depth_m": SEABED_M, "seabed_backscatter": 0.001}
POSE = np.array([100.0, 100.0, 0.0])  # heading east: starboard is -y


def _terrain(objects=()):
    return build_terrain({**FLAT, "objects": list(objects)}, np.random.default_rng(0))


def _sonar(terrain, seed=0, **cfg):
    return Sidescan(SidescanConfig(**cfg), terrain, np.random.default_rng(seed))


def _starboard_echo(terrain, altitude_m):
    return _sonar(terrain).echo_many(POSE[None], np.array([SEABED_M - altitude_m])).echo[0, 1]


def _shadow_end_ground_m(terrain, bare, altitude_m, after_slant_m):
    """Ground range (flat-bed conversion) where the starboard echo climbs back to half of
    the bare seabed's behind the last empty bin past ``after_slant_m``."""
    sonar = _sonar(terrain)
    e, ref = _starboard_echo(terrain, altitude_m), _starboard_echo(bare, altitude_m)
    s = (np.arange(e.size) + 0.5) * sonar.bin_m
    empty = np.flatnonzero((e <= 1e-12 * ref.max()) & (s > after_slant_m))
    k = empty.max() + 1
    ratio = e / np.where(ref > 0, ref, np.inf)
    while ratio[k] < 0.5:
        k += 1
    frac = (0.5 - ratio[k - 1]) / (ratio[k] - ratio[k - 1])
    return float(slant_to_ground_flat((k - 0.5 + frac) * sonar.bin_m, altitude_m))


def _ground_bin_m(sonar, ground_m, altitude_m):
    """Ground extent of one slant-range bin at ``ground_m``."""
    return sonar.bin_m * float(np.hypot(ground_m, altitude_m)) / ground_m


@pytest.mark.parametrize("altitude_m, height_m, edge_m", [(10.0, 2.0, 40.0), (15.0, 1.0, 25.0),
                                                          (8.0, 0.5, 60.0)])
def test_box_shadow_is_x_h_over_a_minus_h(altitude_m, height_m, edge_m):
    """Behind a box of height h whose far top edge is at ground range x, seen from
    altitude a, the seabed is hidden over x·h/(a−h): in the line of sight of the ground
    profile and in the waterfall (flat-bed ground range of the shadow's end), each within
    one ground-range bin at that range."""
    box = {"kind": "box", "position_m": [100.0, 100.0 - (edge_m - 1.0)], "length_m": 6.0,
           "width_m": 2.0, "height_m": height_m, "backscatter": 0.01}
    world, bare = _terrain([box]), _terrain()
    sonar = _sonar(world)
    expected = edge_m * height_m / (altitude_m - height_m)
    tol = _ground_bin_m(sonar, edge_m, altitude_m)
    g = sonar.ground_m
    below = world.depth(POSE[0] + 0 * g, POSE[1] - g) - (SEABED_M - altitude_m)
    vis = line_of_sight(g, below[None, :])[0]
    hidden = np.flatnonzero(~vis & (g > edge_m - 1e-9))
    assert abs(g[hidden.max()] + sonar.bin_m - edge_m - expected) <= tol
    end = _shadow_end_ground_m(world, bare, altitude_m, after_slant_m=edge_m - 3.0)
    assert abs(end - edge_m - expected) <= tol


def _brute_hidden(terrain, altitude_m, ground_m):
    """Ray march (``cast_rays``) from the transducer to each starboard seabed point: True
    where something nearer blocks it."""
    origin = np.array([POSE[0], POSE[1], -(SEABED_M - altitude_m)])
    pts = np.stack([POSE[0] + 0 * ground_m, POSE[1] - ground_m,
                    -terrain.depth(POSE[0] + 0 * ground_m, POSE[1] - ground_m)], axis=1)
    d = pts - origin
    dist = np.linalg.norm(d, axis=1)
    hits = cast_rays(terrain, np.repeat(origin[None], len(pts), axis=0), d, dist + 0.5,
                     step_m=0.02, refine_steps=12)
    return hits.range_m < dist - 1e-3


def _ridge_terrain(ground_m, height_m, sigma_m):
    r = 0.25
    n = int(200 / r)
    y = (np.arange(n) + 0.5) * r
    ridge = height_m * np.exp(-0.5 * ((y - (POSE[1] - ground_m)) / sigma_m) ** 2)
    z = np.repeat((SEABED_M - ridge)[:, None], n, axis=1)
    return Terrain(grid=Grid(z=z, x0=0.0, y0=0.0, resolution_m=r), name="ridge",
                   seabed_backscatter=0.001)


@pytest.mark.parametrize("shape", ["cylinder", "ridge"])
def test_shadow_matches_a_brute_force_ray_march(shape):
    """A lying cylinder and a seabed ridge: the hidden ground found by the running
    elevation maximum is what a ray march to every ground point finds, and the waterfall's
    shadow ends where the march's does, within one ground-range bin."""
    altitude_m = 10.0
    if shape == "cylinder":
        cyl = {"kind": "cylinder", "axis": "lying", "radius_m": 0.75, "length_m": 8.0,
               "position_m": [100.0, 100.0 - 35.0], "backscatter": 0.01}
        world, bare = _terrain([cyl]), _terrain()
    else:
        world, bare = _ridge_terrain(30.0, 3.0, 1.5), _terrain()
    sonar = _sonar(world)
    g = sonar.ground_m[(sonar.ground_m > 20.0) & (sonar.ground_m < 70.0)]
    brute = _brute_hidden(world, altitude_m, g)
    full_g = sonar.ground_m
    below = world.depth(POSE[0] + 0 * full_g, POSE[1] - full_g) - (SEABED_M - altitude_m)
    ours = ~line_of_sight(full_g, below[None, :])[0][(full_g > 20.0) & (full_g < 70.0)]
    assert brute.sum() > 20  # a real shadow
    assert np.count_nonzero(brute != ours) <= 2  # at most the two edge samples
    end_brute = float(g[np.flatnonzero(brute).max()])
    tol = _ground_bin_m(sonar, end_brute, altitude_m)
    assert abs(float(g[np.flatnonzero(ours).max()]) - end_brute) <= tol
    end = _shadow_end_ground_m(world, bare, altitude_m, after_slant_m=25.0)
    assert abs(end - (end_brute + sonar.bin_m)) <= tol


def test_slant_to_ground_is_exact_on_a_flat_bed():
    """Ground -> slant -> ground round trips, the water column has no ground range, and
    the first bottom return of a flat bed is the altitude."""
    g = np.linspace(0.0, 75.0, 301)
    np.testing.assert_allclose(slant_to_ground_flat(ground_to_slant_flat(g, 12.0), 12.0), g,
                               atol=1e-9)
    assert np.isnan(slant_to_ground_flat(np.array([5.0]), 12.0)).all()
    sonar = _sonar(_terrain())
    batch = sonar.echo_many(POSE[None], np.array([SEABED_M - 12.0]))
    assert batch.altitude_m[0] == pytest.approx(12.0, abs=1e-9)
    s = (np.arange(sonar.cfg.bins) + 0.5) * sonar.bin_m
    assert np.all(batch.echo[0][:, s < 12.0 - sonar.bin_m] == 0.0)  # the water column
    assert np.all(batch.echo[0][:, (s > 13.0) & (s < 74.0)] > 0.0)  # the seabed everywhere


def test_shadowed_bins_hold_the_noise_floor_never_zero():
    box = {"kind": "box", "position_m": [100.0, 61.0], "length_m": 6.0, "width_m": 2.0,
           "height_m": 2.0, "backscatter": 0.01}
    world = _terrain([box])
    sonar = _sonar(world)
    poses = np.stack([np.linspace(98, 102, 27), np.full(27, 100.0), np.zeros(27)], axis=1)
    pings = sonar.measure_many(poses, np.full(27, SEABED_M - 10.0))
    codes = np.stack([p.starboard for p in pings])
    echo = sonar.echo_many(poses, np.full(27, SEABED_M - 10.0)).echo[:, 1]
    s = (np.arange(sonar.cfg.bins) + 0.5) * sonar.bin_m
    shadow = (echo == 0.0) & (s > 42.0)[None, :]
    assert shadow.sum() > 1000
    assert codes[shadow].min() >= 1  # code 0 is reserved for no data
    db = dequantise_db(codes[shadow], pings[0].db_min, pings[0].db_max)
    noise_db = 10 * np.log10(np.median(np.broadcast_to(sonar.noise, echo.shape)[shadow]))
    assert abs(np.median(db) - (noise_db - 1.6)) < 1.0  # median of exp(1) is ln 2: -1.6 dB
    assert codes.min() >= 1 and (quantise_db(np.array([np.nan, 1e-30]), -80, -5) == [0, 1]).all()


def test_waterfalls_are_deterministic_per_seed_and_batches_equal_single_pings(monkeypatch):
    objs = [{"kind": "random_field", "count": 12, "region_m": [60, 140, 30, 170],
             "min_separation_m": 8.0, "seed": 3}]
    world = _terrain(objs)
    n = 120
    poses = np.stack([np.linspace(70, 130, n), np.full(n, 100.0), np.full(n, 0.02)], axis=1)
    depths = np.full(n, SEABED_M - 10.0) + np.linspace(0, 0.5, n)
    batch = _sonar(world, seed=5).measure_many(poses, depths)
    again = _sonar(world, seed=5).measure_many(poses, depths)
    one = _sonar(world, seed=5)
    singles = [one.measure(poses[k], float(depths[k])) for k in range(n)]
    other = _sonar(world, seed=6).measure_many(poses, depths)
    for a, b, c in zip(batch, again, singles):
        assert np.array_equal(a.port, b.port) and np.array_equal(a.starboard, b.starboard)
        assert np.array_equal(a.port, c.port) and np.array_equal(a.starboard, c.starboard)
        assert a.altitude_m == c.altitude_m
    assert any(not np.array_equal(a.port, b.port) for a, b in zip(batch, other))
    # other groupings of the pings (blocks of object rays, chunks of profiles) change nothing
    monkeypatch.setattr(sidescan, "BLOCK_PINGS", 7)
    monkeypatch.setattr(sidescan, "CHUNK_PINGS", 3)
    regrouped = _sonar(world, seed=5).measure_many(poses, depths)
    assert all(np.array_equal(a.port, b.port) and np.array_equal(a.starboard, b.starboard)
               for a, b in zip(batch, regrouped))
    # the objects were in the fan (the batch took the object rays' path) and the
    # noise-free echo of a batch equals the single pings' bit for bit
    sonar = _sonar(world)
    echo = sonar.echo_many(poses, depths).echo
    bare = _sonar(_terrain()).echo_many(poses, depths).echo
    assert np.count_nonzero(np.any(echo != bare, axis=2)) > 40
    for k in (0, 17, 61, n - 1):
        np.testing.assert_array_equal(sonar.echo_many(poses[k:k + 1], depths[k:k + 1]).echo[0],
                                      echo[k])


def test_the_along_track_footprint_grows_with_range():
    """A 0.3 m object shows in more pings at 60 m than at 12 m: the 0.3 deg beam is
    0.31 m wide at 60 m and 0.06 m at 12 m, the pings 0.15 m apart."""
    def pings_showing(ground_m):
        obj = {"kind": "box", "position_m": [100.0, 100.0 - ground_m], "length_m": 0.3,
               "width_m": 0.5, "height_m": 0.4, "backscatter": 0.03}
        world, bare = _terrain([obj]), _terrain()
        poses = np.stack([100.0 + np.arange(-10, 11) * 0.15, np.full(21, 100.0), np.zeros(21)], 1)
        d = np.full(21, SEABED_M - 10.0)
        diff = np.abs(_sonar(world).echo_many(poses, d).echo - _sonar(bare).echo_many(poses, d).echo)
        return int(np.count_nonzero(diff[:, 1].max(axis=1) > 1e-9))
    near, far = pings_showing(12.0), pings_showing(60.0)
    assert 2 <= near < far
    assert far >= 4


def test_ping_interval_registry_and_what_a_ping_carries():
    cfg = SidescanConfig()
    assert cfg.range_m == 75 and cfg.bins == 1000 and cfg.horizontal_beam_deg == 0.3
    assert cfg.slant_correction == "flat" and cfg.products == ("landmarks", "waterfall")
    sonar = SENSORS.get("sidescan")(cfg, _terrain(), np.random.default_rng(0))
    assert sonar.rate_hz == pytest.approx(1500.0 / 150.0)
    assert SidescanConfig(range_m=50, sound_speed_mps=1480).ping_interval_s == pytest.approx(100 / 1480)
    ping = sonar.measure(POSE, SEABED_M - 10.0)
    assert isinstance(ping, SidescanPing)
    assert {f.name for f in dataclasses.fields(ping)} == {
        "port", "starboard", "altitude_m", "bin_m", "db_min", "db_max"}  # no identities
    assert ping.port.dtype == np.uint8 and ping.port.shape == (1000,)
    with pytest.raises(ValueError):
        ping.port[0] = 3  # read-only
    with pytest.raises(ValueError):
        SidescanConfig(db_min=-5, db_max=-80)


def test_sediment_patch_brightens_the_seabed_it_covers():
    cfg = {**FLAT, "backscatter_patches": {"count": 1, "radius_m": [15, 15],
                                           "backscatter": [0.01, 0.01], "edge_m": 0.0, "seed": 1}}
    world = build_terrain(cfg, np.random.default_rng(0))
    layer = world.layers["backscatter"]
    i, j = np.argwhere(np.asarray(layer.z) > 0.005).mean(axis=0)
    cx, cy = layer.x0 + (j + 0.5) * 0.25, layer.y0 + (i + 0.5) * 0.25
    # the patch 40 m to starboard (heading east from its north, or west from its south)
    pose = np.array([cx, cy + 40.0, 0.0]) if cy < 100 else np.array([cx, cy - 40.0, np.pi])
    d = np.array([SEABED_M - 10.0])
    e = Sidescan(SidescanConfig(), world, np.random.default_rng(0)).echo_many(pose[None], d).echo
    e0 = Sidescan(SidescanConfig(), _terrain(), np.random.default_rng(0)).echo_many(pose[None], d).echo
    s = (np.arange(1000) + 0.5) * 0.075
    on = (s > np.hypot(30, 10)) & (s < np.hypot(50, 10))
    assert np.median(e[0, 1, on] / e0[0, 1, on]) == pytest.approx(10.0, rel=0.01)

"""Objects and walls in the world: the depth field every sensor sees, the shared ray query,
and the MBES over them."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from cslam_sim.errors import ConfigError
from cslam_sim.sensors.config import MbesConfig
from cslam_sim.sensors.mbes import Mbes
from cslam_sim.world.raycast import HIT_NONE, HIT_OBJECT, HIT_SEABED, HIT_WALL, cast_rays
from cslam_sim.world.terrain import build_terrain

FLAT = {"kind": "plane", "slope_deg": 0.0, "extent_m": [400, 400], "resolution_m": 1.0,
        "mean_depth_m": 50.0}


def _terrain(objects=(), walls=(), **over):
    return build_terrain({**FLAT, **over, "objects": list(objects), "walls": list(walls)},
                         np.random.default_rng(0))


def _ideal_mbes(terrain, beams=101, swath_deg=90.0):
    cfg = MbesConfig(range_noise_frac=0.0, dropout_prob=0.0, beams=beams, swath_deg=swath_deg)
    return Mbes(cfg, terrain, np.random.default_rng(0))


def _world_points(pose, pts):
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return pose[0] + c * pts[:, 0] - s * pts[:, 1], pose[1] + s * pts[:, 0] + c * pts[:, 1]


@pytest.mark.parametrize("slope_deg", [0.0, 2.0])
def test_mbes_sounding_over_a_box_is_shallower_by_its_height(slope_deg):
    """Beams landing on a box's top read the seabed depth at the box centre minus the box
    height (flat top); beams beside it read the seabed."""
    box = {"kind": "box", "position_m": [200, 200], "length_m": 12, "width_m": 8,
           "height_m": 3.0, "heading_deg": 25}
    bare = _terrain(slope_deg=slope_deg)
    world = _terrain([box], slope_deg=slope_deg)
    base = float(bare.depth(200.0, 200.0))
    pose = np.array([200.0, 200.0, 0.4])
    pts = _ideal_mbes(world).ping(pose, 20.0)
    xw, yw = _world_points(pose, pts)
    seabed = bare.depth(xw, yw)
    on_top = np.abs(pts[:, 2] - (base - 3.0)) < 1e-6
    assert on_top.sum() >= 5  # the box is ~8 m across under a 30 m altitude fan
    assert np.all(seabed[on_top] - pts[on_top, 2] > 3.0 - 0.25)  # slope 2 deg over <= 6 m
    # every sounding lies on the composite world surface, and off the box on the seabed
    assert np.abs(pts[:, 2] - world.depth(xw, yw)).max() < 1e-3
    off = ~on_top & (np.hypot(xw - 200, yw - 200) > 8)
    assert off.sum() > 50 and np.abs(pts[off, 2] - seabed[off]).max() < 1e-3
    # without objects nothing changes: the same MBES on the bare seabed reads the seabed
    pts0 = _ideal_mbes(bare).ping(pose, 20.0)
    x0, y0 = _world_points(pose, pts0)
    assert np.abs(pts0[:, 2] - bare.depth(x0, y0)).max() < 1e-3


def test_object_surfaces_are_the_analytic_shapes():
    """Depth over each kind follows its shape: box flat top, boulder half-ellipsoid,
    standing cylinder disc, lying cylinder circular profile across its axis."""
    t = _terrain([
        {"kind": "box", "position_m": [100, 100], "length_m": 10, "width_m": 4, "height_m": 2,
         "heading_deg": 90},
        {"kind": "boulder", "position_m": [200, 100], "length_m": 8, "width_m": 4, "height_m": 3},
        {"kind": "cylinder", "position_m": [300, 100], "radius_m": 2, "height_m": 6},
        {"kind": "cylinder", "position_m": [200, 300], "radius_m": 1.5, "axis": "lying",
         "length_m": 30, "height_m": 2.0},
    ])
    # box heading north: 10 m along y, 4 m along x
    assert t.depth(101.9, 104.9) == pytest.approx(48.0)
    assert t.depth(102.1, 100.0) == pytest.approx(50.0)
    assert t.depth(100.0, 105.1) == pytest.approx(50.0)
    # boulder: 50 - 3 sqrt(1 - (u/4)^2 - (v/2)^2)
    u, v = np.array([0.0, 2.0, 0.0, 3.0]), np.array([0.0, 0.0, 1.0, 1.0])
    q = (u / 4) ** 2 + (v / 2) ** 2
    expect = np.where(q <= 1, 50 - 3 * np.sqrt(np.clip(1 - q, 0, 1)), 50.0)
    assert t.depth(200 + u, 100 + v) == pytest.approx(expect)
    # standing cylinder: a disc of radius 2 at depth 44
    assert t.depth(np.array([301.9, 300.0, 302.1]), np.array([100.0, 101.9, 100.0])) == \
        pytest.approx([44.0, 44.0, 50.0])
    # lying cylinder along east, top 2 m above the seabed, r = 1.5: axis at depth 49.5
    v = np.array([0.0, 0.5, 1.0, 1.4])
    expect = np.minimum(49.5 - np.sqrt(1.5**2 - v**2), 50.0)
    assert t.depth(np.full(4, 210.0), 300 + v) == pytest.approx(expect)
    assert t.depth(216.0, 300.0) == pytest.approx(50.0)  # past its 15 m half length


def test_objects_change_nothing_without_them_and_are_off_by_default():
    """No objects or walls: no scene, and depth is the seabed bit for bit."""
    t = _terrain()
    assert t.scene is None
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0, 400, 5000), rng.uniform(0, 400, 5000)
    assert np.array_equal(t.depth(x, y), t.seabed_depth(x, y))
    fractal = build_terrain({"kind": "fractal", "extent_m": [300, 300], "seed": 4},
                            np.random.default_rng(0))
    assert fractal.scene is None and fractal.seabed_backscatter == 0.3


def _tank():
    """A 40 m x 20 m tank (walls to the surface, 0.3 m thick) on a flat 10 m deep floor,
    with a box in it."""
    walls = [{"vertices_m": [[10, 10], [50, 10], [50, 30], [10, 30]], "backscatter": 0.7}]
    box = {"kind": "box", "position_m": [40, 20], "length_m": 2, "width_m": 2, "height_m": 4}
    return _terrain([box], walls, extent_m=[60, 40], resolution_m=0.1, mean_depth_m=10.0)


def test_horizontal_rays_in_a_tank_hit_the_walls():
    """Near-horizontal rays (a scanning sonar) from inside a walled tank hit the inner wall
    faces at the analytic ranges with inward normals; the box shadows the wall behind."""
    t = _tank()
    ang = np.deg2rad(np.arange(0, 360, 15.0))
    o = np.tile([20.0, 20.0, -8.0], (ang.size, 1))  # below the box top (6 m)
    d = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=1)
    hits = cast_rays(t, o, d, 60.0)
    assert np.all(hits.hit)
    c, s = np.cos(ang), np.sin(ang)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (50 - 0.15 - 20) / c, np.where(c < 0, (10 + 0.15 - 20) / c, np.inf))
        ty = np.where(s > 0, (30 - 0.15 - 20) / s, np.where(s < 0, (10 + 0.15 - 20) / s, np.inf))
    expect = np.minimum(tx, ty)
    east = ang == 0.0  # the box (x 39..41 at y 19..21) is in the way
    assert hits.kind[east] == HIT_OBJECT and hits.range_m[east] == pytest.approx(19.0)
    assert np.all(hits.kind[~east] == HIT_WALL) and np.all(hits.index[~east] == 0)
    assert hits.range_m[~east] == pytest.approx(expect[~east], abs=1e-9)
    assert np.allclose(hits.backscatter[~east], 0.7)
    # normals point back into the tank (against the ray); points lie on the wall faces
    assert np.all(np.einsum("ij,ij->i", hits.normal, d) < 0)
    assert np.allclose(hits.point[:, 2], -8.0)
    assert hits.incidence_rad[ang == np.deg2rad(90)] == pytest.approx(0.0, abs=1e-12)
    # a ray going up leaves the water: no hit from the (absent) surface
    up = cast_rays(t, np.array([[20.0, 20.0, -5.0]]), np.array([[0.0, 0.0, 1.0]]), 60.0)
    assert up.kind[0] == HIT_NONE and np.isnan(up.range_m[0])


def test_sidescan_fan_sees_the_box_and_its_shadow():
    """A fan of rays in the vertical plane across track: rays hitting the box come back
    from it; the seabed just behind it (seen from the sonar) gets no ray — the shadow."""
    t = _tank()
    # vehicle at (40, 13) heading east, 3 m above the floor; starboard-to-port = +y
    grazing = np.deg2rad(np.linspace(2.0, 80.0, 400))  # depression angles
    o = np.tile([40.0, 13.0, -7.0], (grazing.size, 1))
    d = np.stack([np.zeros_like(grazing), np.cos(grazing), -np.sin(grazing)], axis=1)
    hits = cast_rays(t, o, d, 40.0)
    on_box = hits.kind == HIT_OBJECT
    assert on_box.any()
    seabed_y = hits.point[hits.kind == HIT_SEABED, 1]
    assert not np.any((seabed_y > 21.0) & (seabed_y < 28.0))  # shadow behind the 4 m box
    assert np.any(seabed_y < 19.0)  # in front of it, the floor
    # on the flat floor the incidence angle is 90 deg minus the depression angle
    floor = hits.kind == HIT_SEABED
    assert np.allclose(hits.incidence_rad[floor], np.pi / 2 - grazing[floor], atol=1e-6)
    assert np.allclose(hits.backscatter[floor], 0.3)


def test_ray_hits_agree_with_the_depth_field():
    """One truth of the geometry: random rays stop on the world surface of ``depth()``,
    never pass through it earlier, and vertical rays read ``depth()`` exactly."""
    t = build_terrain({"kind": "fractal", "extent_m": [200, 200], "resolution_m": 1.0,
                       "relief_m": 6.0, "mean_depth_m": 30.0, "seed": 2,
                       "objects": [
                           {"kind": "box", "position_m": [90, 100], "length_m": 8,
                            "width_m": 5, "height_m": 2.5, "heading_deg": 40},
                           {"kind": "boulder", "position_m": [110, 95], "length_m": 6,
                            "height_m": 2.0},
                           {"kind": "cylinder", "position_m": [100, 115], "radius_m": 1.0,
                            "axis": "lying", "length_m": 20, "heading_deg": -20},
                           {"kind": "cylinder", "position_m": [105, 85], "radius_m": 1.5,
                            "height_m": 4.0}],
                       "walls": [{"vertices_m": [[70, 70], [130, 70]], "closed": False,
                                  "height_m": 3.0}]},
                      np.random.default_rng(0))
    rng = np.random.default_rng(7)
    n = 3000
    o = np.stack([rng.uniform(80, 120, n), rng.uniform(75, 125, n), np.full(n, -15.0)], axis=1)
    vertical = cast_rays(t, o, np.tile([0.0, 0.0, -1.0], (n, 1)), 60.0)
    assert np.all(vertical.hit)
    assert np.abs(-vertical.point[:, 2] - t.depth(o[:, 0], o[:, 1])).max() < 1e-3
    assert (vertical.kind == HIT_OBJECT).sum() > 100  # the objects cover part of the box
    dirs = rng.normal(size=(n, 3))
    dirs[:, 2] = -np.abs(dirs[:, 2]) - 0.4  # down enough to land within the terrain
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    hits = cast_rays(t, o, dirs, 80.0, step_m=0.25)
    ok = hits.hit
    assert ok.mean() > 0.95
    r = hits.range_m[ok]
    for frac in np.linspace(0.05, 0.995, 25):  # all earlier points are in the water
        p = o[ok] + (frac * r)[:, None] * dirs[ok]
        assert np.all(t.depth(p[:, 0], p[:, 1]) + p[:, 2] > -1e-6)
    beyond = o[ok] + (r + 0.02)[:, None] * dirs[ok]  # just past the hit: inside the world
    assert np.mean(t.depth(beyond[:, 0], beyond[:, 1]) + beyond[:, 2] <= 1e-6) > 0.99
    kinds = set(np.unique(hits.kind[ok]))
    assert {HIT_SEABED, HIT_OBJECT, HIT_WALL} <= kinds


def test_bad_objects_and_walls_name_the_field():
    with pytest.raises(ConfigError) as err:
        _terrain([{"kind": "box", "position_m": [500, 10], "length_m": 1, "width_m": 1,
                   "height_m": 1}])
    assert err.value.where == "terrain.objects.0.position_m"
    with pytest.raises(ConfigError) as err:
        _terrain([{"kind": "boulder", "position_m": [10, 10], "length_m": 1, "height_m": 60}])
    assert err.value.where == "terrain.objects.0.height_m"
    with pytest.raises(ConfigError) as err:
        _terrain([{"kind": "cylinder", "position_m": [10, 10], "radius_m": 1, "axis": "lying",
                   "length_m": 5, "height_m": 3}])
    assert err.value.where.startswith("terrain.objects.0")
    with pytest.raises(ConfigError) as err:
        _terrain(walls=[{"vertices_m": [[0, 0], [10, 0]]}])  # closed needs >= 3
    assert err.value.where.startswith("terrain.walls.0")
    with pytest.raises(ConfigError) as err:
        build_terrain({"kind": "mix", "components": [
            {"kind": "fractal", "objects": [{"kind": "box", "position_m": [1, 1],
                                             "length_m": 1, "width_m": 1, "height_m": 1}]}]},
            np.random.default_rng(0))
    assert err.value.where == "terrain" and "components.0 sets objects" in str(err.value)


def test_terrain_with_objects_pickles():
    """Terrains go to process pools: the scene survives a pickle round trip."""
    t = _tank()
    t2 = pickle.loads(pickle.dumps(t))
    x, y = np.linspace(0, 60, 300), np.linspace(0, 40, 300)
    assert np.array_equal(t2.depth(x, y), t.depth(x, y))
    assert t2.scene.objects[0].top_depth_m == pytest.approx(6.0)



def test_scene_fields_stay_out_of_dumps_until_used():
    """A scenario without objects dumps (and so hashes: run ids) as before the scene fields
    existed; one with objects round-trips through its dump."""
    from pathlib import Path

    from cslam_sim.scenario import load_scenario

    root = Path(__file__).resolve().parents[2] / "scenarios"
    plain = load_scenario(root / "default.yaml").model_dump(mode="json")["terrain"]
    assert not {"objects", "walls", "seabed_backscatter"} & set(plain)
    with_objects = load_scenario(root / "objects.yaml")
    dumped = with_objects.model_dump(mode="json")
    assert len(dumped["terrain"]["objects"]) == 8 and len(dumped["terrain"]["walls"]) == 1
    assert load_scenario(dumped).terrain == with_objects.terrain


def test_world_grid_carries_the_tops_at_cell_centres():
    t = _tank()
    g = t.world_grid()
    assert g.shape == t.grid.shape and g is not t.grid
    assert np.array_equal(g.z, t.depth(*np.meshgrid(*t.grid.cell_centers())))
    assert np.nanmin(g.z) == 0.0 and np.isclose(g.sample(40.0, 20.0), 6.0)
    bare = _terrain()
    assert bare.world_grid() is bare.grid


def test_the_world_answers_what_sonars_ask():
    """The ``World`` protocol of the sensors: a terrain is one; over a box its top and the
    box's reflectivity, beside it the seabed's; a ray's object range without the object's
    identity."""
    from cslam_sim.sensors.base import World

    box = {"kind": "box", "position_m": [200, 200], "length_m": 20, "width_m": 10, "height_m": 5,
           "backscatter": 0.9}
    t = _terrain([box], seabed_backscatter=0.2)
    assert isinstance(t, World) and t.has_objects and not _terrain().has_objects
    x, y = np.array([200.0, 150.0]), np.array([200.0, 150.0])
    np.testing.assert_allclose(t.depth(x, y), [45.0, 50.0], atol=1e-9)
    np.testing.assert_allclose(t.seabed_depth(x, y), [50.0, 50.0], atol=1e-9)
    np.testing.assert_allclose(t.backscatter(x, y), [0.9, 0.2])
    # straight down from 10 m over the box: 35 m to its top; beside it nothing
    rng_m = t.object_range(np.array([[200.0, 200.0, 10.0], [150.0, 150.0, 10.0]]),
                           np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]), np.array([100.0, 100.0]))
    np.testing.assert_allclose(rng_m, [35.0, np.inf])
    hits = t.cast_rays(np.array([[200.0, 200.0, -10.0]]), np.array([[0.0, 0.0, -1.0]]), 100.0)
    assert hits.kind[0] == HIT_OBJECT and abs(hits.range_m[0] - 35.0) < 1e-6

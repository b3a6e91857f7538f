"""Seeded object fields and sediment patches in ``terrain`` (cslam_sim.world.object_fields):
the side-scan targets scene is expressible, reproducible per seed, new per scenario seed,
and a terrain without these entries builds exactly as before."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.errors import ConfigError
from cslam_sim.world.raycast import HIT_SEABED, cast_rays
from cslam_sim.world.scenes import sidescan_targets
from cslam_sim.world.terrain import build_terrain, parse_terrain_config

TARGETS = {"kind": "random_field", "count": 30}
SANDY = sidescan_targets()


def _build(cfg, seed=0):
    return build_terrain(cfg, np.random.default_rng(seed))


def test_targets_scene_meets_its_specification():
    """60 objects: the first 30 boxes/boulders 1-5 m long, 0.3-2 m high, >= 20 m apart;
    then 30 clutter boulders 0.2-0.6 m long and <= 0.2 m high; all with backscatter in
    0.003-0.03, inside the terrain less its 20 m margin; the ripples stay <= 0.1 m."""
    t = _build(SANDY)
    objs = t.scene.objects
    assert len(objs) == 60 and [o.index for o in objs] == list(range(60))
    targets, clutter = objs[:30], objs[30:]
    assert {o.kind for o in targets} == {"box", "boulder"}
    xy = np.array([[o.x_m, o.y_m] for o in targets])
    d = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    assert d[~np.eye(30, dtype=bool)].min() >= 20.0
    for o in targets:
        assert 1.0 <= o.length_m <= 5.0 and 1.0 <= o.width_m <= 5.0
        assert 0.3 - 1e-9 <= o.base_depth_m - o.top_depth_m <= 2.0 + 1e-9
    for o in clutter:
        assert 0.2 <= o.length_m <= 0.6 and o.base_depth_m - o.top_depth_m <= 0.2 + 1e-9
    for o in objs:
        assert 0.003 <= o.backscatter <= 0.03 and 20 <= o.x_m <= 580 and 20 <= o.y_m <= 580
    # sand ripples <= 0.1 m: the seabed less its best-fit plane
    z = np.asarray(t.grid.z, dtype=float)
    yy, xx = np.mgrid[0:z.shape[0], 0:z.shape[1]].astype(float)
    a = np.column_stack([xx.ravel(), yy.ravel(), np.ones(z.size)])
    resid = z.ravel() - a @ np.linalg.lstsq(a, z.ravel(), rcond=None)[0]
    assert np.ptp(resid) <= 0.1 and np.ptp(resid) > 0.03


def test_layout_is_reproducible_per_seed_and_new_per_scenario_seed():
    def layout(cfg, seed):
        return [(o.kind, o.x_m, o.y_m, o.heading_rad, o.backscatter)
                for o in _build(cfg, seed).scene.objects]
    flat = {"kind": "plane", "slope_deg": 0.0, "extent_m": [300, 300], "resolution_m": 1.0,
            "mean_depth_m": 30.0, "objects": [TARGETS]}
    assert layout(flat, 4) == layout(flat, 4)
    assert layout(flat, 4) != layout(flat, 5)
    fixed = {**flat, "objects": [{**TARGETS, "seed": 11}]}
    assert layout(fixed, 4) == layout(fixed, 5)  # its own seed fixes it


def test_explicit_objects_stay_first_and_fields_keep_away_from_them():
    box = {"kind": "box", "position_m": [150, 150], "length_m": 4, "width_m": 2, "height_m": 1}
    cfg = {"kind": "plane", "slope_deg": 0.0, "extent_m": [300, 300], "resolution_m": 1.0,
           "mean_depth_m": 30.0, "objects": [box, {**TARGETS, "count": 40}]}
    objs = _build(cfg).scene.objects
    assert objs[0].x_m == 150 and objs[0].kind == "box" and len(objs) == 41
    assert min(np.hypot(o.x_m - 150, o.y_m - 150) for o in objs[1:]) >= 20.0


def test_without_generators_nothing_is_drawn():
    """An explicit object list builds the same scene and leaves the stream untouched."""
    box = {"kind": "box", "position_m": [50, 50], "length_m": 4, "width_m": 2, "height_m": 1}
    cfg = {"kind": "fractal", "extent_m": [200, 200], "objects": [box]}
    rng = np.random.default_rng(7)
    t = build_terrain(cfg, rng)
    after = rng.bit_generator.state
    rng2 = np.random.default_rng(7)
    build_terrain({"kind": "fractal", "extent_m": [200, 200]}, rng2)
    assert after == rng2.bit_generator.state and "backscatter" not in t.layers
    dumped = parse_terrain_config(cfg).model_dump()
    assert "backscatter_patches" not in dumped


def test_too_many_objects_for_the_region_name_the_field():
    cfg = {"kind": "plane", "slope_deg": 0.0, "extent_m": [100, 100], "resolution_m": 1.0,
           "mean_depth_m": 30.0, "objects": [{**TARGETS, "count": 200}]}
    with pytest.raises(ConfigError, match=r"terrain\.objects\.0\.count"):
        _build(cfg)


def test_sediment_patches_are_a_per_cell_layer_the_ray_query_reports():
    cfg = {"kind": "plane", "slope_deg": 0.0, "extent_m": [200, 200], "resolution_m": 1.0,
           "mean_depth_m": 30.0, "seabed_backscatter": 0.001,
           "backscatter_patches": {"count": 3, "radius_m": [30, 40], "backscatter": [0.01, 0.02],
                                   "edge_m": 0.0, "seed": 2}}
    t = _build(cfg)
    layer = np.asarray(t.layers["backscatter"].z)
    assert layer.shape == t.grid.shape
    assert np.isclose(layer.min(), 0.001) and 0.01 <= layer.max() <= 0.02
    inside = np.argwhere(layer > 0.005)[0]
    x = t.grid.x0 + (inside[1] + 0.5) * 1.0
    y = t.grid.y0 + (inside[0] + 0.5) * 1.0
    hits = cast_rays(t, np.array([[x, y, -10.0]]), np.array([[0.0, 0.0, -1.0]]), 100.0)
    assert hits.kind[0] == HIT_SEABED
    assert hits.backscatter[0] == pytest.approx(layer[inside[0], inside[1]])
    assert t.seabed_backscatter_at(np.array([x]), np.array([y]))[0] == hits.backscatter[0]

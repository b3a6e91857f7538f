"""Whole missions over the world's special cases: a seabed half of no-data cells, and the shipped objects scenario."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cslam_sim.io.raster import write_geotiff
from cslam_sim.scenario import load_scenario
from cslam_sim.sensors.mbes import Mbes
from cslam_sim.world.terrain import build_terrain
from tests.conftest import punch_holes


def test_mission_over_a_half_no_data_grid_runs_and_scores(tmp_path):
    """A real-grid mission (GeoTIFF, kind: grid) over a survey grid that is 50 % no-data
    in irregular patches completes; every sounding lies on data; the maps score against
    the cells with data."""
    from cslam_sim.experiments.run.mission import run_scenario

    base = build_terrain({"kind": "fractal", "extent_m": [1600, 1600], "resolution_m": 4.0,
                          "mean_depth_m": 120.0, "relief_m": 50.0, "seed": 11},
                         np.random.default_rng(0))
    z = punch_holes(base.grid.z, 4.0, 0.5, seed=3)
    assert 0.49 < np.isnan(z).mean() < 0.51
    path = tmp_path / "holes.tif"
    write_geotiff(str(path), base.grid.with_z(z))
    scenario = load_scenario({
        "name": "holes", "seed": 2, "duration_s": 1500,
        "terrain": {"kind": "grid", "path": str(path), "values": "depth", "resolution_m": 4.0},
        "vehicles": [
            {"name": "a", "plan": {"kind": "lawnmower", "origin": [300, 300], "leg_length_m": 1000,
                                   "spacing_m": 120, "legs": 3}, "altitude_m": 40},
            {"name": "b", "plan": {"kind": "lawnmower", "origin": [300, 1300], "heading_deg": -90,
                                   "leg_length_m": 1000, "spacing_m": 120, "legs": 3},
             "altitude_m": 40}],
        "submaps": {"pings": 150},
        "comms": {"channel": {"kind": "ideal"}},
    })
    result = run_scenario(scenario)
    m = result.metrics
    terrain = build_terrain(scenario.terrain, np.random.default_rng(0))
    track_xy = np.vstack([tr.true[:, :2] for tr in result.trajectories.values()])
    assert np.mean(~terrain.contains(track_xy[:, 0], track_xy[:, 1])) > 0.2  # over holes
    assert m["submaps"] >= 4
    for key in ("map_error_m", "dr_map_error_m", "truepose_map_error_m", "map_coverage"):
        assert m[key] is not None and math.isfinite(m[key]), key
    assert m["truepose_map_error_m"] < 0.5
    true_dem = result.products["bathy"]["dems"]["true"]
    covered = np.isfinite(true_dem.z)
    xs, ys = true_dem.cell_centers()
    xx, yy = np.meshgrid(xs, ys)
    truth_here = terrain.depth(xx[covered], yy[covered])
    assert np.mean(np.isfinite(truth_here)) > 0.9  # the map is where the data is


def test_shipped_objects_scenario_wires_the_objects_into_the_mission():
    """scenarios/objects.yaml: the mission's MBES gets the terrain's objects (through the
    terrain's depth query), and a ping over a container reads its top."""
    from pathlib import Path

    from cslam_sim.scenario import load_scenario
    from cslam_sim.sim.engine import Mission

    scenario = load_scenario(Path(__file__).resolve().parents[2] / "scenarios" / "objects.yaml")
    mission = Mission(scenario)
    terrain = mission.terrain
    assert terrain.scene is not None and len(terrain.scene.objects) == 8
    # the mission's sensors: a {vehicle: sensor} mapping, or slots holding a ``sensor``
    sensors = (list(mission.sensors.values()) if isinstance(mission.sensors, dict)
               else [slot.sensor for slot in mission.sensors])
    mbes_list = [s for s in sensors if isinstance(s, Mbes)]
    assert len(mbes_list) == 2
    for sensor in mbes_list:
        assert sensor.world is terrain  # the objects come with the world it was given
    box = terrain.scene.objects[0]
    assert box.kind == "box"
    sensor = mbes_list[0]
    cfg = sensor.cfg.model_copy(update={"range_noise_frac": 0.0, "dropout_prob": 0.0})
    mbes = Mbes(cfg, terrain, np.random.default_rng(0))
    pts = mbes.ping(np.array([box.x_m, box.y_m, 0.0]), box.base_depth_m - 20.0)
    nadir = pts[np.argmin(np.abs(pts[:, 1]))]
    assert nadir[2] == pytest.approx(box.top_depth_m, abs=1e-6)
    assert box.base_depth_m - box.top_depth_m == pytest.approx(2.6)

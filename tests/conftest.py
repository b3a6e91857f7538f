"""Shared fixtures: small scenarios that run in seconds."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from cslam_sim.world.terrain.synthetic import fbm_field

SMALL = {
    "name": "small",
    "seed": 3,
    "duration_s": 1500,
    "terrain": {"kind": "fractal", "extent_m": [1600, 1600], "mean_depth_m": 120, "relief_m": 60},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [250, 300], "heading_deg": 0,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4},
         "altitude_m": 60, "dr": {"noise_level": 0.05}},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [350, 1350], "heading_deg": -90,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4},
         "altitude_m": 60, "dr": {"noise_level": 0.05}},
    ],
    "submaps": {"pings": 150, "resolution_m": 5, "min_final_pings": 100},
}


@pytest.fixture
def small_scenario() -> dict:
    """Two AUVs with crossing lawnmowers over a 1.6 km fractal seabed, 25 minutes."""
    return copy.deepcopy(SMALL)


def punch_holes(z: np.ndarray, resolution_m: float, fraction: float, seed: int) -> np.ndarray:
    """``z`` with irregular no-data patches covering ``fraction`` of the cells: the top
    quantile of a smooth seeded random field (blobs ~100-300 m across)."""
    field = fbm_field(z.shape, resolution_m, 0.9, 300.0, np.random.default_rng(seed))
    out = np.array(z, dtype=float)
    out[field > np.quantile(field, 1.0 - fraction)] = np.nan
    return out


@pytest.fixture(scope="session")
def mss_pool():
    """The MSS pool scene of ``scenarios/mss_pool_rectangles.yaml``: its terrain (the 4 m x
    2 m walled tank with three objects), its vehicle and its sonar (Table 1, setting A),
    read part by part for the unit tests of the sensor and the scan formation."""
    from pathlib import Path

    import numpy as np

    from cslam_sim.scenario import read_yaml
    from cslam_sim.sensors.mss import MssConfig
    from cslam_sim.world.terrain import build_terrain
    from cslam_sim.world.vehicles import VehicleConfig

    data = read_yaml(Path(__file__).resolve().parents[1] / "scenarios" / "mss_pool_rectangles.yaml")
    spec = data["vehicles"][0]
    terrain = build_terrain(data["terrain"], np.random.default_rng(0))
    vehicle = VehicleConfig(**{k: v for k, v in spec.items() if k != "sensors"})
    return terrain, vehicle, MssConfig(**spec["sensors"][0])

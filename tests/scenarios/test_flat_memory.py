"""A long mission's memory stays flat: with sensing windowed in simulated time and the
closed submaps' soundings in the spill file, what the process holds grows with the
mission's small bookkeeping (grids, graph, logs), not with its soundings."""

from __future__ import annotations

import tracemalloc

import pytest

from cslam_sim.scenario import scenario_from_dict
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline

HOURS = 4
LONG = {
    "name": "long_two",
    "seed": 2,
    "duration_s": HOURS * 3600,
    "terrain": {"kind": "fractal", "extent_m": [3000, 3000], "mean_depth_m": 120, "relief_m": 50, "seed": 5},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [300, 300], "leg_length_m": 2400,
                               "spacing_m": 120, "legs": 20}, "altitude_m": 50,
         "sensors": [{"kind": "mbes", "beams": 128}]},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [2700, 300], "heading_deg": 90,
                               "leg_length_m": 2400, "spacing_m": 120, "legs": 20}, "altitude_m": 50,
         "sensors": [{"kind": "mbes", "beams": 128}]},
    ],
    "submaps": {"pings": 300, "resolution_m": 5},
    "comms": {"channel": {"kind": "ideal"}},
}
"""Two AUVs crossing lawnmowers for four hours: ~3.6 M soundings (~95 MB as the submaps
keep them), against a few MB of everything else the mission keeps."""


@pytest.mark.slow
def test_a_four_hour_missions_traced_memory_stays_flat() -> None:
    """Traced memory sampled at every simulated hour: hour 4 within 1.25x of hour 1 (the
    soundings alone would add ~24 MB an hour), and the soundings are in the spill file."""
    tracemalloc.start()
    try:
        mission = Mission(scenario_from_dict(LONG))
        attach_pipeline(mission)
        samples: list[int] = []

        def sample():
            for _ in range(HOURS):
                yield mission.env.timeout(3600.0)
                samples.append(tracemalloc.get_traced_memory()[0])

        mission.env.process(sample())
        mission.run()
    finally:
        tracemalloc.stop()
    soundings = sum(len(sm.points_anchor) for sm in mission.submaps)
    per_hour = 26 * soundings / HOURS  # bytes the soundings and their truth would add an hour
    assert len(samples) == HOURS and soundings > 2_000_000
    growth = samples[-1] - samples[0]
    assert samples[-1] <= 1.25 * samples[0], [s / 1e6 for s in samples]
    assert growth < 0.25 * per_hour, (growth / 1e6, per_hour / 1e6)

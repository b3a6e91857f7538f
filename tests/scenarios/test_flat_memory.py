"""A long mission's memory grows with its bookkeeping, not with its soundings: with sensing
windowed in simulated time and the closed submaps' soundings in the spill file, what the
process holds grows only by the grids, the server's copies and index vectors, the graph
and the ping logs (about 2.8 MB per vehicle-hour here, against 12 MB of soundings)."""

from __future__ import annotations

import tracemalloc

import pytest

from cslam_sim.core.spill import SpilledArray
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
def test_a_four_hour_missions_traced_memory_grows_by_its_bookkeeping_only() -> None:
    """Traced memory sampled at every simulated hour: from hour 1 to hour 4 it grows by
    less than 0.3x the bytes the soundings of those hours take as the submaps keep them
    (measured: ~0.24x, from the index vectors, grids and logs; keeping the soundings in
    memory would make it > 1x), and the soundings are in the spill file."""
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
    submaps = mission.submaps
    soundings = sum(len(sm.points_anchor) for sm in submaps)
    assert len(samples) == HOURS and soundings > 2_000_000
    assert all(isinstance(sm.points_anchor, SpilledArray) for sm in submaps)
    later = 26 * soundings * (HOURS - 1) / HOURS  # bytes of the soundings of hours 2..4
    growth = samples[-1] - samples[0]
    assert 0 < growth < 0.3 * later, ([round(v / 1e6, 1) for v in samples], round(later / 1e6, 1))

"""Windowed sensing: sensing each sensor block by block as simulated time reaches it gives
the products, truth and ping logs of sensing the whole mission up front, publishes them at
the same times in the same order, and keeps none of the measurements it replayed."""

from __future__ import annotations

import dataclasses
import gc

import numpy as np
import pytest

from cslam_sim.core.spill import SpilledArray
from cslam_sim.scenario import scenario_from_dict
from cslam_sim.sim import engine
from cslam_sim.sim.engine import Measured, Mission

TWO = {
    "name": "two",
    "seed": 3,
    "duration_s": 400,
    "terrain": {"kind": "fractal", "extent_m": [900, 900], "mean_depth_m": 100, "relief_m": 40, "seed": 7},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [200, 200], "leg_length_m": 350,
                               "spacing_m": 150, "legs": 2}, "altitude_m": 50},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [650, 250], "heading_deg": 90,
                               "leg_length_m": 350, "spacing_m": 150, "legs": 2}, "altitude_m": 45,
         "dr": {"noise_level": 0.03}},
    ],
    "submaps": {"pings": 70, "resolution_m": 5, "min_final_pings": 30},
    "comms": {"channel": {"kind": "ideal"}},
}
"""Two AUVs for under seven simulated minutes: a dozen submaps, closing at other times."""


def _run(up_front: bool) -> tuple[Mission, list[tuple[float, object]]]:
    mission = Mission(scenario_from_dict(TWO))
    published: list[tuple[float, object]] = []
    mission.product_events.subscribe(lambda p: published.append((mission.env.now, p)))
    if up_front:
        mission.sense()
    mission.run()
    return mission, published


def _plain(value: object) -> object:
    """A product's field or truth row as comparable plain data (arrays as dtype + bytes)."""
    if isinstance(value, (np.ndarray, SpilledArray)):
        a = np.asarray(value)
        return ("array", a.dtype.str, a.shape, a.tobytes())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return (type(value).__name__, tuple((f.name, _plain(getattr(value, f.name)))
                                            for f in dataclasses.fields(value)))
    if isinstance(value, dict):
        return tuple((k, _plain(v)) for k, v in value.items())
    if isinstance(value, (list, tuple)):
        return tuple(_plain(v) for v in value)
    return value


@pytest.fixture(autouse=True)
def _empty_memo():
    engine.clear_sensing_memo()
    yield
    engine.clear_sensing_memo()


def test_windowed_sensing_equals_sensing_up_front():
    windowed, published = _run(up_front=False)
    assert windowed.sensed is None  # no record of the whole sensing
    gc.collect()
    assert not any(isinstance(o, Measured) for o in gc.get_objects())  # none kept once replayed
    whole, published_whole = _run(up_front=True)
    assert whole.sensed is not None
    assert len(windowed.submaps) >= 8 and {s.vehicle for s in windowed.submaps} == {"a", "b"}
    # the same products, in the same order, published at the same simulated times
    assert [t for t, _ in published] == [t for t, _ in published_whole]
    assert [_plain(p) for _, p in published] == [_plain(p) for _, p in published_whole]
    assert [_plain(p) for p in windowed.products] == [_plain(p) for p in whole.products]
    # the same truth rows, recorded in the same order
    assert [k for k, _ in windowed.truth.items()] == [k for k, _ in whole.truth.items()]
    assert [_plain(v) for _, v in windowed.truth.items()] == [_plain(v) for _, v in whole.truth.items()]
    assert len(windowed.sensing_truth) == len(whole.sensing_truth)
    # the same measurements logged (their wall times are measured afresh)
    assert windowed.pings.keys() == whole.pings.keys()
    for name, log in windowed.pings.items():
        assert log.t_s == whole.pings[name].t_s and len(log.t_s) > 300
        assert log.interval_s == whole.pings[name].interval_s
        assert len(log.wall_s) == len(log.t_s) and all(w >= 0.0 for w in log.wall_s)
    assert windowed.stage_wall_s["sensing"] > 0.0 and windowed.stage_wall_s["submapping"] > 0.0


def test_a_mission_senses_as_simulated_time_goes():
    """Half-way through, the builders have closed only about half the submaps (sensing up
    front would have closed them all before the first event)."""
    mission = Mission(scenario_from_dict(TWO))
    mission.env.run(until=200.0)
    half = len(mission.sensing_truth)
    mission.env.run(until=mission.end_time_s + 1e-6)
    assert 0 < half < len(mission.sensing_truth)
    assert len(mission.truth) == len(mission.products) == len(mission.sensing_truth)


def test_sensing_up_front_once_windowed_sensing_started_is_refused():
    mission = Mission(scenario_from_dict(TWO))
    mission.env.run(until=10.0)
    with pytest.raises(RuntimeError, match="block by block"):
        mission.sense()

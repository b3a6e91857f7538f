"""Helpers shared by the mission-tier tests: a tiny one-vehicle scenario, a sweep file of
it, and a plan that leaves the seabed."""

from pathlib import Path

import pytest
import yaml

TINY = {
    "name": "tiny",
    "seed": 1,
    "duration_s": 300,
    "terrain": {"kind": "fractal", "extent_m": [800, 800], "mean_depth_m": 100, "relief_m": 40, "seed": 7},
    "vehicles": [{"name": "a", "plan": {"kind": "lawnmower", "origin": [200, 200], "leg_length_m": 350,
                                        "spacing_m": 150, "legs": 2}, "altitude_m": 50}],
    "submaps": {"pings": 100, "resolution_m": 5, "min_final_pings": 50},
    "comms": {"channel": {"kind": "ideal"}},
}
"""One AUV for five simulated minutes over an 800 m seabed: about a second per run."""

OFF_MAP = "vehicles.0.plan.origin=[5000, 5000]"
"""Valid as a scenario, but its plan leaves the terrain: refused before the mission (by
``run``, ``validate`` and sweep planning alike)."""

BROKEN = "name=broken"
"""A variant whose mission fails while it runs, under the ``broken_missions`` fixture."""

FAULT = "simulated fault in the mission"
"""The error a ``broken`` mission raises."""


@pytest.fixture
def broken_missions(monkeypatch):
    """Missions of scenarios named ``broken`` raise ``RuntimeError(FAULT)`` once started
    (in this process: sweeps on one worker): a failure no check before the mission sees."""
    from cslam_sim.experiments.run import mission

    real = mission.run_scenario

    def run_scenario(scenario, *args, **kwargs):
        if scenario.name == "broken":
            raise RuntimeError(FAULT)
        return real(scenario, *args, **kwargs)

    monkeypatch.setattr(mission, "run_scenario", run_scenario)


def tiny_sweep(tmp_path: Path, seeds: list[int], variants: dict | None = None) -> Path:
    path = tmp_path / "tiny.sweep.yaml"
    path.write_text(yaml.safe_dump({"scenario": TINY, "seeds": seeds,
                                    "variants": variants or {"png": ["codec.kind=png"]}}))
    return path

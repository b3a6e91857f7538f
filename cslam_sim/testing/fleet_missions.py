"""The fleet scenario cut to its hub and the first N AUVs, for N hours: the missions the
scale and back-end benchmarks run (``benchmarks/speed/scale.py``,
``benchmarks/speed/backend_solve_costs.py``)."""

from __future__ import annotations

from pathlib import Path

import yaml

FLEET_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "fleet.yaml"
ORDER = ("auv01", "auv06", "auv02", "auv07", "auv03", "auv08", "auv04", "auv09", "auv05", "auv10")
"""The fleet's AUVs in the order they join: east-west and north-south lines alternate."""


def scenario_for(vehicles: int, hours: float) -> dict:
    """The fleet scenario with its hub and the first ``vehicles`` AUVs of ``ORDER``."""
    data = yaml.safe_load(FLEET_SCENARIO.read_text())
    keep = set(ORDER[:vehicles])
    data["vehicles"] = [v for v in data["vehicles"] if v["name"] == "hub" or v["name"] in keep]
    data["duration_s"] = float(hours) * 3600.0
    data["name"] = f"fleet_{vehicles}x{hours:g}h"
    return data

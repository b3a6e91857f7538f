"""Submap grids of real simulated missions, for the codec benchmarks: the default
scenario's vehicles and submapping flown over a named seabed (``TERRAINS``), no network
or server (``cslam_sim.sim.engine.generate_submaps``)."""

from __future__ import annotations

from pathlib import Path

from cslam_sim.core.grid import Grid

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "default.yaml"
"""The repository's default scenario (the package is installed from its checkout)."""

TERRAINS: dict[str, dict | None] = {
    "fractal": None,  # the default scenario's own seabed
    "canyon": {"kind": "canyon", "extent_m": [3000, 3000], "resolution_m": 2.0,
               "mean_depth_m": 400, "relief_m": 40, "depth_m": 120},
}
"""Seabeds the codec benchmarks fly the default mission over (``None``: its own)."""


def mission_grids(terrain: str, duration_s: float) -> list[Grid]:
    """Submap grids of the default scenario flown over ``TERRAINS[terrain]`` for
    ``duration_s`` seconds."""
    from cslam_sim.scenario import load_scenario
    from cslam_sim.sim.engine import generate_submaps

    sc = load_scenario(DEFAULT_SCENARIO, overrides=[f"duration_s={duration_s:g}"])
    if TERRAINS[terrain] is not None:
        sc = load_scenario({**sc.model_dump(mode="json", exclude_none=True), "terrain": TERRAINS[terrain]})
    return [s.grid for s in generate_submaps(sc)]

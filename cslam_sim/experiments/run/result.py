"""``RunResult``: everything a mission run produced, as plain picklable data."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cslam_sim.core.grid import Grid


@dataclass
class VehicleTrajectory:
    """Per-ping poses of one vehicle (one row of trajectories.csv per ping)."""

    t_s: np.ndarray
    true: np.ndarray
    dr: np.ndarray
    est: np.ndarray | None
    """(P, 3) estimated poses, or None where the server has no estimate."""
    depth_m: np.ndarray


@dataclass
class RunResult:
    scenario_name: str
    seed: int
    scenario: dict
    """The validated scenario as plain data (``Scenario.model_dump(mode='json')``)."""
    metrics: dict
    trajectories: dict[str, VehicleTrajectory]
    terrain: Grid
    terrain_geo: dict
    packet_rows: list[dict] = field(default_factory=list)
    loop_closure_rows: list[dict] = field(default_factory=list)
    loop_closure_segments: list[dict] = field(default_factory=list)
    estimate_rows: Sequence[dict] = field(default_factory=list)
    """``estimates.csv``: the server's anchor estimates after each optimisation (a
    ``cslam_sim.slam.estimate_log.EstimateLog``: its rows read as dicts)."""
    products: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Per product kind, the plain data its scoring made for its files (the bathymetric
    submaps': ``dems``, ``consistency_maps``, ``consistency_bins``, ``error_grids``, ...)."""
    extras: dict[str, Any] = field(default_factory=dict)

"""How each product kind is scored against the truth and what it writes in a run folder:
the ``PRODUCT_RUNS`` registry, keyed like ``PRODUCTS`` (docs/architecture.md, "The product
path").

A kind's scoring reads the finished mission (its products of the kind, the truth side
table, the world), the server's estimates and the trajectories, and returns its part of
``metrics.json`` and the plain data its writer needs (kept in ``RunResult.products``, so
a result stays picklable). Its writer puts that data into the run folder (``map.tif`` and
the map figures for the bathymetric submaps; ``landmarks.csv`` for landmarks; ...). The
run scores every kind the scenario's sensors feed, in the order the sensors name them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from cslam_sim.core.registry import Registry

if TYPE_CHECKING:
    from cslam_sim.experiments.run.result import RunResult, VehicleTrajectory
    from cslam_sim.experiments.run.score_cache import ScoreCache
    from cslam_sim.scenario import Scenario
    from cslam_sim.sim.engine import Mission
    from cslam_sim.sim.pipeline import Pipeline


@dataclass(frozen=True)
class ScoringInput:
    """What a kind's scoring reads: the scenario, the finished mission (products, truth,
    terrain), the pipeline (the servers' estimates), the trajectories and the sweep's
    score cache (``None`` outside a sweep)."""

    scenario: Scenario
    mission: Mission
    pipeline: Pipeline
    trajectories: dict[str, VehicleTrajectory]
    score_cache: ScoreCache | None = None


@dataclass
class ProductScore:
    """A kind's part of ``metrics.json`` and the data its writer needs."""

    metrics: dict = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class ProductRun:
    """A kind's scoring and run-folder writer."""

    name: str
    score: Callable[[ScoringInput], ProductScore]
    write: Callable[[RunResult, dict, Path, bool], list[Path]] | None = None
    """``write(result, data, out_dir, figures) -> paths``: its files (figures only when
    ``figures``)."""


def sensor_feeding(scenario: Scenario, kind: str) -> Any:
    """The parameters of the first sensor of the scenario that feeds product ``kind``
    (``ValueError`` when none does)."""
    from cslam_sim.sensors.base import sensor_products

    for vc in scenario.vehicles:
        for cfg in vc.sensors:
            if kind in sensor_products(cfg):
                return cfg
    raise ValueError(f"no sensor of the scenario feeds {kind}")


PRODUCT_RUNS: Registry[ProductRun] = Registry("product scoring")
"""Scoring and writers by product kind: ``PRODUCT_RUNS.get(kind)``."""

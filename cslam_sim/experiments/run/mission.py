"""One mission run: ``run_scenario(scenario) -> RunResult`` (docs/architecture.md).

Pure and picklable: the same scenario and seed give the same result bit for bit
(wall-clock timings aside), so sweeps can farm it out to processes or a Dask cluster.
The experiment hooks (false loop closures) are attached here, and every truth-scored
figure is computed here from the mission's truth side table.
"""

from __future__ import annotations

import contextlib
import sqlite3
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cslam_sim.codecs.config import codec_label
from cslam_sim.core import compiled
from cslam_sim.core.allocator import keep_freed_memory, resident_gb
from cslam_sim.errors import OutputError, write_failure
from cslam_sim.experiments.run.closures import (
    loop_closure_metrics,
    loop_closure_rows,
    loop_closure_segments,
)
from cslam_sim.experiments.run.products import PRODUCT_RUNS, ProductScore, ScoringInput
from cslam_sim.experiments.run.result import RunResult, VehicleTrajectory
from cslam_sim.experiments.run.robustness import false_closure_hook
from cslam_sim.experiments.run.score_cache import ScoreCache
from cslam_sim.experiments.run.scoring import trajectory_scores
from cslam_sim.mapping.store import SqliteStore
from cslam_sim.metrics.loop_closures import inlier_rates_at
from cslam_sim.metrics.trajectory import mean_errors_over_fleet, position_rmse
from cslam_sim.scenario import Scenario
from cslam_sim.sensors.base import sensor_products
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline


def run_scenario(scenario: Scenario, progress: bool = False, store_path: str | Path | None = None,
                 score_cache: ScoreCache | None = None, reuse_sensing: bool = False) -> RunResult:
    """Simulate the mission, run the CSLAM pipeline on it and score against truth.

    ``store_path``: write the server's submap store to this SQLite file as the mission
    runs (one transaction per submap; closed into a single file at the end); by default
    the store lives in memory and is dropped with the run. ``score_cache``: reuse the
    consistency-based errors of clouds already scored (a sweep's cache; the metrics are
    the same with or without it). ``reuse_sensing``: replay the sensing of an earlier run
    of this process with the same vehicles, seabed, submapping and seed, if it is kept
    (``Mission``; the metrics are the same either way)."""
    wall0 = time.perf_counter()
    keep_freed_memory()  # big freed arrays are reused, not faulted in afresh
    if vehicle_hours(scenario) >= COMPILED_VEHICLE_HOURS:
        compiled.preload()  # the mission's gridding and sampling take the compiled loops too
    mission = Mission(scenario, reuse_sensing=reuse_sensing)
    try:
        store = SqliteStore(store_path, mode="w") if store_path is not None else None
    except (OSError, sqlite3.Error) as exc:
        reason = write_failure(exc)
        if reason is None:
            raise
        raise OutputError(str(store_path), reason) from exc
    hooks = {}

    def hook_for(owner: str):
        hooks[owner] = false_closure_hook(scenario.server, mission.streams, owner)
        return hooks[owner]

    try:
        pipeline = attach_pipeline(mission, closure_hook_for=hook_for, store=store)
        return _run_and_score(scenario, mission, pipeline, hooks, progress, wall0, score_cache)
    except (OSError, sqlite3.Error) as exc:
        reason = write_failure(exc)
        if reason is None or store_path is None:
            raise
        raise OutputError(str(store_path), reason) from exc
    finally:
        if store is not None:
            with contextlib.suppress(OSError, sqlite3.Error):  # a full disk: the error above says so
                store.close()


def _run_and_score(scenario: Scenario, mission: Mission, pipeline, hooks: dict, progress: bool,
                   wall0: float, score_cache: ScoreCache | None = None) -> RunResult:
    """Run the mission, then score it in steps: trajectories, maps and closures, the
    real-time ratio, the metrics and the result."""
    mission.run(progress=progress)
    pipeline.finalize()
    wall_sim = time.perf_counter() - wall0
    at_mission_end = resident_gb()
    trajs = _trajectories(mission, pipeline)
    t_score = time.perf_counter()
    scored = _score(scenario, mission, pipeline, trajs, hooks, score_cache)
    wall_score = time.perf_counter() - t_score
    scored_peak = resident_gb()["peak"]
    realtime_ratio = _realtime_ratio(mission, pipeline)
    timing = {
        "wall_time_s": time.perf_counter() - wall0,
        "realtime_factor": mission.end_time_s / wall_sim if wall_sim > 0 else None,
        "realtime_ratio": realtime_ratio,
        "stages_s": {**mission.stage_wall_s, **pipeline.stage_wall_s(), "scoring": wall_score},
        "server_cpu_s": pipeline.server.cpu_s,
        **({"score_cache_hits": scored.cache_hits} if score_cache is not None else {}),
        "sensing_reused": mission.sensing_reused,
        "resident_gb": {"mission_end": _gb(at_mission_end["now"]), "peak_mission": _gb(at_mission_end["peak"]),
                        "peak_scored": _gb(scored_peak)},
    }
    metrics = _metrics(scenario, mission, pipeline, trajs, scored, timing)
    return _result(scenario, mission, pipeline, trajs, scored, metrics)


def _gb(value: float | None) -> float | None:
    return None if value is None else round(value, 3)


@dataclass
class _Scored:
    """What scoring a finished mission against its truth gives (``_score``)."""

    ate_m: float
    dr_ate_m: float
    closure_rows: list[dict]
    closure_metrics: dict
    graph_g2o: str | None
    products: dict[str, ProductScore]
    """Each product kind's part of the metrics and the data its writer needs."""
    cache_hits: int
    """Scores the sweep's cache supplied (0 without one)."""


METRICS_ORDER = ("scenario", "seed", "codec", "submaps", "ate_m", "dr_ate_m", "consistency_error_m",
                 "dr_consistency_error_m", "truepose_consistency_error_m", "consistency_cbee_m",
                 "dr_consistency_cbee_m", "truepose_consistency_cbee_m", "mean_position_error_m",
                 "dr_mean_position_error_m", "map_error_m", "dr_map_error_m", "truepose_map_error_m",
                 "map_coverage", "loop_closures", "packets", "server_map")
"""The documented order of ``metrics.json``'s leading keys (docs/outputs.md): the run's own
and its products' keys in the layout users know; other keys of the products follow, then
``sim_time_s`` and ``timing``."""


COMPILED_VEHICLE_HOURS = 2.0
"""Vehicle-hours from which a run loads numba before its mission (``core.compiled``), so
that the mission's many small gridding and sampling calls take the compiled loops (the
same numbers): the import (~0.5 s) then pays for itself. Shorter runs load it at
scoring, for large inputs only."""


def vehicle_hours(scenario: Scenario) -> float:
    """The scenario's vehicles times its duration, in hours (the server vehicle counted)."""
    return len(scenario.vehicles) * float(scenario.duration_s) / 3600.0


def scored_kinds(scenario: Scenario) -> list[str]:
    """The product kinds the scenario's sensors feed, in the order they first name them
    (each is scored by its ``PRODUCT_RUNS`` entry, when it has one)."""
    kinds: dict[str, None] = {}
    for vc in scenario.vehicles:
        for cfg in vc.sensors:
            kinds.update(dict.fromkeys(sensor_products(cfg)))
    return [k for k in kinds if k in PRODUCT_RUNS]


def _trajectories(mission: Mission, pipeline) -> dict[str, VehicleTrajectory]:
    """Every vehicle's per-DR-step true, DR and estimated poses."""
    est_traj = pipeline.trajectory_estimates()
    return {name: VehicleTrajectory(t_s=track.t_s, true=track.true, dr=track.dr, est=est_traj.get(name),
                                    depth_m=track.depth_m)
            for name, track in mission.tracks.items()}


def _score(scenario: Scenario, mission: Mission, pipeline, trajs: dict[str, VehicleTrajectory],
           hooks: dict, score_cache: ScoreCache | None) -> _Scored:
    """The trajectories, the server's loop closures and every product kind, scored against
    the truth side table."""
    server = pipeline.servers.get(scenario.server_vehicle)
    ate, dr_ate = trajectory_scores(trajs)
    hits0 = score_cache.hits if score_cache is not None else 0
    si = ScoringInput(scenario, mission, pipeline, trajs, score_cache)
    products = {kind: PRODUCT_RUNS.get(kind).score(si) for kind in scored_kinds(scenario)}
    lc_rows = loop_closure_rows(server, mission.truth, scenario.submaps.resolution_m)
    hook = hooks.get(scenario.server_vehicle)
    lc_metrics = loop_closure_metrics(lc_rows, server, injected_false=hook.injected if hook else 0,
                                      own_solution_ate_m=_own_solutions(mission, pipeline)
                                      if scenario.server.each_vehicle_slam else None)
    graph_g2o = _g2o_text(server) if server is not None else None
    hits = score_cache.hits - hits0 if score_cache is not None else 0
    return _Scored(ate, dr_ate, lc_rows, lc_metrics, graph_g2o, products, hits)


def _realtime_ratio(mission: Mission, pipeline) -> float | None:
    """Share of measurements whose sensing, product building and whatever processing they
    triggered (coding, decoding, loop closure, optimisation) fit in one measurement
    interval."""
    extra = pipeline.ping_extra_wall()
    ok, total = 0, 0
    for name, log in mission.pings.items():
        w = np.asarray(log.wall_s) + extra.get(name, 0.0)
        ok += int(np.sum(w <= np.asarray(log.interval_s)))
        total += len(w)
    return ok / total if total else None


def _metrics(scenario: Scenario, mission: Mission, pipeline, trajs: dict[str, VehicleTrajectory],
             scored: _Scored, timing: dict) -> dict:
    """``metrics.json`` (docs/outputs.md): the run's keys and every product kind's, in the
    documented order (``METRICS_ORDER``)."""
    parts = {
        "scenario": scenario.name,
        "seed": scenario.seed,
        "codec": codec_label(scenario.codec),
        "ate_m": scored.ate_m,
        "dr_ate_m": scored.dr_ate_m,
        **mean_errors_over_fleet(trajs),
        "loop_closures": scored.closure_metrics,
        "packets": pipeline.packet_metrics(),
    }
    for score in scored.products.values():
        part = dict(score.metrics)
        for key, value in part.pop("timing", {}).items():  # a kind's wall-clock figures
            timing[key] = value
        parts.update(part)
    metrics = {k: parts.pop(k) for k in METRICS_ORDER if k in parts}
    metrics.update(parts)
    metrics["sim_time_s"] = mission.end_time_s
    metrics["timing"] = timing
    metrics["loop_closures"]["inlier_rate_at"] = inlier_rates_at(scored.closure_rows,
                                                                 scenario.submaps.resolution_m)
    return metrics


def _result(scenario: Scenario, mission: Mission, pipeline, trajs: dict[str, VehicleTrajectory],
            scored: _Scored, metrics: dict) -> RunResult:
    """The run's plain-data result: metrics, trajectories, tables and each product kind's
    data for its files."""
    server = pipeline.servers.get(scenario.server_vehicle)
    return RunResult(
        scenario_name=scenario.name,
        seed=scenario.seed,
        scenario=scenario.model_dump(mode="json"),
        metrics=metrics,
        trajectories=trajs,
        terrain=mission.terrain.grid,
        terrain_geo=dict(getattr(mission.terrain, "geo", {}) or {}),
        packet_rows=pipeline.packet_rows(),
        loop_closure_rows=scored.closure_rows,
        loop_closure_segments=loop_closure_segments(scored.closure_rows, server, mission.truth),
        estimate_rows=server.estimate_rows if server is not None else [],
        products={kind: score.data for kind, score in scored.products.items()},
        extras={"graph_g2o": scored.graph_g2o},
    )


G2O_NOTES = ["anchor node n >= 1 of a vehicle is its submap n-1; node 0 is its known start pose",
             "generic families are prior-map vehicles (docs/store.md, Prior maps)"]


def _g2o_text(server) -> str:
    """The server's final pose graph in g2o text (written as graph.g2o)."""
    import tempfile

    from cslam_sim.mapping.products import PRODUCTS
    from cslam_sim.slam.backend.g2o import write_g2o

    offsets = sorted({(PRODUCTS.get(k[1]).node_offset, k[1]) for k in server.anchors
                      if PRODUCTS.get(k[1]).node_offset > 0})
    notes = G2O_NOTES + [f"anchor nodes of {kind} products are numbered {offset} + index + 1"
                         for offset, kind in offsets]
    with tempfile.TemporaryDirectory() as tmp:
        path = write_g2o(server.graph, Path(tmp) / "graph.g2o", notes=notes)
        return Path(path).read_text()


def _own_solutions(mission: Mission, pipeline) -> dict[str, float]:
    """With ``each_vehicle_slam``: each vehicle's own-solution ATE of its own track (m)."""
    out = {}
    for owner, srv in pipeline.servers.items():
        tr = mission.tracks[owner]
        est = srv.trajectory(owner, tr.t_s, tr.dr, tr.dr[0], float(tr.t_s[0]))
        out[owner] = position_rmse(tr.true[:, :2], est[:, :2])
    return out

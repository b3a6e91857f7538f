"""One mission run: ``run_scenario(scenario) -> RunResult`` (docs/architecture.md).

Pure and picklable: the same scenario and seed give the same result bit for bit
(wall-clock timings aside), so sweeps can farm it out to processes or a Dask cluster.
The experiment hooks (false loop closures) are attached here, and every truth-scored
figure is computed here from the mission's truth side table.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from cslam_sim.codecs.config import codec_label
from cslam_sim.core.allocator import keep_freed_memory
from cslam_sim.experiments.run.closures import (
    loop_closure_metrics,
    loop_closure_rows,
    loop_closure_segments,
)
from cslam_sim.experiments.run.result import RunResult, VehicleTrajectory
from cslam_sim.experiments.run.robustness import false_closure_hook
from cslam_sim.experiments.run.score_cache import ScoreCache
from cslam_sim.experiments.run.scoring import (
    place_submaps,
    score_maps,
    score_server_map,
    server_map_cloud,
    trajectory_scores,
)
from cslam_sim.mapping.store import SqliteStore
from cslam_sim.metrics.cbee import cbee_by_pose_set, cbee_of_stream
from cslam_sim.metrics.loop_closures import inlier_rates_at
from cslam_sim.metrics.trajectory import mean_errors_over_fleet, position_rmse
from cslam_sim.scenario import Scenario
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
    mission = Mission(scenario, reuse_sensing=reuse_sensing)
    store = SqliteStore(store_path, mode="w") if store_path is not None else None
    hooks = {}

    def hook_for(owner: str):
        hooks[owner] = false_closure_hook(scenario.server, mission.streams, owner)
        return hooks[owner]

    pipeline = attach_pipeline(mission, closure_hook_for=hook_for, store=store)
    try:
        return _run_and_score(scenario, mission, pipeline, hooks, progress, wall0, score_cache)
    finally:
        if store is not None:
            store.close()


def _run_and_score(scenario: Scenario, mission: Mission, pipeline, hooks: dict, progress: bool,
                   wall0: float, score_cache: ScoreCache | None = None) -> RunResult:
    mission.run(progress=progress)
    pipeline.finalize()
    wall_sim = time.perf_counter() - wall0
    server = pipeline.servers.get(scenario.server_vehicle)

    # 1. per-ping trajectories (truth, DR, estimate)
    est_traj = pipeline.trajectory_estimates()
    trajs: dict[str, VehicleTrajectory] = {}
    for name, track in mission.tracks.items():
        trajs[name] = VehicleTrajectory(t_s=track.t_s, true=track.true, dr=track.dr,
                                        est=est_traj.get(name), depth_m=track.depth_m)

    # 2. maps with the three pose sets
    t_score = time.perf_counter()
    est_anchor = pipeline.anchor_estimates()
    est_pings = {n: (tr.t_s, tr.est) for n, tr in trajs.items() if tr.est is not None}
    clouds = place_submaps(mission.submaps, mission.truth, est_anchor, est_pings)
    scores = score_maps(clouds, scenario.submaps.resolution_m, mission.terrain.depth)
    ate, dr_ate = trajectory_scores(trajs)
    entries = server.own_entries() if server is not None else {}
    server_cloud = server_map_cloud(entries, server.anchor_estimates() if server is not None else {})
    server_map = score_server_map(server_cloud, len(entries), scores.dems["true"], mission.terrain.depth)
    lc_rows = loop_closure_rows(server, mission.truth, scenario.submaps.resolution_m)
    hook = hooks.get(scenario.server_vehicle)
    lc_metrics = loop_closure_metrics(lc_rows, server, injected_false=hook.injected if hook else 0,
                                      own_solution_ate_m=_own_solutions(mission, pipeline)
                                      if scenario.server.each_vehicle_slam else None)
    graph_g2o = _g2o_text(server) if server is not None else None
    memo = score_cache.memo if score_cache is not None else None
    hits0 = score_cache.hits if score_cache is not None else 0
    cbee = cbee_by_pose_set(clouds, scenario.seed, memo=memo)
    server_cbee = cbee_of_stream(server_cloud, scenario.seed, "metrics/cbee/server", memo=memo)
    wall_score = time.perf_counter() - t_score

    # 3. timing: a ping meets real time when its sensing, submapping and whatever
    #    processing it triggered (coding, decoding, loop closure, optimisation) fit in
    #    one ping interval
    extra = pipeline.ping_extra_wall()
    ok, total = 0, 0
    for name, log in mission.pings.items():
        w = np.asarray(log.wall_s) + extra.get(name, 0.0)
        ok += int(np.sum(w <= np.asarray(log.interval_s)))
        total += len(w)
    wall_total = time.perf_counter() - wall0
    stages = {**mission.stage_wall_s, **pipeline.stage_wall_s(), "scoring": wall_score}

    cons = scores.consistency
    metrics = {
        "scenario": scenario.name,
        "seed": scenario.seed,
        "codec": codec_label(scenario.codec),
        "submaps": len(mission.submaps),
        "ate_m": ate,
        "dr_ate_m": dr_ate,
        "consistency_error_m": cons["est"].error_m,
        "dr_consistency_error_m": cons["dr"].error_m,
        "truepose_consistency_error_m": cons["true"].error_m,
        **cbee,
        **mean_errors_over_fleet(trajs),
        "map_error_m": scores.map_error_m["est"],
        "dr_map_error_m": scores.map_error_m["dr"],
        "truepose_map_error_m": scores.map_error_m["true"],
        "map_coverage": scores.coverage["est"],
        "loop_closures": lc_metrics,
        "packets": pipeline.packet_metrics(),
        "server_map": {
            "submaps": server_map.submaps,
            "map_error_m": server_map.map_error_m,
            "consistency_error_m": server_map.consistency_error_m,
            "map_coverage": server_map.map_coverage,
            "consistency_cbee_m": server_cbee,
        },
        "sim_time_s": mission.end_time_s,
        "timing": {
            "wall_time_s": wall_total,
            "realtime_factor": mission.end_time_s / wall_sim if wall_sim > 0 else None,
            "realtime_ratio": ok / total if total else None,
            "stages_s": stages,
            "server_cpu_s": pipeline.server.cpu_s,
            **({"score_cache_hits": score_cache.hits - hits0} if score_cache is not None else {}),
            "sensing_reused": mission.sensing_reused,
        },
    }
    metrics["loop_closures"]["inlier_rate_at"] = inlier_rates_at(lc_rows, scenario.submaps.resolution_m)
    return RunResult(
        scenario_name=scenario.name,
        seed=scenario.seed,
        scenario=scenario.model_dump(mode="json"),
        metrics=metrics,
        trajectories=trajs,
        dems={**scores.dems, "server": server_map.dem},
        consistency_maps={k: v.grid() for k, v in cons.items()},
        consistency_bins={k: v.bin_errors_m for k, v in cons.items()},
        terrain=mission.terrain.grid,
        terrain_geo=dict(getattr(mission.terrain, "geo", {}) or {}),
        packet_rows=pipeline.packet_rows(),
        loop_closure_rows=lc_rows,
        loop_closure_segments=loop_closure_segments(lc_rows, mission.truth),
        extras={"error_grids": {**scores.error_grids, "server": server_map.error}, "coverage": scores.coverage,
                "submap_outlines": [_outline(sm) for sm in mission.submaps],
                "graph_g2o": graph_g2o},
    )


G2O_NOTES = ["anchor node n >= 1 of a vehicle is its submap n-1; node 0 is its known start pose",
             "generic families are prior-map vehicles (docs/store.md, Prior maps)"]


def _g2o_text(server) -> str:
    """The server's final pose graph in g2o text (written as graph.g2o)."""
    import tempfile

    from cslam_sim.slam.backend.g2o import write_g2o

    with tempfile.TemporaryDirectory() as tmp:
        path = write_g2o(server.graph, Path(tmp) / "graph.g2o", notes=G2O_NOTES)
        return Path(path).read_text()


def _own_solutions(mission: Mission, pipeline) -> dict[str, float]:
    """With ``each_vehicle_slam``: each vehicle's own-solution ATE of its own track (m)."""
    out = {}
    for owner, srv in pipeline.servers.items():
        tr = mission.tracks[owner]
        est = srv.trajectory(owner, tr.t_s, tr.dr, tr.dr[0], float(tr.t_s[0]))
        out[owner] = position_rmse(tr.true[:, :2], est[:, :2])
    return out


def _outline(sm) -> dict:
    x0, x1, y0, y1 = sm.grid.extent
    return {"vehicle": sm.vehicle, "index": sm.index, "extent": [x0, x1, y0, y1]}

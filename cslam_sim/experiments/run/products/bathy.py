"""Scoring and run-folder files of the bathymetric submaps (``bathy``; docs/outputs.md).

The *same* MBES soundings of the whole fleet are placed with each pose set — each ping's
true pose, its DR pose and its pose on the server's estimated trajectory — and fused, so
consistency error, map error and coverage compare directly; the server's own map (the
decoded grids it holds, at its optimised anchors) is scored beside them. Writes
``map.tif``, ``server_map.tif`` and the map figures.
"""

from __future__ import annotations

from pathlib import Path


from cslam_sim.experiments.run.products.base import (
    PRODUCT_RUNS,
    ProductRun,
    ProductScore,
    ScoringInput,
)
from cslam_sim.experiments.run.result import RunResult
from cslam_sim.experiments.run.scoring import (
    POSE_SETS,
    cloud_cbee,
    pose_set_cloud,
    score_clouds,
    score_server_map,
    server_map_cloud,
)
from cslam_sim.io.raster import write_geotiff
from cslam_sim.metrics.cbee import POSE_SET_KEYS


def score_bathy(si: ScoringInput) -> ProductScore:
    """Maps with the three pose sets, the server map, and their consistency-based errors."""
    scenario, mission, pipeline = si.scenario, si.mission, si.pipeline
    submaps = mission.products_of("bathy")
    server = pipeline.servers.get(scenario.server_vehicle)
    est_anchor = pipeline.anchor_estimates()
    est_pings = {n: (tr.t_s, tr.est) for n, tr in si.trajectories.items() if tr.est is not None}
    memo = si.score_cache.memo if si.score_cache is not None else None
    cbee = {}

    def score_cbee(name: str, cloud) -> None:  # noqa: ANN001 - one pose set's SubmapCloud
        cbee[POSE_SET_KEYS[name]] = cloud_cbee(cloud, scenario.seed, f"metrics/cbee/{name}", memo=memo)

    # each pose set's cloud given submap by submap and scored band by band
    clouds = {name: pose_set_cloud(submaps, mission.truth, name, est_anchor, est_pings) for name in POSE_SETS}
    scores = score_clouds(clouds, scenario.submaps.resolution_m, mission.terrain.depth, each=score_cbee)
    entries = server.own_entries() if server is not None else {}
    server_cloud = server_map_cloud(entries, server.anchor_estimates() if server is not None else {})
    server_map = score_server_map(server_cloud, len(entries), scores.dems["true"], mission.terrain.depth)
    server_cbee = cloud_cbee(server_cloud, scenario.seed, "metrics/cbee/server", memo=memo)
    cons = scores.consistency
    metrics = {
        "submaps": len(submaps),
        "consistency_error_m": cons["est"].error_m,
        "dr_consistency_error_m": cons["dr"].error_m,
        "truepose_consistency_error_m": cons["true"].error_m,
        **cbee,
        "map_error_m": scores.map_error_m["est"],
        "dr_map_error_m": scores.map_error_m["dr"],
        "truepose_map_error_m": scores.map_error_m["true"],
        "map_coverage": scores.coverage["est"],
        "server_map": {
            "submaps": server_map.submaps,
            "map_error_m": server_map.map_error_m,
            "consistency_error_m": server_map.consistency_error_m,
            "map_coverage": server_map.map_coverage,
            "consistency_cbee_m": server_cbee,
        },
    }
    data = {
        "dems": {**scores.dems, "server": server_map.dem},
        "consistency_maps": {k: v.grid() for k, v in cons.items()},
        "consistency_bins": {k: v.bin_errors_m for k, v in cons.items()},
        "error_grids": {**scores.error_grids, "server": server_map.error},
        "coverage": scores.coverage,
        "submap_outlines": [_outline(sm) for sm in submaps],
    }
    return ProductScore(metrics, data)


def _outline(sm) -> dict:  # noqa: ANN001 - a Submap
    x0, x1, y0, y1 = sm.grid.extent
    return {"vehicle": sm.vehicle, "index": sm.index, "extent": [x0, x1, y0, y1]}


def write_bathy(result: RunResult, data: dict, out: Path, figures: bool) -> list[Path]:
    """``map.tif`` (the re-navigated map), ``server_map.tif`` (the server's own) and, with
    ``figures``, ``map.png``, ``map_error.png``, ``server_map_error.png`` and
    ``consistency_hist.png``."""
    written = [write_geotiff(out / "map.tif", data["dems"]["est"], result.terrain_geo)]
    if "server" in data["dems"]:
        written.append(write_geotiff(out / "server_map.tif", data["dems"]["server"], result.terrain_geo))
    if figures:
        from cslam_sim.plots.run import save_map_figures

        bins = {label: data["consistency_bins"][key]
                for key, label in (("true", "true poses"), ("dr", "DR"), ("est", "estimate"))}
        written += save_map_figures(out, fused_map=data["dems"]["est"], error_map=data["error_grids"]["est"],
                                    server_error_map=data["error_grids"].get("server"), consistency_bins=bins)
    return written


PRODUCT_RUNS.register("bathy")(ProductRun(name="bathy", score=score_bathy, write=write_bathy))

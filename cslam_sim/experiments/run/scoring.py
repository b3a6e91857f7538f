"""Scoring of a mission against ground truth (docs/outputs.md, docs/metrics.md).

The same MBES points are placed with three pose sets — **truth** (each ping's true pose:
the ceiling), **DR** (each ping's dead-reckoned pose: the floor) and the **estimate**
(each ping's pose on the server's final estimated trajectory: DR corrected by the SE(2)
correction interpolated between the optimised submap anchors, exact at the anchors) — so
consistency error, map error and coverage of the three are directly comparable (same
points, same bins). The estimated map is the re-navigation of all the fleet's data with
the server's trajectory estimate; submaps the server never received are re-rendered from
the vehicle's interpolated estimate (DR where the server has no estimate of a vehicle).
Without a per-ping estimate (DR-only runs) submaps move rigidly by ``est_anchor ⊖
dr_anchor``.

The **server map** is scored separately (:func:`server_map_cloud`, :func:`score_server_map`):
what the server itself holds — the decoded grids of the submaps it received (restored by
the codec) and its own uncompressed ones — placed at its optimised anchors. Unlike the
re-navigation it shows what the codec and the lossy channel cost the map.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.arrays import finite_rows
from cslam_sim.core.grid import Grid
from cslam_sim.core.submap import Submap
from cslam_sim.core.truth import TruthTable
from cslam_sim.experiments.run.score_cache import StreamedArray
from cslam_sim.mapping.gridding import grid_bounds
from cslam_sim.mapping.store.dem import COVER_RADIUS_CELLS, placed_cells
from cslam_sim.metrics.cbee import cbee_memo_params, cbee_of_cloud
from cslam_sim.metrics.consistency import (
    ConsistencyResult,
    consistency_bins_banded,
)
from cslam_sim.metrics.mapping import (
    error_grid,
    fuse_cloud,
    map_coverage,
    mean_abs_error,
)
from cslam_sim.metrics.tiles import SubmapCloud
from cslam_sim.metrics.trajectory import ate_over_vehicles, position_pairs

POSE_SETS = ("est", "dr", "true")
FUSED_RADIUS_CELLS = 0.49
SERVER_MAP_RADIUS_CELLS = COVER_RADIUS_CELLS
"""IDW radius (cells) when fusing the server's grid cells (one point per cell, moved by the
correction) onto the scoring lattice: the covering radius of a moved square lattice, as
``cslam-sim export`` fuses a store (0.49 would leave holes between moved cells)."""
SERVER_MAP_BIN_FACTOR = 3.0
"""The server map's consistency bins are this many grid cells wide: with one point per
grid cell per submap, bins of one cell would rarely hold enough points of two submaps."""


@dataclass
class MapScores:
    dems: dict[str, Grid]
    consistency: dict[str, ConsistencyResult]
    map_error_m: dict[str, float]
    coverage: dict[str, float]
    error_grids: dict[str, Grid]


def rerender(sm: Submap, ping_poses: np.ndarray) -> np.ndarray:
    """A submap's points placed ping by ping: ``pose_k ⊕ rel_k⁻¹ ⊕ p`` for each point ``p``
    (anchor frame) of ping ``k`` (``rel_k`` = the ping's DR pose relative to the anchor).
    The submap's points and ping numbers are read once each (they may be spilled to disk,
    ``cslam_sim.core.spill``: every read is a copy)."""
    per_ping = se2.compose(ping_poses, se2.inverse(sm.ping_poses_rel))
    p = np.asarray(sm.points_anchor)
    out = np.empty(p.shape)  # float64: world coordinates need it
    return se2.transform_per_pose(per_ping, p, np.asarray(sm.point_ping), out)


def submap_ids(submaps: list[Submap]) -> np.ndarray:
    """(N,) int32: the index in ``submaps`` of each point of the merged clouds."""
    counts = [len(sm.points_anchor) for sm in submaps]
    return np.repeat(np.arange(len(submaps), dtype=np.int32), counts)


def place_pose_set(
    submaps: list[Submap], truth: TruthTable, name: str, est_anchor: dict[tuple[str, int], np.ndarray],
    est_pings: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> np.ndarray:
    """The merged (N, 3) cloud of one pose set (``"est"``, ``"dr"`` or ``"true"``), each
    submap's points written into one array in submap order (no concatenated copy).

    With ``est_pings`` (vehicle → (ping times, estimated ping poses)) the estimated map is
    re-rendered ping by ping from the estimated trajectory, as the DR and true-pose maps
    are from theirs; without it each submap is moved rigidly by ``est_anchor ⊖ dr_anchor``."""
    if name not in POSE_SETS:
        raise ValueError(f"pose set must be one of {POSE_SETS}, got {name!r}")
    out = np.empty((sum(len(sm.points_anchor) for sm in submaps), 3))
    i = 0
    for sm in submaps:
        n = len(sm.points_anchor)
        out[i:i + n] = place_submap(sm, truth, name, est_anchor, est_pings)
        i += n
    return out


def place_submap(
    sm: Submap, truth: TruthTable, name: str, est_anchor: dict[tuple[str, int], np.ndarray],
    est_pings: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> np.ndarray:
    """One submap's (N, 3) world points in pose set ``name`` (:func:`place_pose_set`)."""
    if name == "dr":
        return sm.points_world()
    if name == "true":
        return np.asarray(truth[sm.product_key].points_true_world, dtype=float)
    if est_pings is not None and sm.vehicle in est_pings:
        t_s, poses = est_pings[sm.vehicle]
        k = np.clip(np.searchsorted(t_s, sm.ping_times_s - 1e-6), 0, len(t_s) - 1)
        return rerender(sm, poses[k])
    return sm.points_world(est_anchor.get(sm.key, sm.anchor_dr))


def pose_set_cloud(
    submaps: list[Submap], truth: TruthTable, name: str, est_anchor: dict[tuple[str, int], np.ndarray],
    est_pings: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> SubmapCloud:
    """Pose set ``name``'s merged cloud as a :class:`SubmapCloud` (submap ids: the index in
    ``submaps``, as :func:`submap_ids`): each submap is placed once here for its bounds and
    again whenever a band of the scoring needs it, never all at once."""
    if name not in POSE_SETS:
        raise ValueError(f"pose set must be one of {POSE_SETS}, got {name!r}")
    return SubmapCloud.from_places(
        lambda s: finite_rows(place_submap(submaps[s], truth, name, est_anchor, est_pings)), len(submaps))


def place_submaps(
    submaps: list[Submap], truth: TruthTable, est_anchor: dict[tuple[str, int], np.ndarray],
    est_pings: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Merged point clouds ``(points (N,3), submap ids (N,))`` for each pose set, all held
    at once (:func:`place_pose_set` for one; a run scores them band by band,
    :func:`score_clouds`)."""
    ids = submap_ids(submaps)
    return {k: (place_pose_set(submaps, truth, k, est_anchor, est_pings), ids) for k in POSE_SETS}


def score_clouds(
    clouds: dict[str, SubmapCloud], resolution_m: float, truth_depth,
    each: Callable[[str, SubmapCloud], None] | None = None,
) -> MapScores:
    """DEMs on one common lattice, consistency error, map error and coverage per pose set,
    band by band from clouds given submap by submap (``metrics.tiles``): no pose set's
    cloud is ever held whole, and the numbers are bit for bit those of the whole-array
    metrics on the merged clouds. The lattice spans every set's bounds (known from the
    clouds); then each set in turn gets its consistency, ``each(name, cloud)`` (e.g. its
    consistency-based error) and its DEM."""
    corners = []  # each set's xy minimum and maximum: the lattice spans them all
    for cloud in clouds.values():
        if cloud.n_points:
            x_min, x_max, y_min, y_max = cloud.bbox()
            corners += [(x_min, y_min), (x_max, y_max)]
    x0, y0, rows, cols = grid_bounds(np.array(corners) if corners else np.zeros((1, 2)), resolution_m)
    like = Grid(z=np.zeros((rows, cols), dtype=np.float32), x0=x0, y0=y0, resolution_m=resolution_m)
    cons, dems, merr, errs = {}, {}, {}, {}
    for name, cloud in clouds.items():  # one set after the other, reusing its placed points
        cons[name] = consistency_bins_banded(cloud, resolution_m)
        if each is not None:
            each(name, cloud)
        # IDW within a disc of 0.49 cells of each centre (the fleet's MBES data are dense,
        # ~15 soundings per 5 m cell), a band of rows at a time
        dems[name] = fuse_cloud(cloud, like, radius_cells=FUSED_RADIUS_CELLS)
        cloud.forget()
        errs[name] = error_grid(dems[name], truth_depth)
        merr[name] = mean_abs_error(errs[name])
    cov = {name: map_coverage(dems[name], dems["true"]) for name in clouds}
    return MapScores(dems, cons, merr, cov, errs)


@dataclass
class ServerMapScores:
    dem: Grid
    submaps: int
    map_error_m: float
    consistency_error_m: float
    map_coverage: float
    error: Grid
    """Signed per-cell error ``server map − truth`` (for the figure)."""


def server_map_cloud(entries, anchors: dict[tuple[str, int], np.ndarray]) -> SubmapCloud:
    """The merged cloud of the server's held grids (their valid cell centres, each grid
    moved by the rigid correction ``est_anchor ⊖ dr_anchor`` of its optimised anchor; submap
    ids: the order of ``entries``), given grid by grid (``metrics.tiles``): it is scored
    band by band like the pose sets' clouds, never held whole."""
    held = list(entries.items())

    def place(s: int) -> np.ndarray:
        key, entry = held[s]
        return finite_rows(placed_cells(entry.grid, entry.anchor_dr, anchors[key]))

    return SubmapCloud.from_places(place, len(held))


def score_server_map(cloud: SubmapCloud, n_submaps: int, reference: Grid,
                     truth_depth) -> ServerMapScores:
    """The server map on the lattice of ``reference`` (the true-pose DEM, whose covered cells
    are also the surveyed area): map error vs truth, consistency error (bins
    ``SERVER_MAP_BIN_FACTOR`` cells wide) and coverage of the surveyed area, band by band
    (bit for bit the whole-array metrics of the merged cloud)."""
    dem = fuse_cloud(cloud, reference, radius_cells=SERVER_MAP_RADIUS_CELLS)
    cons = consistency_bins_banded(cloud, SERVER_MAP_BIN_FACTOR * reference.resolution_m)
    cloud.forget()
    err = error_grid(dem, truth_depth)
    return ServerMapScores(dem, n_submaps, mean_abs_error(err), cons.error_m, map_coverage(dem, reference), err)


def trajectory_scores(trajs: dict) -> tuple[float, float]:
    """``(ate_m, dr_ate_m)``; vehicles without an estimate count with their DR."""
    est_pairs, dr_pairs = position_pairs(trajs)
    return ate_over_vehicles(est_pairs), ate_over_vehicles(dr_pairs)


def cloud_cbee(cloud: SubmapCloud, seed: int, stream: str, memo=None) -> float:  # noqa: ANN001 - a Memo
    """The consistency-based error of a merged cloud given submap by submap, band by band
    (``cbee_of_cloud``: bit for bit ``cbee_of_stream`` of the merged arrays), drawing from
    ``RngStreams(seed).get(stream)``, through ``memo`` when given: its key is that of the
    merged arrays (``StreamedArray``), so a sweep's cache serves both forms."""
    def compute() -> float:
        return cbee_of_cloud(cloud, seed, stream)

    if memo is None:
        return compute()
    nonempty = cloud.counts > 0
    points = StreamedArray(np.dtype(np.float64), (cloud.n_points, 3),
                           blocks=lambda: (cloud.place(s) for s in range(len(cloud))))
    ids = StreamedArray(np.dtype(np.int32), (cloud.n_points,), runs=(cloud.offsets[nonempty], cloud.ids[nonempty]))
    return memo("cbee", [points, ids], cbee_memo_params(seed, stream), compute)

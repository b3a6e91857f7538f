"""Scoring one pose set at a time, band by band and in chunks, gives the numbers of
whole-array scoring."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.core.submap import Submap
from cslam_sim.core.truth import ProductTruth, TruthTable
from cslam_sim.experiments.run.scoring import (
    FUSED_RADIUS_CELLS,
    cloud_cbee,
    place_pose_set,
    pose_set_cloud,
    score_clouds,
    submap_ids,
)
from cslam_sim.experiments.run.score_cache import ScoreCache
from cslam_sim.mapping import gridding
from cslam_sim.mapping.gridding import grid_bounds
from cslam_sim.metrics import cbee
from cslam_sim.metrics.consistency import _bin_points, consistency_bins, consistency_bins_banded
from cslam_sim.metrics.mapping import error_grid, fuse_cloud, fuse_points, map_coverage, mean_abs_error
from cslam_sim.metrics.tiles import SubmapCloud


def _depth(x, y):
    return 100.0 + 0.05 * np.asarray(x) + 2.0 * np.sin(np.asarray(y) / 15.0)


def _clouds(seed: int = 3) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Three pose sets of four overlapping strips (the same points moved differently)."""
    rng = np.random.default_rng(seed)
    strips = []
    for k in range(4):
        x = rng.uniform(30 * k, 30 * k + 80, 6000)
        y = rng.uniform(0, 120, 6000)
        strips.append(np.column_stack([x, y, _depth(x, y) + rng.normal(0, 0.05, 6000)]))
    true = np.concatenate(strips)
    ids = np.repeat(np.arange(4, dtype=np.int32), 6000)
    shift = {"est": [0.4, -0.3, 0.05], "dr": [3.0, 2.0, 0.2]}
    clouds = {"true": true}
    for name, (dx, dy, dz) in shift.items():
        moved = true.copy()
        moved[:, 0] += dx * ids
        moved[:, 1] += dy * ids
        moved[:, 2] += dz * ids
        clouds[name] = moved
    return {k: clouds[k] for k in ("est", "dr", "true")}, ids


@pytest.mark.parametrize("band_points", [10**9, 2500])
def test_scoring_band_by_band_equals_scoring_whole_clouds(band_points, monkeypatch) -> None:
    """DEMs on the lattice of all three clouds, plane-fit consistency, map error and
    coverage from clouds given submap by submap, in one band or in many: bit for bit those
    of the whole-array metrics on the three clouds; ``each`` sees every set once."""
    from cslam_sim.metrics import tiles

    clouds, ids = _clouds()
    seen: list[str] = []
    monkeypatch.setattr(tiles, "BAND_POINTS", band_points)  # the bands the scoring plans
    got = score_clouds({k: SubmapCloud.from_arrays(c, ids) for k, c in clouds.items()}, 2.0, _depth,
                       each=lambda name, cloud: seen.append(name))
    assert seen == list(clouds)
    x0, y0, rows, cols = grid_bounds(np.concatenate([c[:, :2] for c in clouds.values()]), 2.0)
    like = Grid(z=np.zeros((rows, cols), dtype=np.float32), x0=x0, y0=y0, resolution_m=2.0)
    dems = {k: fuse_points(c, 2.0, like=like, radius_cells=FUSED_RADIUS_CELLS) for k, c in clouds.items()}
    for name, pts in clouds.items():
        assert np.array_equal(got.dems[name].z, dems[name].z, equal_nan=True)
        assert (got.dems[name].x0, got.dems[name].y0) == (x0, y0)
        whole = consistency_bins(pts, ids, 2.0)
        assert got.consistency[name].error_m == whole.error_m
        assert np.array_equal(got.consistency[name].bin_errors_m, whole.bin_errors_m)
        assert got.map_error_m[name] == mean_abs_error(error_grid(dems[name], _depth))
        assert got.coverage[name] == map_coverage(dems[name], dems["true"])
    assert got.consistency["dr"].error_m > got.consistency["true"].error_m  # the shifts show


def _strips(n_sub: int = 12, seed: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Overlapping strips in a 2-D arrangement: bands cut across many submaps."""
    rng = np.random.default_rng(seed)
    parts, ids = [], []
    for k in range(n_sub):
        c = rng.uniform(0, 150, 2)
        n = int(rng.integers(0, 4000))  # some submaps are empty
        xy = c + rng.normal(0, 25, (n, 2))
        parts.append(np.column_stack([xy, _depth(xy[:, 0], xy[:, 1]) + rng.normal(0, 0.1, n) + 0.3 * (k % 3)]))
        ids.append(np.full(n, 2 * k + 5))
    return np.concatenate(parts), np.concatenate(ids)


@pytest.mark.parametrize("chunk", [1 << 21, 1700])
@pytest.mark.parametrize("band_points", [10**9, 3000, 200])
def test_banded_plane_fit_consistency_is_the_whole_arrays(chunk, band_points) -> None:
    """Every kept bin's residual std, points, row and column, and the mean, bit for bit,
    also when the whole-array pass splits its sums into chunks that cut submaps."""
    pts, ids = _strips()
    whole = consistency_bins(pts, ids, 3.0, chunk_points=chunk)
    got = consistency_bins_banded(SubmapCloud.from_arrays(pts, ids), 3.0, chunk_points=chunk,
                                  band_points=band_points)
    assert got.n_bins == whole.n_bins > 50 and got.error_m == whole.error_m
    for field in ("bin_errors_m", "bin_points", "bin_rows", "bin_cols"):
        assert np.array_equal(getattr(got, field), getattr(whole, field)), field
    assert (got.x0, got.y0, got.shape) == (whole.x0, whole.y0, whole.shape)


@pytest.mark.parametrize("radius", [FUSED_RADIUS_CELLS, 1.3])
def test_banded_fusion_is_the_whole_clouds(radius) -> None:
    pts, ids = _strips()
    x0, y0, rows, cols = grid_bounds(pts[:, :2], 2.0)
    like = Grid(z=np.zeros((rows, cols), dtype=np.float32), x0=x0, y0=y0, resolution_m=2.0)
    whole = fuse_points(pts, 2.0, like=like, radius_cells=radius)
    for band_points in (10**9, 2000):
        got = fuse_cloud(SubmapCloud.from_arrays(pts, ids), like, radius_cells=radius, band_points=band_points)
        assert np.array_equal(got.z, whole.z, equal_nan=True) and np.isfinite(got.z).sum() > 1000


def test_a_streamed_clouds_cache_key_is_the_merged_arrays(tmp_path) -> None:
    """The score cache keys a cloud given submap by submap as the merged arrays it stands
    for, so a cached consistency-based error serves both forms."""
    pts, ids = _strips()
    cloud = SubmapCloud.from_arrays(pts, ids)
    merged = np.repeat(cloud.ids.astype(np.int32), cloud.counts)  # the ids as a run scores them
    cache = ScoreCache(tmp_path)
    first = cloud_cbee(cloud, 3, "metrics/cbee/est", memo=cache.memo)
    assert cache.misses == 1
    again = cache.memo("cbee", [pts, merged], cbee.cbee_memo_params(3, "metrics/cbee/est"), lambda: -1.0)
    assert again == first and cache.hits == 1
    ref = cbee.consistency_cbee(pts, merged, cbee.RngStreams(3).get("metrics/cbee/est")).error_m
    assert first == ref


@pytest.mark.parametrize("radius", [FUSED_RADIUS_CELLS, 1.0])
def test_idw_gridding_is_the_same_for_any_chunk_size(monkeypatch, radius) -> None:
    pts = _clouds()[0]["dr"]
    whole = gridding.idw_grid(pts, 2.0, radius_cells=radius)
    monkeypatch.setattr(gridding, "IDW_CHUNK_POINTS", 777)
    assert np.array_equal(gridding.idw_grid(pts, 2.0, radius_cells=radius).z, whole.z, equal_nan=True)


def test_the_cbee_layout_is_the_same_for_any_chunk_size(monkeypatch) -> None:
    clouds, ids = _clouds()
    ref = cbee.consistency_cbee(clouds["est"], ids, np.random.default_rng(5), cells=40)
    monkeypatch.setattr(cbee, "_CHUNK_POINTS", 333)
    got = cbee.consistency_cbee(clouds["est"], ids, np.random.default_rng(5), cells=40)
    assert got.error_m == ref.error_m > 0
    assert np.array_equal(got.cell_values_m, ref.cell_values_m, equal_nan=True)


def test_plane_fit_binning_is_the_same_for_any_chunk_size() -> None:
    pts = _clouds()[0]["est"]
    a = _bin_points(pts[:, 0], pts[:, 1], 2.0, chunk=1 << 20)
    b = _bin_points(pts[:, 0], pts[:, 1], 2.0, chunk=999)
    assert all(np.array_equal(u, v) for u, v in zip(a[:2], b[:2])) and a[2:] == b[2:]


def _submaps() -> tuple[list[Submap], TruthTable, dict]:
    """Three submaps of one vehicle, their truth and an estimate of the second's anchor."""
    rng = np.random.default_rng(1)
    truth = TruthTable()
    subs = []
    for k, n in enumerate((50, 80, 30)):
        pts = rng.normal(0, 20, (n, 3)) + [0, 0, 100]
        sm = Submap(vehicle="auv1", index=k, t_start_s=0.0, t_end_s=1.0, points_anchor=pts,
                    ping_times_s=np.zeros(1), ping_poses_rel=np.zeros((1, 3)),
                    point_ping=np.zeros(n, dtype=int), anchor_dr=np.array([10.0 * k, 5.0, 0.1 * k]),
                    anchor_cov=np.eye(3), grid=Grid(z=np.zeros((1, 1)), x0=0.0, y0=0.0, resolution_m=1.0))
        truth.record(sm.product_key, ProductTruth(anchor_true=sm.anchor_dr,
                                                  points_true_world=(pts + 1.0).astype(np.float32)))
        subs.append(sm)
    return subs, truth, {("auv1", 1): np.array([12.0, 4.0, 0.2])}


def test_place_pose_set_writes_each_submap_where_concatenation_would() -> None:
    """DR (the submap's own anchor), true (the truth table's points, float32 widened) and
    estimate (moved rigidly by est ⊖ DR without per-ping poses) clouds, and the ids."""
    subs, truth, est_anchor = _submaps()
    assert np.array_equal(place_pose_set(subs, truth, "dr", est_anchor),
                          np.concatenate([sm.points_world() for sm in subs]))
    assert np.array_equal(place_pose_set(subs, truth, "true", est_anchor),
                          np.concatenate([truth[sm.product_key].points_true_world for sm in subs]).astype(float))
    est = np.concatenate([sm.points_world(est_anchor.get(sm.key, sm.anchor_dr)) for sm in subs])
    assert np.array_equal(place_pose_set(subs, truth, "est", est_anchor), est)
    assert submap_ids(subs).tolist() == [0] * 50 + [1] * 80 + [2] * 30
    with pytest.raises(ValueError, match="pose set"):
        place_pose_set(subs, truth, "other", est_anchor)


def test_pose_set_clouds_place_what_place_pose_set_places() -> None:
    subs, truth, est_anchor = _submaps()
    for name in ("dr", "true", "est"):
        cloud = pose_set_cloud(subs, truth, name, est_anchor)
        merged = np.concatenate([cloud.place(s) for s in range(len(cloud))])
        assert np.array_equal(merged, place_pose_set(subs, truth, name, est_anchor))
        assert list(cloud.counts) == [50, 80, 30] and list(cloud.ids) == [0, 1, 2]
        assert cloud.bbox() == (merged[:, 0].min(), merged[:, 0].max(), merged[:, 1].min(), merged[:, 1].max())


@pytest.mark.parametrize("band_points", [400, 10**9])
def test_the_server_map_scored_band_by_band_is_its_merged_cloud(band_points, monkeypatch) -> None:
    """The server's held grids (valid cells, some NaN; each moved by its anchor correction)
    scored as a cloud given grid by grid: DEM, consistency, map error, coverage and CBEE
    bit for bit those of the merged arrays, with many bands and with one."""
    from types import SimpleNamespace

    from cslam_sim.experiments.run.scoring import (
        SERVER_MAP_BIN_FACTOR,
        SERVER_MAP_RADIUS_CELLS,
        score_server_map,
        server_map_cloud,
    )
    from cslam_sim.mapping.store.dem import placed_cells
    from cslam_sim.metrics import tiles

    monkeypatch.setattr(tiles, "BAND_POINTS", band_points)
    rng = np.random.default_rng(8)
    entries, anchors = {}, {}
    for k in range(5):
        x0, y0 = 20.0 * k, 15.0 * (k % 2)
        xs, ys = np.meshgrid(x0 + 2.0 * (np.arange(40) + 0.5), y0 + 2.0 * (np.arange(30) + 0.5))
        z = (_depth(xs, ys) + rng.normal(0, 0.05, xs.shape)).astype(np.float32)
        z[rng.random(z.shape) < 0.1] = np.nan
        key = ("auv1" if k % 2 else "auv2", k)
        anchor_dr = np.array([x0 + 40.0, y0 + 30.0, 0.1 * k])
        entries[key] = SimpleNamespace(grid=Grid(z=z, x0=x0, y0=y0, resolution_m=2.0), anchor_dr=anchor_dr)
        anchors[key] = anchor_dr + (rng.normal(0, 1.0, 3) * [1, 1, 0.01] if k else 0.0)
    pts = [placed_cells(e.grid, e.anchor_dr, anchors[key]) for key, e in entries.items()]
    merged = np.concatenate(pts)
    ids = np.repeat(np.arange(len(pts)), [len(p) for p in pts])
    lo, hi = merged[:, :2].min(0) - 5, merged[:, :2].max(0) + 5
    reference = Grid(z=np.zeros((int((hi[1] - lo[1]) / 2), int((hi[0] - lo[0]) / 2)), dtype=np.float32),
                     x0=float(lo[0]), y0=float(lo[1]), resolution_m=2.0)
    cloud = server_map_cloud(entries, anchors)
    assert cloud.n_points == len(merged)
    got = score_server_map(cloud, len(entries), reference, _depth)
    dem = fuse_points(merged, 2.0, like=reference, radius_cells=SERVER_MAP_RADIUS_CELLS)
    assert np.array_equal(got.dem.z, dem.z, equal_nan=True)
    assert got.consistency_error_m == consistency_bins(merged, ids, SERVER_MAP_BIN_FACTOR * 2.0).error_m
    assert got.map_error_m == mean_abs_error(error_grid(dem, _depth))
    assert got.map_coverage == map_coverage(dem, reference)
    assert cloud_cbee(cloud, 4, "metrics/cbee/server") == cbee.cbee_of_stream((merged, ids), 4, "metrics/cbee/server")

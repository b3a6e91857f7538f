"""Scoring one pose set at a time, in chunks, gives the numbers of whole-array scoring."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.core.submap import Submap
from cslam_sim.core.truth import ProductTruth, TruthTable
from cslam_sim.experiments.run.scoring import (
    FUSED_RADIUS_CELLS,
    place_pose_set,
    score_pose_sets,
    submap_ids,
)
from cslam_sim.mapping import gridding
from cslam_sim.mapping.gridding import grid_bounds
from cslam_sim.metrics import cbee
from cslam_sim.metrics.consistency import _bin_points, consistency_bins
from cslam_sim.metrics.mapping import error_grid, fuse_points, map_coverage, mean_abs_error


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


def test_scoring_one_pose_set_at_a_time_equals_scoring_them_together() -> None:
    """DEMs on the lattice of all three clouds, plane-fit consistency, map error and
    coverage: bit for bit those of the three clouds held at once; every cloud is placed
    twice and handed to ``each`` once."""
    clouds, ids = _clouds()
    calls: list[str] = []
    seen: list[str] = []

    def place(name: str) -> np.ndarray:
        calls.append(name)
        return clouds[name].copy()

    got = score_pose_sets(place, ids, 2.0, _depth, each=lambda name, pts: seen.append(name))
    assert sorted(calls) == sorted(2 * list(clouds)) and seen == list(clouds)
    x0, y0, rows, cols = grid_bounds(np.concatenate([c[:, :2] for c in clouds.values()]), 2.0)
    like = Grid(z=np.zeros((rows, cols), dtype=np.float32), x0=x0, y0=y0, resolution_m=2.0)
    dems = {k: fuse_points(c, 2.0, like=like, radius_cells=FUSED_RADIUS_CELLS) for k, c in clouds.items()}
    for name, pts in clouds.items():
        assert np.array_equal(got.dems[name].z, dems[name].z, equal_nan=True)
        assert (got.dems[name].x0, got.dems[name].y0) == (x0, y0)
        assert got.consistency[name].error_m == consistency_bins(pts, ids, 2.0).error_m
        assert got.map_error_m[name] == mean_abs_error(error_grid(dems[name], _depth))
        assert got.coverage[name] == map_coverage(dems[name], dems["true"])
    assert got.consistency["dr"].error_m > got.consistency["true"].error_m  # the shifts show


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


def test_place_pose_set_writes_each_submap_where_concatenation_would() -> None:
    """DR (the submap's own anchor), true (the truth table's points, float32 widened) and
    estimate (moved rigidly by est ⊖ DR without per-ping poses) clouds, and the ids."""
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
    est_anchor = {("auv1", 1): np.array([12.0, 4.0, 0.2])}
    assert np.array_equal(place_pose_set(subs, truth, "dr", est_anchor),
                          np.concatenate([sm.points_world() for sm in subs]))
    assert np.array_equal(place_pose_set(subs, truth, "true", est_anchor),
                          np.concatenate([truth[sm.product_key].points_true_world for sm in subs]).astype(float))
    est = np.concatenate([sm.points_world(est_anchor.get(sm.key, sm.anchor_dr)) for sm in subs])
    assert np.array_equal(place_pose_set(subs, truth, "est", est_anchor), est)
    assert submap_ids(subs).tolist() == [0] * 50 + [1] * 80 + [2] * 30
    with pytest.raises(ValueError, match="pose set"):
        place_pose_set(subs, truth, "other", est_anchor)

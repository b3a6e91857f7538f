"""Consistency-based error (Roman & Singh 2006, the ID(O) paper's CSLAM tables):
``cslam_sim.metrics.cbee``; docs/metrics.md."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cslam_sim.core.rng import RngStreams
from cslam_sim.metrics import cbee as cb
from cslam_sim.metrics.cbee import cbee_by_pose_set, consistency_cbee


def _swath(rng: np.random.Generator, n: int, x0: float, x1: float) -> np.ndarray:
    """``n`` points over a sloped, rippled seabed in [x0, x1] × [0, 100] m."""
    x = rng.uniform(x0, x1, n)
    y = rng.uniform(0, 100, n)
    z = 100 + 0.2 * x + 3 * np.sin(y / 7.0)
    return np.column_stack([x, y, z])


def _brute_force(points: np.ndarray, ids: np.ndarray, rng: np.random.Generator,
                 cells: int, per_cell: int, draws: int) -> float:
    """Reference: the same subsample and draws (the module's own helpers consume the
    generator in the same order), then plain loops over cells and points."""
    pts, codes = cb._clean(points, ids)
    lay = cb._layout(pts, codes, cells, per_cell, rng)
    picks = cb._pick(lay, draws, rng)
    values = []
    for cell in np.unique(lay.g_cell):
        groups = np.flatnonzero(lay.g_cell == cell)
        draw_vals = []
        for k in range(draws):
            best = None
            for g in groups:
                p = picks[k, g]
                near = [q for q in range(len(lay.xyz)) if lay.sub[q] != lay.sub[p]
                        and abs(lay.row[q] - lay.row[p]) <= 1 and abs(lay.col[q] - lay.col[p]) <= 1]
                if near:
                    dmin = min(float(np.linalg.norm(lay.xyz[q] - lay.xyz[p])) for q in near)
                    best = dmin if best is None else max(best, dmin)
            if best is not None:
                draw_vals.append(best)
        if draw_vals:
            assert len(draw_vals) == draws
            values.append(float(np.mean(draw_vals)))
    pos = [v for v in values if v > 0]
    return float(np.sqrt(np.mean(np.square(pos)))) if pos else (0.0 if values else float("nan"))


def test_identical_submaps_score_zero() -> None:
    pts = _swath(np.random.default_rng(0), 2000, 0, 100)
    both = np.vstack([pts, pts])
    ids = np.repeat([0, 1], len(pts))
    # per_cell above any cell's count: both submaps keep the same points
    res = consistency_cbee(both, ids, np.random.default_rng(1), cells=20, per_cell=1000)
    assert res.error_m == 0.0
    assert res.n_cells == 0 and np.isfinite(res.cell_values_m).sum() > 0


def test_known_vertical_offset_is_recovered_exactly() -> None:
    """Two copies of one flat swath, the second 1.5 m deeper: every point's nearest point
    of the other submap is its own twin, 1.5 m away (any other is farther), so every
    cell and the RMS are 1.5 m."""
    pts = _swath(np.random.default_rng(2), 3000, 0, 100)
    pts[:, 2] = 120.0
    res = consistency_cbee(np.vstack([pts, pts + [0, 0, 1.5]]), np.repeat([0, 1], len(pts)),
                           np.random.default_rng(3), cells=25, per_cell=1000)
    assert res.error_m == pytest.approx(1.5, abs=1e-9)


def test_grows_with_vertical_offset_and_single_submap_is_undefined() -> None:
    rng = np.random.default_rng(4)
    a = _swath(rng, 3000, 0, 60)
    b = _swath(rng, 3000, 40, 100)  # overlaps a in x ∈ [40, 60]
    ids = np.repeat([0, 1], 3000)
    errs = [consistency_cbee(np.vstack([a, b + [0, 0, dz]]), ids, RngStreams(1).get("t"),
                             cells=50).error_m for dz in (0.0, 0.5, 1.0, 2.0, 4.0)]
    assert all(e2 > e1 for e1, e2 in itertools.pairwise(errs))
    assert errs[-1] > 3.5  # a 4 m offset dominates the point-spacing floor
    assert np.isnan(consistency_cbee(a, np.zeros(len(a), int), np.random.default_rng(0)).error_m)


@pytest.mark.parametrize("per_cell", [3, 50])
def test_matches_brute_force_on_a_small_cloud(per_cell: int) -> None:
    """Three overlapping submaps (one offset and tilted) on a coarse grid; with
    ``per_cell = 3`` the subsampling is active."""
    rng = np.random.default_rng(5)
    a = _swath(rng, 150, 0, 60)
    b = _swath(rng, 150, 30, 100) + [0, 0, 0.7]
    c = _swath(rng, 100, 20, 80)
    c[:, 2] += 0.05 * c[:, 0] - 2.0
    pts = np.vstack([a, b, c])
    ids = np.repeat([7, 3, 11], [150, 150, 100])  # arbitrary, unsorted ids
    fast = consistency_cbee(pts, ids, np.random.default_rng(6), cells=8, per_cell=per_cell,
                            draws=4).error_m
    slow = _brute_force(pts, ids, np.random.default_rng(6), cells=8, per_cell=per_cell, draws=4)
    assert fast == pytest.approx(slow, rel=1e-12)
    assert fast > 0


def test_tree_fallback_is_exact_when_the_nearest_point_lies_outside_the_neighbourhood() -> None:
    """Submap 1 has one point in the next cell but 100 m up, and one two cells away at the
    same depth: the k-d tree's nearest (outside the 3 × 3 neighbourhood) must be replaced
    by the neighbourhood's point."""
    pts = np.array([[0.5, 0.5, 0.0],     # submap 0, cell (0, 0): the query
                    [0.0, 0.0, 0.0], [3.0, 3.0, 0.0],  # submap 0: corners fix a 3 × 3 grid
                    [1.5, 0.5, 100.0],   # submap 1, cell (0, 1): in the neighbourhood
                    [2.9, 0.5, 0.0]])    # submap 1, cell (0, 2): outside it, nearer in 3-D
    ids = np.array([0, 0, 0, 1, 1])
    pts_, codes = cb._clean(pts, ids)
    lay = cb._layout(pts_, codes, 3, 20, np.random.default_rng(0))
    d = cb.nearest_other_submap(lay)
    i = int(np.flatnonzero((lay.xyz == [0.5, 0.5, 0.0]).all(axis=1))[0])
    assert d[i] == pytest.approx(np.hypot(1.0, 100.0))
    j = int(np.flatnonzero((lay.xyz == [3.0, 3.0, 0.0]).all(axis=1))[0])
    assert np.isinf(d[j])  # no other submap in its neighbourhood


def test_seeded_by_pose_set_and_reproducible() -> None:
    rng = np.random.default_rng(8)
    a, b = _swath(rng, 2000, 0, 60), _swath(rng, 2000, 30, 100) + [0, 0, 0.4]
    cloud = (np.vstack([a, b]), np.repeat([0, 1], 2000))
    clouds = {"est": cloud, "dr": cloud, "true": cloud}
    first = cbee_by_pose_set(clouds, seed=3, cells=40)
    assert first == cbee_by_pose_set(clouds, seed=3, cells=40)
    assert set(first) == {"consistency_cbee_m", "dr_consistency_cbee_m", "truepose_consistency_cbee_m"}
    # own stream per pose set: the same cloud gives (slightly) different draws
    assert len(set(first.values())) > 1
    assert first != cbee_by_pose_set(clouds, seed=4, cells=40)


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ValueError):
        consistency_cbee(np.zeros((3, 2)), np.zeros(3), np.random.default_rng(0))
    with pytest.raises(ValueError):
        consistency_cbee(np.zeros((3, 3)), np.zeros(3), np.random.default_rng(0), cells=0)


def test_both_k_d_trees_give_the_same_nearest_points_and_distances() -> None:
    """pykdtree (when installed) and scipy's cKDTree: equal indices and distances, bit for
    bit, with and without points beyond the first-pass bound."""
    pytest.importorskip("pykdtree")
    rng = np.random.default_rng(4)
    pts = rng.normal(0, 1, (5000, 3)) * [300.0, 300.0, 20.0] + [1000.0, 1000.0, -80.0]
    queries = pts[rng.integers(0, 5000, 20000)] + rng.normal(0, 2.0, (20000, 3))
    queries[:50] += [0.0, 0.0, 500.0]  # nothing within the bound: searched again
    a = cb.tree_nearest(pts, queries, 5.0, backend="pykdtree")
    b = cb.tree_nearest(pts, queries, 5.0, backend="scipy")
    assert np.array_equal(a[1], b[1])
    assert np.array_equal(a[0], b[0])
    assert np.all(np.isfinite(a[0][:50])) and a[0][:50].min() > 5.0


def test_cbee_is_the_same_with_either_k_d_tree(monkeypatch) -> None:
    pytest.importorskip("pykdtree")
    rng = np.random.default_rng(8)
    swaths = [_swath(rng, 3000, 0, 60), _swath(rng, 3000, 40, 100), _swath(rng, 3000, 80, 140)]
    for k, sw in enumerate(swaths):
        sw[:, 2] += 0.3 * k + rng.normal(0, 0.1, len(sw))
    pts = np.concatenate(swaths)
    sid = np.repeat(np.arange(3), 3000)
    fast = consistency_cbee(pts, sid, np.random.default_rng(1), cells=30)
    monkeypatch.setattr(cb, "_PyKDTree", None)
    plain = consistency_cbee(pts, sid, np.random.default_rng(1), cells=30)
    assert fast.error_m == plain.error_m
    assert np.array_equal(fast.cell_values_m, plain.cell_values_m, equal_nan=True)


def _overlapping_layout(seed: int, cells: int):
    """Five overlapping swaths with offsets in depth, laid out as the metric does."""
    rng = np.random.default_rng(seed)
    swaths = [_swath(rng, 8000, 40 * k, 40 * k + 90) + [0.0, 0.0, 0.25 * k] for k in range(5)]
    pts, codes = cb._clean(np.concatenate(swaths), np.repeat(np.arange(5), 8000))
    return cb._layout(pts, codes, cells, 20, np.random.default_rng(seed))


@pytest.mark.parametrize("cells", [3, 25, 120])
def test_compiled_search_equals_the_numpy_reference_bit_for_bit(cells) -> None:
    """The compiled loop (own cell first, neighbour cells skipped by their distance bound)
    and the k-d trees with their brute-force fallback: the same distances, bit for bit,
    for every point and for a subset (cells of 3 m to 60 m: few and many skipped cells)."""
    pytest.importorskip("numba")
    lay = _overlapping_layout(5, cells)
    needed = np.random.default_rng(2).random(len(lay.xyz)) < 0.4
    for flags in (None, needed):
        ref = cb.nearest_other_submap(lay, flags, backend="numpy")
        fast = cb.nearest_other_submap(lay, flags, backend="compiled")
        assert np.isfinite(ref).sum() > 0.5 * (len(ref) if flags is None else flags.sum())
        assert np.array_equal(ref, fast)


def test_compiled_search_handles_the_fallback_case_and_empty_neighbourhoods() -> None:
    """The case the trees need their fallback for (nearest point outside the 3 × 3
    neighbourhood) and a point with no other submap near: as the reference."""
    pytest.importorskip("numba")
    pts = np.array([[0.5, 0.5, 0.0], [0.0, 0.0, 0.0], [3.0, 3.0, 0.0],
                    [1.5, 0.5, 100.0], [2.9, 0.5, 0.0]])
    pts_, codes = cb._clean(pts, np.array([0, 0, 0, 1, 1]))
    lay = cb._layout(pts_, codes, 3, 20, np.random.default_rng(0))
    fast = cb.nearest_other_submap(lay, backend="compiled")
    assert np.array_equal(fast, cb.nearest_other_submap(lay, backend="numpy"))
    i = int(np.flatnonzero((lay.xyz == [0.5, 0.5, 0.0]).all(axis=1))[0])
    assert fast[i] == np.hypot(1.0, 100.0)


def test_cbee_is_the_same_with_either_search(monkeypatch) -> None:
    """The whole metric with the compiled search, the numpy one, and numba taken away."""
    pytest.importorskip("numba")
    rng = np.random.default_rng(11)
    swaths = [_swath(rng, 4000, 30 * k, 30 * k + 80) + [0.0, 0.0, 0.2 * k] for k in range(4)]
    pts, sid = np.concatenate(swaths), np.repeat(np.arange(4), 4000)
    monkeypatch.setattr(cb, "COMPILED_MIN_POINTS", 0)  # the compiled search by default
    fast = consistency_cbee(pts, sid, np.random.default_rng(1), cells=40)
    ref = consistency_cbee(pts, sid, np.random.default_rng(1), cells=40, search="numpy")
    monkeypatch.setattr(cb.cbee_kernel, "available", lambda: False)
    plain = consistency_cbee(pts, sid, np.random.default_rng(1), cells=40)
    for other in (ref, plain):
        assert fast.error_m == other.error_m > 0
        assert np.array_equal(fast.cell_values_m, other.cell_values_m, equal_nan=True)


def test_small_layouts_use_the_compiled_search_once_it_is_loaded(monkeypatch) -> None:
    """Below ``COMPILED_MIN_POINTS`` the numpy search is the default only while the process
    has not loaded the compiled one; after that a small layout takes the compiled loop,
    with the same distances."""
    pytest.importorskip("numba")
    rng = np.random.default_rng(5)
    pts = np.concatenate([_swath(rng, 300, 0, 60), _swath(rng, 300, 40, 100)])
    pts_, codes = cb._clean(pts, np.repeat([0, 1], 300))
    lay = cb._layout(pts_, codes, 8, 20, np.random.default_rng(0))
    assert len(lay) < cb.COMPILED_MIN_POINTS
    ref = cb.nearest_other_submap(lay, backend="numpy")
    cb.nearest_other_submap(lay, backend="compiled")  # loads the loop
    calls = []
    search = cb.cbee_kernel.search
    monkeypatch.setattr(cb.cbee_kernel, "search", lambda *a: calls.append(1) or search(*a))
    assert np.array_equal(cb.nearest_other_submap(lay), ref)
    assert calls == [1]
    monkeypatch.setattr(cb.cbee_kernel, "loaded", lambda: False)  # a process that has not loaded it
    assert np.array_equal(cb.nearest_other_submap(lay), ref)
    assert calls == [1]


@pytest.mark.parametrize("high", [2, 40, 1 << 20, 1 << 62])
def test_the_layouts_sort_is_a_stable_argsort(high: int) -> None:
    """The layout orders equal (group, tie) keys by position, as a stable sort does: its
    faster sort must give the same permutation, also with many equal keys (few distinct
    values) and with a handful of runs among distinct ones."""
    rng = np.random.default_rng(high)
    for n in (0, 1, 2, 7, 5000, 300_000):
        key = rng.integers(0, high, n, dtype=np.int64)
        np.testing.assert_array_equal(cb.stable_argsort(key), np.argsort(key, kind="stable"))
    key = (rng.integers(0, 1 << 20, 100_000) << 32) | rng.integers(0, 1 << 32, 100_000)
    key[rng.choice(100_000, 50)] = key[rng.choice(100_000, 50)]  # a few repeated keys
    np.testing.assert_array_equal(cb.stable_argsort(key), np.argsort(key, kind="stable"))

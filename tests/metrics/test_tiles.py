"""The merged cloud's kept placed points (cslam_sim.metrics.tiles.SubmapCloud): which
submaps a bounded cloud keeps changes how often it places them, never what a band sees."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core import compiled
from cslam_sim.metrics.consistency import consistency_bins_banded
from cslam_sim.metrics.tiles import SubmapCloud, _Placed

N_SUBMAPS = 40
POINTS = 2_000


def _strips() -> list[np.ndarray]:
    """Submaps as overlapping strips of y, each spanning about a sixth of the map (the
    lawnmower legs of a long mission: any band is reached by several of them)."""
    rng = np.random.default_rng(21)
    parts = []
    for s in range(N_SUBMAPS):
        y0 = 10.0 * s
        pts = np.column_stack([rng.uniform(0, 200, POINTS), rng.uniform(y0, y0 + 70.0, POINTS),
                               50.0 + rng.normal(0, 0.3, POINTS)])
        parts.append(pts)
    return parts


def _sweep(cache_points: int | None) -> tuple[list, int, int]:
    """Every band's gathered (submap, rows, points) south to north, twice (two metrics),
    the placements the sweep made, and the most points the cloud kept at once."""
    parts = _strips()
    placed = []

    def place(s: int) -> np.ndarray:
        placed.append(s)
        return parts[s]

    cloud = SubmapCloud.from_places(place, N_SUBMAPS)
    cloud.cache_points = cache_points
    placed.clear()
    seen, most = [], 0
    for _ in range(2):
        for lo in np.arange(0.0, 470.0, 10.0):
            for s, pts, rows in cloud.gather(lo, lo + 10.0, lambda y, lo=lo: (y >= lo) & (y < lo + 10.0)):
                seen.append((s, rows.tolist(), pts[rows].tobytes()))
            most = max(most, cloud._cached)
        cloud.forget()
    return seen, len(placed), most


def test_what_a_band_sees_does_not_depend_on_the_kept_points() -> None:
    every, once_each, _ = _sweep(None)
    for budget in (0, 3 * POINTS, 5 * POINTS):
        seen, _, most = _sweep(budget)
        assert seen == every
        assert most <= budget
    assert once_each == 2 * N_SUBMAPS  # with room for all, each pass places each submap once


def test_a_bounded_cloud_keeps_the_submaps_it_needs_soonest() -> None:
    """Eight strips reach each band; with room for four, keeping the least recently used
    would place every strip again at every band (the sweep asks for them in a cycle).
    Keeping those that start furthest south places only the others again."""
    _, uncached, _ = _sweep(0)
    _, bounded, most = _sweep(4 * POINTS)
    assert most <= 4 * POINTS
    assert bounded <= 0.65 * uncached, (bounded, uncached)
    assert bounded >= 2 * N_SUBMAPS


def test_banded_consistency_equals_across_cache_sizes() -> None:
    parts = _strips()
    ref = None
    for budget in (None, 0, 3 * POINTS):
        cloud = SubmapCloud.from_places(lambda s: parts[s], N_SUBMAPS)
        cloud.cache_points = budget
        res = consistency_bins_banded(cloud, 2.0, band_points=3 * POINTS)
        got = (res.bin_rows.tobytes(), res.bin_cols.tobytes(), res.bin_errors_m.tobytes())
        ref = got if ref is None else ref
        assert got == ref


@pytest.mark.skipif(not compiled.available(), reason="numba is not installed")
def test_compiled_strip_order_equals_numpy_stable_sort(monkeypatch) -> None:
    """A kept submap's y strips and their stable order, by the compiled counting sort and by
    numpy's radix argsort: the same arrays (many equal strips, the top edge, one submap of
    a single y), and numpy's at a non-finite y."""
    rng = np.random.default_rng(22)
    y = np.round(rng.uniform(-40.0, 260.0, 60_000), 1)  # ties: many points per strip
    y[:3] = [y.min(), y.max(), y.max()]
    edges = np.concatenate([np.arange(4096.0), np.arange(1.0, 4000.0) - 1e-10])  # 1 m strips: on and
    rng.shuffle(edges)  # just below their edges
    clouds = [np.column_stack([rng.normal(size=len(y)), y, rng.normal(size=len(y))]),
              np.column_stack([np.zeros(5), np.full(5, 7.25), np.zeros(5)]),
              np.column_stack([np.zeros(len(edges)), edges, np.zeros(len(edges))])]
    with_nan = clouds[0].copy()
    with_nan[10, 1] = np.nan
    for pts in (*clouds, with_nan):
        got = {}
        for flag in (False, True):
            monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0, f=flag: f)
            placed = _Placed(pts)
            with np.errstate(invalid="ignore"):  # numpy's cast of the NaN's strip
                placed.between(0.0, 1.0)
            got[flag] = placed
        assert got[True].order.dtype == np.int32 and got[True].strips.dtype == np.int16
        np.testing.assert_array_equal(got[True].order, got[False].order)
        np.testing.assert_array_equal(got[True].strips, got[False].strips)
        if pts is clouds[0]:
            assert len(np.unique(got[True].strips)) < len(pts) / 10  # many equal strips

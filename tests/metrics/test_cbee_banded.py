"""The consistency-based error band by band (``cbee.consistency_cbee_banded``): the
whole-array result bit for bit, from a cloud given submap by submap."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cslam_sim.core.rng import RngStreams
from cslam_sim.metrics import cbee as cb
from cslam_sim.metrics.tiles import SubmapCloud, lattice_index, split_rows


def _strip(rng: np.random.Generator, n: int, x0: float, y0: float, y1: float, dz: float) -> np.ndarray:
    """``n`` points of a 40 m wide north-south strip over a rippled seabed."""
    x = rng.uniform(x0, x0 + 40.0, n)
    y = rng.uniform(y0, y1, n)
    return np.column_stack([x, y, 100 + 0.2 * x + 3 * np.sin(y / 7.0) + dz + rng.normal(0, 0.05, n)])


def _parts(seed: int = 0, n_sub: int = 9) -> list[np.ndarray]:
    """Overlapping strips of a few thousand points, some short in y, with depth offsets."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n_sub):
        y0 = rng.uniform(0, 120)
        out.append(_strip(rng, int(rng.integers(1500, 4000)), 25.0 * k, y0, y0 + rng.uniform(60, 200),
                          0.2 * k))
    return out


def _whole(cloud: SubmapCloud, rng: np.random.Generator, **kw) -> cb.CbeeResult:
    """The whole-array metric of the merged cloud ``cloud`` stands for."""
    pts = np.concatenate([cloud.place(s) for s in range(len(cloud))] or [np.zeros((0, 3))])
    return cb.consistency_cbee(pts, np.repeat(cloud.ids, cloud.counts), rng, **kw)


def _same(a: cb.CbeeResult, b: cb.CbeeResult) -> None:
    assert np.array_equal(np.float64(a.error_m), np.float64(b.error_m), equal_nan=True)
    assert np.array_equal(a.cell_values_m, b.cell_values_m, equal_nan=True)
    assert (a.x0, a.y0, a.cell_dx_m, a.cell_dy_m) == (b.x0, b.y0, b.cell_dx_m, b.cell_dy_m)


def _count_bands(monkeypatch) -> list:
    """Record the rows of each band the banded metric lays out."""
    calls = []
    real = cb._band_layout

    def spy(cloud, subs, offsets, codes, grid, a, b, *rest):
        calls.append((a, b))
        return real(cloud, subs, offsets, codes, grid, a, b, *rest)

    monkeypatch.setattr(cb, "_band_layout", spy)
    return calls


@pytest.mark.parametrize("min_rows", [1, cb.BAND_MIN_ROWS])
@pytest.mark.parametrize("band_points", [300, 10**9])
@pytest.mark.parametrize("search", ["compiled", "numpy"])
def test_banded_equals_whole_array_bit_for_bit(monkeypatch, band_points, search, min_rows) -> None:
    """Many bands (a few rows each, down to one) and one band, either search: the same
    error, cell grid and geometry, and the generator left in the same state. Ids 3, 7, 8,
    ... (not contiguous), with empty submaps among them."""
    if search == "compiled":
        pytest.importorskip("numba")
    monkeypatch.setattr(cb, "BAND_MIN_ROWS", min_rows)
    parts = _parts()
    parts.insert(2, np.zeros((0, 3)))
    parts.append(np.zeros((0, 3)))
    ids = np.array([3, 7, 8, 12, 13, 20, 21, 30, 31, 40, 41])
    cloud = SubmapCloud.from_places(lambda s: parts[s], len(parts), ids)
    bands = _count_bands(monkeypatch)
    for cells, per_cell in ((40, 5), (25, 20)):
        bands.clear()
        r_whole, r_band = RngStreams(4).get("metrics/cbee/est"), RngStreams(4).get("metrics/cbee/est")
        whole = _whole(cloud, r_whole, cells=cells, per_cell=per_cell, search=search)
        banded = cb.consistency_cbee_banded(cloud, r_band, cells=cells, per_cell=per_cell,
                                            search=search, band_points=band_points)
        assert whole.error_m > 0 and whole.n_cells > 50
        _same(whole, banded)
        assert r_whole.bit_generator.state == r_band.bit_generator.state
        assert (len(bands) > 10 // min_rows) if band_points < 1000 else (bands == [(0, cells)])
        assert r_whole.random() == r_band.random()


@pytest.mark.parametrize("min_rows", [1, cb.BAND_MIN_ROWS])
def test_each_row_is_laid_out_once(monkeypatch, min_rows) -> None:
    """A band's halo rows come from the band below's layout: the rows the banded metric
    gathers and lays out tile the grid from south to north, none twice (and the result
    is still the whole-array one)."""
    monkeypatch.setattr(cb, "BAND_MIN_ROWS", min_rows)
    parts = _parts(2)
    cloud = SubmapCloud.from_places(lambda s: parts[s], len(parts))
    bands = _count_bands(monkeypatch)
    banded = cb.consistency_cbee_banded(cloud, np.random.default_rng(2), cells=40, band_points=300)
    assert len(bands) > 10 // min_rows
    assert bands[0][0] == 0 and bands[-1][1] == 40
    assert all(lo[1] == hi[0] and hi[0] < hi[1] for lo, hi in zip(bands, bands[1:]))
    _same(_whole(cloud, np.random.default_rng(2), cells=40), banded)


def test_non_finite_points_are_dropped_by_both() -> None:
    """NaN and inf rows in the arrays: the whole-array metric drops them, and so does the
    cloud built from the same arrays (each submap's finite points)."""
    parts = _parts(1, 5)
    pts = np.concatenate(parts)
    ids = np.repeat(np.arange(5) * 2 + 1, [len(p) for p in parts])
    bad = np.random.default_rng(0).choice(len(pts), 40, replace=False)
    pts[bad[:20], 2] = np.nan
    pts[bad[20:], 0] = np.inf
    whole = cb.consistency_cbee(pts, ids, np.random.default_rng(3), cells=30)
    cloud = SubmapCloud.from_arrays(pts, ids)
    assert cloud.n_points == len(pts) - 40
    _same(whole, cb.consistency_cbee_banded(cloud, np.random.default_rng(3), cells=30, band_points=500))


def test_wide_id_range_one_submap_and_empty_cloud() -> None:
    parts = _parts(2, 4)
    wide = SubmapCloud.from_places(lambda s: parts[s], 4, np.array([5, 2_000_000, 2_000_001, 9_000_000]))
    _same(_whole(wide, np.random.default_rng(1), cells=30),
          cb.consistency_cbee_banded(wide, np.random.default_rng(1), cells=30, band_points=400))
    # one submap: nothing to compare with, so no cell has a value
    one = SubmapCloud.from_places(lambda s: parts[1], 1, np.array([6]))
    whole = _whole(one, np.random.default_rng(1), cells=30)
    banded = cb.consistency_cbee_banded(one, np.random.default_rng(1), cells=30, band_points=400)
    assert np.isnan(banded.error_m) and np.isnan(banded.cell_values_m).all()
    _same(whole, banded)
    # no points at all (submaps without points)
    empty = SubmapCloud.from_places(lambda s: np.zeros((0, 3)), 3)
    r_whole, r_band = np.random.default_rng(2), np.random.default_rng(2)
    _same(_whole(empty, r_whole, cells=30), cb.consistency_cbee_banded(empty, r_band, cells=30))
    assert r_whole.bit_generator.state == r_band.bit_generator.state


def test_two_submaps_with_one_id_form_one_submap_in_both() -> None:
    parts = _parts(3, 4)
    cloud = SubmapCloud.from_places(lambda s: parts[s], 4, np.array([1, 2, 1, 3]))
    _same(_whole(cloud, np.random.default_rng(5), cells=30),
          cb.consistency_cbee_banded(cloud, np.random.default_rng(5), cells=30, band_points=400))


class _CoarseTies(np.random.Generator):
    """A generator whose 32-bit ties take only four values (their top two bits): many
    points of one group share a tie."""

    def integers(self, *args, **kwargs):
        return super().integers(*args, **kwargs) >> 30


def test_equal_ties_are_ordered_by_point_index_in_both(monkeypatch) -> None:
    """With four tie values, the whole-array layout keeps, in each (cell, submap) group,
    the points of smallest (tie, index) in that order (an unstable sort scrambles equal
    keys), and the banded metric, its ties coarsened the same way, equals it."""
    parts = _parts(4, 6)
    cloud = SubmapCloud.from_places(lambda s: parts[s], len(parts))
    pts = np.concatenate(parts)
    codes = np.repeat(np.arange(len(parts)), cloud.counts)
    seed = np.random.SeedSequence(9)
    lay = cb._layout(pts, codes, 20, 7, _CoarseTies(np.random.PCG64(seed)))
    ties = _CoarseTies(np.random.PCG64(seed)).integers(0, 1 << 32, len(pts), dtype=np.int64)
    assert len(np.unique(ties)) == 4
    g = (lay.grid.rows(pts[:, 1]) * 20 + lay.grid.cols(pts[:, 0])) * len(parts) + codes
    expect = np.lexsort((np.arange(len(pts)), ties, g))  # by group, tie, then index
    starts = np.flatnonzero(np.r_[True, g[expect][1:] != g[expect][:-1]])
    counts = np.diff(np.r_[starts, len(pts)])
    rank = np.arange(len(pts)) - np.repeat(starts, counts)
    assert np.array_equal(lay.keep, expect[rank < 7])
    assert counts.max() > 50  # large groups: the ties alone leave most of the order open

    real_ties = cb._Stream.ties
    monkeypatch.setattr(cb._Stream, "ties", lambda self, start, count: real_ties(self, start, count) >> 30)
    whole = _whole(cloud, _CoarseTies(np.random.PCG64(seed)), cells=20, per_cell=7)
    banded = cb.consistency_cbee_banded(cloud, np.random.Generator(np.random.PCG64(seed)), cells=20,
                                        per_cell=7, band_points=300)
    assert whole.error_m > 0
    _same(whole, banded)


@pytest.mark.parametrize("bits", [np.random.PCG64, np.random.PCG64DXSM])
@pytest.mark.parametrize("buffered", [False, True])
def test_random_access_draws_equal_the_sequential_ones(bits, buffered) -> None:
    """Ties from any start (odd and even) and the doubles after any number of ties (odd
    and even), with and without a 32-bit half buffered by an earlier draw; ``finish``
    leaves the generator exactly where the sequential draws do."""
    rng = np.random.Generator(bits(11))
    if buffered:
        rng.integers(0, 1 << 32, 3, dtype=np.int64)  # leaves a half buffered
    assert bool(rng.bit_generator.state["has_uint32"]) == buffered
    source = cb._Stream(rng)
    start = rng.bit_generator.state
    seq = rng.integers(0, 1 << 32, 1001, dtype=np.int64)
    for first in (0, 1, 2, 7, 500, 995):
        for count in (0, 1, 2, 5):
            assert np.array_equal(source.ties(first, count), seq[first:first + count])
    for n in (0, 1, 2, 3, 10, 11):
        seq_rng = np.random.Generator(bits())
        seq_rng.bit_generator.state = start
        seq_rng.integers(0, 1 << 32, n, dtype=np.int64)
        u = seq_rng.random((3, 7))
        assert np.array_equal(source.doubles(n, [0, 7, 14], 7), u)
        assert np.array_equal(source.doubles(n, [9], 3)[0], u[1, 2:5])
        source.finish(n, 21)
        assert rng.bit_generator.state == seq_rng.bit_generator.state
        rng.bit_generator.state = start


def test_other_bit_generators_are_refused() -> None:
    cloud = SubmapCloud.from_places(lambda s: np.zeros((0, 3)), 1)
    with pytest.raises(TypeError):
        cb.consistency_cbee_banded(cloud, np.random.Generator(np.random.MT19937(0)))


def test_cbee_of_cloud_is_cbee_of_stream() -> None:
    parts = _parts(5, 5)
    cloud = SubmapCloud.from_places(lambda s: parts[s], 5)
    arrays = (np.concatenate(parts), np.repeat(cloud.ids, cloud.counts))
    ref = cb.cbee_of_stream(arrays, 7, "metrics/cbee/server", cells=30)
    assert ref > 0
    assert cb.cbee_of_cloud(cloud, 7, "metrics/cbee/server", cells=30, band_points=500) == ref


def test_row_spans_bracket_every_point_and_bands_cover_the_rows() -> None:
    parts = _parts(6, 6)
    cloud = SubmapCloud.from_places(lambda s: parts[s], 6)
    _, _, y0, y1 = cloud.bbox()
    rows = 37
    dy = (y1 - y0) / rows
    lo, hi = cloud.row_span(y0, dy, rows)
    for s, p in enumerate(parts):
        r = lattice_index(p[:, 1], y0, dy, rows)
        assert lo[s] == r.min() and hi[s] == r.max()
    bands = split_rows(np.ones(rows), 5)
    assert bands[0] == (0, 5) and bands[-1][1] == rows
    assert all(a[1] == b[0] for a, b in itertools.pairwise(bands))
    dense = split_rows(np.full(rows, 4.0), 5, min_rows=3)  # rows fuller than half a band
    assert dense[0] == (0, 3) and dense[-1][1] == rows
    assert all(b - a == 3 for a, b in dense[:-1]) and all(a[1] == b[0] for a, b in itertools.pairwise(dense))


def test_a_cells_value_does_not_depend_on_the_other_cells() -> None:
    """A band holds some of the cells: each cell's mean over the draws must come out the
    same alone as among many (numpy's mean over a single column sums pairwise)."""
    rng = np.random.default_rng(0)
    d = rng.random(300) * 3.0
    d[::7] = np.inf
    g_cell = np.sort(rng.integers(0, 40, 90))
    picks = rng.integers(0, 300, (10, 90))
    cells, values = cb._cell_values(g_cell, d, picks)
    assert np.isfinite(values).sum() > 20
    for c, v in zip(cells, values):
        sel = g_cell == c
        alone = cb._cell_values(g_cell[sel], d, picks[:, sel])
        assert alone[0].tolist() == [c]
        assert np.array_equal(alone[1], [v], equal_nan=True)


def test_a_query_bound_falls_in_the_strip_numpy_gives_it() -> None:
    """A band's y bounds are turned into strip numbers in plain float arithmetic; every
    bound (inside, on a strip edge, beyond either end, infinite) gets numpy's strip, and
    the points found between two bounds are every point with a y between them."""
    from cslam_sim.metrics.tiles import Y_BUCKETS, _Placed

    rng = np.random.default_rng(9)
    pts = np.column_stack([rng.uniform(0, 50, 20_000), rng.uniform(-37.3, 412.9, 20_000),
                           rng.normal(size=20_000)])
    placed = _Placed(pts)
    placed.between(0.0, 1.0)  # makes the strip order
    edges = placed.y0 + placed.strip_m * np.arange(-3, Y_BUCKETS + 3)
    bounds = np.concatenate([rng.uniform(-500, 900, 5000), edges, np.nextafter(edges, -np.inf),
                             [np.inf, -np.inf, 1e300, -1e300]])
    for y in bounds:
        assert placed._strip_of(y) == int(placed._strip(y)), y
    for lo, hi in rng.uniform(-60, 430, (200, 2)):
        lo, hi = min(lo, hi), max(lo, hi)
        idx, y = placed.between(lo, hi)
        inside = np.flatnonzero((pts[:, 1] >= lo) & (pts[:, 1] <= hi))
        assert np.all(np.diff(idx) > 0) and np.isin(inside, idx).all()
        np.testing.assert_array_equal(y, pts[idx, 1])


def test_compiled_strip_selection_equals_the_numpy_one(monkeypatch) -> None:
    """Where a band takes many of a submap's points, the compiled pass that flags and reads
    them off gives numpy's indices and y; the whole cloud's banded CBEE is unchanged."""
    from cslam_sim.core import compiled
    from cslam_sim.metrics.tiles import _Placed

    if not compiled.available():
        pytest.skip("numba is not installed")
    rng = np.random.default_rng(10)
    pts = np.column_stack([rng.uniform(0, 50, 30_000), rng.uniform(0, 300, 30_000),
                           rng.normal(size=30_000)])
    spans = [(20.0, 200.0), (0.0, 150.0), (100.0, 300.0), (-5.0, 31.0), (40.0, 41.0)]
    seen = {}
    for name, flag in (("numpy", False), ("compiled", True)):
        monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0, f=flag: f)
        placed = _Placed(pts)
        seen[name] = [placed.between(lo, hi) for lo, hi in spans]
    for (i_np, y_np), (i_c, y_c) in zip(seen["numpy"], seen["compiled"]):
        assert i_np.dtype == i_c.dtype == np.int64 and y_c.dtype == np.float64
        np.testing.assert_array_equal(i_c, i_np)
        np.testing.assert_array_equal(y_c, y_np)
    assert 16 * len(seen["numpy"][0][0]) > len(pts) > len(seen["numpy"][0][0])  # the many path

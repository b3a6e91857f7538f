"""Consistency-based error evaluation (CBEE) of a merged point cloud (Roman & Singh,
"Consistency based error evaluation for deep sea bathymetric mapping with robotic
vehicles", ICRA 2006) — the "consistency error" of the ID(O) paper's CSLAM tables
(Tables IV-VI, its reference [87]). See docs/metrics.md.

Unlike the plane-fit surface variance of ``consistency.py`` (Roman & Singh 2005), this
metric measures how far the points of one submap lie from the *other* submaps' points:

1. A regular grid of ``cells × cells`` cells spans the bounding box of the points in
   x and y (cells are rectangular when the box is not square).
2. In each cell, each submap's points are subsampled to at most ``per_cell`` (random,
   without replacement). Only the kept points take part below.
3. For each kept point ``p`` of submap ``s`` in cell ``c``: ``d(p)`` = its smallest 3-D
   distance to a kept point of any submap other than ``s`` lying in the 3 × 3 cell
   neighbourhood of ``c`` (undefined when there is none).
4. ``draws`` times per cell: take one random kept point of each submap present in the
   cell, and keep the largest ``d`` over those submaps (the cell's worst disagreement).
   The cell's value is the mean over the draws.
5. The error is the RMS over the cells whose value is > 0; 0 when cells have a value
   but all are 0 (identical overlapping submaps); NaN when no cell has one (no overlap).

Computation: by default ``d`` comes from a compiled loop over each needed point's own
cell and the neighbour cells that can still hold a nearer point (``cbee_kernel``, numba).
The pure-numpy reference, used without numba, finds it per submap ``t`` with a k-d tree
of ``t``'s kept points, queried by the other submaps' kept points in the 3 × 3-dilated
footprint of ``t``: the tree's nearest point is the neighbourhood's nearest whenever it
lies in the query's 3 × 3 neighbourhood, and the few queries where it does not are
resolved by brute force over ``t``'s points in those nine cells. Both are exact and sum
squared differences in axis order, so they give the same ``d`` bit for bit.

The random draws: one 32-bit tie per finite point, in cloud order, orders each
(cell, submap) group (sorted by (group, tie), equal ties by the points' order: a stable
sort) and the first ``per_cell`` are kept; then ``rng.random((draws, G))`` over the G
groups in sorted order picks the draws' points.

Band by band (:func:`consistency_cbee_banded`, for a cloud given submap by submap as a
``tiles.SubmapCloud``): a first pass places each submap once to count every grid row's
points and groups (the grid itself comes from the submaps' bounds); then each band of
rows, with one row of halo on either side for the 3 × 3 neighbourhoods, gathers its
points from the submaps reaching it, in cloud order, with the ties of their positions
in the whole cloud (drawn by advancing a copy of the generator's state), and lays them
out as the whole cloud would: a group lies in one row, so the band's groups are whole
and keep the same points in the same order. A band's lower halo rows (and its first
row) were laid out by the band below, so their kept points are taken from that band's
layout and only the rows above it are gathered: each row is laid out once. The band's
groups' draws are taken at their positions in ``rng.random((draws, G))`` the same way,
its cells' values computed, and the RMS runs over all bands' positive values in
ascending cell order: the same numbers bit for bit as the whole-array computation, with
one band's points in memory.
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

try:  # a faster k-d tree with the same arithmetic (tree_nearest)
    from pykdtree.kdtree import KDTree as _PyKDTree
except ImportError:  # pragma: no cover - scipy's tree gives the same values
    _PyKDTree = None

from cslam_sim.core import compiled
from cslam_sim.core.rng import RngStreams
from cslam_sim.metrics import cbee_kernel
from cslam_sim.metrics.consistency import clean_point_inputs
from cslam_sim.metrics.tiles import SubmapCloud, lattice_index, split_rows

DEFAULT_CELLS = 500
DEFAULT_PER_CELL = 20
DEFAULT_DRAWS = 10
_SEARCH_BOUND_CELLS = 2.0
"""First-pass bound of the nearest-point search, in cells (a speed setting only)."""
COMPILED_MIN_POINTS = compiled.MIN_POINTS
"""Kept points from which the compiled search is the default while the process has not
loaded it: below, the numpy search takes well under a second and a process need not load
numba (~0.15 GB, ~0.5 s). Once loaded (``cbee_kernel.loaded``), every layout uses it."""
BAND_MIN_ROWS = 3
"""Grid rows a band of the banded CBEE spans at least: it lays out one row of halo on each
side too, so at a density where a row holds most of a band's points (the fleet's 24-hour
mission: ~0.4 M a row) fewer rows would double the work or worse."""
_CHUNK_POINTS = 1 << 18
"""Points per chunk of the layout's per-point arithmetic (its working memory only)."""
_MAX_TIE_RUNS = 10_000
"""Runs of equal keys :func:`stable_argsort` puts in order one by one; beyond, it sorts
stably instead."""


@dataclass(frozen=True)
class CbeeResult:
    """Outcome of the consistency-based error."""

    error_m: float
    """RMS of the cell values > 0 (metres); 0 if all defined cells are 0; NaN if none."""
    cell_values_m: np.ndarray
    """(cells_y, cells_x) mean-of-draws value of each cell, NaN where undefined."""
    x0: float
    """West edge of the grid (the points' minimum x), metres."""
    y0: float
    """South edge of the grid (the points' minimum y), metres."""
    cell_dx_m: float
    cell_dy_m: float

    @property
    def n_cells(self) -> int:
        """Number of cells with a value > 0 (the cells the RMS runs over)."""
        v = self.cell_values_m
        return int(np.sum(np.isfinite(v) & (v > 0)))


@dataclass(frozen=True)
class _Grid:
    """The ``cells × cells`` grid over the cloud's xy bounding box, and the number of each
    (cell, submap) group: ``(row · cells + col) · n_sub + submap code``."""

    cells: int
    n_sub: int
    x0: float = 0.0
    y0: float = 0.0
    dx: float = 1.0
    dy: float = 1.0
    """The grid's south-west corner and cell sides (metres)."""

    @classmethod
    def over(cls, x_min: float, x_max: float, y_min: float, y_max: float, cells: int,
             n_sub: int) -> _Grid:
        """The grid spanning [x_min, x_max] × [y_min, y_max] (sides of 1 m along an axis
        without extent)."""
        x0, y0 = float(x_min), float(y_min)
        ext_x, ext_y = float(x_max) - x0, float(y_max) - y0
        return cls(cells, n_sub, x0, y0, ext_x / cells if ext_x > 0 else 1.0,
                   ext_y / cells if ext_y > 0 else 1.0)

    @property
    def packs(self) -> bool:
        """Whether every group number fits the high half of one int64 sort key."""
        return self.cells * self.cells * self.n_sub <= (1 << 31)

    def rows(self, y: np.ndarray) -> np.ndarray:
        return lattice_index(y, self.y0, self.dy, self.cells)

    def cols(self, x: np.ndarray) -> np.ndarray:
        return lattice_index(x, self.x0, self.dx, self.cells)

    def groups(self, pts: np.ndarray, codes: np.ndarray | int,
               rows: np.ndarray | None = None) -> np.ndarray:
        """int64 group of each point (``rows``: their rows, when already known)."""
        rows = self.rows(pts[:, 1]) if rows is None else rows
        return (rows * self.cells + self.cols(pts[:, 0])) * self.n_sub + codes


@dataclass(frozen=True)
class _Layout:
    """Kept points sorted by (cell, submap) and the (cell, submap) groups they form."""

    points: np.ndarray  # (N, 3) the cloud (not copied)
    keep: np.ndarray  # (K,) the kept points' rows of ``points``, sorted by (cell, submap)
    sub: np.ndarray  # (K,) submap code
    cell: np.ndarray  # (K,) flat cell index row * cells_x + col
    row: np.ndarray
    col: np.ndarray
    g_start: np.ndarray  # (G,) first kept point of each group
    g_count: np.ndarray  # (G,)
    g_cell: np.ndarray  # (G,) flat cell of each group (groups sorted by cell)
    grid: _Grid
    rows_to: int = -1
    """One past the last grid row a band's layout covers (-1: not a band's)."""

    def rows(self, a: int, c: int) -> _Layout:
        """The part of a compact layout (:func:`_compact`) in grid rows ``a..c-1``, copied
        (the rest can be let go): the same kept points and groups, in the same order (a
        row's groups are contiguous)."""
        cells = self.grid.cells
        k0, k1 = (int(i) for i in np.searchsorted(self.cell, [a * cells, c * cells]))
        g0, g1 = (int(i) for i in np.searchsorted(self.g_cell, [a * cells, c * cells]))
        return _Layout(points=self.points[k0:k1].copy(), keep=self.keep[:k1 - k0].copy(),
                       sub=self.sub[k0:k1].copy(), cell=self.cell[k0:k1].copy(),
                       row=self.row[k0:k1].copy(), col=self.col[k0:k1].copy(),
                       g_start=self.g_start[g0:g1] - k0, g_count=self.g_count[g0:g1].copy(),
                       g_cell=self.g_cell[g0:g1].copy(), grid=self.grid, rows_to=c)

    @property
    def shape(self) -> tuple[int, int]:
        return self.grid.cells, self.grid.cells

    @property
    def x0(self) -> float:
        return self.grid.x0

    @property
    def y0(self) -> float:
        return self.grid.y0

    @property
    def dx(self) -> float:
        return self.grid.dx

    @property
    def dy(self) -> float:
        return self.grid.dy

    @property
    def cell_m(self) -> float:
        """The larger side of a cell, metres."""
        return max(self.dx, self.dy)

    @property
    def compact(self) -> bool:
        """Whether ``points`` holds the kept points only, in layout order (a band's layout,
        :func:`_compact`)."""
        return self.rows_to >= 0

    @cached_property
    def xyz(self) -> np.ndarray:
        """(K, 3) the kept points in layout order (``points`` itself in a compact layout;
        else a copy, made when the numpy search first asks for it and kept with the layout,
        while the compiled search makes its own and drops it on return)."""
        return self.points if self.compact else self.points.take(self.keep, axis=0)

    def __len__(self) -> int:
        return len(self.keep)


def consistency_cbee(
    points_xyz: np.ndarray,
    submap_ids: np.ndarray,
    rng: np.random.Generator,
    *,
    cells: int = DEFAULT_CELLS,
    per_cell: int = DEFAULT_PER_CELL,
    draws: int = DEFAULT_DRAWS,
    search: str | None = None,
) -> CbeeResult:
    """Consistency-based error of a merged cloud; see the module docstring.

    ``points_xyz`` (N, 3) ``[x, y, depth]`` in one world frame, ``submap_ids`` (N,) the
    submap of each point (any integer or hashable dtype). ``rng`` drives the subsampling
    and the draws (derive it from the scenario seed, e.g.
    ``RngStreams(seed).get("metrics/cbee/est")``). ``search``: the nearest-point search's
    backend (``nearest_other_submap``; the same values either way)."""
    cells, per_cell, draws = _sizes(cells, per_cell, draws)
    pts, codes = _clean(points_xyz, submap_ids)
    lay = _layout(pts, codes, cells, per_cell, rng)
    picks = _pick(lay, draws, rng)
    return _result([_band_values(lay, picks, lay.g_cell, search)], lay.grid)


def consistency_cbee_banded(
    cloud: SubmapCloud,
    rng: np.random.Generator,
    *,
    cells: int = DEFAULT_CELLS,
    per_cell: int = DEFAULT_PER_CELL,
    draws: int = DEFAULT_DRAWS,
    search: str | None = None,
    band_points: int | None = None,
) -> CbeeResult:
    """:func:`consistency_cbee` of the merged cloud ``cloud`` stands for (its submaps'
    points concatenated, each point's submap id its submap's), computed band by band of
    grid rows with about ``band_points`` points each (see the module docstring): the same
    result bit for bit, and ``rng`` left in the same state, holding one band's points at a
    time. ``rng`` must be driven by a PCG64 or PCG64DXSM bit generator (its draws are
    taken out of order, by position); each submap is placed once to count the rows'
    points and groups, then once for each band its rows reach."""
    cells, per_cell, draws = _sizes(cells, per_cell, draws)
    source = _Stream(rng)
    filled = np.flatnonzero(cloud.counts > 0)
    n = cloud.n_points
    if n == 0:
        return _result([], _Grid(cells, 1))
    codes = np.zeros(len(cloud), dtype=np.int64)
    codes[filled] = _dense_codes(cloud.ids[filled])
    grid = _Grid.over(*cloud.bbox(), cells, int(codes[filled].max()) + 1)
    row_points, row_groups = _census(cloud, grid, codes, filled)
    n_groups = int(row_groups.sum())
    groups_before = np.cumsum(row_groups) - row_groups
    span_lo, span_hi = cloud.row_span(grid.y0, grid.dy, cells)
    offsets = cloud.offsets
    parts = []
    lay = None  # the last band's layout (its kept points): the next band's lower rows
    for r0, r1 in split_rows(row_points, band_points, min_rows=BAND_MIN_ROWS):
        a, b = max(r0 - 1, 0), min(r1 + 1, cells)  # the band and one row of halo each side
        # rows a.. the last band laid out already come from its layout; only the rows
        # above it are gathered and laid out (each row once, not once per band it reaches)
        c = a if lay is None else max(a, min(lay.rows_to, b))
        if c < b:
            low = None if c == a else lay.rows(a, c)
            del lay  # the rows below ``a`` are done with
            subs = np.flatnonzero((span_lo < b) & (span_hi >= c))
            lay = _compact(_band_layout(cloud, subs, offsets, codes, grid, c, b,
                                        int(row_points[c:b].sum()), per_cell, source), b, low)
            del low
        else:  # the last band's layout reaches this band's top already
            lay = lay.rows(a, b)
        h0, h1 = (int(i) for i in np.searchsorted(lay.g_cell, [r0 * cells, r1 * cells]))
        if h1 - h0 != int(row_groups[r0:r1].sum()):
            raise RuntimeError("a submap placed different points on a second call")
        u = source.doubles(n, (d * n_groups + int(groups_before[r0]) for d in range(draws)), h1 - h0)
        parts.append(_band_values(lay, _picks_of(lay, u, h0), lay.g_cell[h0:h1], search))
    del lay
    cloud.drop_extras(source)
    source.finish(n, draws * n_groups)
    return _result(parts, grid)


def _sizes(cells: int, per_cell: int, draws: int) -> tuple[int, int, int]:
    if int(cells) < 1 or int(per_cell) < 1 or int(draws) < 1:
        raise ValueError("cells, per_cell and draws must be >= 1")
    return int(cells), int(per_cell), int(draws)


def _clean(points_xyz: np.ndarray, submap_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plane-fit metric's input checks, then submap codes made dense (0..K-1)."""
    pts, ids = clean_point_inputs(points_xyz, submap_ids)
    return pts, _dense_codes(ids)


def _dense_codes(ids: np.ndarray) -> np.ndarray:
    """Integer ids as codes from 0: ``ids - min`` over a small range, else their ranks among
    the distinct ids (the same codes from each point's id or from each submap's)."""
    if ids.size:
        lo, hi = int(ids.min()), int(ids.max())
        if hi - lo < 1_000_000:  # small integer range: no sort needed
            return ids - lo
    return np.unique(ids, return_inverse=True)[1].astype(np.int64).ravel()


def _layout(
    pts: np.ndarray, codes: np.ndarray, cells: int, per_cell: int, rng: np.random.Generator
) -> _Layout:
    """Grid the points, subsample each (cell, submap) group to ``per_cell`` and sort."""
    n = len(pts)
    if n == 0:
        return _subsampled(np.zeros((0, 3)), np.zeros(0, dtype=np.int64), None, _Grid(cells, 1), per_cell)
    grid = _Grid.over(pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max(), cells,
                      int(codes.max()) + 1)
    # random rank within each group: sort by (group, random 32-bit tie), keep the first
    # per_cell; one int64 sort key (group << 32) | tie when the groups fit, built in place
    # chunk by chunk (no full-length group array), else the groups apart
    tie = rng.integers(0, 1 << 32, n, dtype=np.int64)
    group = None if grid.packs else np.empty(n, dtype=np.int64)
    for start in range(0, n, _CHUNK_POINTS):
        sl = slice(start, min(start + _CHUNK_POINTS, n))
        g = grid.groups(pts[sl], codes[sl])
        if group is None:
            tie[sl] |= g << 32
        else:
            group[sl] = g
    return _subsampled(pts, tie, group, grid, per_cell)


def _subsampled(pts: np.ndarray, tie: np.ndarray, group: np.ndarray | None, grid: _Grid,
                per_cell: int) -> _Layout:
    """The layout of the points ``pts`` with random ties ``tie`` and groups ``group`` (or,
    when ``group`` is None, the groups in the high bits of ``tie``): sorted by (group, tie)
    and, for equal ones, by position (a stable sort, so a band of points in cloud order
    sorts as the whole cloud does), the first ``per_cell`` of each group kept."""
    n = len(pts)
    if group is None:
        order = stable_argsort(tie)

        def groups_at(idx: np.ndarray) -> np.ndarray:  # the points' groups: their keys' high bits
            return tie[idx] >> 32
    else:  # too many (cell, submap) groups for one 63-bit key
        order = np.lexsort((tie, group))  # stable

        def groups_at(idx: np.ndarray) -> np.ndarray:
            return group[idx]
    # where each group's run starts in sorted order, read chunk by chunk
    first = np.empty(n, dtype=bool)
    prev = None
    for start in range(0, n, _CHUNK_POINTS):
        g = groups_at(order[start:start + _CHUNK_POINTS])
        first[start] = prev is None or g[0] != prev
        first[start + 1:start + len(g)] = g[1:] != g[:-1]
        prev = g[-1]
    starts = np.flatnonzero(first)
    del first
    counts = np.diff(np.r_[starts, n])
    kept = np.zeros(n, dtype=bool)  # the first per_cell positions of each group's run
    for k in range(min(per_cell, int(counts.max(initial=0)))):
        kept[starts[counts > k] + k] = True
    keep = order[kept]  # still sorted by (group, key)
    del order, kept
    if n < (1 << 31):
        keep = keep.astype(np.int32)
    # the kept points' group, cell, row, column and submap follow from their group
    # numbers (group = cell * n_sub + submap, cell = row * cells + col)
    g_kept = groups_at(keep)
    del groups_at
    first_k = np.r_[True, g_kept[1:] != g_kept[:-1]] if len(keep) else np.zeros(0, dtype=bool)
    g_start = np.flatnonzero(first_k)
    del first_k
    g_count = np.diff(np.r_[g_start, len(keep)])
    # cells, rows, columns and submap codes as 32-bit integers where they fit (the same
    # values in half the memory)
    small = np.int32 if max(grid.cells * grid.cells, grid.n_sub) < (1 << 31) else np.int64
    cell_k, sub_k = np.divmod(g_kept, grid.n_sub)
    del g_kept
    sub_k = sub_k.astype(small)
    cell_k = cell_k.astype(small)
    row_k, col_k = np.divmod(cell_k, small(grid.cells))
    return _Layout(points=pts, keep=keep, sub=sub_k, cell=cell_k, row=row_k, col=col_k,
                   g_start=g_start, g_count=g_count, g_cell=cell_k[g_start], grid=grid)


def _compact(lay: _Layout, rows_to: int, low: _Layout | None = None) -> _Layout:
    """The compact layout (its kept points only, in layout order, ``keep`` then counting up)
    of ``low``'s rows, when given (a compact layout of the rows just below), then those of
    ``lay`` (a band's layout, up to row ``rows_to``), each kept point copied once: what the
    search and the draws read of it is the same, since groups are sorted by cell and a
    row's cells are contiguous, and the band's other points are let go."""
    parts = [] if low is None else [low]
    k = 0 if low is None else len(low.keep)
    points = np.empty((k + len(lay.keep), 3))
    if low is not None:
        points[:k] = low.points
    np.take(lay.points, lay.keep, axis=0, out=points[k:])

    def joined(name: str, last: np.ndarray | None = None) -> np.ndarray:
        return np.concatenate([getattr(p, name) for p in parts] + [getattr(lay, name) if last is None else last])

    return _Layout(points=points, keep=np.arange(k + len(lay.keep), dtype=lay.keep.dtype),
                   sub=joined("sub"), cell=joined("cell"), row=joined("row"), col=joined("col"),
                   g_start=joined("g_start", lay.g_start + k), g_count=joined("g_count"),
                   g_cell=joined("g_cell"), grid=lay.grid, rows_to=rows_to)


def stable_argsort(key: np.ndarray) -> np.ndarray:
    """``np.argsort(key, kind="stable")`` of a 1-D integer array, by the faster unstable
    sort: equal keys lie side by side after it, and each run of them is then put in
    ascending position, which is what a stable sort leaves. (The layout's keys are
    ``(group << 32) | random tie``: equal keys are rare, ~n·m/2³³ for groups of m points,
    and numpy's default sort of 64-bit integers is several times faster than its stable
    one.)"""
    order = np.argsort(key)
    if len(order) < 2:
        return order
    dup = np.empty(len(order) - 1, dtype=bool)  # dup[i]: sorted keys i and i + 1 equal
    for start in range(0, len(dup), _CHUNK_POINTS):
        k = key[order[start:min(start + _CHUNK_POINTS + 1, len(order))]]
        np.equal(k[1:], k[:-1], out=dup[start:start + len(k) - 1])
    if dup.any():
        at = np.flatnonzero(dup)
        run_start = at[np.r_[True, at[1:] != at[:-1] + 1]]
        run_end = at[np.r_[at[1:] != at[:-1] + 1, True]] + 2  # one past the run's last key
        if len(run_start) > _MAX_TIE_RUNS:  # many equal keys (not random ties): sort stably
            return np.argsort(key, kind="stable")
        for a, b in zip(run_start.tolist(), run_end.tolist()):
            order[a:b] = np.sort(order[a:b])
    return order


def _census(cloud: SubmapCloud, grid: _Grid, codes: np.ndarray,
            filled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cells,), (cells,): each grid row's points and (cell, submap) groups, placing each
    submap once (the submaps of one code together: their points form one group per cell)."""
    cells = grid.cells
    row_points = np.zeros(cells, dtype=np.int64)
    row_groups = np.zeros(cells, dtype=np.int64)
    seen = np.zeros((cells, cells), dtype=bool)  # the cells the current code occupies
    by_code = filled[np.argsort(codes[filled], kind="stable")]
    ends = np.flatnonzero(np.r_[codes[by_code][1:] != codes[by_code][:-1], True]) + 1
    for members in np.split(by_code, ends[:-1]):
        r_lo, r_hi = cells, -1
        for s in members:
            pts = cloud.place(int(s))
            if len(pts) != cloud.counts[s]:
                raise RuntimeError(f"submap {s} placed {len(pts)} points, its count is {cloud.counts[s]}")
            rows = grid.rows(pts[:, 1])
            row_points += np.bincount(rows, minlength=cells)
            seen[rows, grid.cols(pts[:, 0])] = True
            r_lo, r_hi = min(r_lo, int(rows.min())), max(r_hi, int(rows.max()))
        row_groups[r_lo:r_hi + 1] += seen[r_lo:r_hi + 1].sum(axis=1)
        seen[r_lo:r_hi + 1] = False
    return row_points, row_groups


def _band_layout(cloud: SubmapCloud, subs: np.ndarray, offsets: np.ndarray, codes: np.ndarray,
                 grid: _Grid, a: int, b: int, size: int, per_cell: int, source: _Stream) -> _Layout:
    """The layout of the points in grid rows ``a..b-1`` (``size`` of them), gathered from
    the submaps ``subs`` (ascending) in cloud order with the ties of their places in the
    whole cloud: the whole cloud's layout restricted to those rows, since every point of
    a (cell, submap) group lies in the group's row."""
    pts = np.empty((size, 3))
    tie = np.empty(size, dtype=np.int64)
    group = None if grid.packs else np.empty(size, dtype=np.int64)
    at = 0
    # rows a..b-1 lie within these y (generous by a row; rows are exact below), the
    # clipped first and last rows reach to the cloud's edges
    y_lo = grid.y0 + (a - 1) * grid.dy if a > 0 else -np.inf
    y_hi = grid.y0 + (b + 1) * grid.dy if b < grid.cells else np.inf
    cloud.drop_below(y_lo)  # bands go south to north: submaps below this one are done
    for s in subs:
        s = int(s)
        placed, cand, y = cloud.between(s, y_lo, y_hi)
        rows = grid.rows(y)
        inside = (rows >= a) & (rows < b)
        sel, rows = cand[inside], rows[inside]
        if sel.size == 0:
            continue
        end = at + sel.size
        if end > size:
            raise RuntimeError("a submap placed different points on a second call")
        pts[at:end] = placed.take(sel, axis=0)  # take: a faster row gather than [sel]
        del placed
        # the submap's ties, drawn once while its points are kept (bands share them)
        t = cloud.extra(s, source, lambda s=s: source.ties(int(offsets[s]), int(cloud.counts[s])))[sel]
        g = grid.groups(pts[at:end], codes[s], rows)
        if group is None:
            tie[at:end] = t | (g << 32)
        else:
            tie[at:end], group[at:end] = t, g
        at = end
    if at != size:
        raise RuntimeError("a submap placed different points on a second call")
    return _subsampled(pts, tie, group, grid, per_cell)


class _Stream:
    """Random access, by position, to what :func:`consistency_cbee` draws from ``rng``: ``n``
    ties ``rng.integers(0, 1 << 32, n, dtype=np.int64)`` (one 32-bit half of a 64-bit
    output each, the low half first, a half left buffered by earlier draws first of all),
    then ``rng.random((draws, G))`` (one 64-bit output a double; a half left over by an odd
    number of ties stays buffered, unused). ``advance`` on a copy of the starting state
    reaches any output (and drops the buffered half)."""

    def __init__(self, rng: np.random.Generator) -> None:
        if not isinstance(rng.bit_generator, (np.random.PCG64, np.random.PCG64DXSM)):
            raise TypeError("the banded CBEE needs a PCG64 or PCG64DXSM generator (advance), "
                            f"got {type(rng.bit_generator).__name__}")
        self._rng = rng
        self._state = rng.bit_generator.state
        self._held = int(bool(self._state["has_uint32"]))

    def _at(self, outputs: int) -> np.random.Generator:
        bits = type(self._rng.bit_generator)()
        bits.state = self._state
        bits.advance(outputs)
        return np.random.Generator(bits)

    def _halves(self, ties: int) -> int:
        """Halves of fresh outputs that the first ``ties`` ties take."""
        return max(ties - self._held, 0)

    def ties(self, start: int, count: int) -> np.ndarray:
        """Ties ``start .. start + count - 1``."""
        out = np.empty(count, dtype=np.int64)
        k = 1 if self._held and start == 0 and count else 0
        if k:
            out[0] = self._state["uinteger"]
        j = self._halves(start + k)
        gen = self._at(j // 2)
        if j % 2:
            gen.integers(0, 1 << 32, 1, dtype=np.int64)  # the low half, tie start - 1
        out[k:] = gen.integers(0, 1 << 32, count - k, dtype=np.int64)
        return out

    def doubles(self, n_ties: int, offsets: Iterable[int], count: int) -> np.ndarray:
        """(len(offsets), count): row ``i`` the ``count`` doubles from the ``offsets[i]``-th
        drawn after the ``n_ties`` ties."""
        skip = (self._halves(n_ties) + 1) // 2
        return np.array([self._at(skip + o).random(count) for o in offsets]).reshape(-1, count)

    def finish(self, n_ties: int, n_doubles: int) -> None:
        """Leave ``rng`` as drawing the ``n_ties`` ties, then ``n_doubles`` doubles, does
        (down to the buffered half: the high half of the last output a tie was cut from)."""
        j = self._halves(n_ties)
        state = self._at((j + 1) // 2 + n_doubles).bit_generator.state
        held, last = self._state["has_uint32"], self._state["uinteger"]
        if n_ties:
            held = j % 2  # an odd count leaves the high half of the last output, the next tie
            if j:
                last = int(self.ties(n_ties if held else n_ties - 1, 1)[0])
        state["has_uint32"], state["uinteger"] = held, last
        self._rng.bit_generator.state = state


def _pick(lay: _Layout, draws: int, rng: np.random.Generator) -> np.ndarray:
    """(draws, G) kept-point index of one uniformly random kept point per group per draw."""
    return _picks_of(lay, rng.random((draws, len(lay.g_start))), 0)


def _picks_of(lay: _Layout, u: np.ndarray, g0: int) -> np.ndarray:
    """(draws, Gb) kept-point index picked in groups ``g0 .. g0 + Gb - 1`` by the uniform
    draws ``u`` (draws, Gb)."""
    start = lay.g_start[None, g0:g0 + u.shape[1]]
    count = lay.g_count[None, g0:g0 + u.shape[1]]
    return start + np.minimum((u * count).astype(np.int64), count - 1)


def _band_values(lay: _Layout, picks: np.ndarray, g_cell: np.ndarray,
                 search: str | None) -> tuple[np.ndarray, np.ndarray]:
    """(occupied cells ascending, their values) of the groups picked in ``picks`` (the
    groups of cells ``g_cell``)."""
    needed = np.zeros(len(lay), dtype=bool)
    needed[picks] = True
    d = nearest_other_submap(lay, needed, backend=search)
    return _cell_values(g_cell, d, picks)


def _result(parts: Sequence[tuple[np.ndarray, np.ndarray]], grid: _Grid) -> CbeeResult:
    """The result from each band's (occupied cells, values), bands in ascending cells."""
    cells = grid.cells
    values_grid = np.full(cells * cells, np.nan)
    positive, defined_any = [np.zeros(0)], False
    for cells_present, values in parts:
        defined = np.isfinite(values)
        values_grid[cells_present[defined]] = values[defined]
        positive.append(values[defined & (values > 0)])
        defined_any = defined_any or bool(defined.any())
    pos = np.concatenate(positive)
    if pos.size:
        err = float(np.sqrt(np.mean(pos * pos)))
    else:
        err = 0.0 if defined_any else float("nan")
    return CbeeResult(error_m=err, cell_values_m=values_grid.reshape(cells, cells), x0=grid.x0,
                      y0=grid.y0, cell_dx_m=grid.dx, cell_dy_m=grid.dy)


def nearest_other_submap(lay: _Layout, needed: np.ndarray | None = None,
                         backend: str | None = None) -> np.ndarray:
    """``d(p)`` of the kept points (those flagged in ``needed``; all by default): the
    smallest 3-D distance from ``p`` to a kept point of any other submap in the 3 × 3 cell
    neighbourhood of ``p``'s cell; ``inf`` where there is none (or ``p`` is not needed).

    ``backend`` ``"compiled"`` (the loop of ``cbee_kernel``: the default when numba is
    installed and the layout holds at least ``COMPILED_MIN_POINTS`` points or the process
    has already loaded the loop) or ``"numpy"`` (k-d trees per submap, the reference); both
    give the same distances bit for bit (tested)."""
    k = len(lay)
    if k == 0:
        return np.full(0, np.inf)
    if backend is None:
        # the threshold spares a small run loading numba; once loaded it is the faster one
        fast = cbee_kernel.available() and (k >= COMPILED_MIN_POINTS or cbee_kernel.loaded())
        backend = "compiled" if fast else "numpy"
    if backend == "compiled":
        flags = np.ones(k, dtype=bool) if needed is None else np.asarray(needed, dtype=bool)
        keep = None if lay.compact else lay.keep
        return cbee_kernel.search(lay.points, keep, lay.sub, lay.row, lay.col, flags, lay.g_start,
                                  lay.g_count, lay.g_cell, lay.shape, lay.x0, lay.y0, lay.dx, lay.dy)
    if backend != "numpy":
        raise ValueError(f"backend must be 'compiled' or 'numpy', got {backend!r}")
    d = np.full(k, np.inf)
    ny, nx = lay.shape
    n_sub = int(lay.sub.max()) + 1
    # kept points are sorted by (cell, submap): each submap's points in cell order
    # a stable sort of small integers (radix sort when they fit 16 bits)
    by_sub = np.argsort(lay.sub.astype(np.int16) if n_sub < (1 << 15) else lay.sub, kind="stable")
    bounds = np.searchsorted(lay.sub[by_sub], np.arange(n_sub + 1))
    mask = np.zeros((ny + 2, nx + 2), dtype=bool)  # one-cell border: no edge cases
    for t in range(n_sub):
        t_idx = by_sub[bounds[t]:bounds[t + 1]]
        if t_idx.size == 0:
            continue
        r, c = lay.row[t_idx], lay.col[t_idx]
        r0, r1, c0, c1 = int(r.min()), int(r.max()) + 3, int(c.min()), int(c.max()) + 3
        # t's points are in cell order: mark each occupied cell once, dilated by one cell
        t_cell = lay.cell[t_idx]
        first = np.r_[True, t_cell[1:] != t_cell[:-1]]
        ur, uc = r[first], c[first]
        for a in (0, 1, 2):
            for b in (0, 1, 2):
                mask[ur + a, uc + b] = True
        # candidate queries: other submaps' points inside t's dilated footprint
        # kept points are in row-major cell order: t's dilated rows are one slice
        lo, hi = np.searchsorted(lay.cell, [max(r0 - 1, 0) * nx, (r1 - 1) * nx])
        sl = slice(int(lo), int(hi))
        inbox = (lay.col[sl] >= c0 - 1) & (lay.col[sl] <= c1 - 2) & (lay.sub[sl] != t)
        if needed is not None:
            inbox &= needed[sl]
        q_idx = lo + np.flatnonzero(inbox)
        q_idx = q_idx[mask[lay.row[q_idx] + 1, lay.col[q_idx] + 1]]
        mask[r0:r1, c0:c1] = False  # clear t's footprint for the next submap
        if q_idx.size == 0:
            continue
        dist, nn = tree_nearest(lay.xyz[t_idx], lay.xyz[q_idx], _SEARCH_BOUND_CELLS * lay.cell_m)
        hit = t_idx[nn]
        near = ((np.abs(lay.row[hit] - lay.row[q_idx]) <= 1)
                & (np.abs(lay.col[hit] - lay.col[q_idx]) <= 1))
        if not near.all():
            far = q_idx[~near]
            dist[~near] = _brute_nearest(lay, t_idx, far)
        d[q_idx] = np.minimum(d[q_idx], dist)
    return d


def tree_nearest(points: np.ndarray, queries: np.ndarray, bound: float,
                 backend: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(distance, index)`` of each query's nearest point, by a k-d tree of ``points``
    searched first within ``bound`` (it prunes more of the tree) and, for the queries with
    nothing that close, again without it: the exact nearest either way.

    ``backend`` ``"pykdtree"`` (the default when installed: about twice as fast) or
    ``"scipy"`` (``cKDTree``). Both sum the squared coordinate differences in axis order
    and take the root, so they give the same distances bit for bit (tested)."""
    backend = backend or ("pykdtree" if _PyKDTree is not None else "scipy")
    if backend == "pykdtree":
        tree = _PyKDTree(points, leafsize=16)
        dist, nn = tree.query(queries, k=1, distance_upper_bound=bound)
        nn = nn.astype(np.int64)
    else:
        tree = cKDTree(points, leafsize=32, balanced_tree=False, compact_nodes=False)
        dist, nn = tree.query(queries, k=1, distance_upper_bound=bound)
    miss = np.flatnonzero(nn == len(points))
    if miss.size:
        dist[miss], nn[miss] = tree.query(queries[miss], k=1)
    return dist, nn


def _brute_nearest(lay: _Layout, t_idx: np.ndarray, q_idx: np.ndarray) -> np.ndarray:
    """Exact neighbourhood-restricted nearest distance from each ``q_idx`` point to the
    points ``t_idx`` (one submap, sorted by cell), by a ragged gather over nine cells."""
    t_cells = lay.cell[t_idx]
    _, nx = lay.shape
    starts, counts, owner = [], [], []
    for a in (-1, 0, 1):
        for b in (-1, 0, 1):
            rr, cc = lay.row[q_idx] + a, lay.col[q_idx] + b
            ok = (rr >= 0) & (cc >= 0) & (cc < nx) & (rr < lay.shape[0])
            target = rr * nx + cc
            lo = np.searchsorted(t_cells, target, side="left")
            hi = np.searchsorted(t_cells, target, side="right")
            n = np.where(ok, hi - lo, 0)
            starts.append(lo)
            counts.append(n)
            owner.append(np.arange(len(q_idx)))
    starts_a, counts_a, owner_a = (np.concatenate(v) for v in (starts, counts, owner))
    sel = counts_a > 0
    starts_a, counts_a, owner_a = starts_a[sel], counts_a[sel], owner_a[sel]
    total = int(counts_a.sum())
    offs = np.arange(total) - np.repeat(np.cumsum(counts_a) - counts_a, counts_a)
    cand = t_idx[np.repeat(starts_a, counts_a) + offs]
    who = np.repeat(owner_a, counts_a)
    diff = lay.xyz[cand] - lay.xyz[q_idx[who]]
    # in axis order, as the trees and the compiled search sum (einsum's vector sums round
    # differently, by CPU)
    d2 = diff[:, 0] * diff[:, 0] + diff[:, 1] * diff[:, 1]
    d2 += diff[:, 2] * diff[:, 2]
    best = np.full(len(q_idx), np.inf)
    np.minimum.at(best, who, d2)
    return np.sqrt(best)


def _cell_values(g_cell: np.ndarray, d: np.ndarray, picks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The occupied cells of the groups ``g_cell`` (ascending) and the mean over the draws
    of each one's largest ``d`` over its picked points (one per submap); NaN for cells
    where no submap has another submap in its neighbourhood."""
    if picks.shape[1] == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0)
    cell_first = np.flatnonzero(np.r_[True, g_cell[1:] != g_cell[:-1]])
    vals = d[picks]  # (draws, G); inf where undefined
    vals = np.where(np.isfinite(vals), vals, -1.0)
    cell_max = np.maximum.reduceat(vals, cell_first, axis=1)  # (draws, cells)
    defined = cell_max[0] >= 0  # definedness is per group, so equal across draws
    # each cell's mean over its draws, the draws laid side by side: numpy sums a
    # contiguous run pairwise, so a cell's value is the same in a band of cells as among
    # all of them (a reduction across rows would add draw by draw for many cells and
    # pairwise for one)
    means = np.ascontiguousarray(cell_max.T).mean(axis=1)
    return g_cell[cell_first], np.where(defined, means, np.nan)


POSE_SET_KEYS = {"est": "consistency_cbee_m", "dr": "dr_consistency_cbee_m",
                 "true": "truepose_consistency_cbee_m"}
"""metrics.json key of each pose set's consistency-based error."""


def cbee_by_pose_set(
    clouds: dict[str, tuple[np.ndarray, np.ndarray]], seed: int, *, cells: int = DEFAULT_CELLS,
    memo: Memo | None = None,
) -> dict[str, float]:
    """metrics.json keys ``consistency_cbee_m``, ``dr_consistency_cbee_m`` and
    ``truepose_consistency_cbee_m`` from the merged clouds ``{"est"|"dr"|"true": (points,
    submap ids)}``; each pose set draws from its own stream
    ``RngStreams(seed).get("metrics/cbee/<pose set>")``. Other pose sets are ignored.
    For any other cloud (e.g. the server map) call ``consistency_cbee`` directly with
    its own stream name, or :func:`cbee_of_stream`.

    ``memo(name, arrays, params, compute)``, when given, may return a stored value for
    the same inputs instead of calling ``compute`` (a sweep's score cache)."""
    return {key: cbee_of_stream(clouds[name], seed, f"metrics/cbee/{name}", cells=cells, memo=memo)
            for name, key in POSE_SET_KEYS.items() if name in clouds}


def cbee_of_stream(cloud: tuple[np.ndarray, np.ndarray], seed: int, stream: str, *,
                   cells: int = DEFAULT_CELLS, memo: Memo | None = None) -> float:
    """``consistency_cbee(...).error_m`` of ``cloud`` (points, submap ids) drawing from
    ``RngStreams(seed).get(stream)``; through ``memo`` when given (see
    :func:`cbee_by_pose_set`)."""
    def compute() -> float:
        return consistency_cbee(*cloud, RngStreams(int(seed)).get(stream), cells=cells).error_m

    if memo is None:
        return compute()
    return memo("cbee", cloud, cbee_memo_params(seed, stream, cells=cells), compute)


def cbee_of_cloud(cloud: SubmapCloud, seed: int, stream: str, *, cells: int = DEFAULT_CELLS,
                  band_points: int | None = None) -> float:
    """:func:`cbee_of_stream`'s value for the merged cloud ``cloud`` stands for, computed
    band by band (:func:`consistency_cbee_banded`) in bands of about ``band_points`` points;
    no memo (the caller keeps any cache, e.g. keyed by :func:`cbee_memo_params`)."""
    return consistency_cbee_banded(cloud, RngStreams(int(seed)).get(stream), cells=cells,
                                   band_points=band_points).error_m


Memo = Callable[[str, Sequence[np.ndarray], dict, Callable[[], float]], float]
"""``memo(name, arrays, params, compute) -> value``: ``compute()`` or a stored equal value."""


def cbee_memo_params(seed: int, stream: str, *, cells: int = DEFAULT_CELLS,
                     per_cell: int = DEFAULT_PER_CELL, draws: int = DEFAULT_DRAWS) -> dict:
    """Everything besides the cloud that a CBEE value depends on: the random stream, the
    parameters, and the source of the code computing it."""
    from cslam_sim.core import rng as rng_module
    from cslam_sim.metrics import consistency as consistency_module
    from cslam_sim.metrics import tiles as tiles_module

    global _FINGERPRINT
    if _FINGERPRINT is None:
        h = hashlib.blake2b(digest_size=16)
        for mod in (sys.modules[__name__], consistency_module, tiles_module, rng_module):
            h.update(Path(mod.__file__).read_bytes())
        _FINGERPRINT = h.hexdigest()
    return {"seed": int(seed), "stream": stream, "cells": int(cells), "per_cell": int(per_cell),
            "draws": int(draws), "code": _FINGERPRINT}


_FINGERPRINT: str | None = None

"""Merged point clouds read submap by submap, and the bands of lattice rows that scoring
works in, so a map is scored without the whole cloud in memory (docs/performance.md).

A :class:`SubmapCloud` stands for the merged cloud of a run's submaps — the
concatenation of every submap's finite points in submap order, each point's submap id
that of its submap — without holding it: ``place(s)`` gives submap ``s``'s points when
asked, and the cloud keeps only each submap's point count and xy bounds. A banded metric
asks for the submaps whose bounds reach a band of rows (:meth:`SubmapCloud.reaching`),
keeps the points in those rows and computes what the band's rows need; the points it
sees come in the merged cloud's order, so sums over a cell add the same numbers in the
same order as the whole-array computation does.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from cslam_sim.core import compiled
from cslam_sim.core.arrays import finite_rows

BAND_POINTS = 500_000
"""Points a band of rows aims to hold (its working memory: ~100 to ~300 bytes a point).
With half a million the default mission's scoring peaks ~45 MB lower than with a
million, for ~3 % more scoring CPU (more, smaller bands to gather and lay out)."""
CACHE_POINTS = 24_000_000
"""Placed points a cloud keeps for reuse (~40 bytes each with their y order). Bands are
taken from south to north, so the submaps reaching the next band are mostly those of the
last one; when the kept points would pass this number, the cloud keeps the submaps that
start furthest south (they are needed soonest and longest) and places the others again
when asked, rather than letting go of the least recently used, which a sweep asks for
again next (every band would then place every submap anew)."""


Y_BUCKETS = 4096
"""Strips of y a kept submap's points are sorted into (a radix sort of 16-bit strip
numbers): a band finds its points among the strips it overlaps."""


@dataclass
class _Placed:
    """A submap's placed points as the cloud keeps them: the points, their order by strip
    of y (made when a band first asks), and what a metric keeps beside them (``extra``)."""

    points: np.ndarray
    order: np.ndarray | None = None
    strips: np.ndarray | None = None
    """The strip of each point in ``order``, ascending."""
    y0: float = 0.0
    strip_m: float = 1.0
    extras: dict = field(default_factory=dict)

    def between(self, y_lo: float, y_hi: float) -> tuple[np.ndarray, np.ndarray]:
        """Ascending indices of the points of the strips that ``[y_lo, y_hi]`` overlaps (a
        superset of those with ``y_lo <= y <= y_hi``, which callers keep exactly): a slice
        of the strip order, re-sorted, not a pass over the submap; and the y of those
        points (the points' y column itself, not a copy, when every point is among them)."""
        if self.order is None:
            y = self.points[:, 1]
            self.y0 = float(y.min()) if len(y) else 0.0
            span = float(y.max()) - self.y0 if len(y) else 0.0
            self.strip_m = span / (Y_BUCKETS - 1) if span > 0 else 1.0
            if compiled.wanted(len(y)):  # one counting sort: the stable sort's order
                self.order = np.empty(len(y), dtype=np.int32)
                self.strips = np.empty(len(y), dtype=np.int16)
                if not _strip_order_kernel(y, self.y0, self.strip_m, np.zeros(Y_BUCKETS + 2, dtype=np.int64),
                                           self.order, self.strips):
                    self.order = None  # a non-finite y: numpy's order below
            if self.order is None:
                strip = self._strip(y)
                self.order = np.argsort(strip, kind="stable").astype(np.int32)  # radix: 16-bit keys
                self.strips = strip[self.order]
        a = int(np.searchsorted(self.strips, self._strip_of(y_lo), "left"))
        b = int(np.searchsorted(self.strips, self._strip_of(y_hi), "right"))
        n = len(self.points)
        y_col = self.points[:, 1]
        if b - a == n:
            return np.arange(n, dtype=np.int64), y_col
        if 16 * (b - a) < n:  # a few points: sort them
            idx = np.sort(self.order[a:b]).astype(np.int64)
        elif compiled.wanted(n):  # many: flag them and read them off in one compiled pass
            idx, y = np.empty(b - a, dtype=np.int64), np.empty(b - a)
            _flagged_kernel(self.order[a:b], y_col, np.zeros(n, dtype=np.bool_), idx, y)
            return idx, y
        else:  # many: flag them (the same ascending indices)
            mask = np.zeros(n, dtype=bool)
            mask[self.order[a:b]] = True
            idx = np.flatnonzero(mask)
        return idx, y_col.take(idx)

    def _strip(self, y: np.ndarray | float) -> np.ndarray:
        """Strip number of each ``y``, clipped to -1 .. Y_BUCKETS (an infinite query bound
        lands past every strip)."""
        k = np.floor((np.asarray(y, dtype=float) - self.y0) / self.strip_m)
        return np.clip(k, -1, Y_BUCKETS).astype(np.int16)

    def _strip_of(self, y: float) -> int:
        """:meth:`_strip` of one query bound, in plain float arithmetic (the same number:
        a band asks twice per submap, and numpy's scalar overhead was most of the cost)."""
        k = (float(y) - self.y0) / self.strip_m
        if k != k:  # NaN: whatever numpy makes of it
            return int(self._strip(y))
        if k == math.inf or k == -math.inf:
            return Y_BUCKETS if k > 0 else -1
        return min(max(math.floor(k), -1), Y_BUCKETS)


def _flagged_loop(picked, y_col, mask, idx, y):
    """The ascending indices ``idx`` of the points ``picked`` (distinct) and their ``y``:
    flagged in ``mask`` (all False), then read off in index order."""
    for i in picked:
        mask[i] = True
    j = 0
    for i in range(mask.shape[0]):
        if mask[i]:
            idx[j] = i
            y[j] = y_col[i]
            j += 1


_flagged_kernel = compiled.Kernel(_flagged_loop)


def _strip_order_loop(y, y0, strip_m, counts, order, strips):
    """:meth:`_Placed._strip` of every ``y`` and their stable ascending order, by a counting
    sort over the strips -1 .. Y_BUCKETS (``counts``: Y_BUCKETS + 2 zeros): ``order`` the
    indices, ``strips`` their strips. False (and nothing kept) at a non-finite ``y``."""
    n = y.shape[0]
    for i in range(n):
        if not math.isfinite(y[i]):
            return False
        k = min(max(math.floor((y[i] - y0) / strip_m), -1), Y_BUCKETS)  # np.floor, then clip
        counts[k + 1] += 1
    start = 0
    for b in range(counts.shape[0]):
        c = counts[b]
        counts[b] = start
        start += c
    for i in range(n):
        k = min(max(math.floor((y[i] - y0) / strip_m), -1), Y_BUCKETS)
        j = counts[k + 1]
        order[j] = i
        strips[j] = k
        counts[k + 1] = j + 1
    return True


_strip_order_kernel = compiled.Kernel(_strip_order_loop)


@dataclass
class SubmapCloud:
    """A merged cloud given submap by submap (see the module docstring)."""

    placer: Callable[[int], np.ndarray]
    """``placer(s)``: submap ``s``'s finite points, (counts[s], 3) float64, in order."""
    counts: np.ndarray
    """(S,) int64: finite points of each submap."""
    bounds: np.ndarray
    """(S, 4): each submap's x min, x max, y min, y max (NaN for a submap without points)."""
    ids: np.ndarray
    """(S,) int64: each submap's id (the merged cloud's submap id of its points)."""
    cache_points: int | None = None
    """How many placed points to keep for reuse (default ``CACHE_POINTS``; 0: none)."""
    _cache: dict = field(default_factory=dict, init=False, repr=False)
    _cached: int = field(default=0, init=False, repr=False)
    _by_start: list = field(default_factory=list, init=False, repr=False)
    """``(y min, s)`` of the kept submaps with points, ascending: the last go first."""

    def _entry(self, s: int) -> _Placed:
        s = int(s)
        entry = self._cache.get(s)
        if entry is not None:
            return entry
        pts = self.placer(s).view()
        pts.setflags(write=False)
        entry = _Placed(pts)
        budget = CACHE_POINTS if self.cache_points is None else int(self.cache_points)
        if self._make_room(len(pts), float(self.bounds[s, 2]), budget):
            self._cache[s] = entry
            self._cached += len(pts)
            if len(pts):  # a submap without points costs nothing and has no y bounds
                bisect.insort(self._by_start, (float(self.bounds[s, 2]), s))
        return entry

    def _make_room(self, n: int, y_min: float, budget: int) -> bool:
        """Whether ``n`` more points, of a submap starting at ``y_min``, can be kept: kept
        submaps starting further north are let go (the furthest first) until they fit."""
        if n > budget:
            return False
        need = self._cached + n - budget
        k = len(self._by_start)
        while need > 0 and k and self._by_start[k - 1][0] > y_min:
            k -= 1
            need -= len(self._cache[self._by_start[k][1]].points)
        if need > 0:  # those starting further north would not make room: keep them all
            return False
        for _, s in self._by_start[k:]:
            self._cached -= len(self._cache.pop(s).points)
        del self._by_start[k:]
        return True

    def place(self, s: int) -> np.ndarray:
        """Submap ``s``'s finite points (read-only; kept for reuse while there is room, see
        ``CACHE_POINTS``)."""
        return self._entry(s).points

    def between(self, s: int, y_lo: float, y_hi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(points, idx, y)``: submap ``s``'s placed points, the ascending indices of those
        in the strips of y that ``[y_lo, y_hi]`` overlaps — every point with
        ``y_lo <= y <= y_hi`` and a few near it, which the caller sorts out exactly (found
        in the kept strip order, not by a pass over the points) — and their y (the points'
        y column itself, not a copy, when every point is among them)."""
        entry = self._entry(s)
        idx, y = entry.between(y_lo, y_hi)
        return entry.points, idx, y

    def extra(self, s: int, key: object, make: Callable[[], np.ndarray]) -> np.ndarray:
        """A per-submap array a metric keeps beside the placed points while they are kept
        (``make()`` when it is not there yet); :meth:`drop_extras` forgets them."""
        entry = self._entry(s)
        if key not in entry.extras:
            entry.extras[key] = make()
        return entry.extras[key]

    def drop_extras(self, key: object) -> None:
        """Forget every submap's extra ``key``."""
        for entry in self._cache.values():
            entry.extras.pop(key, None)

    def drop_below(self, y: float) -> None:
        """Drop the kept submaps whose points all lie below ``y``: bands are taken from
        south to north, so a band starting at ``y`` and those after it never need them
        (a pass that starts again from the south places them again)."""
        dead = [s for s in self._cache if self.bounds[s, 3] < y]
        for s in dead:
            self._cached -= len(self._cache.pop(s).points)
        if dead:
            self._by_start = [pair for pair in self._by_start if pair[1] in self._cache]

    def forget(self) -> None:
        """Drop the kept placed points."""
        self._cache.clear()
        self._cached = 0
        self._by_start.clear()

    @classmethod
    def from_places(cls, place: Callable[[int], np.ndarray], n_submaps: int,
                    ids: np.ndarray | None = None) -> SubmapCloud:
        """Place every submap once for its count and bounds (``place`` must drop non-finite
        points, as the whole-array metrics do)."""
        counts = np.zeros(n_submaps, dtype=np.int64)
        bounds = np.full((n_submaps, 4), np.nan)
        for s in range(n_submaps):
            pts = place(s)
            counts[s] = len(pts)
            if len(pts):
                bounds[s] = (pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max())
        ids = np.arange(n_submaps, dtype=np.int64) if ids is None else np.asarray(ids, dtype=np.int64)
        return cls(placer=place, counts=counts, bounds=bounds, ids=ids)

    @classmethod
    def from_arrays(cls, points_xyz: np.ndarray, submap_ids: np.ndarray) -> SubmapCloud:
        """The cloud of arrays whose submap ids come in runs (each submap's points
        together, as a run's merged clouds are): for tests and small clouds."""
        pts = np.asarray(points_xyz, dtype=float)
        ids = np.asarray(submap_ids)
        if pts.ndim != 2 or pts.shape[1] != 3 or ids.shape != (len(pts),):
            raise ValueError(f"points (N, 3) and ids (N,) expected, got {pts.shape} and {ids.shape}")
        starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]]) if len(ids) else np.zeros(0, dtype=np.int64)
        ends = np.r_[starts[1:], len(ids)].astype(np.int64)
        run_ids = ids[starts].astype(np.int64)
        if len(np.unique(run_ids)) != len(run_ids):
            raise ValueError("submap ids must come in runs (each submap's points together)")
        parts = [finite_rows(pts[a:b]) for a, b in zip(starts, ends)]
        return cls.from_places(lambda s: parts[s], len(parts), run_ids)

    def __len__(self) -> int:
        return len(self.counts)

    @property
    def n_points(self) -> int:
        return int(self.counts.sum())

    @property
    def offsets(self) -> np.ndarray:
        """(S,) int64: where each submap's points start in the merged cloud."""
        return np.cumsum(self.counts) - self.counts

    def bbox(self) -> tuple[float, float, float, float]:
        """x min, x max, y min, y max of every point (the minimum of the submaps' minima is
        the cloud's minimum, exactly); NaNs for an empty cloud."""
        b = self.bounds[self.counts > 0]
        if len(b) == 0:
            return (np.nan,) * 4
        return float(b[:, 0].min()), float(b[:, 1].max()), float(b[:, 2].min()), float(b[:, 3].max())

    def reaching(self, y_lo: float, y_hi: float) -> np.ndarray:
        """Indices (ascending) of the submaps with a point whose y may lie in [y_lo, y_hi]."""
        b = self.bounds
        with np.errstate(invalid="ignore"):
            hit = (self.counts > 0) & (b[:, 3] >= y_lo) & (b[:, 2] <= y_hi)
        return np.flatnonzero(hit)

    def row_span(self, y0: float, dy: float, rows: int) -> tuple[np.ndarray, np.ndarray]:
        """(S,), (S,): the first and last row of the lattice ``lattice_index(y, y0, dy, rows)``
        that each submap's points can fall in (exact: the index is monotone in y, so the
        rows of a submap's y bounds bracket those of its points); ``rows`` and -1 for a
        submap without points (it reaches no row)."""
        lo = np.full(len(self), rows, dtype=np.int64)
        hi = np.full(len(self), -1, dtype=np.int64)
        ok = self.counts > 0
        lo[ok] = lattice_index(self.bounds[ok, 2], y0, dy, rows)
        hi[ok] = lattice_index(self.bounds[ok, 3], y0, dy, rows)
        return lo, hi

    def gather(self, y_lo: float, y_hi: float,
               select: Callable[[np.ndarray], np.ndarray]) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
        """For each submap reaching [y_lo, y_hi], in order: ``(s, points, rows)`` with
        ``rows`` the ascending indices (within the submap) of the points near [y_lo, y_hi]
        (:meth:`between`: a superset of those inside) that ``select(y of those)``
        flags, and ``points`` the submap's placed points (all of them). Kept submaps wholly
        below ``y_lo`` are dropped first (:meth:`drop_below`)."""
        self.drop_below(y_lo)
        for s in self.reaching(y_lo, y_hi):
            pts, idx, y = self.between(int(s), y_lo, y_hi)
            keep = idx[select(y)]
            if keep.size:
                yield int(s), pts, keep


def lattice_index(v: np.ndarray, v0: float, step: float, n: int) -> np.ndarray:
    """int64 index of each coordinate ``v`` on a lattice of ``n`` steps from ``v0``
    (``⌊(v - v0) / step⌋``, clipped to 0..n-1): the cell row or column of a point. One
    formula for everything that bins or bands points, so they agree on every point."""
    return np.clip(((np.asarray(v) - v0) / step).astype(np.int64), 0, n - 1)


def row_bands(cloud: SubmapCloud, y0: float, dy: float, rows: int,
              band_points: int | None = None) -> list[tuple[int, int]]:
    """Split rows ``0..rows-1`` of a lattice (row ``i`` spans ``y0 + i·dy`` to
    ``y0 + (i+1)·dy``) into consecutive bands ``(r0, r1)`` of about ``band_points``
    points each, estimating each row's points by spreading each submap's count evenly
    over the rows its bounds span (a band is the unit of memory, not of the results:
    any split gives the same numbers; default ``BAND_POINTS``)."""
    band_points = BAND_POINTS if band_points is None else int(band_points)
    if rows <= 0:
        return []
    per_row = np.zeros(rows + 1)
    ok = cloud.counts > 0
    if ok.any():
        lo, hi = (span[ok] for span in cloud.row_span(y0, dy, rows))
        share = cloud.counts[ok] / (hi - lo + 1)
        np.add.at(per_row, lo, share)  # a difference array: + at the first row, - after the last
        np.add.at(per_row, hi + 1, -share)
    return split_rows(np.cumsum(per_row[:rows]), band_points)


def split_rows(per_row: np.ndarray, band_points: int | None = None,
               min_rows: int = 1) -> list[tuple[int, int]]:
    """Consecutive bands ``(r0, r1)`` of the rows ``0..len(per_row)-1``, each closed at the
    first row where its points (``per_row``: each row's points, counted or estimated)
    reach ``band_points`` (default ``BAND_POINTS``) and it spans ``min_rows`` rows."""
    band_points = BAND_POINTS if band_points is None else int(band_points)
    rows = len(per_row)
    if rows <= 0:
        return []
    bands, r0, acc = [], 0, 0.0
    for i in range(rows):
        acc += per_row[i]
        if acc >= band_points and i + 1 - r0 >= min_rows and i + 1 < rows:
            bands.append((r0, i + 1))
            r0, acc = i + 1, 0.0
    bands.append((r0, rows))
    return bands

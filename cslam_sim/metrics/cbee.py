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
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

try:  # a faster k-d tree with the same arithmetic (tree_nearest)
    from pykdtree.kdtree import KDTree as _PyKDTree
except ImportError:  # pragma: no cover - scipy's tree gives the same values
    _PyKDTree = None

from cslam_sim.core.rng import RngStreams
from cslam_sim.metrics import cbee_kernel
from cslam_sim.metrics.consistency import clean_point_inputs

DEFAULT_CELLS = 500
DEFAULT_PER_CELL = 20
DEFAULT_DRAWS = 10
_SEARCH_BOUND_CELLS = 2.0
"""First-pass bound of the nearest-point search, in cells (a speed setting only)."""
COMPILED_MIN_POINTS = 200_000
"""Kept points from which the compiled search is the default: below, the numpy search
takes well under a second and a process need not load numba (~0.15 GB, ~0.5 s)."""
_CHUNK_POINTS = 1 << 18
"""Points per chunk of the layout's per-point arithmetic (its working memory only)."""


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
    shape: tuple[int, int]
    x0: float = 0.0
    y0: float = 0.0
    dx: float = 1.0
    dy: float = 1.0
    """The grid's south-west corner and cell sides (metres)."""

    @property
    def cell_m(self) -> float:
        """The larger side of a cell, metres."""
        return max(self.dx, self.dy)

    @cached_property
    def xyz(self) -> np.ndarray:
        """(K, 3) the kept points in layout order (a copy, made when first asked for: the
        compiled search reads ``points`` through ``keep`` instead)."""
        return self.points.take(self.keep, axis=0)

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
    if int(cells) < 1 or int(per_cell) < 1 or int(draws) < 1:
        raise ValueError("cells, per_cell and draws must be >= 1")
    pts, codes = _clean(points_xyz, submap_ids)
    lay = _layout(pts, codes, int(cells), int(per_cell), rng)
    picks = _pick(lay, int(draws), rng)
    needed = np.zeros(len(lay), dtype=bool)
    needed[picks] = True
    d = nearest_other_submap(lay, needed, backend=search)
    values = _cell_values(lay, d, picks)
    ny, nx = lay.shape
    grid = np.full(ny * nx, np.nan)
    defined = np.isfinite(values)
    if lay.g_cell.size:
        cells_present = lay.g_cell[np.r_[True, lay.g_cell[1:] != lay.g_cell[:-1]]]  # sorted
        grid[cells_present[defined]] = values[defined]
    pos = values[defined & (values > 0)]
    if pos.size:
        err = float(np.sqrt(np.mean(pos * pos)))
    else:
        err = 0.0 if defined.any() else float("nan")
    return CbeeResult(error_m=err, cell_values_m=grid.reshape(ny, nx), x0=lay.x0, y0=lay.y0,
                      cell_dx_m=lay.dx, cell_dy_m=lay.dy)


def _clean(points_xyz: np.ndarray, submap_ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The plane-fit metric's input checks, then submap codes made dense (0..K-1)."""
    pts, ids = clean_point_inputs(points_xyz, submap_ids)
    if ids.size:
        lo, hi = int(ids.min()), int(ids.max())
        if hi - lo < 1_000_000:  # small integer range: no sort needed
            return pts, ids - lo
    codes = np.unique(ids, return_inverse=True)[1].astype(np.int64).ravel()
    return pts, codes


def _layout(
    pts: np.ndarray, codes: np.ndarray, cells: int, per_cell: int, rng: np.random.Generator
) -> _Layout:
    """Grid the points, subsample each (cell, submap) group to ``per_cell`` and sort."""
    if len(pts) == 0:
        e = np.zeros(0, dtype=np.int64)
        return _Layout(np.zeros((0, 3)), e, e, e, e, e, e, e, e, (cells, cells))
    x0, y0 = float(pts[:, 0].min()), float(pts[:, 1].min())
    ext_x = float(pts[:, 0].max()) - x0
    ext_y = float(pts[:, 1].max()) - y0
    dx = ext_x / cells if ext_x > 0 else 1.0
    dy = ext_y / cells if ext_y > 0 else 1.0
    n = len(pts)
    n_sub = int(codes.max()) + 1
    # each point's group (cell, submap) = cell * n_sub + submap, cell = row * cells + col;
    # computed in chunks of points, so only the group numbers take a full-length array
    group = np.empty(n, dtype=np.int64)
    for start in range(0, n, _CHUNK_POINTS):
        sl = slice(start, min(start + _CHUNK_POINTS, n))
        col = np.clip(((pts[sl, 0] - x0) / dx).astype(np.int64), 0, cells - 1)
        row = np.clip(((pts[sl, 1] - y0) / dy).astype(np.int64), 0, cells - 1)
        group[sl] = (row * cells + col) * n_sub + codes[sl]
    # random rank within each group: sort by (group, random key), keep the first per_cell
    # one int64 sort key: group in the high bits, a random 32-bit tie-break below
    tie = rng.integers(0, 1 << 32, n, dtype=np.int64)
    if int(group.max()) < (1 << 31):
        for start in range(0, n, _CHUNK_POINTS):  # the key (group << 32) | tie, in place
            sl = slice(start, min(start + _CHUNK_POINTS, n))
            tie[sl] |= group[sl] << 32
        del group
        key = tie
        order = np.argsort(key)

        def groups_at(idx: np.ndarray) -> np.ndarray:  # the points' groups: their keys' high bits
            return key[idx] >> 32
    else:  # too many (cell, submap) groups for one 63-bit key
        order = np.lexsort((tie, group))

        def groups_at(idx: np.ndarray) -> np.ndarray:
            return group[idx]
    del tie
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
    for k in range(min(per_cell, int(counts.max()))):
        kept[starts[counts > k] + k] = True
    keep = order[kept]  # still sorted by (group, key)
    del order, kept
    if n < (1 << 31):
        keep = keep.astype(np.int32)
    # the kept points' group, cell, row, column and submap follow from their group
    # numbers (group = cell * n_sub + submap, cell = row * cells + col)
    g_kept = groups_at(keep)
    del groups_at
    first_k = np.r_[True, g_kept[1:] != g_kept[:-1]]
    g_start = np.flatnonzero(first_k)
    del first_k
    g_count = np.diff(np.r_[g_start, len(keep)])
    # cells, rows, columns and submap codes as 32-bit integers where they fit (the same
    # values in half the memory)
    small = np.int32 if max(cells * cells, n_sub) < (1 << 31) else np.int64
    cell_k, sub_k = np.divmod(g_kept, n_sub)
    del g_kept
    sub_k = sub_k.astype(small)
    cell_k = cell_k.astype(small)
    row_k, col_k = np.divmod(cell_k, small(cells))
    lay = _Layout(
        points=pts, keep=keep, sub=sub_k, cell=cell_k,
        row=row_k, col=col_k, g_start=g_start, g_count=g_count, g_cell=cell_k[g_start],
        shape=(cells, cells), x0=x0, y0=y0, dx=dx, dy=dy,
    )
    return lay


def nearest_other_submap(lay: _Layout, needed: np.ndarray | None = None,
                         backend: str | None = None) -> np.ndarray:
    """``d(p)`` of the kept points (those flagged in ``needed``; all by default): the
    smallest 3-D distance from ``p`` to a kept point of any other submap in the 3 × 3 cell
    neighbourhood of ``p``'s cell; ``inf`` where there is none (or ``p`` is not needed).

    ``backend`` ``"compiled"`` (the loop of ``cbee_kernel``: the default when numba is
    installed and the layout holds at least ``COMPILED_MIN_POINTS`` points) or ``"numpy"``
    (k-d trees per submap, the reference); both give the same distances bit for bit
    (tested)."""
    k = len(lay)
    if k == 0:
        return np.full(0, np.inf)
    if backend is None:
        backend = "compiled" if k >= COMPILED_MIN_POINTS and cbee_kernel.available() else "numpy"
    if backend == "compiled":
        flags = np.ones(k, dtype=bool) if needed is None else np.asarray(needed, dtype=bool)
        return cbee_kernel.search(lay.points, lay.keep, lay.sub, lay.row, lay.col, flags, lay.g_start,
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


def _pick(lay: _Layout, draws: int, rng: np.random.Generator) -> np.ndarray:
    """(draws, G) kept-point index of one uniformly random kept point per group per draw."""
    n_groups = len(lay.g_start)
    u = rng.random((draws, n_groups))
    return lay.g_start[None, :] + np.minimum((u * lay.g_count[None, :]).astype(np.int64),
                                             lay.g_count[None, :] - 1)


def _cell_values(lay: _Layout, d: np.ndarray, picks: np.ndarray) -> np.ndarray:
    """Mean over the draws of each occupied cell's largest ``d`` over its picked points
    (one per submap); NaN for cells where no submap has another submap in its
    neighbourhood. Returned in the order of the occupied cells (ascending flat index)."""
    if picks.shape[1] == 0:
        return np.zeros(0)
    cell_first = np.flatnonzero(np.r_[True, lay.g_cell[1:] != lay.g_cell[:-1]])
    vals = d[picks]  # (draws, G); inf where undefined
    vals = np.where(np.isfinite(vals), vals, -1.0)
    cell_max = np.maximum.reduceat(vals, cell_first, axis=1)  # (draws, cells)
    defined = cell_max[0] >= 0  # definedness is per group, so equal across draws
    out = np.full(len(cell_first), np.nan)
    out[defined] = cell_max[:, defined].mean(axis=0)
    return out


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


Memo = Callable[[str, Sequence[np.ndarray], dict, Callable[[], float]], float]
"""``memo(name, arrays, params, compute) -> value``: ``compute()`` or a stored equal value."""


def cbee_memo_params(seed: int, stream: str, *, cells: int = DEFAULT_CELLS,
                     per_cell: int = DEFAULT_PER_CELL, draws: int = DEFAULT_DRAWS) -> dict:
    """Everything besides the cloud that a CBEE value depends on: the random stream, the
    parameters, and the source of the code computing it."""
    from cslam_sim.core import rng as rng_module
    from cslam_sim.metrics import consistency as consistency_module

    global _FINGERPRINT
    if _FINGERPRINT is None:
        h = hashlib.blake2b(digest_size=16)
        for mod in (sys.modules[__name__], consistency_module, rng_module):
            h.update(Path(mod.__file__).read_bytes())
        _FINGERPRINT = h.hexdigest()
    return {"seed": int(seed), "stream": stream, "cells": int(cells), "per_cell": int(per_cell),
            "draws": int(draws), "code": _FINGERPRINT}


_FINGERPRINT: str | None = None

"""The consistency-based error's nearest-other-submap search as a compiled loop (numba).

Same definition as ``cbee.nearest_other_submap`` (its pure-numpy path, the tested
reference): for each needed kept point ``p`` of submap ``s``, the smallest 3-D distance to
a kept point of another submap in the 3 × 3 cell neighbourhood of ``p``'s cell. The loop
visits ``p``'s own cell first, then each neighbour cell unless its rectangle lies farther
from ``p`` in x and y than the best distance so far (a lower bound of every 3-D distance
in it, widened by a safety margin far above rounding), so it touches a few dozen points
per query instead of building a tree per submap. Squared distances are summed in axis
order ``(dx² + dy²) + dz²`` and the root taken once, as the k-d trees do: the distances are
the same bit for bit (tested). The loop runs on one thread.

numba is a declared dependency; ``available()`` says whether it is installed, and
``cbee.nearest_other_submap`` falls back to numpy without it. The compiled code is cached
on disk (numba's ``cache=True``), so only a process that finds no cache pays the compile.
"""

from __future__ import annotations

import math

import numpy as np

from cslam_sim.core import compiled

_MARGIN_M = 1e-6
"""Slack on the cell-rectangle bound (metres): a point is never skipped because of rounding
in the cell's edges (coordinates of a few km carry errors ~1e-12 m)."""


_ROW_OFF = np.array([0, -1, -1, -1, 0, 0, 1, 1, 1], dtype=np.int64)
_COL_OFF = np.array([0, -1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
"""The 3 × 3 neighbourhood, the own cell first."""


def available() -> bool:
    """True when numba is installed (the compiled search is used). numba itself is
    imported at the first search: it costs a run ~0.15 GB of memory and ~0.5 s that a
    run without bathymetric scoring need not pay."""
    return compiled.available()


def _search(xyz, sub, row, col, needed, cell_start, g_start, g_count, g_sub,
            nrows, ncols, x0, y0, dx, dy, margin, out):
    """Fill ``out[i]`` for every needed kept point ``i`` (``xyz[i]``, the kept points in
    layout order; ``inf`` where no other submap has a point in its neighbourhood).
    ``cell_start[c]:cell_start[c + 1]`` are cell ``c``'s groups."""
    for i in range(xyz.shape[0]):
        if not needed[i]:
            continue
        px, py, pz = xyz[i, 0], xyz[i, 1], xyz[i, 2]
        s, r, c = sub[i], row[i], col[i]
        best = math.inf
        for k in range(9):  # own cell first: it bounds the others
            a, b = _ROW_OFF[k], _COL_OFF[k]
            rr, cc = r + a, c + b
            if rr < 0 or rr >= nrows or cc < 0 or cc >= ncols:
                continue
            if k:
                gx = 0.0
                if b < 0:
                    gx = px - (x0 + c * dx) - margin
                elif b > 0:
                    gx = (x0 + (c + 1) * dx) - px - margin
                gy = 0.0
                if a < 0:
                    gy = py - (y0 + r * dy) - margin
                elif a > 0:
                    gy = (y0 + (r + 1) * dy) - py - margin
                gx = max(gx, 0.0)
                gy = max(gy, 0.0)
                if gx * gx + gy * gy > best:
                    continue
            q = rr * ncols + cc
            for g in range(cell_start[q], cell_start[q + 1]):
                if g_sub[g] == s:
                    continue
                j0 = g_start[g]
                for j in range(j0, j0 + g_count[g]):
                    ex = xyz[j, 0] - px
                    ey = xyz[j, 1] - py
                    ez = xyz[j, 2] - pz
                    d2 = ex * ex + ey * ey
                    d2 = d2 + ez * ez
                    best = min(best, d2)
        out[i] = math.sqrt(best)


_kernel = compiled.Kernel(_search)


def loaded() -> bool:
    """True once this process has imported numba (this search or another compiled loop,
    ``cslam_sim.core.compiled``): from then on a search of any size costs no load."""
    return compiled.loaded()


def search(pts: np.ndarray, keep: np.ndarray | None, sub: np.ndarray, row: np.ndarray, col: np.ndarray,
           needed: np.ndarray, g_start: np.ndarray, g_count: np.ndarray,
           g_cell: np.ndarray, shape: tuple[int, int], x0: float, y0: float, dx: float,
           dy: float) -> np.ndarray:
    """``d`` of the kept points flagged in ``needed`` (``inf`` elsewhere); the arguments are
    ``cbee``'s layout (the cloud, its kept rows sorted by (cell, submap), their groups) and
    its grid geometry; ``keep`` None: ``pts`` are the kept points, in layout order."""
    nrows, ncols = shape
    cell_start = np.searchsorted(g_cell, np.arange(nrows * ncols + 1)).astype(np.int64)
    g_sub = sub[g_start]
    # the kept points in layout order: a group's points are then contiguous, which the
    # loop reads ~1.5x faster than through ``keep`` (a copy, dropped on return, unless
    # ``pts`` already are them)
    xyz = (np.ascontiguousarray(pts, dtype=np.float64) if keep is None
           else np.asarray(pts, dtype=np.float64).take(keep, axis=0))
    out = np.full(len(xyz), np.inf)
    _kernel(xyz, sub, row, col, needed, cell_start,
              g_start, g_count, g_sub, nrows, ncols, float(x0), float(y0), float(dx), float(dy),
              _MARGIN_M, out)
    return out

"""Distance of mapped points to the true walls (the MSS basin's wall error, docs/mss.md).

A wall is a polyline of centre-line vertices with a thickness (``terrain.walls[]``); a
point's error is its distance to the nearest wall *face*: the distance to the nearest
centre-line segment less half the thickness, in absolute value, clipped at ``clip_m``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def wall_segments(walls: Sequence[Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, 2) segment starts, (S, 2) ends and (S,) half thicknesses of every wall."""
    starts, ends, half = [], [], []
    for w in walls:
        v = np.asarray(w.vertices_m, dtype=float)
        if getattr(w, "closed", True) and len(v) > 2:
            v = np.vstack([v, v[:1]])
        starts.append(v[:-1])
        ends.append(v[1:])
        half.append(np.full(len(v) - 1, 0.5 * float(w.thickness_m)))
    if not starts:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0)
    return np.vstack(starts), np.vstack(ends), np.concatenate(half)


def wall_distance_m(points: np.ndarray, walls: Sequence[Any], clip_m: float = 1.0) -> np.ndarray:
    """(N,) distance of each (N, 2) point to the nearest wall face, clipped at ``clip_m``."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    a, b, half = wall_segments(walls)
    if not len(a) or not len(p):
        return np.full(len(p), float(clip_m))
    ab = b - a
    length2 = np.maximum((ab**2).sum(axis=1), 1e-12)
    best = np.full(len(p), np.inf)
    for s in range(len(a)):
        t = np.clip(((p - a[s]) @ ab[s]) / length2[s], 0.0, 1.0)
        d = np.abs(np.linalg.norm(p - (a[s] + t[:, None] * ab[s]), axis=1) - half[s])
        best = np.minimum(best, d)
    return np.minimum(best, float(clip_m))

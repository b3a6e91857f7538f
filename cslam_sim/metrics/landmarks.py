"""Scoring side-scan landmarks against the true objects (truth side only).

``match_to_truth`` labels each landmark with the true object it lies on (the object whose
footprint is nearest, within ``radius_m`` of it, 2 m by default, or ``None``: a false
detection; ``footprint_distance`` measures to a box's rectangle and to a boulder's or a
standing cylinder's ellipse along the ray from its centre);
``precision_recall`` counts how many landmarks are true and how many of the objects that
could be seen were found. Only scoring code calls these: the detector and the
association never see the objects (docs/sidescan.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cslam_sim.mapping.landmarks import Landmark
from cslam_sim.world.objects import SceneObject


def footprint_distance(objects: Sequence[SceneObject], xy: np.ndarray) -> np.ndarray:
    """(L, K) distance of each point to each object's footprint (0 inside it), m."""
    pos = np.asarray(xy, dtype=float).reshape(-1, 2)
    if not len(objects):
        return np.zeros((len(pos), 0))
    c = np.array([[o.x_m, o.y_m] for o in objects])
    h = np.array([o.heading_rad for o in objects])
    half_l = np.array([0.5 * (o.length_m if np.isfinite(o.length_m) else 2 * o.radius_m) for o in objects])
    half_w = np.array([0.5 * (o.width_m if np.isfinite(o.width_m) else 2 * o.radius_m) for o in objects])
    box = np.array([o.kind == "box" or (o.kind == "cylinder" and o.length_m != o.width_m) for o in objects])
    d = pos[:, None, :] - c[None, :, :]
    u = d[..., 0] * np.cos(h) + d[..., 1] * np.sin(h)
    v = -d[..., 0] * np.sin(h) + d[..., 1] * np.cos(h)
    rect = np.hypot(np.maximum(np.abs(u) - half_l, 0.0), np.maximum(np.abs(v) - half_w, 0.0))
    r = np.hypot(u, v)
    rho = np.hypot(u / np.maximum(half_l, 1e-9), v / np.maximum(half_w, 1e-9))
    ellipse = np.where(rho > 1.0, r * (1.0 - 1.0 / np.maximum(rho, 1e-12)), 0.0)
    return np.where(box[None, :], rect, ellipse)


def match_to_truth(landmarks: Sequence[Landmark], objects: Sequence[SceneObject],
                   radius_m: float = 2.0, xy: np.ndarray | None = None) -> list[int | None]:
    """Index (``SceneObject.index``) of the object each landmark lies on, or ``None``.
    ``xy`` (L, 2): positions to score instead of the landmarks' navigation-frame ones
    (e.g. placed with the true trajectory)."""
    if xy is None and not landmarks:
        return []
    pos = np.array([lm.xy for lm in landmarks]) if xy is None else np.asarray(xy, float).reshape(-1, 2)
    if not objects:
        return [None] * len(pos)
    d = footprint_distance(objects, pos)
    k = np.argmin(d, axis=1)
    return [int(objects[j].index) if d[i, j] <= radius_m else None for i, j in enumerate(k)]


def precision_recall(labels: Sequence[int | None], visible: Sequence[int]) -> tuple[float, float]:
    """(precision, recall) of labelled landmarks against the ``visible`` object indices;
    an empty side gives 1.0."""
    true = [x for x in labels if x is not None]
    precision = len(true) / len(labels) if labels else 1.0
    wanted = set(visible)
    recall = len(wanted & set(true)) / len(wanted) if wanted else 1.0
    return float(precision), float(recall)

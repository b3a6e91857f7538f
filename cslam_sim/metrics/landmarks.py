"""Scoring side-scan landmarks against the true objects (truth side only).

``match_to_truth`` labels each landmark with the true object it lies on (the nearest
object centre within ``radius_m``, 2 m by default, or ``None``: a false detection);
``precision_recall`` counts how many landmarks are true and how many of the objects that
could be seen were found. Only scoring code calls these: the detector and the
association never see the objects (docs/sidescan.md).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cslam_sim.mapping.landmarks import Landmark
from cslam_sim.world.objects import SceneObject


def match_to_truth(landmarks: Sequence[Landmark], objects: Sequence[SceneObject],
                   radius_m: float = 2.0, xy: np.ndarray | None = None) -> list[int | None]:
    """Index (``SceneObject.index``) of the object each landmark lies on, or ``None``.
    ``xy`` (L, 2): positions to score instead of the landmarks' navigation-frame ones
    (e.g. placed with the true trajectory)."""
    if not landmarks:
        return []
    pos = np.array([lm.xy for lm in landmarks]) if xy is None else np.asarray(xy, float)
    if not objects:
        return [None] * len(landmarks)
    centres = np.array([[o.x_m, o.y_m] for o in objects])
    d = np.hypot(*(pos[:, None, :] - centres[None, :, :]).transpose(2, 0, 1))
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

"""Small array helpers shared by the sensors, world, mapping and metrics code."""

from __future__ import annotations

import numpy as np


def finite_rows(a: np.ndarray) -> np.ndarray:
    """The rows of a 2-D array whose values are all finite (``a`` itself, not a copy, when
    every value is: the usual case for millions of soundings, where a masked copy costs
    more than the check)."""
    if np.isfinite(a).all():
        return a
    return a[np.isfinite(a).all(axis=1)]


def small_index(values: np.ndarray) -> np.ndarray:
    """Floats as ``intp`` indices, truncated toward zero: ``values.astype(np.intp)`` for
    values within the int32 range (through int32, which numpy converts floats to about
    twice as fast as to int64)."""
    return values.astype(np.int32).astype(np.intp)

"""Small array helpers shared by the mapping and metrics code."""

from __future__ import annotations

import numpy as np


def finite_rows(a: np.ndarray) -> np.ndarray:
    """The rows of a 2-D array whose values are all finite (``a`` itself, not a copy, when
    every value is: the usual case for millions of soundings, where a masked copy costs
    more than the check)."""
    if np.isfinite(a).all():
        return a
    return a[np.isfinite(a).all(axis=1)]

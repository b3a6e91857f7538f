"""Ground truth kept beside the products, never inside them.

A product builder records the true anchor pose and the true-pose points of each product it
closes in a :class:`TruthTable` keyed like the product (``(vehicle, index)``, as the
submap store keys a mission's products). Only scoring and the experiment hooks read it, so
nothing the server computes can use truth by accident.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ProductTruth:
    """Ground truth of one closed product (scoring only)."""

    anchor_true: np.ndarray
    """(3,) true pose of the product's anchor."""
    points_true_world: np.ndarray
    """(N, 3) the product's points placed with the true poses (float32)."""


class TruthTable:
    """Side table of ground truth, keyed like the products: ``(vehicle, index)``."""

    def __init__(self) -> None:
        self._rows: dict[tuple[str, int], ProductTruth] = {}

    def record(self, key: tuple[str, int], truth: ProductTruth) -> None:
        self._rows[key] = truth

    def __getitem__(self, key: tuple[str, int]) -> ProductTruth:
        return self._rows[key]

    def get(self, key: tuple[str, int]) -> ProductTruth | None:
        return self._rows.get(key)

    def __contains__(self, key: object) -> bool:
        return key in self._rows

    def __len__(self) -> int:
        return len(self._rows)

    def items(self):  # noqa: ANN201 - a view of (key, ProductTruth) pairs
        return self._rows.items()

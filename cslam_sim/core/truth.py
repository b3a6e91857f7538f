"""Ground truth kept beside the products, never inside them.

A product builder records the truth of each product it closes — the true pose of its
anchor, and whatever else the product's scoring needs (the true-pose points of a submap,
the objects a landmark lies on, the true pose of each scan-line) — in a
:class:`TruthTable` keyed like the product: ``(vehicle, product kind, index)``, as the
submap store keys a mission's products. Two products of one vehicle (a submap and a
landmark list, say) therefore never collide. Only scoring and the experiment hooks read
the table, so nothing the server computes can use truth by accident.
"""

from __future__ import annotations

from collections.abc import ItemsView, Iterator
from dataclasses import dataclass, field

import numpy as np

from cslam_sim.core.product import ProductKey
from cslam_sim.core.spill import SpilledArray

__all__ = ["ProductKey", "ProductTruth", "TruthTable"]



@dataclass(frozen=True)
class ProductTruth:
    """Ground truth of one closed product (scoring only)."""

    anchor_true: np.ndarray
    """(3,) true pose of the product's anchor."""
    points_true_world: np.ndarray | SpilledArray | None = None
    """(N, 3) the product's points placed with the true poses (float32), for the products
    that hold points (a submap); a handle when its builder spilled them
    (``cslam_sim.core.spill``: ``np.asarray`` reads them, a fresh copy each time)."""
    extra: dict = field(default_factory=dict)
    """Product-specific truth for its own scoring (arrays or plain values)."""


class TruthTable:
    """Side table of ground truth, keyed like the products: ``(vehicle, product, index)``."""

    def __init__(self) -> None:
        self._rows: dict[ProductKey, ProductTruth] = {}

    def record(self, key: ProductKey, truth: ProductTruth) -> None:
        self._rows[_key(key)] = truth

    def __getitem__(self, key: ProductKey) -> ProductTruth:
        return self._rows[_key(key)]

    def get(self, key: ProductKey) -> ProductTruth | None:
        return self._rows.get(_key(key))

    def __contains__(self, key: object) -> bool:
        try:
            return _key(key) in self._rows  # type: ignore[arg-type]
        except (TypeError, ValueError):
            return False

    def __len__(self) -> int:
        return len(self._rows)

    def items(self) -> ItemsView[ProductKey, ProductTruth]:
        return self._rows.items()

    def of_product(self, product: str) -> Iterator[tuple[ProductKey, ProductTruth]]:
        """The rows of one product kind, in the order they were recorded."""
        return ((k, v) for k, v in self._rows.items() if k[1] == product)


def _key(key: ProductKey) -> ProductKey:
    vehicle, product, index = key
    return (str(vehicle), str(product), int(index))

"""What crosses the spine between a vehicle's product builder and everything after it.

Every closed product — a bathymetric submap, a side-scan landmark list, an MSS scan —
names its kind (``product``, the ``PRODUCTS`` registry key), the vehicle that made it and
its index among that vehicle's products of the kind. Those three are its key
(``ProductKey``) in the truth side table, the submap store and ``packets.csv``; the rest
of a product is its kind's business (docs/architecture.md, "The product path").
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

ProductKey = tuple[str, str, int]
"""``(vehicle, product kind, index)``: what names one closed product everywhere."""


@runtime_checkable
class Product(Protocol):
    """A closed product as the engine publishes it."""

    product: str
    """Its kind: the ``PRODUCTS`` registry key (``bathy``, ...)."""
    vehicle: str
    """The vehicle that made it."""
    index: int
    """Its index among that vehicle's products of this kind, from 0."""


def product_key(p: Product) -> ProductKey:
    """``(vehicle, product, index)`` of a closed product."""
    return (str(p.vehicle), str(p.product), int(p.index))

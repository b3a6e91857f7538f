"""Products as plug-ins (``PRODUCTS`` registry): what vehicles build from their sensors'
measurements and the path each kind takes. Importing this package registers every built-in
kind (``bathy``; the side-scan's ``landmarks`` and ``waterfall``)."""

from cslam_sim.mapping.products import bathy  # noqa: F401  (registers "bathy")
from cslam_sim.mapping.products import sidescan  # noqa: F401  (registers "landmarks", "waterfall")
from cslam_sim.mapping.products.base import (
    PRODUCTS,
    BuildContext,
    IngestView,
    MessageContext,
    ProductBuilder,
    ProductKind,
    Received,
    kind_of_wire_id,
)

__all__ = ["PRODUCTS", "BuildContext", "IngestView", "MessageContext", "ProductBuilder", "ProductKind",
           "Received", "kind_of_wire_id"]

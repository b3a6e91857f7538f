"""The product plug-in family: what a vehicle builds from its sensors' measurements, and
the whole path each kind of product takes (docs/architecture.md, "The product path").

A product (a bathymetric submap; side-scan landmarks, waterfalls and mosaics; MSS scans)
accumulates measurements projected with the vehicle's DR pose and **closes by its own
rule** (ping count, information content, a straight pass, a full scan). Its kind declares,
beside its builder, where it goes:

- **over the modem** to the server: its message (``encode`` on the vehicle — with the
  scenario's codec when the kind carries a grid, its own compact encoding otherwise —
  and ``decode`` on the server; both start with the navigation header of
  :mod:`cslam_sim.mapping.products.navheader`, whose first byte carries the kind's
  ``wire_id``), ``own`` (the server vehicle's own product, handed over uncompressed), and
  its ``ingest``: the nodes and factors it adds to the server's graph and what it stores,
  through the narrow :class:`IngestView`. An optional ``after_optimize`` hook runs after
  every optimisation of that server (for products that re-render, like MSS scans);
- or **on board only** (``onboard_only``: a side-scan waterfall or mosaic that never
  crosses the channel).

How a kind is scored and which files it writes in a run folder are registered at the
experiments floor under the same name (``cslam_sim.experiments.run.products``), since
scoring reads ground truth. Nothing downstream tests a product's type or imports one
kind's functions by name: the engine, the clients and the server dispatch through
``PRODUCTS``.

Truth never enters a product: a builder writes the truth of what it closes into the
:class:`~cslam_sim.core.truth.TruthTable` it is given, keyed ``(vehicle, product,
index)``, which only scoring reads.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar

import numpy as np

from cslam_sim.core.product import Product, ProductKey, product_key
from cslam_sim.core.registry import Registry
from cslam_sim.core.spill import SpillFile
from cslam_sim.core.truth import ProductTruth, TruthTable
from cslam_sim.mapping.products.navheader import NavHeader

if TYPE_CHECKING:
    from cslam_sim.core.grid import Grid
    from cslam_sim.mapping.store.base import StoredSubmap
    from cslam_sim.mapping.submaps import SubmapConfig
    from cslam_sim.world.dr import DrConfig

__all__ = ["PRODUCTS", "BuildContext", "IngestView", "MessageContext", "Product", "ProductBuilder",
           "ProductKey", "ProductKind", "ProductTruth", "Received", "TruthTable", "product_key"]

M = TypeVar("M", contravariant=True)
"""A sensor's measurement type (e.g. the MBES's ``MbesPing``)."""
P = TypeVar("P", covariant=True)
"""A product type (e.g. ``Submap``)."""

NodeLabel = Any
"""A pose-graph node label (``cslam_sim.slam.backend.NodeLabel``: ``(vehicle, n)``)."""


class ProductBuilder(Protocol, Generic[M, P]):
    """Accumulates one vehicle's measurements of one sensor and closes products."""

    def add(self, t_s: float, dr_pose: np.ndarray, true_pose: np.ndarray, dr_cov: np.ndarray,
            measurement: M, dt_s: float) -> P | None:
        """Add one measurement; returns a closed product when the closing rule fires."""
        ...

    def finish(self, final: bool = False) -> P | None:
        """Close what is accumulated (``final``: at mission end, if worth keeping)."""
        ...


@dataclass(frozen=True)
class BuildContext:
    """What a builder is made from: the vehicle, its sensor's parameters, the sections of
    the scenario products read, the truth table it records into and the mission's spill
    file, if any (where a builder may write the big arrays of what it closes, read back
    only for scoring: ``cslam_sim.core.spill``)."""

    vehicle: str
    sensor: Any
    """The sensor's parameter model (``vehicles[].sensors[]``: a ``PluginConfig``)."""
    submaps: SubmapConfig
    """The scenario's ``submaps`` section."""
    dr: DrConfig
    """The vehicle's dead-reckoning parameters."""
    truth: TruthTable
    spill: SpillFile | None = None


@dataclass(frozen=True)
class MessageContext:
    """What coding a message needs: the scenario's codec (``None`` for a kind that takes
    none) and its context, and the sending vehicle's index in the scenario."""

    codec: Any
    ctx: Any
    vehicle_index: int = 0


@dataclass(frozen=True)
class Received:
    """A product as the server gets it: the navigation header, the bytes that crossed the
    channel after it (``None`` for the server vehicle's own product) and the decoded
    content (a ``Grid`` for a bathymetric submap; the kind's own type otherwise)."""

    nav: NavHeader
    payload: bytes | None
    content: Any


class IngestView(Protocol):
    """The narrow view of a server that a product kind's ``ingest`` and ``after_optimize``
    work through: its graph's nodes and factors, its map of grid products, its store."""

    mission: str
    """This mission's name in the store."""
    codec_label: str
    """Label of the scenario codec (what the store records for a coded payload)."""
    t_s: float
    """Simulated time of the delivery being ingested."""

    def add_anchor(self, vehicle: str, product: str, index: int, nav: NavHeader) -> int | None:
        """A pose node for the product's anchor in its vehicle's chain (odometry from the
        vehicle's previous anchor, any product); its node number, or ``None`` when the
        product was ingested already (a broadcast echo)."""
        ...

    def estimate(self, vehicle: str, product: str, index: int) -> np.ndarray:
        """Current estimate of an ingested product's anchor (DR until first optimised)."""
        ...

    def hold_grid(self, vehicle: str, index: int, node: int, grid: Grid, nav: NavHeader) -> Any:
        """Hold a grid product in the server's map (the front-ends close loops on it)."""
        ...

    def close_loops(self, entry: Any) -> dict[int, float] | None:
        """Try the front-end's candidates for a held grid, add the accepted loop closures
        and optimise if any was; the grid's BoW histogram."""
        ...

    def add_landmark(self, xy_world: np.ndarray) -> int:
        """A new ``Point2`` landmark node at ``xy_world``; its id."""
        ...

    def add_landmark_observation(self, node: NodeLabel, landmark: int, xy: np.ndarray, cov: np.ndarray,
                                 known_inlier: bool = False) -> int:
        """Landmark ``landmark`` seen at ``xy`` in the body frame of pose ``node``."""
        ...

    def add_scanline(self, vehicle: str, index: int, initial: np.ndarray) -> NodeLabel:
        """A scan-line pose node of ``vehicle``."""
        ...

    def add_between(self, a: NodeLabel, b: NodeLabel, delta: np.ndarray, cov: np.ndarray,
                    known_inlier: bool = True, replaces: int | None = None) -> int:
        """A between factor ``between(a, b) ≈ delta`` on any two pose nodes; ``replaces``:
        the id an earlier call returned, whose factor this one replaces (same id)."""
        ...

    def sibling(self, name: str) -> IngestView:
        """Another view over the same vehicles and back-end with its own empty graph (one
        per name): a kind comparing methods on the same data runs each in its own."""
        ...

    def node(self, vehicle: str, index: int) -> NodeLabel:
        """The label of anchor node ``index`` of ``vehicle``."""
        ...

    def pose(self, node: NodeLabel) -> np.ndarray:
        """The graph's current estimate of a pose node."""
        ...

    def poses(self, nodes: Sequence[NodeLabel]) -> np.ndarray:
        """(n, 3) the graph's current estimates of pose nodes, in their order."""
        ...

    def landmark(self, landmark: int) -> np.ndarray:
        """The graph's current estimate of a landmark."""
        ...

    def optimize(self) -> None:
        """Solve the graph now (the after-optimisation hooks run after it)."""
        ...

    def put_product(self, sm: StoredSubmap) -> None:
        """Keep the product in the server's store (one transaction)."""
        ...

    def state(self, product: str) -> dict:
        """The kind's own memory on this server (what it holds between deliveries)."""
        ...


@dataclass(frozen=True)
class ProductKind:
    """A registered product kind: how it is built and the path it takes."""

    name: str
    builder: Callable[[BuildContext], ProductBuilder]
    """``builder(ctx) -> ProductBuilder`` for one vehicle's sensor."""
    codec_inputs: tuple[str, ...] = ()
    """What a codec must take to carry this kind (a codec class's ``input_kind``, ``"grid"``
    when it declares none): ``("grid",)`` for a depth grid; ``()`` for a kind that carries
    its own compact encoding and ignores the scenario's codec."""
    onboard_only: bool = False
    """Never crosses the channel (waterfalls, mosaics): no message, no ingest."""
    wire_id: int | None = None
    """The kind's code in the navigation header's first byte (0–15; ``bathy`` is 0)."""
    encode: Callable[[Any, MessageContext], bytes] | None = None
    """``encode(product, ctx) -> bytes``: exactly what the modem sends."""
    decode: Callable[[bytes, MessageContext], Received] | None = None
    """``decode(message, ctx) -> Received``; ``DecodeError`` on bad bytes."""
    own: Callable[[Any, int], Received] | None = None
    """``own(product, vehicle_index) -> Received``: the server vehicle's own product,
    uncompressed, for the same ingest."""
    ingest: Callable[[Received, str, IngestView], None] | None = None
    """``ingest(received, vehicle, view)``: the nodes, factors and store rows it adds."""
    after_optimize: Callable[[IngestView], None] | None = None
    """Called after each optimisation of a server that ingested this kind."""
    link_priority: int = 0
    """Its messages' priority on the sender's link (``Network.send``): a kind whose small
    messages matter for navigation goes ahead of queued bulk maps; 0 keeps the order."""
    node_offset: int = 0
    """The kind's anchor nodes are numbered ``node_offset + index + 1`` in their vehicle's
    chain (so kinds never share a node; ``bathy`` keeps ``index + 1``)."""
    metadata: dict = field(default_factory=dict)
    """Free-form notes (docs)."""

    def check(self) -> None:
        """``ValueError`` naming the kind when its declaration is incomplete."""
        name = self.name
        if self.onboard_only:
            if self.ingest is not None or self.encode is not None:
                raise ValueError(f"product kind {name!r} is onboard_only but declares a message or an ingest")
            return
        if self.ingest is None:
            raise ValueError(f"product kind {name!r} declares neither an ingest nor onboard_only")
        missing = [f for f in ("encode", "decode", "own") if getattr(self, f) is None]
        if missing:
            raise ValueError(f"product kind {name!r} goes to the server but declares no {', '.join(missing)}")
        if self.wire_id is None or not 0 <= self.wire_id <= 15:
            raise ValueError(f"product kind {name!r} needs a wire_id in 0-15 for the navigation header")


PRODUCTS: Registry[ProductKind] = Registry("product")
"""Product kinds keyed by name (``bathy``); ``PRODUCTS.get(kind)`` is a ``ProductKind``."""


def kind_of_wire_id(wire_id: int) -> ProductKind | None:
    """The registered kind whose messages carry ``wire_id``, or ``None``."""
    for name in PRODUCTS.kinds():
        kind = PRODUCTS.get(name)
        if kind.wire_id == wire_id and not kind.onboard_only:
            return kind
    return None

"""The bathymetric submap product (the ``bathy`` kind): MBES pings → ``Submap``, and its
path to the server.

Closing rule and gridding: :mod:`cslam_sim.mapping.submaps` (ping count or the Roman &
Singh criteria; IDW grid at ``submaps.resolution_m``). What crosses the network: the
44-byte navigation header (:mod:`cslam_sim.mapping.products.navheader`, product type 0)
followed by the scenario codec's bytes for the submap's depth grid. On the server the
submap becomes an anchor node in its vehicle's chain and a grid in the server's map,
against which the front-end closes loops; it is stored with its payload and BoW histogram.
"""

from __future__ import annotations

from cslam_sim.core.submap import Submap
from cslam_sim.mapping.products.base import (
    PRODUCTS,
    BuildContext,
    IngestView,
    MessageContext,
    ProductKind,
    Received,
)
from cslam_sim.mapping.products.navheader import NavHeader, pack_nav, unpack_nav
from cslam_sim.mapping.store.base import StoredSubmap
from cslam_sim.mapping.submaps import SubmapBuilder

WIRE_ID = 0
"""The product type of a submap message (its first byte is the header version alone)."""


def build_bathy(ctx: BuildContext) -> SubmapBuilder:
    """A submap builder for one vehicle's MBES pings (its soundings spilled to the
    mission's spill file, if it has one)."""
    return SubmapBuilder(ctx.vehicle, ctx.submaps, ctx.dr.noise_level, ctx.truth, ctx.spill)


def _nav(sm: Submap, vehicle_index: int) -> NavHeader:
    return NavHeader(WIRE_ID, vehicle_index, sm.index, float(sm.ping_times_s[sm.anchor_ping]),
                     sm.anchor_dr, sm.anchor_cov)


def encode_message(sm: Submap, ctx: MessageContext) -> bytes:
    """Navigation header + codec bytes of the submap's grid: exactly what is sent."""
    nav = _nav(sm, ctx.vehicle_index)
    return (pack_nav(WIRE_ID, nav.vehicle_index, nav.index, nav.t_anchor_s, nav.anchor_dr, nav.anchor_cov)
            + ctx.codec.encode(sm.grid, ctx.ctx))


def decode_message(message: bytes, ctx: MessageContext) -> Received:
    """The header, the codec payload and the decoded grid; ``DecodeError`` on bad bytes."""
    nav, payload = unpack_nav(message)
    return Received(nav, payload, ctx.codec.decode(payload, ctx.ctx))


def own_submap(sm: Submap, vehicle_index: int) -> Received:
    """The server vehicle's own submap: its exact header values and grid, uncompressed."""
    return Received(_nav(sm, vehicle_index), None, sm.grid)


def ingest_submap(rx: Received, vehicle: str, view: IngestView) -> None:
    """An anchor node with odometry from the vehicle's previous product, the grid in the
    server's map, the front-end's loop closures against it, and the store row."""
    nav = rx.nav
    node = view.add_anchor(vehicle, "bathy", nav.index, nav)
    if node is None:  # a duplicate (e.g. broadcast echo): ignore
        return
    entry = view.hold_grid(vehicle, nav.index, node, rx.content, nav)
    bow = view.close_loops(entry)
    view.put_product(StoredSubmap(
        mission=view.mission, vehicle=vehicle, idx=nav.index, product="bathy",
        codec="raw" if rx.payload is None else view.codec_label, payload=rx.payload, grid=rx.content,
        t_anchor_s=float(nav.t_anchor_s), anchor_dr=entry.anchor_dr, anchor_dr_cov=entry.anchor_cov,
        anchor=view.estimate(vehicle, "bathy", nav.index), anchor_cov=entry.anchor_cov, bow=bow,
        extra={"node": node}))


BATHY = PRODUCTS.register("bathy")(ProductKind(
    name="bathy", builder=build_bathy, codec_inputs=("grid",), wire_id=WIRE_ID,
    encode=encode_message, decode=decode_message, own=own_submap, ingest=ingest_submap))

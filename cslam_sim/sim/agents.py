"""Clients and the whole CSLAM pipeline of a mission (docs/architecture.md).

Each vehicle's ``Client`` takes the products its vehicle closes and dispatches them by
their kind (``PRODUCTS``): a kind that stays on board is left there; any other is coded
into its network message by its kind (for a submap: navigation header + the scenario
codec's bytes; a kind without a grid brings its own encoding) and queued on the modem for
the server (or broadcast). The server vehicle hands its own products to its server
uncompressed, through the same ingest: only what crosses the channel is coded. The server
processes a message at the simulated time the network rebuilt it.

Wall-clock costs are charged to the ping during which they happen, for the real-time
ratio: encoding to the client's ping that closed the submap, server processing to the
server vehicle's ping at the delivery time.

Nothing here reads ground truth: truth-scored reporting lives in ``experiments/``.
"""

from __future__ import annotations

import hashlib
import time
import warnings
from collections import defaultdict
from collections.abc import Callable

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec, codec_label
from cslam_sim.comms import Network
from cslam_sim.core.product import Product
from cslam_sim.mapping.bow import vocabulary_sha256
from cslam_sim.mapping.products import PRODUCTS, MessageContext
from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES
from cslam_sim.mapping.store import (
    META_BOW_VOCABULARY,
    META_MISSION,
    META_TERRAIN,
    MemoryStore,
    SubmapStore,
)
from cslam_sim.sim.engine import Mission
from cslam_sim.slam.server import ClosureHook, Server


def terrain_sha256(mission: Mission) -> str:
    """Identity of the mission's seabed: SHA-256 of its true depth grid and georeferencing."""
    g = mission.terrain.grid
    h = hashlib.sha256(np.ascontiguousarray(g.z).tobytes())
    h.update(repr((g.x0, g.y0, g.resolution_m, g.z.shape)).encode())
    return h.hexdigest()


def warn_if_other_seabed(prior_seabeds: dict[str, str | None], ours: str) -> None:
    """Warn when a prior map (path -> the seabed hash it recorded) was made over another
    seabed than ``ours`` (a synthetic terrain is drawn from the scenario seed unless
    ``terrain.seed`` is fixed)."""
    for path, theirs in prior_seabeds.items():
        if theirs is not None and theirs != ours:
            warnings.warn(f"server.prior_map: {path} was made over another seabed than this mission's "
                          "(fix terrain.seed in both missions to survey the same synthetic seabed)", stacklevel=2)


def mission_id(name: str, seed: int) -> str:
    """A mission's name in the submap store: the scenario's name and seed."""
    return f"{name}/seed{seed}"


class Client:
    """One vehicle's product sender."""

    def __init__(self, pipeline: CslamPipeline, name: str, index: int) -> None:
        self.pipeline = pipeline
        self.name = name
        self.index = index
        self.ctx = CodecContext()
        self.bytes_sent: list[tuple[str, int]] = []
        """``(product kind, message bytes)`` of every message offered."""

    def on_product(self, product: Product) -> None:
        if product.vehicle != self.name:
            return
        kind = PRODUCTS.get(product.product)
        if kind.onboard_only:
            return  # stays on the vehicle
        p = self.pipeline
        if self.name in p.servers:
            # a vehicle fuses its own products uncompressed: only what crosses the channel is coded
            p.charge(self.name, p.servers[self.name].receive_own(product, self.index, float(p.mission.env.now)),
                     "server")
        if self.name != p.server_name or p.each_vehicle_slam:
            w0 = time.perf_counter()
            message = kind.encode(product, MessageContext(p.codec if kind.codec_inputs else None, self.ctx,
                                                          self.index))
            p.charge(self.name, time.perf_counter() - w0, "encode")
            self.bytes_sent.append((kind.name, len(message)))
            broadcast = p.scenario.server.broadcast or p.each_vehicle_slam
            dst = None if broadcast else p.server_name
            p.network.send(self.name, dst, message, kind="data", droppable_map=True,
                           tag=(kind.name, int(product.index)), priority=kind.link_priority)


class CslamPipeline:
    """Clients + network + server(s) attached to a ``Mission``.

    ``closure_hook_for(owner)`` gives the optional hook of the server ``owner`` runs (an
    experiment's, e.g. false loop closures); ``servers`` maps each fusing vehicle to its
    server (the server vehicle's, plus every vehicle's own with ``each_vehicle_slam``).
    ``store`` is the server vehicle's submap store (default: in memory); the others'
    solutions keep theirs in memory."""

    def __init__(self, mission: Mission,
                 closure_hook_for: Callable[[str], ClosureHook | None] | None = None,
                 store: SubmapStore | None = None) -> None:
        self.mission = mission
        sc = mission.scenario
        self.scenario = sc
        self.mission_id = mission_id(sc.name, sc.seed)
        """This mission's name in the submap store."""
        self.server_name = sc.server_vehicle
        self.codec = build_codec(sc.codec)
        self.codec_label = codec_label(sc.codec)
        self.store = store if store is not None else MemoryStore()
        seabed = terrain_sha256(mission)
        self.store.set_meta(META_BOW_VOCABULARY, vocabulary_sha256())
        self.store.set_meta(META_MISSION, self.mission_id)
        self.store.set_meta(META_TERRAIN, seabed)
        names = mission.vehicle_names
        self.network = Network(mission.env, sc.comms, names, mission.position, mission.streams.get)
        self.each_vehicle_slam = sc.server.each_vehicle_slam
        owners = [self.server_name] + ([n for n in names if n != self.server_name] if self.each_vehicle_slam else [])
        self.servers: dict[str, Server] = {
            owner: self._make_server(owner, closure_hook_for(owner) if closure_hook_for else None,
                                     self.store if owner == self.server_name else MemoryStore())
            for owner in owners}
        self.server = self.servers[self.server_name]
        warn_if_other_seabed(self.server.prior_seabeds, seabed)
        self.clients = {n: Client(self, n, k) for k, n in enumerate(names)}
        self._charges: dict[str, list[tuple[float, float]]] = defaultdict(list)
        self.stage = {"encode": 0.0, "server": 0.0}
        for c in self.clients.values():
            mission.product_events.subscribe(c.on_product)
        for n in self.servers:
            self.network.subscribe(n, lambda d, n=n: self.deliver(n, d.payload))

    def _make_server(self, owner: str, hook: ClosureHook | None, store: SubmapStore) -> Server:
        m = self.mission
        names = m.vehicle_names
        return Server(self.scenario.server, self.codec, names,
                      {n: m.tracks[n].dr[0] for n in names}, {n: float(m.tracks[n].t_s[0]) for n in names},
                      {v.name: v.dr.noise_level for v in self.scenario.vehicles}, m.streams, owner=owner,
                      closure_hook=hook, store=store, mission=self.mission_id, codec_label=self.codec_label)

    # -- bookkeeping -------------------------------------------------------------------
    def charge(self, vehicle: str, wall_s: float, stage: str) -> None:
        self._charges[vehicle].append((float(self.mission.env.now), wall_s))
        self.stage[stage] += wall_s

    def deliver(self, vehicle: str, message: bytes) -> None:
        """Hand a product message to ``vehicle``'s SLAM solution (the server's, or its own)."""
        wall = self.servers[vehicle].receive_message(message, float(self.mission.env.now))
        self.charge(vehicle, wall, "server")

    # -- Pipeline interface --------------------------------------------------------------
    def finalize(self) -> None:
        """The end of the mission's solves and the server's final store update; their wall
        time counts in the server's back-end stage."""
        for srv in self.servers.values():
            last = srv.graph.last_result
            if srv.graph.loop_closures() or (last is not None and last.cheap):
                w0 = time.perf_counter()
                srv.optimize(final=True)  # a bounded schedule's final full GNC
                self._count_backend(srv, time.perf_counter() - w0)
        w0 = time.perf_counter()
        self.server.finish()
        self._count_backend(self.server, time.perf_counter() - w0)

    def _count_backend(self, srv: Server, wall_s: float) -> None:
        srv.wall["backend"] += wall_s
        self.stage["server"] += wall_s

    def anchor_estimates(self) -> dict[tuple[str, int], np.ndarray]:
        return self.server.anchor_estimates()

    def trajectory_estimates(self, owner: str | None = None) -> dict[str, np.ndarray]:
        """Every vehicle's estimated DR-step poses by the server of ``owner`` (default: the
        server vehicle's)."""
        srv = self.servers[owner or self.server_name]
        return {name: srv.trajectory(name, tr.t_s, tr.dr, tr.dr[0], float(tr.t_s[0]))
                for name, tr in self.mission.tracks.items()}

    def packet_rows(self) -> list[dict]:
        return self.network.packet_rows()

    def packet_metrics(self) -> dict:
        out = dict(self.network.summary())
        sent = [s for c in self.clients.values() for s in c.bytes_sent]
        grid_sizes = [n for kind, n in sent if PRODUCTS.get(kind).codec_inputs]
        out["submap_message_bytes_mean"] = float(np.mean(grid_sizes)) if grid_sizes else None
        out["nav_header_bytes"] = NAV_HEADER_BYTES
        out["submaps_fused"] = len(self.server.own_entries())
        by_kind: dict[str, list[int]] = {}
        for kind, n in sent:
            by_kind.setdefault(kind, []).append(n)
        out["message_bytes_mean_by_product"] = {k: float(np.mean(v)) for k, v in sorted(by_kind.items())}
        out["undecodable"] = self.server.decode_failures
        if self.server.discarded:
            out["discarded_by_product"] = dict(sorted(self.server.discarded.items()))
        return out

    def ping_extra_wall(self) -> dict[str, np.ndarray]:
        out = {}
        for name, charges in self._charges.items():
            t = np.asarray(self.mission.pings[name].t_s)
            extra = np.zeros(len(t))
            if len(t) == 0:  # a vehicle without sensors (a server that only listens)
                out[name] = extra
                continue
            for t_c, w in charges:
                k = min(int(np.searchsorted(t, t_c - 1e-9)), len(t) - 1)
                extra[k] += w
            out[name] = extra
        return out

    def stage_wall_s(self) -> dict[str, float]:
        return {**self.stage, **{f"server_{k}": v for k, v in self.server.wall.items()}}

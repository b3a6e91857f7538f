"""The server vehicle (ID(O) paper §VII, Fig. 7; docs/backend.md, docs/registration.md).

Every product reaches the server one way: a message rebuilt by the network from a
client's bytes is decoded by its product kind (the navigation header's first byte names
the kind; ``PRODUCTS``), the server vehicle's own products are handed over uncompressed
(:meth:`Server.receive_own`), and both go through the kind's ``ingest``, which works
through the :class:`Server`'s narrow ``IngestView`` (``mapping.products.base``): a pose
node for the product's anchor in its vehicle's chain, with odometry from that vehicle's
previous *received* product (``DR_j ⊖ DR_i`` from the navigation headers, covariance from
the DR model over the elapsed interval); for a grid product (a bathymetric submap) the
grid in the server's map, the front-end's candidates registered and verified, accepted
loop closures added and the graph re-optimised with GNC-TLS; landmark and scan-line nodes
and their factors for the products that have them; and the store row. Node 0 of every
vehicle is its known initial pose (GNSS at the surface), with a tight prior. A message
whose product kind is unknown, or whose bytes do not decode, is counted (``undecodable``)
and dropped with a warning — never decoded as another kind.

The server sees only bytes and navigation headers — never the mission or its truth. The
front-end gets a narrow :class:`~cslam_sim.slam.loop_closure.FrontendView`; experiments
may pass a ``closure_hook`` that sees each accepted loop closure before the back-end (the
false-closure robustness runs use it).
"""

from __future__ import annotations

import bisect
import contextlib
import time
import warnings
from collections import OrderedDict
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.core import se2
from cslam_sim.core.product import ProductKey
from cslam_sim.core.rng import RngStreams
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.products import PRODUCTS, MessageContext, Received, kind_of_wire_id
from cslam_sim.mapping.products.navheader import NavHeader, product_type_of
from cslam_sim.mapping.store import Constraint, MemoryStore, StoredSubmap, SubmapStore
from cslam_sim.slam.backend import PoseGraph
from cslam_sim.slam.config import ServerConfig
from cslam_sim.slam.estimate_log import EstimateLog
from cslam_sim.slam.loop_closure import Attempt, FrontendView, MapEntry, make_frontend
from cslam_sim.slam.prior_map import PRIOR_KEY_CHARS, PriorMap, prior_map_paths, read_prior_maps
from cslam_sim.slam.trajectory import interpolate_trajectory
from cslam_sim.slam.verify import relative_pose_covariance
from cslam_sim.world.dr import relative_dr_covariance


@dataclass(frozen=True)
class Anchor:
    """A product's anchor node in its vehicle's chain, from its navigation header."""

    node: int
    t_anchor_s: float
    anchor_dr: np.ndarray
    anchor_cov: np.ndarray


PRIOR_COV = np.diag([0.5**2, 0.5**2, np.deg2rad(0.5) ** 2])
"""Initial pose prior: GNSS fix and compass at the surface."""
KEY_CHARS = "abcdefghijklmnopqrstuvwxyz"
ESTIMATE_MOVED_M = 0.01
"""An anchor whose optimised position moved less than this (and its yaw less than
``ESTIMATE_MOVED_RAD``) since its last ``estimate_rows`` entry gets no new row."""
ESTIMATE_MOVED_RAD = 1e-4
_NEVER_LOGGED = np.full(3, np.nan)


@dataclass
class LoopClosureRecord:
    t_s: float
    a: tuple[str, int]
    b: tuple[str, int]
    score: float
    accepted: bool
    z: np.ndarray | None
    """Estimated ``between(anchor_a, anchor_b)``."""
    lc_id: int | None
    reason: str


ClosureHook = Callable[[Attempt, np.ndarray], np.ndarray]
"""Sees each accepted loop closure's attempt and measurement before the back-end; returns
the measurement to use and may refuse the attempt (``attempt.accepted = False``)."""


class Server:
    """Receives products, detects loop closures and keeps the fused pose graph; the
    ``IngestView`` a product kind's ingest works through."""

    def __init__(self, cfg: ServerConfig, codec, vehicles: list[str], start_poses: dict[str, np.ndarray],
                 start_times: dict[str, float], noise_levels: dict[str, float], streams: RngStreams,
                 owner: str, closure_hook: ClosureHook | None = None, store: SubmapStore | None = None,
                 mission: str = "mission", codec_label: str = "") -> None:
        self.cfg = cfg
        self.owner = owner
        self.closure_hook = closure_hook
        self.store: SubmapStore = store if store is not None else MemoryStore()
        """Every product the server holds, by key and footprint (docs/store.md)."""
        self.mission = mission
        """This mission's name in the store."""
        self.codec_label = codec_label or str(getattr(codec, "label", "") or "unknown")
        """Label of the payloads' codec in the store."""
        self._stored_products: set[ProductKey] = set()
        """This mission's products already written to the store."""
        self._lru: OrderedDict[tuple[str, int], MapEntry] = OrderedDict()
        """Entries whose grid is in memory, least recently used first (``cache_submaps``)."""
        self.prior_keys: dict[tuple[str, int], tuple] = {}
        """Entries loaded from prior maps -> their store key."""
        self._prior_chars: dict[str, str] = {}
        """Prior vehicle (``mission/vehicle``) -> its key character in the graph."""
        self.codec = codec
        self.ctx = CodecContext()
        self.vehicles = list(vehicles)
        self.noise = noise_levels
        self.streams = streams
        self._rngs: dict[str, np.random.Generator] = {}
        self.graph = PoseGraph(self.cfg.backend)
        # a server bounding its grid cache keeps its BoW posting lists on disk too
        self.frontend = make_frontend(self.cfg.frontend, index_on_disk=self.cfg.cache_submaps is not None)
        self.entries: dict[tuple[str, int], MapEntry] = {}
        """The grids of the server's map (this mission's bathymetric submaps and the prior
        maps'), keyed ``(vehicle, index)``: what the front-end closes loops on."""
        self.anchors: dict[ProductKey, Anchor] = {}
        """This mission's products with an anchor node, in the order they were ingested."""
        self._node_key: dict[tuple[str, int], ProductKey] = {}
        self.last: dict[str, tuple[int, np.ndarray, float]] = {}
        self.records: list[LoopClosureRecord] = []
        self.decode_failures = 0
        """Messages whose bytes did not decode, or whose product kind is unknown."""
        self.unknown_products: dict[int, int] = {}
        self.discarded: dict[str, int] = {}
        """Products dropped on receipt per kind (``server.discard_products``)."""
        """Messages of an unknown product type, by type."""
        self.optimizations = 0
        self.estimate_rows = EstimateLog()
        """``estimates.csv``: after each optimisation, this mission's anchors that moved
        (``ESTIMATE_MOVED_M``, ``ESTIMATE_MOVED_RAD``) or are new, as the server knew them."""
        self._logged: dict[ProductKey, np.ndarray] = {}
        self.wall: dict[str, float] = {"decode": 0.0, "frontend": 0.0, "backend": 0.0}
        self.cpu_s = 0.0
        """Process CPU seconds spent receiving products (decode, front-end, back-end, store):
        the server's compute cost, unlike the wall times not inflated by other processes."""
        self._receiving = False
        self.frontend_wall_per_submap: list[tuple[float, float]] = []
        self._estimate: dict[tuple[str, int], np.ndarray] = {}
        self._estimated_indices: dict[str, list[int]] = {}
        """Per vehicle, the sorted submap indices that have an optimised estimate."""
        self._anchor_estimate: dict[ProductKey, np.ndarray] = {}
        """The optimised anchor of every product without a grid entry."""
        self._held_since: list[tuple[str, int]] = []
        """Nodes given a grid entry since the last optimisation (their estimate moves from
        ``_anchor_estimate`` to ``_estimate`` at the next)."""
        self._ingested: list[str] = []
        """Product kinds ingested so far, in first-ingest order (their hooks run in it)."""
        self._state: dict[str, dict] = {}
        self._landmarks = 0
        self._in_hooks = False
        self.t_s = 0.0
        """Simulated time of the delivery being ingested."""
        self._start_poses = {n: np.asarray(start_poses[n], dtype=float) for n in self.vehicles}
        self._start_times = {n: float(start_times[n]) for n in self.vehicles}
        self._siblings: dict[str, Server] = {}
        """Servers of the same vehicles a kind asked for (``sibling``)."""
        for k, name in enumerate(self.vehicles):
            self.graph.add_vehicle(name, KEY_CHARS[k], start_poses[name], PRIOR_COV)
            self.last[name] = (0, np.asarray(start_poses[name], dtype=float), float(start_times[name]))
        self.view = FrontendView(self.entries, self.current_anchor, self.rng_for)
        """What the front-end sees of the server."""
        self.prior_seabeds: dict[str, str | None] = {}
        """Seabed hash of each loaded prior map (for the mission's check; unused here)."""
        if cfg.prior_map:
            prior = read_prior_maps(prior_map_paths(cfg.prior_map), mission,
                                    single=isinstance(cfg.prior_map, str))
            self.prior_seabeds = prior.seabeds
            self._add_prior_map(prior)

    def rng_for(self, name: str) -> np.random.Generator:
        if name not in self._rngs:
            self._rngs[name] = self.streams.get(f"server/{self.owner}/{name}")
        return self._rngs[name]

    # -- state queries ---------------------------------------------------------------
    def current_anchor(self, entry: MapEntry) -> np.ndarray:
        """Current estimate of a stored submap's anchor (DR until first optimised)."""
        est = self._estimate.get(entry.key)
        return est if est is not None else self._predict(entry)

    def _predict(self, entry: MapEntry) -> np.ndarray:
        """DR anchor moved by the correction of the vehicle's latest optimised node
        before it."""
        indices = self._estimated_indices.get(entry.vehicle, [])
        k = bisect.bisect_left(indices, entry.key[1])
        if k == 0:
            return entry.anchor_dr
        ref_key = (entry.vehicle, indices[k - 1])
        corr = se2.compose(self._estimate[ref_key], se2.inverse(self.entries[ref_key].anchor_dr))
        return se2.compose(corr, entry.anchor_dr)

    # -- receiving ---------------------------------------------------------------------
    def receive_message(self, message: bytes, t_s: float) -> float:
        """Process one product message; returns the wall time it took (s)."""
        with self._cpu_timer():
            return self._receive_message(message, t_s)

    def receive_own(self, product, vehicle_index: int, t_s: float) -> float:  # noqa: ANN001 - any Product
        """Ingest one of the server vehicle's own products, uncompressed (the same ingest as
        a received one); returns the wall time it took (s)."""
        with self._cpu_timer():
            w0 = time.perf_counter()
            kind = PRODUCTS.get(product.product)
            self._ingest(kind, kind.own(product, vehicle_index), product.vehicle, t_s)
            return time.perf_counter() - w0

    @contextlib.contextmanager
    def _cpu_timer(self) -> Iterator[None]:
        """Add the block's process CPU time to ``cpu_s`` (outermost call only)."""
        if self._receiving:
            yield
            return
        self._receiving = True
        c0 = time.process_time()
        try:
            yield
        finally:
            self.cpu_s += time.process_time() - c0
            self._receiving = False

    def _receive_message(self, message: bytes, t_s: float) -> float:
        w0 = time.perf_counter()
        try:
            wire_id = product_type_of(message)
            kind = kind_of_wire_id(wire_id)
            if kind is None:
                self.unknown_products[wire_id] = self.unknown_products.get(wire_id, 0) + 1
                warnings.warn(f"server {self.owner}: dropped a message of unknown product type {wire_id} "
                              "(counted in packets.undecodable; no registered product kind has that wire id)",
                              stacklevel=2)
                raise DecodeError(f"unknown product type {wire_id}")
            rx = kind.decode(message, self._message_context(kind))
            if rx.nav.vehicle_index >= len(self.vehicles):
                raise DecodeError(f"unknown vehicle index {rx.nav.vehicle_index}")
        except DecodeError:
            self.decode_failures += 1
            return time.perf_counter() - w0
        self.wall["decode"] += time.perf_counter() - w0
        self._ingest(kind, rx, self.vehicles[rx.nav.vehicle_index], t_s)
        return time.perf_counter() - w0

    def _message_context(self, kind) -> MessageContext:  # noqa: ANN001 - a ProductKind
        return MessageContext(self.codec if kind.codec_inputs else None, self.ctx)

    def _ingest(self, kind, rx: Received, vehicle: str, t_s: float) -> None:  # noqa: ANN001 - a ProductKind
        self.t_s = float(t_s)
        if kind.name in self.cfg.discard_products:
            self.discarded[kind.name] = self.discarded.get(kind.name, 0) + 1
            return
        if kind.name not in self._ingested:
            self._ingested.append(kind.name)
        kind.ingest(rx, vehicle, self)

    # -- the ingest view (``mapping.products.base.IngestView``) ------------------------
    def add_anchor(self, vehicle: str, product: str, index: int, nav: NavHeader) -> int | None:
        key = (vehicle, product, int(index))
        if key in self.anchors:
            return None
        node = PRODUCTS.get(product).node_offset + int(index) + 1
        anchor = Anchor(node, float(nav.t_anchor_s), np.asarray(nav.anchor_dr, dtype=float),
                        np.asarray(nav.anchor_cov, dtype=float))
        self.anchors[key] = anchor
        self._node_key[(vehicle, node)] = key
        self._add_node(vehicle, anchor)
        return node

    def estimate(self, vehicle: str, product: str, index: int) -> np.ndarray:
        key = (vehicle, product, int(index))
        entry = self._grid_entry(key)
        if entry is not None:
            return self.current_anchor(entry)
        est = self._anchor_estimate.get(key)
        return est if est is not None else self._predict_anchor(vehicle, self.anchors[key])

    def _grid_entry(self, key: ProductKey) -> MapEntry | None:
        """The grid this mission's product ``key`` holds in the server's map, if it holds one."""
        entry = self.entries.get((key[0], key[2]))
        return entry if entry is not None and entry.product == key[1] else None

    def _optimised(self, key: ProductKey) -> np.ndarray | None:
        """The optimised anchor of product ``key`` (``None`` before its first optimisation)."""
        entry = self._grid_entry(key)
        return self._estimate.get(entry.key) if entry is not None else self._anchor_estimate.get(key)

    def _is_stored(self, entry: MapEntry) -> bool:
        """Whether a held grid is in the store already (so it may be evicted and reloaded)."""
        return (entry.vehicle, entry.product, entry.key[1]) in self._stored_products

    def _predict_anchor(self, vehicle: str, anchor: Anchor) -> np.ndarray:
        """A product's DR anchor moved by the correction of its vehicle's latest optimised
        anchor (any product) before it in time."""
        corr = self._correction_before(vehicle, anchor)
        return anchor.anchor_dr if corr is None else se2.compose(corr, anchor.anchor_dr)

    def _correction_before(self, vehicle: str, anchor: Anchor) -> np.ndarray | None:
        """The left correction ``est ⊕ DR⁻¹`` of ``vehicle``'s latest optimised anchor (any
        product) not after ``anchor`` in time; ``None`` before its first optimised one."""
        best = None
        for key, other in self.anchors.items():
            if key[0] != vehicle or other.t_anchor_s > anchor.t_anchor_s or other is anchor:
                continue
            est = self._optimised(key)
            if est is not None and (best is None or other.t_anchor_s >= best[0].t_anchor_s):
                best = (other, est)
        if best is None:
            return None
        return se2.compose(best[1], se2.inverse(best[0].anchor_dr))

    def hold_grid(self, vehicle: str, index: int, node: int, grid, nav: NavHeader) -> MapEntry:  # noqa: ANN001
        key = (vehicle, int(index))
        product = self._node_key[(vehicle, node)][1]
        held = self.entries.get(key)
        if held is not None and held.product != product:
            raise ValueError(f"server {self.owner}: {vehicle}'s {product!r} {index} and {held.product!r} {index} "
                             "both hold a grid; the server's map keys grids by (vehicle, index), so a vehicle's "
                             "grids come from one product kind")
        entry = MapEntry(key, node, grid, np.asarray(nav.anchor_dr, dtype=float),
                         np.asarray(nav.anchor_cov, dtype=float), float(nav.t_anchor_s), product=product)
        self._hold(entry, (self.mission, vehicle, product, int(index)))
        self._held_since.append((vehicle, node))
        return entry

    def close_loops(self, entry: MapEntry) -> dict[int, float] | None:
        return self._close_loops(entry, self.t_s)

    def add_landmark(self, xy_world: np.ndarray) -> int:
        landmark = self._landmarks
        self._landmarks += 1
        self.graph.add_landmark(landmark, xy_world)
        return landmark

    def add_landmark_observation(self, node, landmark: int, xy: np.ndarray, cov: np.ndarray,  # noqa: ANN001
                                 known_inlier: bool = False) -> int:
        return self.graph.add_landmark_observation(node, landmark, xy, cov, known_inlier)

    def add_scanline(self, vehicle: str, index: int, initial: np.ndarray):  # noqa: ANN201 - a NodeLabel
        return self.graph.add_scanline(vehicle, index, initial)

    def add_between(self, a, b, delta: np.ndarray, cov: np.ndarray, known_inlier: bool = True,  # noqa: ANN001
                    replaces: int | None = None) -> int:
        return self.graph.add_pose_between(a, b, delta, cov, known_inlier, replaces=replaces)

    def sibling(self, name: str) -> Server:
        """Another server over the same vehicles, start poses and back-end, with its own
        empty graph and memory store (made once per name): a kind that compares methods on
        the same data runs each in its own graph. Its kinds' hooks never run."""
        if name not in self._siblings:
            self._siblings[name] = Server(
                self.cfg.model_copy(update={"prior_map": None}), self.codec, self.vehicles, self._start_poses,
                self._start_times, self.noise, self.streams, owner=f"{self.owner}/{name}", store=MemoryStore(),
                mission=self.mission, codec_label=self.codec_label)
        return self._siblings[name]

    def node(self, vehicle: str, index: int) -> tuple[str, int]:
        return (vehicle, int(index))

    def pose(self, node) -> np.ndarray:  # noqa: ANN001 - a NodeLabel
        return self.graph.estimate(node)

    def poses(self, nodes) -> np.ndarray:  # noqa: ANN001 - a sequence of NodeLabels
        return self.graph.estimates(nodes)

    def landmark(self, landmark: int) -> np.ndarray:
        return self.graph.estimate(int(landmark))

    def state(self, product: str) -> dict:
        return self._state.setdefault(product, {})

    def put_product(self, sm: StoredSubmap) -> None:
        """The view's ``store``: one product row (and for a held grid, its eviction is
        allowed from now on)."""
        self.store.put(sm)
        key = (sm.vehicle, sm.product, int(sm.idx))
        self._stored_products.add(key)
        if sm.grid is not None and self._grid_entry(key) is not None:
            self._enforce_cache()

    # -- prior maps ----------------------------------------------------------------------
    def _add_prior_map(self, prior: PriorMap) -> None:
        """Entries, index entries, graph nodes, stored constraints (known inliers) and one
        prior per connected group of a prior map (``slam.prior_map``)."""
        for k, vehicle in enumerate(prior.vehicles()):
            self._prior_chars[vehicle] = PRIOR_KEY_CHARS[k]
        for sm in prior.submaps:
            entry = MapEntry(sm.key, sm.idx, sm.grid, sm.anchor_dr, sm.anchor_cov, sm.t_anchor_s)
            self.prior_keys[entry.key] = sm.store_key
            self._hold(entry, None)  # prior grids stay in memory: their file is closed after loading
            self.graph.add_node_generic(self._prior_chars[sm.vehicle], sm.idx, sm.anchor)
            self._estimate[entry.key] = sm.anchor
            self.frontend.add(entry, sm.bow)
        for a, b, z, cov in prior.constraints:
            self.graph.add_between(self._prior_chars[a[0]], a[1], self._prior_chars[b[0]], b[1], z, cov,
                                   known_inlier=True)
        for key in prior.anchored:
            self.graph.add_prior_generic(self._prior_chars[key[0]], key[1], self._estimate[key],
                                         self.entries[key].anchor_cov)

    # -- the grid cache ------------------------------------------------------------------
    def _hold(self, entry: MapEntry, store_key: tuple | None) -> None:
        """Keep ``entry`` in the server's map. With a ``store_key`` its grid may be evicted
        and reloads from the store; without one (a prior map's) it stays in memory."""
        self.entries[entry.key] = entry
        if store_key is None:
            return
        store = self.store
        entry.loader = lambda: store.get(store_key).grid
        entry.on_access = self._touch
        self._lru[entry.key] = entry

    def _touch(self, entry: MapEntry) -> None:
        lru = self._lru
        if entry.key in lru:
            lru.move_to_end(entry.key)
        else:
            lru[entry.key] = entry
            self._enforce_cache()

    def _enforce_cache(self) -> None:
        """Evict least recently used grids beyond ``cache_submaps`` (stored ones only)."""
        limit = self.cfg.cache_submaps
        if limit is None:
            return
        lru = self._lru
        while len(lru) > limit:
            key, victim = next(iter(lru.items()))
            if not self._is_stored(victim):
                break  # the submap being received is not stored yet: evict after it is
            del lru[key]
            victim.evict()

    def cached_grids(self) -> int:
        """How many decoded grids are in memory now."""
        return sum(1 for e in self.entries.values() if e.in_memory)

    def _add_node(self, veh: str, anchor: Anchor) -> None:
        w0 = time.perf_counter()
        prev_node, prev_dr, prev_t = self.last[veh]
        self.graph.add_node(veh, anchor.node, anchor.anchor_dr)
        delta = se2.between(prev_dr, anchor.anchor_dr)
        if prev_node == 0:
            # from the known start: the header's cumulative DR covariance, in the start frame
            rot = np.eye(3)
            rot[:2, :2] = se2.rot2(prev_dr[2]).T
            cov = rot @ anchor.anchor_cov @ rot.T + np.diag([1e-4, 1e-4, 1e-8])
        else:
            cov = relative_dr_covariance(delta, max(abs(anchor.t_anchor_s - prev_t), 1.0), self.noise[veh])
        self.graph.add_odometry(veh, prev_node, anchor.node, delta, cov)
        self.last[veh] = (anchor.node, anchor.anchor_dr, anchor.t_anchor_s)
        self.wall["backend"] += time.perf_counter() - w0

    def _close_loops(self, entry: MapEntry, t_s: float) -> dict[int, float] | None:
        """Try the front-end's candidates, add accepted closures and optimise; returns the
        entry's BoW histogram (if the front-end indexes one)."""
        w0 = time.perf_counter()
        candidates = self.frontend.candidates(entry, self.view)
        accepted = 0
        for other, score in candidates:
            att: Attempt = self.frontend.register(entry, other, self.view)
            att.score = score
            self._record(entry, att, t_s)
            accepted += int(att.accepted)
        bow = self.frontend.add(entry)
        w1 = time.perf_counter()
        self.wall["frontend"] += w1 - w0
        self.frontend_wall_per_submap.append((t_s, w1 - w0))
        if accepted:
            self.optimize()
        self.wall["backend"] += time.perf_counter() - w1
        return bow

    def _record(self, entry: MapEntry, att: Attempt, t_s: float) -> None:
        other = att.other
        z = lc_id = None
        if att.pose is not None:
            # registration T maps the new submap (src) onto the candidate (dst):
            # measurement between(dst anchor, src anchor) (verify.relative_pose_covariance)
            cov = att.cov if att.cov is not None else np.diag([4.0, 4.0, np.deg2rad(1.0) ** 2])
            z, cov_z = relative_pose_covariance(att.pose, cov, entry.anchor_dr, other.anchor_dr)
            if att.accepted and self.closure_hook is not None:
                z = self.closure_hook(att, z)
            if att.accepted:
                if other.key in self.prior_keys:
                    lc_id = self.graph.add_between(self._prior_chars[other.vehicle], other.node,
                                                   self.graph.vehicles()[entry.vehicle][0], entry.node,
                                                   z, cov_z, known_inlier=False)
                else:
                    lc_id = self.graph.add_loop_closure(other.vehicle, other.node, entry.vehicle, entry.node,
                                                        z, cov_z)
        self.records.append(LoopClosureRecord(t_s, other.key, entry.key, att.score, att.accepted, z, lc_id,
                                              att.reason))

    def optimize(self, final: bool = False) -> None:
        """Solve the graph (``final``: the end of the mission's solve, which is a full GNC
        under every ``server.backend.schedule``) and pass its estimates on."""
        res = self.graph.optimize(final=final)
        self.optimizations += 1
        prior_vehicle = {char: veh for veh, char in self._prior_chars.items()}
        # the estimates the solve left as they were are already here: only the moved (and
        # new) ones are written, so a cheap solve's cost follows its region, not the map —
        # unless a node got a grid entry after its first estimate, which moves it
        held, self._held_since = self._held_since, []
        every = any(label not in res.moved for label in held)
        written: list[ProductKey] = []  # in ``anchors`` order: the graph's nodes are in add_anchor's
        for (veh, node), pose in (res.poses if every else res.moved).items():
            if veh in self.vehicles and node > 0:
                key = self._node_key.get((veh, node))
                if key is None:
                    continue
                written.append(key)
                entry = self._grid_entry(key)
                if entry is not None and entry.node == node:
                    self._set_estimate(entry.key, np.asarray(pose))
                else:
                    self._anchor_estimate[key] = np.asarray(pose)
            elif veh in prior_vehicle:
                self._set_estimate((prior_vehicle[veh], node), np.asarray(pose))
        if len(self._estimate) != sum(map(len, self._estimated_indices.values())):
            # some were written elsewhere (a prior map's grids): index them all anew
            self._estimated_indices = {}
            for veh, idx in sorted(self._estimate):
                self._estimated_indices.setdefault(veh, []).append(idx)
        logged = None if every else written
        if res.cheap:
            # a bounded schedule's cheap solve: the store gets the estimates of the full
            # solves only (one transaction of every anchor each; finish() writes the final ones)
            self._log_estimates(logged)
            self._after_optimize()
            return
        # the submap being received is stored after its loop closures: it gets its anchor then
        update = {(self.mission, key[0], self.entries[key].product, key[1]): (pose, self.entries[key].anchor_cov)
                  for key, pose in self._estimate.items() if self._is_stored(self.entries[key])}
        update.update({(self.mission, *key): (pose, self.anchors[key].anchor_cov)
                       for key, pose in self._anchor_estimate.items() if key in self._stored_products})
        self.store.update_anchors(update)
        self._log_estimates(logged)
        self._after_optimize()

    def _set_estimate(self, key: tuple[str, int], pose: np.ndarray) -> None:
        """An optimised grid anchor; a first one joins its vehicle's sorted indices."""
        if key not in self._estimate:
            bisect.insort(self._estimated_indices.setdefault(key[0], []), key[1])
        self._estimate[key] = pose

    def _log_estimates(self, keys: list[ProductKey] | None = None) -> None:
        """Append the anchors this optimisation moved (or first estimated) to ``estimate_rows``
        (the test for each anchor in one array operation: this runs after every solve).
        ``keys``: the anchors whose estimate the solve wrote, in ``anchors`` order (the
        others cannot have moved); default every anchor."""
        keys_in, keys, poses = keys, [], []
        for key in self.anchors if keys_in is None else keys_in:
            pose = self._optimised(key)
            if pose is not None:
                keys.append(key)
                poses.append(pose)
        if not keys:
            return
        now = np.array(poses)
        last = np.array([self._logged.get(key, _NEVER_LOGGED) for key in keys])
        # NaN (never logged) fails both comparisons: a first estimate is always logged
        still = (np.hypot(now[:, 0] - last[:, 0], now[:, 1] - last[:, 1]) < ESTIMATE_MOVED_M) \
            & (np.abs(se2.wrap_angle(now[:, 2] - last[:, 2])) < ESTIMATE_MOVED_RAD)
        for i in np.flatnonzero(~still).tolist():
            key, pose = keys[i], poses[i]
            self._logged[key] = pose
            self.estimate_rows.append(self.t_s, key, float(pose[0]), float(pose[1]), float(pose[2]))

    def _after_optimize(self) -> None:
        """Each ingested kind's after-optimisation hook (a hook may optimise again; hooks
        do not run inside hooks)."""
        if self._in_hooks:
            return
        self._in_hooks = True
        try:
            for name in self._ingested:
                hook = PRODUCTS.get(name).after_optimize
                if hook is not None:
                    hook(self)
        finally:
            self._in_hooks = False

    def finish(self) -> None:
        """End of mission: final anchors with their marginal covariances and the graph's
        constraints between this mission's products go to the store."""
        poses = self.final_poses()
        update = {}
        for key, anchor in self.anchors.items():
            if key not in self._stored_products:
                continue
            vehicle = key[0]
            try:
                cov = self.graph.marginal_covariance(vehicle, anchor.node)
            except RuntimeError:  # GTSAM's on an ill-conditioned graph: keep the DR covariance
                cov = anchor.anchor_cov
            update[(self.mission, *key)] = (np.asarray(poses[(vehicle, anchor.node)]), cov)
        if update:
            self.store.update_anchors(update)
        self.store.put_constraints(self._constraints())

    def _constraints(self) -> list[Constraint]:
        """Odometry between received products and the accepted loop closures (GNC weight
        ≥ 0.5) among this mission's submaps, as store constraints."""
        m = self.mission
        out = []
        for e in self.graph.odometry():
            a, b = self._node_key.get((e.vehicle, e.i)), self._node_key.get((e.vehicle, e.j))
            if a is not None and b is not None:
                out.append(Constraint((m, *a), (m, *b), "odometry", e.delta, e.cov))
        weights = self.lc_weights()
        by_id = {lc.lc_id: lc for lc in self.graph.loop_closures()}
        for r in self.records:
            if r.lc_id is None or r.a in self.prior_keys or weights.get(r.lc_id, 1.0) < 0.5:
                continue
            a, b = self.entries[r.a], self.entries[r.b]
            out.append(Constraint((m, r.a[0], a.product, r.a[1]), (m, r.b[0], b.product, r.b[1]), "loop",
                                  r.z, by_id[r.lc_id].cov))
        return out

    # -- results ---------------------------------------------------------------------
    def lc_weights(self) -> dict[int, float]:
        res = self.graph.last_result
        return dict(res.lc_weights) if res is not None else {}

    def own_entries(self) -> dict[tuple[str, int], MapEntry]:
        """This mission's grids (without those loaded from prior maps)."""
        return {k: e for k, e in self.entries.items() if k not in self.prior_keys}

    def final_poses(self) -> dict:
        """The graph's poses, with every anchor added since the last optimisation at its
        prediction instead of its initial DR value: the correction of its vehicle's latest
        optimised anchor before it, carried along its DR (``_predict_anchor``). Such an
        anchor is joined to the optimised graph only by odometry (an accepted closure or an
        associated landmark would have optimised it), so this is the value an optimisation
        would give it; without it a vehicle's last stretch fell back to DR. (Every anchor in
        the graph at an optimisation gets its optimum, so only the few received since the
        last one are predicted.)"""
        poses = dict(self.graph.poses())
        if not self.optimizations:  # nothing optimised: every anchor is at its DR
            return poses
        for key, anchor in self.anchors.items():
            if self._optimised(key) is None:  # received after the last optimisation
                corr = self._correction_before(key[0], anchor)
                if corr is not None:
                    poses[(key[0], anchor.node)] = se2.compose(corr, anchor.anchor_dr)
        return poses

    def anchor_estimates(self) -> dict[tuple[str, int], np.ndarray]:
        """Final estimate of every received submap's anchor (this mission's grids)."""
        poses = self.final_poses()
        return {key: np.asarray(poses[(key[0], e.node)]) for key, e in self.own_entries().items()}

    def product_estimates(self) -> dict[ProductKey, np.ndarray]:
        """Final estimate of every ingested product's anchor, any kind."""
        poses = self.final_poses()
        return {key: np.asarray(poses[(key[0], a.node)]) for key, a in self.anchors.items()}

    def trajectory(self, vehicle: str, t_s: np.ndarray, dr: np.ndarray, start_pose: np.ndarray,
                   start_t: float) -> np.ndarray:
        """Every DR step's estimated pose, interpolating the SE(2) correction between the
        vehicle's received anchors of every product (and its known start)."""
        poses = self.final_poses()
        items = sorted((a.t_anchor_s, a.node, a) for k, a in self.anchors.items() if k[0] == vehicle)
        t_a = [start_t] + [t for t, _, _ in items]
        dr_a = [start_pose] + [a.anchor_dr for _, _, a in items]
        est_a = [poses[(vehicle, 0)]] + [poses[(vehicle, a.node)] for _, _, a in items]
        t_a = np.asarray(t_a)
        keep = np.concatenate([[True], np.diff(t_a) > 0])
        return interpolate_trajectory(t_a[keep], np.asarray(dr_a)[keep], np.asarray(est_a)[keep], t_s, dr)

"""The server vehicle (ID(O) paper §VII, Fig. 7; docs/backend.md, docs/registration.md).

On each submap — its own, or one rebuilt by the network from a client's message — the
server decodes the grid (only from the bytes that crossed the channel), adds the submap's
anchor node to the pose graph with odometry from the previous *received* submap of that
vehicle (``DR_j ⊖ DR_i`` from the navigation headers, covariance from the DR model over
the elapsed interval), asks the front-end for candidates, registers and verifies them,
adds accepted loop closures and re-optimises with GNC-TLS. Node 0 of every vehicle is
its known initial pose (GNSS at the surface), with a tight prior.

The server sees only bytes and navigation headers — never the mission or its truth. The
front-end gets a narrow :class:`~cslam_sim.slam.loop_closure.FrontendView`; experiments
may pass a ``closure_hook`` that sees each accepted loop closure before the back-end (the
false-closure robustness runs use it).
"""

from __future__ import annotations

import bisect
import contextlib
import time
from collections import OrderedDict
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.core import se2
from cslam_sim.core.rng import RngStreams
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.products.bathy import decode_message
from cslam_sim.mapping.store import Constraint, MemoryStore, StoredSubmap, SubmapStore
from cslam_sim.slam.backend import PoseGraph
from cslam_sim.slam.config import ServerConfig
from cslam_sim.slam.loop_closure import Attempt, FrontendView, MapEntry, make_frontend
from cslam_sim.slam.prior_map import PRIOR_KEY_CHARS, PriorMap, read_prior_maps
from cslam_sim.slam.trajectory import interpolate_trajectory
from cslam_sim.slam.verify import relative_pose_covariance
from cslam_sim.world.dr import relative_dr_covariance

PRIOR_COV = np.diag([0.5**2, 0.5**2, np.deg2rad(0.5) ** 2])
"""Initial pose prior: GNSS fix and compass at the surface."""
KEY_CHARS = "abcdefghijklmnopqrstuvwxyz"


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
    """Receives submaps, detects loop closures and keeps the fused pose graph."""

    def __init__(self, cfg: ServerConfig, codec, vehicles: list[str], start_poses: dict[str, np.ndarray],
                 start_times: dict[str, float], noise_levels: dict[str, float], streams: RngStreams,
                 owner: str, closure_hook: ClosureHook | None = None, store: SubmapStore | None = None,
                 mission: str = "mission", codec_label: str = "") -> None:
        self.cfg = cfg
        self.owner = owner
        self.closure_hook = closure_hook
        self.store: SubmapStore = store if store is not None else MemoryStore()
        """Every submap the server holds, by key and footprint (docs/store.md)."""
        self.mission = mission
        """This mission's name in the store."""
        self.codec_label = codec_label or str(getattr(codec, "label", "") or "unknown")
        """Label of the payloads' codec in the store."""
        self._stored: set[tuple[str, int]] = set()
        """This mission's entries already written to the store."""
        self._lru: OrderedDict[tuple[str, int], MapEntry] = OrderedDict()
        """Entries whose grid is in memory, least recently used first (``cache_submaps``)."""
        self.prior_keys: dict[tuple[str, int], tuple[str, str, int]] = {}
        """Entries loaded from prior maps -> their store key ``(mission, vehicle, idx)``."""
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
        self.last: dict[str, tuple[int, np.ndarray, float]] = {}
        self.records: list[LoopClosureRecord] = []
        self.decode_failures = 0
        self.optimizations = 0
        self.wall: dict[str, float] = {"decode": 0.0, "frontend": 0.0, "backend": 0.0}
        self.cpu_s = 0.0
        """Process CPU seconds spent receiving submaps (decode, front-end, back-end, store):
        the server's compute cost, unlike the wall times not inflated by other processes."""
        self._receiving = False
        self.frontend_wall_per_submap: list[tuple[float, float]] = []
        self._estimate: dict[tuple[str, int], np.ndarray] = {}
        self._estimated_indices: dict[str, list[int]] = {}
        """Per vehicle, the sorted submap indices that have an optimised estimate."""
        for k, name in enumerate(self.vehicles):
            self.graph.add_vehicle(name, KEY_CHARS[k], start_poses[name], PRIOR_COV)
            self.last[name] = (0, np.asarray(start_poses[name], dtype=float), float(start_times[name]))
        self.view = FrontendView(self.entries, self.current_anchor, self.rng_for)
        """What the front-end sees of the server."""
        self.prior_seabeds: dict[str, str | None] = {}
        """Seabed hash of each loaded prior map (for the mission's check; unused here)."""
        if cfg.prior_map:
            paths = [cfg.prior_map] if isinstance(cfg.prior_map, str) else list(cfg.prior_map)
            prior = read_prior_maps(paths, mission)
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
        """Process one submap message; returns the wall time it took (s)."""
        with self._cpu_timer():
            return self._receive_message(message, t_s)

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
            nav, payload, grid = decode_message(message, self.codec, self.ctx)
            if nav.vehicle_index >= len(self.vehicles):
                raise DecodeError(f"unknown vehicle index {nav.vehicle_index}")
        except DecodeError:
            self.decode_failures += 1
            return time.perf_counter() - w0
        self.wall["decode"] += time.perf_counter() - w0
        vehicle = self.vehicles[nav.vehicle_index]
        self.receive_grid(vehicle, nav.submap_index, nav.t_anchor_s, nav.anchor_dr, nav.anchor_cov, grid, t_s,
                          payload=payload)
        return time.perf_counter() - w0

    def receive_grid(self, vehicle: str, index: int, t_anchor_s: float, anchor_dr: np.ndarray,
                     anchor_cov: np.ndarray, grid, t_s: float, payload: bytes | None = None) -> float:
        """Fuse one submap grid (a decoded message, or the owner's own uncompressed
        submap); returns the wall time it took (s)."""
        with self._cpu_timer():
            return self._receive_grid(vehicle, index, t_anchor_s, anchor_dr, anchor_cov, grid, t_s, payload)

    def _receive_grid(self, vehicle: str, index: int, t_anchor_s: float, anchor_dr: np.ndarray,
                      anchor_cov: np.ndarray, grid, t_s: float, payload: bytes | None) -> float:  # noqa: ANN001
        w0 = time.perf_counter()
        key = (vehicle, index)
        if key in self.entries:  # a duplicate (e.g. broadcast echo): ignore
            return time.perf_counter() - w0
        entry = MapEntry(key, index + 1, grid, np.asarray(anchor_dr, dtype=float),
                         np.asarray(anchor_cov, dtype=float), float(t_anchor_s))
        self._hold(entry, (self.mission, vehicle, index))
        self._add_node(entry)
        bow = self._close_loops(entry, t_s)
        self.store.put(StoredSubmap(
            mission=self.mission, vehicle=vehicle, idx=index, product="bathy",
            codec=self.codec_label if payload is not None else "raw", payload=payload, grid=grid,
            t_anchor_s=float(t_anchor_s), anchor_dr=entry.anchor_dr, anchor_dr_cov=entry.anchor_cov,
            anchor=self.current_anchor(entry), anchor_cov=entry.anchor_cov, bow=bow,
            extra={"node": entry.node}))
        self._stored.add(key)
        self._enforce_cache()
        return time.perf_counter() - w0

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
    def _hold(self, entry: MapEntry, store_key: tuple[str, str, int] | None) -> None:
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
            if key not in self._stored:
                break  # the submap being received is not stored yet: evict after it is
            del lru[key]
            victim.evict()

    def cached_grids(self) -> int:
        """How many decoded grids are in memory now."""
        return sum(1 for e in self.entries.values() if e.in_memory)

    def _add_node(self, entry: MapEntry) -> None:
        w0 = time.perf_counter()
        veh = entry.vehicle
        prev_node, prev_dr, prev_t = self.last[veh]
        self.graph.add_node(veh, entry.node, entry.anchor_dr)
        delta = se2.between(prev_dr, entry.anchor_dr)
        if prev_node == 0:
            # from the known start: the header's cumulative DR covariance, in the start frame
            rot = np.eye(3)
            rot[:2, :2] = se2.rot2(prev_dr[2]).T
            cov = rot @ entry.anchor_cov @ rot.T + np.diag([1e-4, 1e-4, 1e-8])
        else:
            cov = relative_dr_covariance(delta, max(entry.t_anchor_s - prev_t, 1.0), self.noise[veh])
        self.graph.add_odometry(veh, prev_node, entry.node, delta, cov)
        self.last[veh] = (entry.node, entry.anchor_dr, entry.t_anchor_s)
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

    def optimize(self) -> None:
        res = self.graph.optimize()
        self.optimizations += 1
        prior_vehicle = {char: veh for veh, char in self._prior_chars.items()}
        for (veh, node), pose in res.poses.items():
            if veh in self.vehicles and node > 0:
                self._estimate[(veh, node - 1)] = np.asarray(pose)
            elif veh in prior_vehicle:
                self._estimate[(prior_vehicle[veh], node)] = np.asarray(pose)
        self._estimated_indices = {}
        for veh, idx in sorted(self._estimate):
            self._estimated_indices.setdefault(veh, []).append(idx)
        # the submap being received is stored after its loop closures: it gets its anchor then
        self.store.update_anchors({
            (self.mission, key[0], key[1]): (pose, self.entries[key].anchor_cov)
            for key, pose in self._estimate.items() if key in self._stored})

    def finish(self) -> None:
        """End of mission: final anchors with their marginal covariances and the graph's
        constraints between this mission's submaps go to the store."""
        anchors = self.anchor_estimates()
        update = {}
        for key, pose in anchors.items():
            entry = self.entries[key]
            try:
                cov = self.graph.marginal_covariance(key[0], entry.node)
            except RuntimeError:  # GTSAM's on an ill-conditioned graph: keep the DR covariance
                cov = entry.anchor_cov
            update[(self.mission, key[0], key[1])] = (pose, cov)
        if update:
            self.store.update_anchors(update)
        self.store.put_constraints(self._constraints())

    def _constraints(self) -> list[Constraint]:
        """Odometry between received submaps and the accepted loop closures (GNC weight ≥ 0.5)
        among this mission's submaps, as store constraints."""
        m = self.mission
        out = [Constraint((m, e.vehicle, e.i - 1), (m, e.vehicle, e.j - 1), "odometry", e.delta, e.cov)
               for e in self.graph.odometry() if e.i > 0]
        weights = self.lc_weights()
        by_id = {lc.lc_id: lc for lc in self.graph.loop_closures()}
        for r in self.records:
            if r.lc_id is None or r.a in self.prior_keys or weights.get(r.lc_id, 1.0) < 0.5:
                continue
            out.append(Constraint((m, r.a[0], r.a[1]), (m, r.b[0], r.b[1]), "loop", r.z, by_id[r.lc_id].cov))
        return out

    # -- results ---------------------------------------------------------------------
    def lc_weights(self) -> dict[int, float]:
        res = self.graph.last_result
        return dict(res.lc_weights) if res is not None else {}

    def own_entries(self) -> dict[tuple[str, int], MapEntry]:
        """This mission's submaps (without those loaded from prior maps)."""
        return {k: e for k, e in self.entries.items() if k not in self.prior_keys}

    def anchor_estimates(self) -> dict[tuple[str, int], np.ndarray]:
        """Final estimate of every received submap's anchor (this mission's)."""
        poses = self.graph.poses()
        return {key: np.asarray(poses[(key[0], e.node)]) for key, e in self.own_entries().items()}

    def trajectory(self, vehicle: str, t_s: np.ndarray, dr: np.ndarray, start_pose: np.ndarray,
                   start_t: float) -> np.ndarray:
        """Every ping's estimated pose, interpolating the SE(2) correction between the
        vehicle's received anchors (and its known start)."""
        poses = self.graph.poses()
        items = sorted((e.t_anchor_s, e) for e in self.entries.values() if e.vehicle == vehicle)
        t_a = [start_t] + [t for t, _ in items]
        dr_a = [start_pose] + [e.anchor_dr for _, e in items]
        est_a = [poses[(vehicle, 0)]] + [poses[(vehicle, e.node)] for _, e in items]
        t_a = np.asarray(t_a)
        keep = np.concatenate([[True], np.diff(t_a) > 0])
        return interpolate_trajectory(t_a[keep], np.asarray(dr_a)[keep], np.asarray(est_a)[keep], t_s, dr)

"""Outlier-robustness mechanics for the pose-graph back-end (docs/backend.md, "Outlier robustness":
with 20 % of the loop closures replaced by random false ones, GNC keeps the ATE within
10 % of the clean run; ID(O) paper section VII, GNC-TLS rejecting invalid loop closures).
Test and benchmark support: used by the back-end's tests and its benchmarks.

- :class:`GraphSpec` — a vehicles-only pose graph as plain data (priors, anchor nodes,
  odometry, loop closures), built into a :class:`~cslam_sim.slam.backend.PoseGraph` by
  :meth:`GraphSpec.build`, or read back from one with :func:`spec_from_pose_graph` (so a
  server run's own graph can be re-solved with false closures injected).
- :func:`replace_with_false_closures` — replace a share of the closures by random ones
  (random node pairs, random relative poses).
- :func:`outlier_robustness` — ATE of the clean graph, of the corrupted graph under the
  configured back-end and under plain LM, plus the GNC weights of the false closures.
- :func:`replay_incrementally` — build a spec step by step, optimising after each step
  that added closures (the server's order), for the solve schedules.
- :func:`synthetic_multi_vehicle` — a seeded multi-vehicle lawnmower survey graph with
  drifting odometry, a lost submap per vehicle and truth-consistent loop closures.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from itertools import pairwise

import numpy as np

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig, NodeLabel, PoseGraph


@dataclass(frozen=True)
class ClosureSpec:
    """A loop closure ``between(pose(a), pose(b)) ≈ delta``."""

    node_a: tuple[str, int]
    node_b: tuple[str, int]
    delta: np.ndarray
    cov: np.ndarray
    is_false: bool = False
    """True for a closure injected by :func:`replace_with_false_closures`."""


@dataclass(frozen=True)
class VehicleSpec:
    name: str
    char: str
    prior_pose: np.ndarray
    prior_cov: np.ndarray


@dataclass
class GraphSpec:
    """A vehicles-only pose graph as plain data."""

    vehicles: list[VehicleSpec]
    nodes: dict[tuple[str, int], np.ndarray]
    """``(vehicle, index) -> DR initial pose``; index 0 of each vehicle is its prior node."""
    odometry: list[tuple[str, int, int, np.ndarray, np.ndarray]]
    """``(vehicle, i, j, delta, cov)``."""
    closures: list[ClosureSpec] = field(default_factory=list)

    def build(self, cfg: BackendConfig) -> tuple[PoseGraph, list[int]]:
        """A PoseGraph holding everything, and the lc id of each closure in order."""
        pg = PoseGraph(cfg)
        for v in self.vehicles:
            pg.add_vehicle(v.name, v.char, v.prior_pose, v.prior_cov)
        for (name, index), initial in self.nodes.items():
            if index != 0:
                pg.add_node(name, index, initial)
        for name, i, j, delta, cov in self.odometry:
            pg.add_odometry(name, i, j, delta, cov)
        ids = [
            pg.add_loop_closure(c.node_a[0], c.node_a[1], c.node_b[0], c.node_b[1], c.delta, c.cov)
            for c in self.closures
        ]
        return pg, ids


def spec_from_pose_graph(pg: PoseGraph) -> GraphSpec:
    """The vehicles, anchor nodes, odometry and vehicle loop closures of ``pg``
    (generic nodes and generic betweens are left out)."""
    vehicles = [VehicleSpec(n, c, p, cov) for n, (c, p, cov) in pg.vehicles().items()]
    names = {v.name for v in vehicles}
    nodes = {lab: pg.initial(lab) for lab in pg.nodes() if lab[0] in names}
    odometry = [(o.vehicle, o.i, o.j, o.delta, o.cov) for o in pg.odometry()]
    closures = [
        ClosureSpec(lc.node_a, lc.node_b, lc.delta, lc.cov)
        for lc in pg.loop_closures()
        if lc.kind != "generic"
    ]
    return GraphSpec(vehicles, nodes, odometry, closures)


def replay_incrementally(
    spec: GraphSpec, cfg: BackendConfig, watch: list | None = None, results: list | None = None
) -> tuple[PoseGraph, list[int], list[str]]:
    """Build ``spec`` step by step (one node of every vehicle per step), optimising after
    each step that added closures and once more with ``final``; returns the graph, the lc
    ids in closure order and the method of every solve. ``watch``: a list that gets the
    graph's poses after every solve, ``results`` its ``OptimizeResult``. This is how the
    server sees a survey: nodes and odometry in time order, each closure as soon as both
    of its nodes exist."""
    pg = PoseGraph(cfg)
    for v in spec.vehicles:
        pg.add_vehicle(v.name, v.char, v.prior_pose, v.prior_cov)
    odometry = {(name, j): (i, delta, cov) for name, i, j, delta, cov in spec.odometry}
    per_vehicle = {
        v.name: sorted(k for (n, k) in spec.nodes if n == v.name and k != 0) for v in spec.vehicles
    }
    pending = list(enumerate(spec.closures))
    ids: dict[int, int] = {}
    methods: list[str] = []
    have: set[tuple[str, int]] = {(v.name, 0) for v in spec.vehicles}
    for step in range(max(len(k) for k in per_vehicle.values())):
        for name, indices in per_vehicle.items():
            if step < len(indices):
                j = indices[step]
                i, delta, cov = odometry[(name, j)]
                pg.add_node(name, j, spec.nodes[(name, j)])
                pg.add_odometry(name, i, j, delta, cov)
                have.add((name, j))
        ready = [(k, c) for k, c in pending if c.node_a in have and c.node_b in have]
        for k, c in ready:
            ids[k] = pg.add_loop_closure(*c.node_a, *c.node_b, c.delta, c.cov)
        pending = [(k, c) for k, c in pending if k not in ids]
        if ready:
            methods.append(pg.optimize().method)
            _record(pg, watch, results)
    methods.append(pg.optimize(final=True).method)
    _record(pg, watch, results)
    return pg, [ids[k] for k in range(len(spec.closures))], methods


def _record(pg: PoseGraph, watch: list | None, results: list | None) -> None:
    if watch is not None:
        watch.append(pg.poses())
    if results is not None:
        results.append(pg.last_result)


def replace_with_false_closures(
    spec: GraphSpec, fraction: float, rng: np.random.Generator, max_offset_m: float | None = None
) -> GraphSpec:
    """A copy of ``spec`` where ``round(fraction·N)`` closures (chosen at random) are
    replaced by false ones: a random pair of distinct nodes (any vehicles) and a random
    relative pose, translation uniform in ±``max_offset_m`` per axis (default: the extent
    of the DR node positions), yaw uniform in [−π, π); the replaced closure's covariance
    is kept so a false closure claims the same confidence as a true one."""
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction must be in [0, 1], got {fraction}")
    labels = list(spec.nodes)
    if max_offset_m is None:
        xy = np.array([spec.nodes[lab][:2] for lab in labels])
        max_offset_m = float(max(np.ptp(xy[:, 0]), np.ptp(xy[:, 1]), 1.0))
    n_false = round(fraction * len(spec.closures))
    replaced = rng.choice(len(spec.closures), size=n_false, replace=False)
    closures = list(spec.closures)
    for k in sorted(replaced.tolist()):
        a, b = rng.choice(len(labels), size=2, replace=False)
        delta = np.array(
            [
                rng.uniform(-max_offset_m, max_offset_m),
                rng.uniform(-max_offset_m, max_offset_m),
                rng.uniform(-np.pi, np.pi),
            ]
        )
        closures[k] = ClosureSpec(labels[a], labels[b], delta, closures[k].cov, is_false=True)
    return replace(spec, closures=closures)


def position_rmse(
    est: dict[NodeLabel, np.ndarray], truth: dict[NodeLabel, np.ndarray]
) -> float:
    """Position RMSE (no alignment) over the nodes present in both."""
    common = [k for k in truth if k in est]
    if not common:
        raise ValueError("no common nodes between estimate and truth")
    d = np.array([est[k][:2] - truth[k][:2] for k in common])
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


@dataclass
class RobustnessReport:
    """Result of :func:`outlier_robustness` (metres for ATEs)."""

    n_closures: int
    n_false: int
    ate_dr_m: float
    ate_clean_m: float
    """ATE with every true closure, under ``cfg``."""
    ate_corrupted_m: float
    """ATE with the false closures, under ``cfg`` (the robust back-end)."""
    ate_corrupted_lm_m: float
    """ATE with the false closures under plain LM (what no robustness gives)."""
    ate_oracle_m: float
    """ATE with the false closures simply removed (the best any rejection can do)."""
    false_weights: list[float]
    true_weights: list[float]

    @property
    def ate_ratio(self) -> float:
        """``ate_corrupted / ate_clean`` (target ≤ 1.10)."""
        return self.ate_corrupted_m / self.ate_clean_m

    @property
    def ate_ratio_vs_oracle(self) -> float:
        """``ate_corrupted / ate_oracle``: the back-end's own share of any loss."""
        return self.ate_corrupted_m / self.ate_oracle_m

    @property
    def false_rejected_share(self) -> float:
        """Share of false closures with weight < 0.5 (1.0 if there are none)."""
        w = np.asarray(self.false_weights)
        return float(np.mean(w < 0.5)) if w.size else 1.0

    @property
    def true_kept_share(self) -> float:
        w = np.asarray(self.true_weights)
        return float(np.mean(w >= 0.5)) if w.size else 1.0


def outlier_robustness(
    spec: GraphSpec,
    truth: dict[NodeLabel, np.ndarray],
    cfg: BackendConfig,
    rng: np.random.Generator,
    fraction: float = 0.2,
    max_offset_m: float | None = None,
) -> RobustnessReport:
    """Solve ``spec`` clean, then with ``fraction`` of its closures replaced by random
    false ones (under ``cfg`` and under plain LM), and compare ATE against ``truth``."""
    pg_clean, _ = spec.build(cfg)
    ate_clean = position_rmse(pg_clean.optimize().poses, truth)
    corrupted = replace_with_false_closures(spec, fraction, rng, max_offset_m)
    pg_bad, ids = corrupted.build(cfg)
    res = pg_bad.optimize()
    pg_lm, _ = corrupted.build(cfg.model_copy(update={"kind": "lm"}))
    ate_lm = position_rmse(pg_lm.optimize().poses, truth)
    oracle = replace(corrupted, closures=[c for c in corrupted.closures if not c.is_false])
    pg_oracle, _ = oracle.build(cfg)
    ate_oracle = position_rmse(pg_oracle.optimize().poses, truth)
    weights = [res.lc_weights[i] for i in ids]
    flags = [c.is_false for c in corrupted.closures]
    return RobustnessReport(
        n_closures=len(spec.closures),
        n_false=int(sum(flags)),
        ate_dr_m=position_rmse(dict(spec.nodes), truth),
        ate_clean_m=ate_clean,
        ate_corrupted_m=position_rmse(res.poses, truth),
        ate_corrupted_lm_m=ate_lm,
        ate_oracle_m=ate_oracle,
        false_weights=[w for w, f in zip(weights, flags) if f],
        true_weights=[w for w, f in zip(weights, flags) if not f],
    )


# --------------------------------------------------------------------- synthetic graph
def _lawnmower(
    origin: np.ndarray, heading: float, legs: int, leg_m: float, gap_m: float, step_m: float
) -> np.ndarray:
    """True anchor poses every ``step_m`` along a lawnmower (legs ``leg_m`` long, ``gap_m``
    apart), first leg along ``heading``."""
    pts: list[tuple[float, float]] = []
    for leg in range(legs):
        along = np.arange(0.0, leg_m + 1e-9, step_m)
        if leg % 2:
            along = along[::-1]
        pts.extend((a, leg * gap_m) for a in along)
    local = np.array(pts)
    c, s = np.cos(heading), np.sin(heading)
    xy = origin[None, :] + local @ np.array([[c, s], [-s, c]])
    d = np.diff(xy, axis=0, append=xy[-1:] + (xy[-1:] - xy[-2:-1]))
    yaw = np.arctan2(d[:, 1], d[:, 0])
    return np.column_stack([xy, yaw])


def synthetic_multi_vehicle(
    rng: np.random.Generator,
    n_vehicles: int = 2,
    legs: int = 4,
    leg_m: float = 400.0,
    gap_m: float = 100.0,
    step_m: float = 50.0,
    odo_sigma_xy: float = 0.05,
    odo_sigma_yaw_rad: float = 0.002,
    lc_radius_m: float = 30.0,
    lc_sigma_m: float = 1.0,
    lc_sigma_yaw_rad: float = 0.01,
    max_closures: int = 40,
) -> tuple[GraphSpec, dict[NodeLabel, np.ndarray]]:
    """A seeded survey graph: vehicle ``v`` flies a lawnmower over the same square with its
    first leg rotated by ``v·90°/n_vehicles``; anchors every ``step_m``; odometry with noise
    σ ∝ √distance (per-metre sigmas ``odo_sigma_xy``, ``odo_sigma_yaw_rad``); each vehicle's
    submap 3 is lost (odometry 2→4); up to ``max_closures`` closures between anchors closer
    than ``lc_radius_m`` (not odometry neighbours), measured as the true relative pose plus
    noise. Returns the spec and the true anchor poses."""
    vehicles, nodes, odometry, truth = [], {}, [], {}
    candidates: list[tuple[NodeLabel, NodeLabel]] = []
    centre = np.array([leg_m / 2, (legs - 1) * gap_m / 2])
    for v in range(n_vehicles):
        name, heading = f"auv{v}", v * (np.pi / 2) / n_vehicles
        c, s = np.cos(heading), np.sin(heading)
        origin = centre - np.array([[c, -s], [s, c]]) @ centre
        poses = _lawnmower(origin, heading, legs, leg_m, gap_m, step_m)
        kept = [k for k in range(len(poses)) if k != 3]
        vehicles.append(VehicleSpec(name, chr(ord("a") + v), poses[0], np.eye(3) * 1e-4))
        dr = poses[0]
        nodes[(name, 0)] = dr
        for i, j in pairwise(kept):
            true_delta = se2.between(poses[i], poses[j])
            dist = max(float(np.hypot(*true_delta[:2])), 1e-3)
            cov = np.diag([odo_sigma_xy**2, odo_sigma_xy**2, odo_sigma_yaw_rad**2]) * dist
            delta = true_delta + rng.multivariate_normal(np.zeros(3), cov)
            dr = se2.compose(dr, delta)
            nodes[(name, j)] = dr
            odometry.append((name, i, j, delta, cov))
        truth.update({(name, k): poses[k] for k in kept})
    labels = list(truth)
    for ia, a in enumerate(labels):
        for b in labels[ia + 1:]:
            near = np.hypot(*(truth[a][:2] - truth[b][:2])) < lc_radius_m
            if near and (a[0] != b[0] or abs(a[1] - b[1]) > 2):
                candidates.append((a, b))
    pick = rng.choice(len(candidates), size=min(max_closures, len(candidates)), replace=False)
    lc_cov = np.diag([lc_sigma_m**2, lc_sigma_m**2, lc_sigma_yaw_rad**2])
    closures = []
    for k in sorted(pick.tolist()):
        a, b = candidates[k]
        delta = se2.between(truth[a], truth[b]) + rng.multivariate_normal(np.zeros(3), lc_cov)
        closures.append(ClosureSpec(a, b, delta, lc_cov))
    return GraphSpec(vehicles, nodes, odometry, closures), truth

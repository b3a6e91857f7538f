"""The server's robust factor graph (ID(O) paper section VII, Fig. 7): :class:`PoseGraph`.

Nodes: ``Pose2`` submap anchors (one ``gtsam.Symbol`` key family per vehicle), ``Pose2``
scan-line nodes (their own family per vehicle, MSS paper section III), ``Point2``
landmarks (C-SLAM side-scan landmarks; one shared family) and generic ``Pose2`` nodes;
key scheme in :mod:`cslam_sim.slam.backend.factors`. Factors: a prior on each vehicle's
known initial pose (assumption 1 of section VII: AUVs start on the surface with GNSS),
odometry between consecutive *received* submaps of a vehicle (from the navigation header,
so a lost submap only makes one odometry edge longer), intra-/inter-vehicle loop-closure
``BetweenFactorPose2`` edges, any ``Pose2`` between or prior, landmark observations
(landmark position in the pose frame, 2 dof) and ``Point2`` priors. Loop closures and
landmark observations are *robust* (GNC-weighted) unless added as known inliers; the
solvers are in :mod:`cslam_sim.slam.backend.solvers`.

Conventions
-----------
- Poses are numpy ``[x, y, yaw]`` in the world frame (``cslam_sim.core.se2``), landmarks
  ``[x, y]``.
- ``delta = between(a, b) = a⁻¹ ⊕ b``: the pose of node ``b`` seen from node ``a``, which
  is exactly ``BetweenFactorPose2(a, b, Pose2(*delta))``'s measurement.
- Covariances are 3×3 in GTSAM's ``Pose2`` tangent ordering ``(x, y, theta)``, expressed
  in the *local* frame (body frame of ``a`` for a between factor's measurement, body
  frame of the node for a prior): GTSAM perturbs poses on the right, ``p ⊕ Exp(ξ)``,
  ``ξ = [δx, δy, δθ]`` (checked in ``tests/slam/backend/test_graph.py``). Units m², m·rad, rad².
  A landmark observation's covariance is 2×2 in the observing pose's body frame.
- Robust factors are gated per dimension (:mod:`cslam_sim.slam.backend.config`).
- A between factor can be *replaced* (``add_pose_between(..., replaces=id)``): its slot in
  the graph takes the new factor, so every solver sees the final factor set and iSAM2
  swaps the factor it holds instead of adding a second one (synthetic scan formation
  registers a re-rendered scan again, MSS paper section II; docs/mss.md).
- GNC restarts every inner LM solve from the values it was given, so repeated calls
  warm-start from the previous optimum: optimised nodes start at their estimate, new
  anchors / scan-lines at their DR pose moved by the correction ``est ⊕ dr⁻¹`` of the
  vehicle's latest optimised node of the same kind before them, new landmarks at the
  position they were added with.
"""

from __future__ import annotations

import bisect
import time
from collections.abc import Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, replace
from typing import Literal

import gtsam
import numpy as np

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend.config import BackendConfig
from cslam_sim.slam.backend.factors import (
    LANDMARK_CHAR,
    NodeKind,
    NodeLabel,
    bearing_range_factor,
    from_pose2,
    gaussian,
    landmark_key,
    point2,
    pose3,
    scanline_char,
    scanline_label,
    to_pose2,
    xy_to_bearing_range,
)
from cslam_sim.slam.backend.local_step import LocalStep
from cslam_sim.slam.backend.marginals import all_marginal_covariances
from cslam_sim.slam.backend.records import (
    BetweenEdge,
    LandmarkObservation,
    LoopClosureFactor,
    OdometryEdge,
    OptimizeResult,
    PriorRecord,
)
from cslam_sim.slam.backend.solvers import Isam2Solver, NoiseBuilder, solve_gnc, solve_lm


@dataclass
class _Node:
    label: NodeLabel | int
    key: int
    dr: np.ndarray
    vehicle: str | None
    kind: NodeKind


class PoseGraph:
    """Incremental robust factor graph; see the module docstring for conventions."""

    def __init__(self, cfg: BackendConfig | None = None) -> None:
        self.cfg = cfg if cfg is not None else BackendConfig()
        self._graph = gtsam.NonlinearFactorGraph()
        self._vehicle_char: dict[str, str] = {}
        self._scan_char: dict[str, str] = {}
        self._generic_chars: set[str] = set()
        self._nodes: dict[int, _Node] = {}
        self._label_key: dict[NodeLabel | int, int] = {}
        self._known_inliers: list[int] = []
        self._closures: dict[int, LoopClosureFactor] = {}
        self._observations: list[LandmarkObservation] = []
        self._builders: dict[int, tuple[int, NoiseBuilder]] = {}
        """Robust factor index -> (dimension, builder with another noise model)."""
        self._estimate: dict[int, np.ndarray] = {}
        self._pose_row: dict[NodeLabel | int, int] = {}
        """Row of each pose node in node order (of ``_pose_nodes``)."""
        self._pose_nodes: list[_Node] = []
        self._pose_keys: list[int] = []
        """Key of each pose node, by row."""
        self._pose_labels: list[NodeLabel] = []
        """Label of each pose node, by row."""
        self._landmark_nodes: list[_Node] = []
        """The landmark nodes, in the order they were added."""
        self._pose_estimates = np.zeros((0, 3))
        """The last optimisation's estimate of each pose node then in the graph, by row."""
        self._by_index: dict[tuple[str, NodeKind], tuple[list[int], list[_Node]]] = {}
        """A vehicle's nodes of one kind, sorted by index (and their indices)."""
        self._weights: dict[int, float] = {}
        self._obs_weights: dict[int, float] = {}
        self._last: OptimizeResult | None = None
        self._marginals: dict[int, np.ndarray] | None = None
        """Every node's marginal covariance at the last optimum (computed at the first
        :meth:`covariance` after it)."""
        self._marginals_error: str | None = None
        """The message of the error computing ``_marginals`` raised, if it did."""
        self._priors: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._prior_records: list[PriorRecord] = []
        self._odometry: list[OdometryEdge] = []
        self._betweens: list[BetweenEdge] = []
        self._between_at: dict[int, int] = {}
        """Factor index of a replaceable between -> its position in ``_betweens``."""
        self._isam: Isam2Solver | None = None
        self.full_solves = 0
        """GNC solves over the whole graph (every robust solve under ``schedule: every``)."""
        self.frozen_solves = 0
        """``schedule: bounded``: cheap solves with the GNC weights frozen."""
        self.escalations = 0
        """``schedule: bounded``: cheap solves that ended with a new robust factor outside
        its gate: each replaced by a full GNC, or, with ``bounded.escalation: local``, first
        judged by a GNC over the region (``local_escalations`` of them settled there)."""
        self._full_size: int | None = None
        """Graph factors at the last full GNC solve (None: none yet)."""
        self._full_robust = 0
        """Robust factors at the last full GNC solve."""
        self._frozen: gtsam.NonlinearFactorGraph | None = None
        """``schedule: bounded``: the graph with each robust factor judged at the last full
        solve scaled by its weight (weight 0 dropped), factors after it as they are; built
        at the first cheap solve after a full one, then extended."""
        self._frozen_upto = 0
        """Factors of the graph already in ``_frozen`` (a prefix)."""
        self._frozen_index: list[int] = []
        """Graph factor index of each factor of ``_frozen``, by position."""
        self._refreeze = False
        """``bounded.escalation: local`` judged new robust factors in a region: the next
        cheap solve rebuilds ``_frozen`` with their weights."""
        self.local_escalations = 0
        """``bounded.escalation: local``: escalations settled by a GNC over the cheap
        step's region (the others, counted in ``escalations`` too, ran a full GNC)."""
        self._step_isam: Isam2Solver | None = None
        """``bounded.step: isam2``: the iSAM2 holding ``_frozen`` since the last full solve."""
        self._local: LocalStep | None = None
        """``bounded.step: local``: ``_frozen``'s adjacency and the current estimate of every
        node, since the last full (or whole-graph) solve."""
        self.local_fallbacks = 0
        """``bounded.step: local``: cheap solves whose region outgrew
        ``bounded.local_max_fraction`` of the graph (the whole graph was solved)."""
        self._solved_upto = 0
        """Factors of the graph at the last :meth:`optimize` (those after it are new)."""

    # ------------------------------------------------------------------ building
    def add_vehicle(
        self, name: str, char: str, prior_pose: np.ndarray, prior_cov: np.ndarray
    ) -> None:
        """Register a vehicle with its key character and the prior on its node 0.

        The vehicle's node 0 is created at ``prior_pose`` if it does not exist yet."""
        if name in self._vehicle_char:
            raise ConfigError(f"vehicles.{name}", "vehicle already added")
        if len(char) != 1 or char in self._vehicle_char.values() or char in self._generic_chars:
            raise ConfigError(f"vehicles.{name}", f"key char {char!r} must be one unused character")
        if char in self._scan_char.values() or char == LANDMARK_CHAR:
            raise ConfigError(
                f"vehicles.{name}", f"key char {char!r} is used by scan-lines or landmarks"
            )
        self._vehicle_char[name] = char
        key = gtsam.Symbol(char, 0).key()
        if key not in self._nodes:
            self._insert_node(
                (name, 0), key, pose3(prior_pose, f"vehicles.{name}.prior_pose"), name, "anchor"
            )
        noise = gaussian(prior_cov, f"vehicles.{name}.prior_cov")
        self._priors[name] = (pose3(prior_pose, "prior_pose"), np.array(prior_cov, dtype=float))
        self._prior_records.append(PriorRecord((name, 0), *self._priors[name]))
        self._add_factor(gtsam.PriorFactorPose2(key, to_pose2(prior_pose), noise), inlier=True)

    def add_node(self, vehicle: str, index: int, initial: np.ndarray) -> None:
        """Add the submap-anchor node ``index`` of ``vehicle`` with its DR pose as initial."""
        char = self._char(vehicle)
        key = gtsam.Symbol(char, index).key()
        self._insert_node((vehicle, index), key, pose3(initial, "initial"), vehicle, "anchor")

    def add_scanline(self, vehicle: str, index: int, initial: np.ndarray) -> NodeLabel:
        """Add scan-line node ``index`` of ``vehicle`` (DR pose of the ping as initial);
        returns its label ``(vehicle + "/scan", index)``. Chain scan-lines with
        :meth:`add_pose_between`."""
        char = self._char(vehicle)
        if vehicle not in self._scan_char:
            sc = scanline_char(char, vehicle)
            if sc in self._vehicle_char.values() or sc in self._generic_chars:
                raise ConfigError(
                    f"vehicles.{vehicle}", f"scan-line key char {sc!r} is already used"
                )
            self._scan_char[vehicle] = sc
        label = scanline_label(vehicle, index)
        key = gtsam.Symbol(self._scan_char[vehicle], index).key()
        self._insert_node(label, key, pose3(initial, "initial"), vehicle, "scanline")
        return label

    def add_node_generic(self, key_char: str, index: int, initial: np.ndarray) -> None:
        """Add a ``Pose2`` node of no vehicle, labelled ``(key_char, index)``."""
        if len(key_char) != 1 or key_char in self._vehicle_char.values():
            raise ConfigError(
                "key_char", f"{key_char!r} must be one character not used by a vehicle"
            )
        if key_char in self._vehicle_char:
            raise ConfigError("key_char", f"{key_char!r} is also a vehicle name")
        if key_char in self._scan_char.values() or key_char == LANDMARK_CHAR:
            raise ConfigError("key_char", f"{key_char!r} is used by scan-lines or landmarks")
        self._generic_chars.add(key_char)
        key = gtsam.Symbol(key_char, index).key()
        self._insert_node((key_char, index), key, pose3(initial, "initial"), None, "generic")

    def add_landmark(self, index: int, initial: np.ndarray) -> None:
        """Add ``Point2`` landmark ``index`` at world position ``initial`` (e.g. the
        observing pose's current estimate composed with its first observation)."""
        xy = point2(initial, f"landmark {index}.initial")
        self._insert_node(int(index), landmark_key(index), xy, None, "landmark")

    def add_prior_generic(
        self, key_char: str, index: int, pose: np.ndarray, cov: np.ndarray
    ) -> int:
        """Prior (known inlier) on a node named by key char; returns its factor index."""
        return self.add_pose_prior(self._label_from_char(key_char, index), pose, cov)

    def add_pose_prior(self, node: NodeLabel, pose: np.ndarray, cov: np.ndarray) -> int:
        """Prior (known inlier) on any pose node; returns its factor index."""
        key = self._key(node)
        noise = gaussian(cov, "prior.cov")
        value = pose3(pose, "prior")
        self._prior_records.append(PriorRecord(node, value, np.array(cov, dtype=float)))
        return self._add_factor(gtsam.PriorFactorPose2(key, to_pose2(value), noise), inlier=True)

    def add_landmark_prior(self, index: int, xy: np.ndarray, cov: np.ndarray) -> int:
        """Prior (known inlier) on a landmark's world position (2×2 covariance, m²)."""
        key = self._landmark(index)
        value = point2(xy, "landmark prior")
        noise = gaussian(cov, "landmark prior.cov", dim=2)
        self._prior_records.append(PriorRecord(int(index), value, np.array(cov, dtype=float)))
        return self._add_factor(gtsam.PriorFactorPoint2(key, value, noise), inlier=True)

    def add_odometry(
        self, vehicle: str, i: int, j: int, delta: np.ndarray, cov: np.ndarray
    ) -> None:
        """Odometry ``DR_j ⊖ DR_i`` between two consecutively received anchors of one
        vehicle (``j - i > 1`` when submaps in between were lost; the anchors of other
        product kinds are numbered apart, so ``j < i`` too when one arrives after)."""
        if i == j:
            raise ConfigError("odometry", f"need two different nodes, got {i} twice")
        ka, kb = self._key((vehicle, i)), self._key((vehicle, j))
        factor = gtsam.BetweenFactorPose2(ka, kb, to_pose2(delta), gaussian(cov, "odometry.cov"))
        self._add_factor(factor, inlier=self.cfg.known_inliers_odometry)
        edge = OdometryEdge(
            vehicle, i, j, pose3(delta, "odometry.delta"), np.array(cov, dtype=float)
        )
        self._odometry.append(edge)
        self._betweens.append(
            BetweenEdge((vehicle, i), (vehicle, j), edge.delta, edge.cov, "odometry")
        )

    def add_loop_closure(
        self, va: str, ia: int, vb: str, ib: int, delta: np.ndarray, cov: np.ndarray
    ) -> int:
        """Loop closure ``between(pose(va, ia), pose(vb, ib)) ≈ delta``; returns its id."""
        kind: Literal["intra", "inter"] = "intra" if va == vb else "inter"
        return self._add_robust((va, ia), (vb, ib), delta, cov, kind)

    def add_between(
        self,
        char_a: str,
        ia: int,
        char_b: str,
        ib: int,
        delta: np.ndarray,
        cov: np.ndarray,
        known_inlier: bool = True,
    ) -> int:
        """:meth:`add_pose_between` on two nodes named by key character (a vehicle's
        anchor char, its scan-line char, or a generic char)."""
        a, b = self._label_from_char(char_a, ia), self._label_from_char(char_b, ib)
        return self.add_pose_between(a, b, delta, cov, known_inlier)

    def add_pose_between(
        self,
        a: NodeLabel,
        b: NodeLabel,
        delta: np.ndarray,
        cov: np.ndarray,
        known_inlier: bool = True,
        replaces: int | None = None,
    ) -> int:
        """Between factor ``between(a, b) ≈ delta`` on any two pose nodes (e.g. a
        scan-line chain, or a scan-line to its submap anchor). Known inliers return the
        factor index; robust ones (``known_inlier=False``) get a loop-closure id and a
        weight. ``replaces``: the id an earlier call of the same kind returned (a factor
        index, or a robust edge's id, loop closures included); that factor is replaced by
        this one, which keeps its id, its slot and its kind, and the id is returned."""
        if replaces is not None:
            return self._replace_between(replaces, a, b, delta, cov, known_inlier)
        if not known_inlier:
            return self._add_robust(a, b, delta, cov, "generic")
        factor = gtsam.BetweenFactorPose2(
            self._key(a), self._key(b), to_pose2(delta), gaussian(cov, "between.cov")
        )
        index = self._add_factor(factor, inlier=True)
        self._between_at[index] = len(self._betweens)
        self._betweens.append(
            BetweenEdge(a, b, pose3(delta, "between.delta"), np.array(cov, dtype=float), "between")
        )
        return index

    def add_landmark_observation(
        self,
        node: NodeLabel,
        landmark: int,
        xy: np.ndarray,
        cov: np.ndarray,
        known_inlier: bool = False,
    ) -> int:
        """Landmark ``landmark`` seen at ``xy`` (metres, body frame of pose ``node``) with
        2×2 covariance ``cov`` in that frame; robust (weighted, gated at 2 dof) unless
        ``known_inlier``. Returns the observation id (key of
        ``OptimizeResult.obs_weights``). Solved as the equivalent bearing-range factor
        (:mod:`cslam_sim.slam.backend.factors`)."""
        z = point2(xy, "landmark observation.xy")
        cov = np.array(cov, dtype=float)
        gaussian(cov, "landmark observation.cov", dim=2)  # validates
        bearing, range_m, cov_br = xy_to_bearing_range(z, cov, "landmark observation.xy")
        return self._add_observation(node, landmark, z, cov, bearing, range_m, cov_br, known_inlier)

    def add_landmark_bearing_range(
        self,
        node: NodeLabel,
        landmark: int,
        bearing_rad: float,
        range_m: float,
        cov: np.ndarray,
        known_inlier: bool = False,
    ) -> int:
        """Landmark seen at ``bearing_rad`` (from the pose's x axis, counter-clockwise) and
        ``range_m``, with 2×2 covariance over ``(bearing, range)`` (rad², rad·m, m²);
        otherwise as :meth:`add_landmark_observation`."""
        if not (np.isfinite(bearing_rad) and np.isfinite(range_m) and range_m > 0):
            raise ConfigError(
                "landmark observation",
                f"need a finite bearing and range > 0, got {bearing_rad}, {range_m}",
            )
        cov_br = np.array(cov, dtype=float)
        gaussian(cov_br, "landmark observation.cov", dim=2)
        z = range_m * np.array([np.cos(bearing_rad), np.sin(bearing_rad)])
        jac = np.array(
            [[-z[1], np.cos(bearing_rad)], [z[0], np.sin(bearing_rad)]]
        )  # ∂(x, y)/∂(b, r)
        cov_xy = jac @ cov_br @ jac.T
        return self._add_observation(
            node, landmark, z, cov_xy, float(bearing_rad), float(range_m), cov_br, known_inlier
        )

    def _add_observation(
        self,
        node: NodeLabel,
        landmark: int,
        z: np.ndarray,
        cov_xy: np.ndarray,
        bearing: float,
        range_m: float,
        cov_br: np.ndarray,
        known_inlier: bool,
    ) -> int:
        pose_key, land_key = self._key(node), self._landmark(landmark)
        if self._nodes[pose_key].kind == "landmark":
            raise ConfigError("landmark observation", f"observer {node} is a landmark, not a pose")

        def build(noise: gtsam.noiseModel.Base) -> gtsam.BearingRangeFactor2D:
            return bearing_range_factor(pose_key, land_key, bearing, range_m, noise)

        index = self._add_factor(
            build(gaussian(cov_br, "landmark observation.cov", dim=2)), inlier=known_inlier
        )
        obs = LandmarkObservation(
            len(self._observations), node, int(landmark), z, cov_xy, cov_br, not known_inlier, index
        )
        self._observations.append(obs)
        if obs.robust:
            self._builders[index] = (2, build)
        return obs.obs_id

    # ------------------------------------------------------------------ queries
    def loop_closures(self) -> list[LoopClosureFactor]:
        """Every robust ``Pose2`` edge, in insertion order."""
        return list(self._closures.values())

    def observations(self) -> list[LandmarkObservation]:
        """Every landmark observation, in insertion order."""
        return list(self._observations)

    def between_edges(self) -> list[BetweenEdge]:
        """Every ``Pose2`` between (odometry, known-inlier, robust), in insertion order."""
        return list(self._betweens)

    def priors(self) -> list[PriorRecord]:
        """Every prior (vehicles' start priors first as added), in insertion order."""
        return list(self._prior_records)

    def vehicles(self) -> dict[str, tuple[str, np.ndarray, np.ndarray]]:
        """``name -> (key char, prior pose, prior covariance)``, in registration order."""
        return {n: (c, *self._priors[n]) for n, c in self._vehicle_char.items()}

    def odometry(self) -> list[OdometryEdge]:
        """Every odometry edge, in insertion order."""
        return list(self._odometry)

    def nodes(self) -> list[NodeLabel]:
        """Labels of every pose node (not landmarks), in insertion order."""
        return [n.label for n in self._nodes.values() if n.kind != "landmark"]  # type: ignore[misc]

    def node_kind(self, label: NodeLabel | int) -> NodeKind:
        return self._nodes[self._key(label)].kind

    def node_vehicle(self, label: NodeLabel) -> str | None:
        """The vehicle an anchor or scan-line belongs to (None for generic nodes)."""
        return self._nodes[self._key(label)].vehicle

    def factor_count(self) -> int:
        """Factors in the graph (priors, odometry, betweens, closures, observations)."""
        return int(self._graph.size())

    def landmark_ids(self) -> list[int]:
        return [int(n.label) for n in self._nodes.values() if n.kind == "landmark"]  # type: ignore[arg-type]

    def initial(self, label: NodeLabel | int) -> np.ndarray:
        """The DR (initial) pose, or landmark position, a node was added with."""
        return self._nodes[self._key(label)].dr.copy()

    def poses(self) -> dict[NodeLabel, np.ndarray]:
        """Latest estimate of every pose node (DR initial for nodes never optimised)."""
        return {
            n.label: self._estimate.get(k, n.dr).copy()  # type: ignore[misc]
            for k, n in self._nodes.items()
            if n.kind != "landmark"
        }

    def estimate(self, label: NodeLabel | int) -> np.ndarray:
        """Latest estimate of one pose node or landmark (its initial value if never
        optimised): one entry of :meth:`poses` or :meth:`landmarks` without building them."""
        k = self._key(label)
        return self._estimate.get(k, self._nodes[k].dr).copy()

    def estimates(self, labels: Sequence[NodeLabel]) -> np.ndarray:
        """(n, 3) latest estimates of pose nodes, row ``i`` = :meth:`estimate` of ``labels[i]``
        (one call instead of one per node)."""
        try:
            rows = np.fromiter(map(self._pose_row.__getitem__, labels), dtype=np.intp, count=len(labels))
        except KeyError:  # not a pose node: let estimate() say so
            est, nodes = self._estimate, self._nodes
            return np.array([est.get(k, nodes[k].dr) for k in map(self._key, labels)], dtype=float).reshape(-1, 3)
        out = np.empty((len(rows), 3))
        optimised = rows < len(self._pose_estimates)  # nodes added since keep their initial value
        out[optimised] = self._pose_estimates[rows[optimised]]
        for i in np.flatnonzero(~optimised):
            out[i] = self._pose_nodes[rows[i]].dr
        return out

    def landmarks(self) -> dict[int, np.ndarray]:
        """Latest estimate of every landmark (initial position if never optimised)."""
        return {int(n.label): self._estimate.get(n.key, n.dr).copy()  # type: ignore[arg-type]
                for n in self._landmark_nodes}

    def lc_weight(self, lc_id: int) -> float | None:
        """Weight of a robust edge at the last solve (None: added after it)."""
        return self._weights.get(lc_id)

    def obs_weight(self, obs_id: int) -> float | None:
        """Weight of a robust landmark observation at the last solve (None: added after
        it, or a known inlier)."""
        return self._obs_weights.get(obs_id)

    @property
    def last_result(self) -> OptimizeResult | None:
        return self._last

    def marginal_covariance(self, vehicle: str, index: int) -> np.ndarray:
        """3×3 marginal covariance of submap anchor ``index`` of ``vehicle``; see
        :meth:`covariance`."""
        return self.covariance((vehicle, index))

    def covariance(self, node: NodeLabel | int) -> np.ndarray:
        """Marginal covariance of a pose node (3×3, Pose2 tangent, local frame) or a
        landmark index (2×2, world frame) at the last optimum. Batch solvers: from the
        graph with robust factors scaled by their weights (weight-0 factors dropped),
        every node's in one pass over its Bayes tree at the first call after an optimize
        (:mod:`cslam_sim.slam.backend.marginals`), then cached; iSAM2: its Bayes tree
        (robust factors at their M-estimator weights)."""
        if self._last is None:
            raise RuntimeError("marginal covariance needs optimize() first")
        key = self._key(node)
        if self._isam is not None:
            return self._isam.marginal_covariance(key)
        if self._marginals is None:
            dims = {k: 2 if n.kind == "landmark" else 3 for k, n in self._nodes.items()}
            try:
                self._marginals = all_marginal_covariances(self._weighted_graph(),
                                                           self._values(self._estimate), dims)
            except RuntimeError as exc:  # an indeterminant system: every key's call says so
                self._marginals = {}
                self._marginals_error = str(exc)
        if self._marginals_error is not None:
            raise RuntimeError(self._marginals_error)
        if key not in self._marginals:
            raise RuntimeError(f"node {node} is in no factor of the weighted graph: it has no marginal")
        return self._marginals[key].copy()

    def landmark_covariance(self, index: int) -> np.ndarray:
        """2×2 world-frame marginal covariance of landmark ``index``."""
        return self.covariance(int(index))

    # ------------------------------------------------------------------ solving
    def optimize(self, final: bool = False) -> OptimizeResult:
        """Optimise the graph: batch GNC over the robust factors (or plain LM when there
        are none / ``kind: lm``), or one incremental iSAM2 step (``kind: isam2``).

        ``schedule: bounded`` (kind gnc): a full GNC only when :meth:`_full_due` says so
        (always with ``final``); otherwise one LM solve from the warm start with the last
        weights frozen (:meth:`_solve_frozen`), replaced by a full GNC when a robust factor
        added since the last full solve ends outside its gate. ``schedule: every`` ignores
        ``final``: every call is a full solve."""
        t0 = time.perf_counter()
        robust_idx = [lc.factor_index for lc in self._closures.values()]
        robust_idx += [o.factor_index for o in self._observations if o.robust]
        frozen = None
        if self.cfg.kind == "isam2":
            if self._isam is None:
                self._isam = Isam2Solver(self.cfg)
            values = self._warm_start(skip=self._isam.fed_keys)
            solved, iters, weights = self._isam.update(self._graph, self._builders, values)
            method = "isam2"
        else:
            lm_params = gtsam.LevenbergMarquardtParams()
            lm_params.setMaxIterations(self.cfg.max_iterations)
            if self.cfg.kind == "lm" or not robust_idx:
                solved, iters, weights = solve_lm(self._graph, self._warm_start(), lm_params)
                method = "lm"
            else:
                if self.cfg.schedule == "bounded" and not self._full_due(final, len(robust_idx)):
                    frozen = self._solve_frozen(lm_params, robust_idx)
                    if frozen is None:
                        self.escalations += 1
                if frozen is not None:
                    solved, iters, weights = frozen
                    method = f"gnc-{self.cfg.loss}-frozen"
                    self.frozen_solves += 1
                else:
                    values = self._warm_start()
                    dims = {idx: self._builders[idx][0] for idx in robust_idx}
                    solved, iters, weights = solve_gnc(
                        self.cfg,
                        self._graph,
                        values,
                        lm_params,
                        self._known_inliers,
                        dims,
                        self._initial_weights(),
                    )
                    method = f"gnc-{self.cfg.loss}"
                    self.full_solves += 1
                    self._full_size = int(self._graph.size())
                    self._full_robust = len(robust_idx)
                    self._frozen = None
                    self._refreeze = False
                    self._step_isam = None
                    self._local = None
        self._solved_upto = int(self._graph.size())
        pose_rows = self._read_poses(solved)
        moved = self._moved_rows(pose_rows)
        self._pose_estimates = pose_rows
        if moved.size:
            # only the estimates this solve changed (bit for bit) or first gave are written
            # again: a cheap solve moves a region, so this stays proportional to it
            fresh = pose_rows[moved]
            fresh.setflags(write=False)
            for k, row in zip(map(self._pose_keys.__getitem__, moved.tolist()), fresh, strict=True):
                self._estimate[k] = row
        for n in self._landmark_nodes:
            self._estimate[n.key] = np.asarray(solved.atPoint2(n.key), dtype=float).copy()
        self._weights = {lc_id: weights[lc.factor_index] for lc_id, lc in self._closures.items()}
        self._obs_weights = {
            o.obs_id: weights[o.factor_index] for o in self._observations if o.robust
        }
        self._marginals = None
        self._marginals_error = None
        if frozen is not None and not self._refreeze:
            # the frozen graph holds each robust factor at its weight: the same sum, in one call
            error = self._frozen.error(solved)  # type: ignore[union-attr]
        else:
            error = self._graph.error(solved) - sum(
                (1.0 - float(weights[idx])) * self._graph.at(idx).error(solved) for idx in robust_idx
            )
        labels = self._pose_labels
        poses = dict(zip(labels, pose_rows.copy(), strict=True))  # = self.poses(), each a copy
        self._last = OptimizeResult(
            poses=poses,
            moved={labels[i]: poses[labels[i]] for i in moved.tolist()},
            lc_weights=dict(self._weights),
            iterations=iters,
            error=float(error),
            method=method,
            wall_s=time.perf_counter() - t0,
            rejected=[i for i, w in self._weights.items() if w < 0.5],
            landmarks=self.landmarks(),
            obs_weights=dict(self._obs_weights),
            rejected_observations=[i for i, w in self._obs_weights.items() if w < 0.5],
        )
        return self._last

    # ------------------------------------------------------------------ internals
    def _full_due(self, final: bool, robust: int) -> bool:
        """``schedule: bounded``: whether this solve must be a full GNC — the final one,
        the first with robust factors, the first after a factor was replaced, or once the
        graph has grown by ``bounded.growth`` (or ``bounded.max_closures`` robust factors)
        since the last full solve."""
        if final or self._full_size is None:
            return True
        b = self.cfg.bounded
        if self._graph.size() >= (1.0 + b.growth) * self._full_size:
            return True
        return b.max_closures is not None and robust - self._full_robust >= b.max_closures

    def _solve_frozen(
        self, lm_params: gtsam.LevenbergMarquardtParams, robust_idx: list[int]
    ) -> tuple[gtsam.Values, int, np.ndarray] | None:
        """The cheap step between full GNC solves, on the graph with every robust factor at
        its last weight (new ones at 1): one LM solve from the warm start
        (``bounded.step: lm``), or one iSAM2 update holding that graph since the last full
        solve (``isam2``: only the new factors and nodes are fed; ``isam2.*`` tune it, with
        no M-estimator). ``None`` (escalate to a full GNC) when ``bounded.escalate`` and a
        robust factor added since the last full solve, still at weight ≥ 0.5, ends with d²
        above its gate, or when iSAM2 fails."""
        size = int(self._graph.size())
        if self._frozen is None or self._refreeze:
            self._frozen_index = []
            self._frozen = self._weighted_graph(self._frozen_index)
            self._refreeze = False
            self._step_isam = None
            self._local = None
        else:
            for idx in range(self._frozen_upto, size):
                self._frozen.add(self._graph.at(idx))
                self._frozen_index.append(idx)
        self._frozen_upto = size
        local = None
        if self.cfg.bounded.step == "isam2":
            if self._step_isam is None:
                isam2 = self.cfg.isam2.model_copy(update={"robust_loss": "none"})
                self._step_isam = Isam2Solver(self.cfg.model_copy(update={"isam2": isam2}))
            try:
                values = self._warm_start(skip=self._step_isam.fed_keys)
                solved, iters, _ = self._step_isam.update(self._frozen, {}, values)
            except RuntimeError:  # e.g. an indeterminant system: let GNC solve it
                self._step_isam = None
                self._frozen = None
                return None
        elif self.cfg.bounded.step == "local":
            local = self._solve_local(lm_params)
            if local is None:
                self.local_fallbacks += 1
                self._local = None
                solved, iters, _ = solve_lm(self._frozen, self._warm_start(), lm_params)
            else:
                solved, iters = local
        else:
            solved, iters, _ = solve_lm(self._frozen, self._warm_start(), lm_params)
        weights = self._initial_weights()
        if self.cfg.bounded.escalate and self._outside_gate(solved, robust_idx, weights):
            if self.cfg.bounded.escalation != "local" or local is None:
                return None
            try:
                solved, more = self._judge_region(lm_params, weights)
            except RuntimeError:  # e.g. an indeterminant region: the full GNC solves it
                return None
            iters += more
            if self._outside_gate(solved, robust_idx, weights):
                return None
            self.local_escalations += 1
            self.escalations += 1
        return solved, iters, weights

    def _unjudged(self, idx: int, weights: np.ndarray) -> bool:
        """Whether graph factor ``idx`` is a robust factor added since the last full solve
        and still at weight ≥ 0.5: one the escalation test (and a region's GNC) judges."""
        return idx >= self._full_size and idx in self._builders and weights[idx] >= 0.5  # type: ignore[operator]

    def _outside_gate(self, solved: gtsam.Values, robust_idx: list[int], weights: np.ndarray) -> bool:
        """Whether a robust factor added since the last full solve, at weight ≥ 0.5, ends
        with d² above its gate at ``solved``."""
        full = self._full_size
        return any(self._unjudged(idx, weights)
                   and 2.0 * float(self._graph.at(idx).error(solved)) > self.cfg.gate(self._builders[idx][0])
                   for idx in robust_idx if idx >= full)  # type: ignore[operator]

    def _judge_region(self, lm_params: gtsam.LevenbergMarquardtParams,
                      weights: np.ndarray) -> tuple[gtsam.Values, int]:
        """``bounded.escalation: local``: a GNC over the local step's last region, its
        boundary held, robust over the factors added since the last full solve that are
        still at weight ≥ 0.5 (each as added, not as frozen), every other factor a known
        inlier. Their weights are written into ``weights``; the region's estimate into the
        step's; ``(every node's values, GNC iterations)``. A factor the region's GNC
        weighs below 1 makes the next cheap solve rebuild the frozen graph."""
        step = self._local
        assert step is not None and step.last is not None
        # slot in the region's graph -> (frozen position, graph index) of each judged factor
        judged = {slot: (pos, self._frozen_index[pos]) for slot, pos in enumerate(step.last[0])
                  if self._unjudged(self._frozen_index[pos], weights)}
        graph, values = step.last_problem({pos: self._graph.at(idx) for pos, idx in judged.values()})
        dims = {slot: self._builders[idx][0] for slot, (_, idx) in judged.items()}
        known = [i for i in range(int(graph.size())) if i not in dims]
        solved, iters, w = solve_gnc(self.cfg, graph, values, lm_params, known, dims, np.ones(graph.size()))
        step.update(solved, step.last[2])
        for slot, (_, idx) in judged.items():
            weights[idx] = w[slot]
            if weights[idx] < 1.0:
                self._refreeze = True
        return step.values, iters

    def _solve_local(self, lm_params: gtsam.LevenbergMarquardtParams) -> tuple[gtsam.Values, int] | None:
        """``bounded.step: local``: solve the region around the factors and nodes added
        since the last solve (:mod:`cslam_sim.slam.backend.local_step`); the estimate of
        every node, or ``None`` when the region outgrew ``bounded.local_max_fraction``."""
        # the step's values hold every node that has an estimate (and only those): the
        # others are the new nodes, which seed the region
        # (every node in the graph at the last solve has an estimate: the pose nodes added
        # since are the rows after the last estimate's)
        added = [self._nodes[k] for k in self._pose_keys[len(self._pose_estimates):]]
        added += [n for n in self._landmark_nodes if n.key not in self._estimate]
        if self._local is None:
            self._local = LocalStep(self._frozen, self._warm_start(), self._landmark_keys(self._nodes))  # type: ignore[arg-type]
        elif added:
            self._local.insert(self._warm_start(among=added), {n.key for n in added if n.kind == "landmark"})
        seeds = {n.key for n in added}
        for idx in range(self._solved_upto, int(self._graph.size())):
            seeds.update(int(k) for k in self._graph.at(idx).keys())
        b = self.cfg.bounded
        return self._local.solve(seeds, lm_params, b.local_hops, b.local_tolerance,
                                 int(b.local_max_fraction * len(self._nodes)))

    def _landmark_keys(self, keys) -> set[int]:  # noqa: ANN001 - an iterable of node keys
        return {k for k in keys if self._nodes[k].kind == "landmark"}

    def _initial_weights(self) -> np.ndarray:
        """Weights for GNC's first (non-robust) solve: the previous call's weights, 1 for
        new robust factors. GNC recomputes every weight from its own schedule afterwards;
        this only keeps the first solve from fighting factors already found false (which
        otherwise takes LM to its iteration cap)."""
        weights = np.ones(self._graph.size())
        for lc_id, w in self._weights.items():
            weights[self._closures[lc_id].factor_index] = w
        for obs_id, w in self._obs_weights.items():
            weights[self._observations[obs_id].factor_index] = w
        return weights

    def _moved_rows(self, pose_rows: np.ndarray) -> np.ndarray:
        """Rows of ``pose_rows`` whose bits differ from the last optimisation's estimate,
        and the rows of pose nodes added since (ascending)."""
        last = self._pose_estimates
        m = len(last)
        same = (np.ascontiguousarray(pose_rows[:m]).view(np.int64) == last.view(np.int64)).all(axis=1)
        return np.concatenate([np.flatnonzero(~same), np.arange(m, len(pose_rows))])

    def _read_poses(self, solved: gtsam.Values) -> np.ndarray:
        """(n, 3) read-only estimates of the pose nodes in ``solved``, in node order: read in
        one call (``extractPose2`` gives them in key order), the same numbers as
        ``from_pose2`` of each."""
        pose_keys = self._pose_keys
        by_key = np.asarray(gtsam.utilities.extractPose2(solved), dtype=float)
        if by_key.shape != (len(pose_keys), 3):  # other Pose2 values in it: one by one
            out = np.array([from_pose2(solved.atPose2(k)) for k in pose_keys], dtype=float).reshape(-1, 3)
        else:
            out = np.empty((len(pose_keys), 3))
            out[np.argsort(np.array(pose_keys, dtype=np.uint64))] = by_key
        out.setflags(write=False)
        return out

    def _warm_start(self, skip: AbstractSet[int] | None = None,
                    among: list[_Node] | None = None) -> gtsam.Values:
        """Initial values: estimate where optimised, else DR moved by the latest
        correction ``est ⊕ dr⁻¹`` of the same vehicle and node kind (identity if none
        yet); landmarks at their estimate or added position. Keys in ``skip`` are left
        out (iSAM2, or the local step, already holds them); ``among``: only these nodes
        (each vehicle's in the graph's order), the rest as if skipped."""
        start: dict[int, np.ndarray] = {}
        skip = skip or set()
        corrections: dict[int, np.ndarray] = {}
        for node in self._nodes.values() if among is None else among:
            if node.key in skip:
                continue
            if node.key in self._estimate:
                start[node.key] = self._estimate[node.key]
            elif node.vehicle:
                start[node.key] = se2.compose(self._correction_before(node, corrections), node.dr)
            else:
                start[node.key] = node.dr
        return self._values(start)

    def _correction_before(self, node: _Node, known: dict[int, np.ndarray]) -> np.ndarray:
        """The correction ``est ⊕ dr⁻¹`` of the optimised node of ``node``'s vehicle and
        kind with the highest index below ``node``'s (identity if none). ``known``: the
        corrections of not optimised nodes found so far (one of them, met on the walk back
        before any optimised node, has the same); ``node``'s is added."""
        indices, nodes = self._by_index[(node.vehicle, node.kind)]  # type: ignore[index]
        correction = np.zeros(3)
        for j in range(bisect.bisect_left(indices, node.label[1]) - 1, -1, -1):  # type: ignore[index]
            if nodes[j].key in self._estimate:
                correction = se2.compose(self._estimate[nodes[j].key], se2.inverse(nodes[j].dr))
                break
            if nodes[j].key in known:
                correction = known[nodes[j].key]
                break
        known[node.key] = correction
        return correction

    def _values(self, estimates: dict[int, np.ndarray]) -> gtsam.Values:
        values = gtsam.Values()
        for key, value in estimates.items():
            if self._nodes[key].kind == "landmark":
                values.insert(key, np.asarray(value, dtype=float))
            else:
                values.insert(key, to_pose2(value))
        return values

    def _weighted_graph(self, index: list[int] | None = None) -> gtsam.NonlinearFactorGraph:
        """The graph with each robust factor's information scaled by its weight (weight 0
        dropped); ``index``, when given, gets each kept factor's graph index."""
        weights = {
            lc.factor_index: self._weights.get(lc.lc_id, 1.0) for lc in self._closures.values()
        }
        weights.update(
            {
                o.factor_index: self._obs_weights.get(o.obs_id, 1.0)
                for o in self._observations
                if o.robust
            }
        )
        covs = {lc.factor_index: lc.cov for lc in self._closures.values()}
        covs.update({o.factor_index: o.cov_bearing_range for o in self._observations if o.robust})
        graph = gtsam.NonlinearFactorGraph()
        for idx in range(self._graph.size()):
            if idx not in self._builders:
                graph.add(self._graph.at(idx))
            elif weights[idx] > 1e-9:
                dim, build = self._builders[idx]
                graph.add(build(gaussian(covs[idx] / weights[idx], "robust factor.cov", dim=dim)))
            else:
                continue
            if index is not None:
                index.append(idx)
        return graph

    def _add_robust(
        self,
        a: NodeLabel,
        b: NodeLabel,
        delta: np.ndarray,
        cov: np.ndarray,
        kind: Literal["intra", "inter", "generic"],
    ) -> int:
        ka, kb = self._key(a), self._key(b)
        if ka == kb:
            raise ConfigError("loop_closure", f"closure from {a} to itself")
        delta = pose3(delta, "loop_closure.delta")
        cov = np.array(cov, dtype=float)

        def build(noise: gtsam.noiseModel.Base) -> gtsam.BetweenFactorPose2:
            return gtsam.BetweenFactorPose2(ka, kb, to_pose2(delta), noise)

        index = self._add_factor(build(gaussian(cov, "loop_closure.cov")), inlier=False)
        self._builders[index] = (3, build)
        lc_id = len(self._closures)
        self._closures[lc_id] = LoopClosureFactor(lc_id, a, b, delta, cov, kind, index)
        self._between_at[index] = len(self._betweens)
        self._betweens.append(BetweenEdge(a, b, delta, cov, "robust", lc_id))
        return lc_id

    def _replace_between(
        self, old: int, a: NodeLabel, b: NodeLabel, delta: np.ndarray, cov: np.ndarray,
        known_inlier: bool,
    ) -> int:
        """Put a new between factor into the slot of between ``old`` (see
        :meth:`add_pose_between`); its next solve sees it in place of the old one."""
        lc = None if known_inlier else self._closures.get(old)
        index = old if known_inlier else (lc.factor_index if lc is not None else -1)
        pos = self._between_at.get(index)
        if pos is None or (self._betweens[pos].kind == "robust") == known_inlier:
            what = "a known-inlier between's factor index" if known_inlier else "a robust edge's id"
            raise ConfigError("between.replaces", f"{old} is not {what}")
        ka, kb = self._key(a), self._key(b)
        if ka == kb:
            raise ConfigError("between", f"between from {a} to itself")
        value, cov = pose3(delta, "between.delta"), np.array(cov, dtype=float)

        def build(noise: gtsam.noiseModel.Base) -> gtsam.BetweenFactorPose2:
            return gtsam.BetweenFactorPose2(ka, kb, to_pose2(value), noise)

        self._graph.replace(index, build(gaussian(cov, "between.cov")))
        self._betweens[pos] = replace(self._betweens[pos], node_a=a, node_b=b, delta=value, cov=cov)
        if lc is not None:
            self._builders[index] = (3, build)
            self._closures[old] = replace(lc, node_a=a, node_b=b, delta=value, cov=cov)
            self._weights.pop(old, None)  # not judged yet: GNC starts it at weight 1
        self._marginals = None
        self._marginals_error = None
        self._frozen = None
        self._step_isam = None
        self._full_size = None  # a bounded schedule re-judges every factor next time
        if self._isam is not None:
            self._isam.replace(index)
        return old

    def _add_factor(self, factor: gtsam.NonlinearFactor, inlier: bool) -> int:
        index = int(self._graph.size())
        self._graph.add(factor)
        if inlier:
            self._known_inliers.append(index)
        return index

    def _insert_node(
        self, label: NodeLabel | int, key: int, dr: np.ndarray, vehicle: str | None, kind: NodeKind
    ) -> None:
        if key in self._nodes or label in self._label_key:
            raise ConfigError("node", f"node {label} already exists")
        node = self._nodes[key] = _Node(label, key, dr, vehicle, kind)
        self._label_key[label] = key
        if kind != "landmark":
            self._pose_row[label] = len(self._pose_nodes)
            self._pose_nodes.append(node)
            self._pose_keys.append(key)
            self._pose_labels.append(label)  # type: ignore[arg-type]
        else:
            self._landmark_nodes.append(node)
        if vehicle:
            indices, nodes = self._by_index.setdefault((vehicle, kind), ([], []))
            at = bisect.bisect_right(indices, label[1])  # type: ignore[index]
            indices.insert(at, label[1])  # type: ignore[index]
            nodes.insert(at, node)

    def _char(self, vehicle: str) -> str:
        if vehicle not in self._vehicle_char:
            raise ConfigError("vehicle", f"unknown vehicle {vehicle!r}; add_vehicle first")
        return self._vehicle_char[vehicle]

    def _label_from_char(self, char: str, index: int) -> NodeLabel:
        for name, c in self._vehicle_char.items():
            if c == char:
                return (name, index)
        for name, c in self._scan_char.items():
            if c == char:
                return scanline_label(name, index)
        return (char, index)

    def _landmark(self, index: int) -> int:
        key = self._label_key.get(int(index))
        if key is None:
            raise ConfigError("landmark", f"unknown landmark {index}; add_landmark first")
        return key

    def _key(self, label: NodeLabel | int) -> int:
        key = self._label_key.get(label)
        if key is None:
            raise ConfigError("node", f"unknown node {label}; add it first")
        return key

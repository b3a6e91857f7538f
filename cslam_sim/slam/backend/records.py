"""Plain records of the pose graph: its edges, observations and priors as added, and the
result of one :meth:`PoseGraph.optimize` call (conventions in
:mod:`cslam_sim.slam.backend.graph`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from cslam_sim.slam.backend.factors import NodeLabel


@dataclass(frozen=True)
class LoopClosureFactor:
    """One robust ``Pose2`` edge (a loop closure, or a generic between added with
    ``known_inlier=False``)."""

    lc_id: int
    """Id returned by :meth:`PoseGraph.add_loop_closure`."""
    node_a: NodeLabel
    node_b: NodeLabel
    delta: np.ndarray
    """Measured ``between(a, b)`` ``[x, y, yaw]``."""
    cov: np.ndarray
    """3×3 covariance, Pose2 tangent ordering, frame of ``a``."""
    kind: Literal["intra", "inter", "generic"]
    factor_index: int
    """Position of the factor in the graph (GNC weight vector index)."""


@dataclass(frozen=True)
class OdometryEdge:
    """One odometry edge ``DR_j ⊖ DR_i`` of a vehicle (as added)."""

    vehicle: str
    i: int
    j: int
    delta: np.ndarray
    cov: np.ndarray


@dataclass(frozen=True)
class BetweenEdge:
    """Any ``Pose2`` between factor, in insertion order (for writers such as g2o)."""

    node_a: NodeLabel
    node_b: NodeLabel
    delta: np.ndarray
    cov: np.ndarray
    kind: Literal["odometry", "between", "robust"]
    """odometry (:meth:`PoseGraph.add_odometry`), a known-inlier between, or a robust edge
    (loop closure / robust between) whose id is ``lc_id``."""
    lc_id: int | None = None


@dataclass(frozen=True)
class LandmarkObservation:
    """Landmark ``landmark`` seen at ``xy`` in the body frame of pose node ``node``."""

    obs_id: int
    node: NodeLabel
    landmark: int
    xy: np.ndarray
    cov: np.ndarray
    """2×2 covariance of ``xy`` in the body frame of ``node``."""
    cov_bearing_range: np.ndarray
    """The same uncertainty over ``(bearing, range)``: the factor's noise model."""
    robust: bool
    factor_index: int


@dataclass(frozen=True)
class PriorRecord:
    """A prior on a pose node (``[x, y, yaw]``, 3×3) or a landmark (``[x, y]``, 2×2)."""

    node: NodeLabel | int
    """Pose label, or landmark index."""
    value: np.ndarray
    cov: np.ndarray


@dataclass
class OptimizeResult:
    """Output of one :meth:`PoseGraph.optimize` call."""

    poses: dict[NodeLabel, np.ndarray]
    """Optimised ``[x, y, yaw]`` of every pose node."""
    lc_weights: dict[int, float]
    """Weight in [0, 1] per loop-closure id (1 = inlier); all 1 for ``kind: lm``."""
    iterations: int
    """GNC outer iterations (0 when GNC stopped at once or was not needed), LM iterations
    for ``kind: lm`` and graphs without robust factors, iSAM2 update() calls."""
    error: float
    """Final error ``0.5·Σ wₖ dₖ²`` of the weighted graph."""
    method: str
    """What ran: ``gnc-tls``, ``gnc-gm``, ``lm`` or ``isam2``; ``gnc-tls-frozen`` /
    ``gnc-gm-frozen`` for a bounded schedule's cheap solve (LM, GNC weights frozen)."""
    wall_s: float = 0.0
    """Wall-clock time of the call."""
    moved: dict[NodeLabel, np.ndarray] = field(default_factory=dict)
    """The entries of ``poses`` this call changed (any bit) or gave a node first: the
    others are the previous call's estimates, unchanged."""
    rejected: list[int] = field(default_factory=list)
    """Loop-closure ids with weight < 0.5."""
    landmarks: dict[int, np.ndarray] = field(default_factory=dict)
    """Optimised ``[x, y]`` of every landmark."""
    obs_weights: dict[int, float] = field(default_factory=dict)
    """Weight per robust landmark-observation id."""
    rejected_observations: list[int] = field(default_factory=list)
    """Robust landmark-observation ids with weight < 0.5."""

    @property
    def cheap(self) -> bool:
        """A bounded schedule's cheap solve (weights frozen), not a full one."""
        return self.method.endswith("-frozen")

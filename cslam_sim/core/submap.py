"""The ``Submap`` data object (docs/outputs.md, "Frames and grids").

A submap keeps its MBES points relative to its **anchor pose** (the DR pose of its
middle ping), its grid axis-aligned in world coordinates as estimated by DR at
creation, the anchor's DR pose and cumulative DR covariance, and each ping's DR pose
relative to the anchor. The points and their ping numbers, which only scoring reads, may
be spilled to disk when the submap closes (a mission's submaps are): they are then
:class:`~cslam_sim.core.spill.SpilledArray` handles, read with ``np.asarray``. Moving a submap = applying the rigid correction
``est_anchor ⊖ dr_anchor`` to its points. Its ground truth (true anchor, true-pose
points) lives in the mission's truth side table (``cslam_sim.core.truth``), not here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.grid import Grid
from cslam_sim.core.product import ProductKey
from cslam_sim.core.spill import SpilledArray


@dataclass
class Submap:
    """A bathymetric submap: the ``bathy`` product."""

    product: ClassVar[str] = "bathy"
    """Its product kind (``mapping.products.PRODUCTS``)."""
    vehicle: str
    """Name of the vehicle that made it."""
    index: int
    """Submap index within its vehicle, from 0."""
    t_start_s: float
    t_end_s: float
    points_anchor: np.ndarray | SpilledArray
    """(N, 3): x, y in the anchor frame (m), depth positive down (m); float32 as the
    builder keeps them (placing them gives float64 world points). A handle when the
    builder spilled them: ``np.asarray`` reads them (a fresh copy each time)."""
    ping_times_s: np.ndarray
    """(P,) simulated time of each ping."""
    ping_poses_rel: np.ndarray
    """(P, 3) each ping's DR pose relative to the anchor."""
    point_ping: np.ndarray | SpilledArray
    """(N,) index of the ping each point came from (int16 as the builder keeps them; a
    handle when spilled, as ``points_anchor``)."""
    anchor_dr: np.ndarray
    """(3,) DR pose of the anchor (middle ping), world frame."""
    anchor_cov: np.ndarray
    """(3, 3) cumulative DR covariance of the anchor pose (x, y, yaw; m², rad²)."""
    grid: Grid
    """IDW grid at the submap resolution, axis-aligned in the world (DR) frame."""
    anchor_ping: int = 0
    """Index (within this submap) of the anchor ping."""
    meta: dict = field(default_factory=dict)

    @property
    def key(self) -> tuple[str, int]:
        """``(vehicle, index)``: the submap among the server's grid entries."""
        return (self.vehicle, self.index)

    @property
    def product_key(self) -> ProductKey:
        """``(vehicle, "bathy", index)``: the key of the truth table and the store."""
        return (self.vehicle, self.product, self.index)

    @property
    def n_pings(self) -> int:
        return len(self.ping_times_s)

    def points_world(self, anchor: np.ndarray | None = None) -> np.ndarray:
        """Points in the world frame placed at ``anchor`` (default: the DR anchor; the
        points are read once, spilled or not)."""
        pose = self.anchor_dr if anchor is None else np.asarray(anchor, dtype=float)
        return se2.transform_points(pose, self.points_anchor)

    def ping_poses_world(self, anchor: np.ndarray | None = None) -> np.ndarray:
        pose = self.anchor_dr if anchor is None else np.asarray(anchor, dtype=float)
        return se2.compose(np.broadcast_to(pose, self.ping_poses_rel.shape), self.ping_poses_rel)

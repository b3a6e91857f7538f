"""Submaps: accumulate projected MBES pings, break, grid (the ``bathy`` product's rule).

Pings are accumulated per vehicle and a submap is broken

* by ping count (``criteria.kind: count``, the default; ``submaps.pings`` = 300), or
* by the Roman & Singh (2005, §IV-B) criteria (``criteria.kind: roman_singh``): the
  *minimum* size needs enough 3-D information — the condition number of the point
  covariance ``(1/N) Σ (m_i − m̄)(m_i − m̄)ᵀ`` must be at most ``max_condition`` (a
  dominantly planar map is poorly conditioned) once ``pings`` have been collected; the
  *maximum* size is reached when the DR position uncertainty relative to the submap
  origin exceeds ``max_dr_std_m``, independent of the minimum condition ("breaking the
  sub-map before the DR navigation error begins dominating the mapping error");
  ``max_pings`` caps both.

A finished submap keeps its points in the frame of its anchor (the DR pose of its
middle ping), each ping's DR pose relative to the anchor, and an IDW grid at
``resolution_m``, axis-aligned in the world frame as estimated by DR (docs/outputs.md,
"Frames and grids"). The true anchor pose and the true-pose points go to the mission's
truth side table (``cslam_sim.core.truth``), never into the submap.

Given a spill file (a mission's, ``cslam_sim.core.spill``), the builder writes the three
arrays only scoring reads — the points in the anchor frame, each point's ping and the
true-pose points — to it when it closes a submap, and the submap and its truth row hold
handles that read them back; without one they hold the arrays.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from cslam_sim.core import se2
from cslam_sim.core.spill import SpillFile, spill_or_keep
from cslam_sim.core.submap import Submap
from cslam_sim.core.truth import ProductTruth, TruthTable
from cslam_sim.mapping.gridding import idw_grid
from cslam_sim.world.dr import q_matrix


class SubmapCriteria(BaseModel):
    """``submaps.criteria``: when to break a submap."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["count", "roman_singh"] = Field(
        "count", description="count: every `pings` pings; roman_singh: 3-D information / DR uncertainty."
    )
    max_condition: float = Field(
        2000.0, gt=1, description="roman_singh: largest acceptable condition number of the point covariance."
    )
    max_dr_std_m: float = Field(
        5.0, gt=0, description="roman_singh: break when the DR position std since the submap origin exceeds this (m)."
    )
    min_pings: int = Field(50, ge=2, description="roman_singh: never break below this many pings.")
    max_pings: int = Field(1200, ge=2, description="roman_singh: always break at this many pings.")


class SubmapConfig(BaseModel):
    """``submaps``: accumulation and gridding."""

    model_config = ConfigDict(extra="forbid")

    pings: int = Field(300, ge=2, description="Pings per submap (at 1 Hz, seconds).")
    resolution_m: float = Field(
        5.0, ge=0.01, le=655.35,
        description="Grid resolution r of each submap (m): a multiple of 0.01 m up to 655.35 m "
                    "(the submap header stores it in centimetres in 16 bits).")
    criteria: SubmapCriteria = Field(default_factory=SubmapCriteria, description="Break criteria.")
    idw_radius_cells: float = Field(1.0, gt=0, description="IDW search radius in cells.")
    idw_power: float = Field(2.0, gt=0, description="IDW distance power.")
    min_final_pings: int = Field(
        150, ge=2, description="At mission end a partial submap is kept if it has at least this many pings."
    )

    @field_validator("resolution_m")
    @classmethod
    def _whole_centimetres(cls, v: float) -> float:
        if abs(v * 100.0 - round(v * 100.0)) > 1e-6:
            raise ValueError("must be a multiple of 0.01 m (the submap header stores centimetres)")
        return v


class SubmapBuilder:
    """Accumulates one vehicle's pings and emits ``Submap`` objects."""

    def __init__(self, vehicle: str, cfg: SubmapConfig, noise_level: float,
                 truth: TruthTable | None = None, spill: SpillFile | None = None) -> None:
        self.vehicle = vehicle
        self.truth = truth if truth is not None else TruthTable()
        """Where the truth of each closed submap is recorded (scoring only)."""
        self.spill = spill
        """Where the soundings of each closed submap go (``None``: kept in memory)."""
        self.cfg = cfg
        self.qd = q_matrix(noise_level)
        self.count = 0
        self._reset()

    def _reset(self) -> None:
        self.t: list[float] = []
        self.dr: list[np.ndarray] = []
        self.true: list[np.ndarray] = []
        self.cov: list[np.ndarray] = []
        self.body: list[np.ndarray] = []
        self._p_rel = np.zeros((3, 3))
        self._dt: list[float] = []  # time step before each ping after the first
        self._grown = 0  # how many of those steps ``p_rel`` includes
        self._m1 = np.zeros(3)
        self._m2 = np.zeros((3, 3))
        self._n = 0

    def add(self, t_s: float, dr_pose: np.ndarray, true_pose: np.ndarray, dr_cov: np.ndarray,
            measurement: np.ndarray, dt_s: float) -> Submap | None:
        """The product-builder interface (``mapping.products``): one MBES ping."""
        return self.add_ping(t_s, dr_pose, true_pose, dr_cov, measurement, dt_s)

    def add_ping(self, t_s: float, dr_pose: np.ndarray, true_pose: np.ndarray,
                 dr_cov: np.ndarray, body_points: np.ndarray, dt_s: float) -> Submap | None:
        """Add one ping; returns a finished submap when a break criterion fires."""
        if self.dr:
            self._dt.append(dt_s)  # p_rel grows when it is read (relative_std_m)
        self.t.append(float(t_s))
        self.dr.append(np.asarray(dr_pose, dtype=float))
        self.true.append(np.asarray(true_pose, dtype=float))
        self.cov.append(np.asarray(dr_cov, dtype=float))
        self.body.append(body_points)
        if self.cfg.criteria.kind == "roman_singh" and len(body_points):
            w = se2.transform_points(dr_pose, body_points)
            self._m1 += w.sum(axis=0)
            self._m2 += w.T @ w
            self._n += len(w)
        if self._should_break():
            return self.finish()
        return None

    def _grow_relative_cov(self) -> None:
        """Bring ``_p_rel`` (the DR covariance relative to the submap's first ping) up to the
        last ping: the pending steps' relative motions and headings are computed at once,
        then the covariance grows step by step as before."""
        k0, k1 = self._grown, len(self._dt)
        if k1 == k0:
            return
        poses = np.array(self.dr[k0:k1 + 1])
        u = se2.between(poses[:-1], poses[1:])
        h = poses[:-1, 2] - self.dr[0][2]
        cos_h, sin_h = np.cos(h), np.sin(h)
        for j in range(k1 - k0):
            c, s = cos_h[j], sin_h[j]
            f = np.eye(3)
            f[0, 2] = -(s * u[j, 0] + c * u[j, 1])
            f[1, 2] = c * u[j, 0] - s * u[j, 1]
            g = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            self._p_rel = f @ self._p_rel @ f.T + g @ (self.qd * self._dt[k0 + j]) @ g.T
        self._grown = k1

    def condition_number(self) -> float:
        if self._n < 4:
            return np.inf
        mean = self._m1 / self._n
        cov = self._m2 / self._n - np.outer(mean, mean)
        ev = np.linalg.eigvalsh(cov)
        return float(ev[-1] / max(ev[0], 1e-12))

    @property
    def p_rel(self) -> np.ndarray:
        """(3, 3) DR covariance of the last ping relative to the submap's first ping."""
        self._grow_relative_cov()
        return self._p_rel

    def relative_std_m(self) -> float:
        p = self.p_rel
        return float(np.sqrt(max(p[0, 0] + p[1, 1], 0.0)))

    def _should_break(self) -> bool:
        n = len(self.t)
        crit = self.cfg.criteria
        if crit.kind == "count":
            return n >= self.cfg.pings
        if n >= crit.max_pings:
            return True
        if n >= crit.min_pings and self.relative_std_m() > crit.max_dr_std_m:
            return True
        return n >= self.cfg.pings and n % 10 == 0 and self.condition_number() <= crit.max_condition

    def finish(self, final: bool = False) -> Submap | None:
        """Close the current submap (``final``: at mission end, only if long enough)."""
        n = len(self.t)
        if n == 0 or (final and n < self.cfg.min_final_pings):
            self._reset()
            return None
        mid = n // 2
        dr = np.array(self.dr)
        true = np.array(self.true)
        anchor = dr[mid]
        rel = se2.between(np.broadcast_to(anchor, dr.shape), dr)
        sizes = np.array([len(b) for b in self.body])
        ping_of_point = np.repeat(np.arange(n), sizes)
        body = np.concatenate(self.body) if sizes.sum() else np.zeros((0, 3))
        pts_anchor = _transform_per_ping(rel, body, ping_of_point)
        pts_world = _transform_per_ping(dr, body, ping_of_point)
        pts_true = _transform_per_ping(true, body, ping_of_point)
        if len(pts_world):
            grid = idw_grid(pts_world, self.cfg.resolution_m,
                            radius_cells=self.cfg.idw_radius_cells, power=self.cfg.idw_power)
        else:
            grid = idw_grid(np.array([[anchor[0], anchor[1], np.nan]]), self.cfg.resolution_m,
                            x0=anchor[0], y0=anchor[1], shape=(1, 1))
        sm = Submap(
            vehicle=self.vehicle,
            index=self.count,
            t_start_s=self.t[0],
            t_end_s=self.t[-1],
            # kept for scoring only (the grid above is made from the float64 points):
            # float32 in the anchor frame (a 1e-5 m step within 100 m of the anchor) and
            # 16-bit ping numbers, 14 bytes a sounding instead of 32; on disk with a spill
            points_anchor=spill_or_keep(self.spill, pts_anchor.astype(np.float32)),
            ping_times_s=np.array(self.t),
            ping_poses_rel=rel,
            point_ping=spill_or_keep(self.spill, ping_of_point.astype(
                np.int16 if n <= np.iinfo(np.int16).max else np.int32)),
            anchor_dr=anchor.copy(),
            anchor_cov=self.cov[mid].copy(),
            grid=grid,
            anchor_ping=mid,
            meta={"relative_std_m": self.relative_std_m()},
        )
        self.truth.record(sm.product_key, ProductTruth(
            anchor_true=true[mid].copy(), points_true_world=spill_or_keep(self.spill, pts_true.astype(np.float32))))
        self.count += 1
        self._reset()
        return sm


def _transform_per_ping(poses: np.ndarray, body: np.ndarray, ping: np.ndarray) -> np.ndarray:
    """Map body-frame points to the frame of ``poses[ping[k]]``'s parent."""
    if len(body) == 0:
        return np.zeros((0, 3))
    return se2.transform_per_pose(poses, body, ping, np.empty_like(body))

"""``server.backend`` configuration and the per-dimension inlier gates (docs/backend.md).

A robust factor of dimension ``d`` (3 for a ``Pose2`` between, 2 for a landmark
observation) is an inlier while its squared Mahalanobis residual ``d² = rᵀΣ⁻¹r`` stays
below a chi-square quantile with ``d`` degrees of freedom, all gates at one probability:

- ``inlier_probability`` set: the gate of dimension ``d`` is ``χ²_d(p)``;
- otherwise ``inlier_threshold`` is the gate of the 3-dof factors, used as given (so an
  all-``Pose2`` graph solves exactly as before per-dimension gates existed), and every
  other dimension's gate is at the same probability ``p = F_χ²₃(inlier_threshold)``.

GTSAM's GNC compares the factor error ``0.5·d²`` with ``barcSq``, so a gate ``g`` becomes
``barcSq = 0.5·g`` (see :mod:`cslam_sim.slam.backend.solvers`).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy.special import chdtrc, chdtri  # chi-square sf / isf (scipy.stats is slow to import)

CHI2_3DOF_99 = 11.344866730144373
"""χ²₃ quantile at probability 0.99: GTSAM's default GNC inlier probability."""


class Isam2Config(BaseModel):
    """``server.backend.isam2``: the incremental solver (used when ``kind: isam2``)."""

    model_config = ConfigDict(extra="forbid")

    robust_loss: Literal["cauchy", "huber", "none"] = Field(
        default="cauchy",
        description="M-estimator on every robust factor (loop closures, landmark observations "
        "not declared known inliers), width sqrt(gate of its dimension); none: iSAM2 trusts "
        "the front-end",
    )
    relinearize_threshold: float = Field(
        default=0.01,
        gt=0,
        description="iSAM2 relinearisation threshold on a variable's update (tangent units)",
    )
    relinearize_skip: int = Field(
        default=1, ge=1, description="check for relinearisation every N updates (GTSAM default 10)"
    )
    extra_updates: int = Field(
        default=2,
        ge=0,
        description="extra iSAM2 update() calls without new factors after each optimize(): "
        "each one relinearises and re-solves (one Gauss-Newton step)",
    )


class BoundedScheduleConfig(BaseModel):
    """``server.backend.bounded``: when the bounded schedule runs a full GNC solve."""

    model_config = ConfigDict(extra="forbid")

    growth: float = Field(
        default=0.2,
        gt=0,
        description="full GNC once the graph holds this fraction more factors than at the "
        "last full solve (0.2: 20 % more); the full solves then cost about 1/growth + 1 "
        "solves of the final graph in all",
    )
    max_closures: int | None = Field(
        default=None,
        ge=1,
        description="also a full GNC once this many robust factors (loop closures, "
        "robust landmark observations) were added since the last full solve; unset: "
        "growth alone decides",
    )
    step: Literal["lm", "isam2", "local"] = Field(
        default="lm",
        description="the cheap solve between full ones, on the graph with the last GNC "
        "weights frozen (new robust factors at weight 1): lm: one Levenberg-Marquardt solve "
        "of the whole graph from the current estimate; isam2: one incremental iSAM2 update "
        "with the new factors (isam2.relinearize_threshold, relinearize_skip, extra_updates "
        "apply; no M-estimator), restarted at every full solve; local: one LM solve of the "
        "region around the new factors, the nodes beyond it held at their estimate, grown "
        "while a held node strains (local_hops, local_tolerance, local_max_fraction)",
    )
    local_hops: int = Field(
        default=2,
        ge=0,
        description="step local: the region starts with the nodes of the new factors and "
        "their neighbours up to this many factors away",
    )
    local_tolerance: float = Field(
        default=1.0,
        gt=0,
        description="step local: a held node whose factors into the region have d² above "
        "their baselines (their d² at the last full solve, or after their first solve) by "
        "more than this in all joins the region, which is solved again",
    )
    local_max_fraction: float = Field(
        default=0.25,
        gt=0,
        le=1,
        description="step local: a region larger than this fraction of the graph's nodes "
        "gives up and the whole graph is solved (one LM, as step lm)",
    )
    escalate: bool = Field(
        default=True,
        description="a cheap solve whose new robust factor ends outside its chi-square "
        "gate (d² > gate) is replaced by a full GNC at once (see escalation)",
    )
    escalation: Literal["full", "local"] = Field(
        default="full",
        description="what an escalation runs: full: a GNC over the whole graph; local "
        "(step local only): first a GNC over the local step's region, its boundary held, "
        "robust over the factors added since the last full solve; a full GNC only when one "
        "of them still ends outside its gate at weight >= 0.5",
    )

    @model_validator(mode="after")
    def _escalation_needs_local_step(self) -> BoundedScheduleConfig:
        if self.escalation == "local" and self.step != "local":
            raise ValueError(f"escalation: local needs step: local (step is {self.step!r})")
        return self


class BackendConfig(BaseModel):
    """``server.backend`` section of a scenario: the pose-graph optimiser."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["gnc", "lm", "isam2"] = Field(
        default="gnc",
        description="gnc: GTSAM GncLMOptimizer, robust over loop closures and landmark "
        "observations (batch); lm: plain Levenberg-Marquardt, every factor trusted (for "
        "comparison); isam2: incremental iSAM2 with M-estimator robust factors",
    )
    loss: Literal["tls", "gm"] = Field(
        default="tls", description="GNC robust loss: truncated least squares or Geman-McClure"
    )
    inlier_threshold: float = Field(
        default=CHI2_3DOF_99,
        gt=0,
        description="chi-square gate on the squared Mahalanobis residual d² = rᵀΣ⁻¹r of a "
        "3-dof robust factor (Pose2 loop closure; unitless); other dimensions are gated at "
        "the same chi-square probability; default χ²₃(0.99)",
    )
    inlier_probability: float | None = Field(
        default=None,
        gt=0,
        lt=1,
        description="if set, every robust factor of dimension d is gated at χ²_d(p) "
        "(replaces inlier_threshold; set one or the other)",
    )
    max_iterations: int = Field(
        default=100, ge=1, description="maximum Levenberg-Marquardt iterations of each inner solve"
    )
    gnc_max_iterations: int = Field(
        default=100, ge=1, description="maximum outer GNC iterations (mu updates)"
    )
    mu_step: float = Field(
        default=2.0,
        gt=1,
        description="GNC factor by which the non-convexity parameter mu changes per iteration "
        "(GTSAM default 1.4; 2.0 halves the iterations at equal results in our tests)",
    )
    known_inliers_odometry: bool = Field(
        default=True,
        description="treat odometry edges as known inliers (priors always are); "
        "false lets GNC down-weight odometry too",
    )
    isam2: Isam2Config = Field(
        default_factory=Isam2Config, description="iSAM2 options (kind: isam2)"
    )
    schedule: Literal["every", "bounded"] = Field(
        default="every",
        description="kind gnc: which optimize() calls run a full GNC over the whole graph. "
        "every: all of them; bounded: a full GNC when the graph has grown by "
        "bounded.growth (or bounded.max_closures robust factors) since the last one, when "
        "a new closure fails its gate, and at the end of the mission; in between one "
        "Levenberg-Marquardt solve from the current estimate with the last GNC weights "
        "frozen and new robust factors at weight 1 (docs/backend.md)",
    )
    bounded: BoundedScheduleConfig = Field(
        default_factory=BoundedScheduleConfig,
        description="options of schedule: bounded",
    )

    @model_validator(mode="after")
    def _one_gate_spelling(self) -> BackendConfig:
        if self.inlier_probability is not None and "inlier_threshold" in self.model_fields_set:
            raise ValueError("set inlier_threshold or inlier_probability, not both")
        if self.schedule == "bounded" and self.kind != "gnc":
            raise ValueError(f"schedule: bounded needs kind: gnc (got kind: {self.kind})")
        return self

    # ------------------------------------------------------------------ gates
    def gate_tail(self) -> float:
        """``1 − p``: the chi-square tail probability beyond every gate."""
        if self.inlier_probability is not None:
            return 1.0 - float(self.inlier_probability)
        return float(chdtrc(3, self.inlier_threshold))

    def gate_probability(self) -> float:
        """``p``: the chi-square probability every gate is at."""
        if self.inlier_probability is not None:
            return float(self.inlier_probability)
        return 1.0 - self.gate_tail()

    def gate(self, dof: int) -> float:
        """Chi-square gate on ``d²`` of a robust factor with ``dof`` dimensions."""
        if dof < 1:
            raise ValueError(f"a factor has at least one dimension, got {dof}")
        if self.inlier_probability is None and dof == 3:
            return float(self.inlier_threshold)  # exactly as configured
        # through the tail (isf), accurate however close p is to 1
        return float(chdtri(dof, self.gate_tail()))

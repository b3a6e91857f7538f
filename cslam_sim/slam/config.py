"""``server:`` section of a scenario: which vehicle fuses, the loop-closure front-end
(``ttt`` | ``ga`` | ``icp`` | ``none``; ``dr`` is an alias of ``none``) and the robust
back-end.

``FRONTENDS`` is the front-end registry: each kind registers its factory with its parameter
model (``slam/loop_closure.py``; the built-in kinds share ``FrontendConfig``), and
``server.frontend`` validates through it (default kind ``ttt``).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator

from cslam_sim.core.plugins import plugin_field
from cslam_sim.core.registry import Registry
from cslam_sim.slam.backend import BackendConfig

FRONTENDS: Registry = Registry("frontend")
"""Front-end factories keyed by ``server.frontend.kind``: ``FRONTENDS.get(kind)(cfg)``."""


class FrontendConfig(BaseModel):
    """``server.frontend``: loop-closure detection and registration."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["ttt", "ga", "icp", "none"] = Field(
        "ttt",
        description="ttt: features + Shape BoW + TEASER-style registration; ga: DR-ellipse candidates + "
        "genetic algorithm; icp: correlation + point-to-plane ICP (Roman & Singh); none (alias dr): no loop closures.",
    )
    top_n: int = Field(5, ge=1, description="Candidates per submap from the Shape BoW index (ttt).")
    min_matches: int = Field(6, ge=3, description="Fewest putative feature matches worth registering.")
    match_k: int = Field(
        3, ge=1, le=10,
        description="ttt: each feature of the new submap is paired with its match_k nearest descriptors "
        "(the max-clique solver tolerates the extra outliers); 1 = mutual nearest neighbours.",
    )
    feature_smooth_cells: float = Field(
        1.0, ge=0, description="ttt: Gaussian smoothing (cells) of decoded grids before feature extraction.")
    nms_radius_cells: int = Field(1, ge=0, le=10, description="ttt: keypoint non-maximum suppression radius (cells).")
    gate_sigma: float | None = Field(
        3.0, gt=0,
        description="ttt: drop index hits whose current anchor estimate is farther than gate_sigma DR standard "
        "deviations (of both anchors) plus both submaps' half-diagonals; None = pure appearance.",
    )
    index_pool: int = Field(50, ge=1, description="ttt: index hits considered before gating (top_n are kept).")
    hypotheses: bool = Field(
        True,
        description="ttt: when the TEASER-style solver or its verification fails, rank one pose per "
        "putative match (keypoint positions + main orientations) by the overlap depth MSE and verify "
        "the best hypotheses_verify of them (slam/hypotheses.py); false = TEASER only.")
    hypotheses_verify: int = Field(3, ge=1, le=50, description="ttt: best single-match hypotheses fully verified.")
    hypotheses_max_mse_ratio: float = Field(
        0.2, gt=0, le=1,
        description="ttt: verify a hypothesis only if its coarse overlap MSE is at most this fraction of "
        "the median over the pair's hypotheses (a right pose stands out; measured on the default "
        "mission: accepted ones ≤ 0.13, 95 % of different-place pairs' best ≥ 0.18); 1 = no gate.")
    noise_bound_m: float = Field(6.0, gt=0, description="Registration noise bound (m) of the consistency graph.")
    verify_rmse_m: float = Field(2.0, gt=0, description="Accept a loop closure if the depth RMSE over the overlap is below this (m).")
    min_overlap: float = Field(0.25, gt=0, le=1, description="Smallest overlap fraction (of the smaller map) to accept.")
    ellipse_sigma: float = Field(3.0, gt=0, description="ga/icp: candidate search radius in DR standard deviations.")
    min_candidate_gap: int = Field(2, ge=1, description="Skip intra-vehicle candidates fewer than this many submaps apart.")


class ServerConfig(BaseModel):
    """``server``: the fusing vehicle and its SLAM pipeline."""

    model_config = ConfigDict(extra="forbid")

    vehicle: str | None = Field(None, description="Name of the server vehicle (default: the first vehicle).")
    frontend: plugin_field(FRONTENDS, default_kind="ttt") = Field(  # type: ignore[valid-type]
        default_factory=FrontendConfig, description="Loop-closure front-end.")
    backend: BackendConfig = Field(default_factory=BackendConfig, description="Robust pose-graph back-end.")
    broadcast: bool = Field(False, description="Clients broadcast submaps instead of unicasting to the server.")
    cache_submaps: int | None = Field(
        None, ge=2,
        description="Most decoded grids (with their features) the server keeps in memory, least "
        "recently used evicted first; the others are reloaded from the submap store when a candidate "
        "needs them, and the Shape BoW posting lists live in a temporary file. Same loop closures as "
        "without a bound. None = keep everything in memory.")
    prior_map: str | list[str] | None = Field(
        None,
        description="Submap store(s) (map.sqlite of earlier missions over the same area, same global "
        "frame) loaded before the mission: their submaps are indexed and closed against, their stored "
        "constraints and anchor uncertainty enter the pose graph (docs/store.md, \"Prior maps\").")
    each_vehicle_slam: bool = Field(False, description="Every vehicle also runs the pipeline on what it receives.")
    false_loop_closures: float = Field(
        0.0, ge=0, lt=1,
        description="Robustness experiments: share of accepted loop closures replaced by random false "
        "ones (uniform offset within ±false_offset_m and any yaw) before the back-end.",
    )
    false_offset_m: float = Field(150.0, gt=0, description="Largest offset of an injected false loop closure (m).")
    false_mode: Literal["replace", "drop"] = Field(
        "replace",
        description="replace: the chosen closures get a false relative pose; drop: they are discarded "
        "(the oracle a robust back-end can at best reach).",
    )
    discard_products: list[str] = Field(
        default_factory=list,
        description="Ablations: product kinds the server ingests nothing of — it drops their messages "
        "on receipt (they still cross the channel, so the traffic is unchanged) and its own products "
        "of those kinds (e.g. [landmarks]: the same run without landmark factors).")

    @field_validator("discard_products")
    @classmethod
    def _known_products(cls, kinds: list[str]) -> list[str]:
        from cslam_sim.mapping.products import PRODUCTS

        unknown = [k for k in kinds if k not in PRODUCTS.kinds()]
        if unknown:
            raise ValueError(f"unknown product kind {unknown[0]!r} (known: {', '.join(PRODUCTS.kinds())})")
        return kinds

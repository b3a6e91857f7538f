"""Loop-closure front-ends of the server (docs/registration.md).

A front-end proposes candidate submaps for a newly received one and registers each
pair; the server verifies, turns accepted registrations into loop-closure factors and
optimises. All registrations work on the *decoded* grids in their DR world frames, and
return ``T`` mapping the new (source) submap's frame onto the candidate's (destination).

* ``ttt`` (default; ID(O) paper §VII): terrain gradient features, Shape BoW index
  (top-N by TF-IDF score — the search does not grow with the whole map), feature
  matching, TEASER-style registration without an initial guess, overlap-MSE verification.
* ``ga`` (§VIII-D): candidates inside the DR uncertainty ellipse around the current
  estimate, genetic-algorithm search over x, y, yaw minimising the overlap MSE.
* ``icp`` (Roman & Singh 2005): the same candidates, 2-D correlation then point-to-plane
  ICP from the current estimate.
* ``none``: no loop closures (the DR baseline over the same network).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.ndimage import gaussian_filter

from cslam_sim.core import se2
from cslam_sim.core.grid import Grid
from cslam_sim.mapping.bow import ShapeBowIndex
from cslam_sim.mapping.features import (
    FeatureConfig,
    Features,
    extract_features,
    knn_correspondences,
)
from cslam_sim.mapping.postings import Postings, SqlitePostings
from cslam_sim.slam.config import FRONTENDS, FrontendConfig
from cslam_sim.slam.ga import GaConfig, register_ga
from cslam_sim.slam.hypotheses import oriented_poses, rank_hypotheses
from cslam_sim.slam.icp import register_icp
from cslam_sim.slam.registration import RegistrationConfig, register_correspondences
from cslam_sim.slam.verify import VerifyConfig, verify_alignment

MIN_HYPOTHESES_FOR_GATE = 10
"""Fewest ranked hypotheses of a pair for their median MSE to judge whether the best stands
out (``FrontendConfig.hypotheses_max_mse_ratio``); with fewer, the best are verified."""


@dataclass
class MapEntry:
    """A submap as the server holds it (decoded grid, navigation header).

    The grid and what is derived from it (features, cell points) may be evicted from
    memory (:meth:`evict`) when the server bounds its cache; the next access reloads the
    grid through ``loader`` (the submap store) and recomputes the rest, which is
    deterministic, so a bounded cache finds the same loop closures as an unbounded one."""

    key: tuple[str, int]
    node: int
    _grid: Grid | None
    anchor_dr: np.ndarray
    anchor_cov: np.ndarray
    t_anchor_s: float
    features: Features | None = None
    cache: dict = field(default_factory=dict)
    loader: Callable[[], Grid] | None = None
    """Reloads the decoded grid after an eviction."""
    extent: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """The grid's footprint ``(x_min, x_max, y_min, y_max)``, kept when evicted."""
    size_m: tuple[float, float] = (0.0, 0.0)
    """The grid's ``(width_m, height_m)``, kept when evicted."""
    on_access: Callable[["MapEntry"], None] | None = None
    """Called whenever the grid is used (the server's LRU bookkeeping)."""
    product: str = "bathy"
    """The grid product kind it holds."""

    def __post_init__(self) -> None:
        if self._grid is not None:
            self.extent = self._grid.extent
            self.size_m = (self._grid.width_m, self._grid.height_m)

    @property
    def vehicle(self) -> str:
        return self.key[0]

    @property
    def grid(self) -> Grid:
        if self._grid is None:
            if self.loader is None:
                raise RuntimeError(f"submap {self.key} was evicted and has no loader")
            self._grid = self.loader()
        if self.on_access is not None:
            self.on_access(self)
        return self._grid

    @property
    def in_memory(self) -> bool:
        return self._grid is not None

    def evict(self) -> None:
        """Drop the grid and what is derived from it (needs a ``loader``)."""
        if self.loader is None:
            raise RuntimeError(f"submap {self.key} cannot be evicted without a loader")
        self._grid = None
        self.features = None
        self.cache.clear()

    def cell_points(self) -> np.ndarray:
        """Valid grid cells as points ``[x, y, depth]`` (for ICP; dropped with the grid on
        eviction)."""
        if "points" not in self.cache:
            grid = self.grid
            xs, ys = grid.cell_centers()
            xx, yy = np.meshgrid(xs, ys)
            ok = grid.valid
            self.cache["points"] = np.column_stack([xx[ok], yy[ok], grid.z[ok]])
        return self.cache["points"]

    @property
    def width_m(self) -> float:
        return self.size_m[0]

    @property
    def height_m(self) -> float:
        return self.size_m[1]


@dataclass(frozen=True)
class FrontendView:
    """What a front-end may see of the server: the stored submaps, the current anchor
    estimate of one, and its own random streams."""

    entries: Mapping[tuple[str, int], MapEntry]
    anchor: Callable[[MapEntry], np.ndarray]
    """Current estimate of a stored submap's anchor (DR until first optimised)."""
    rng: Callable[[str], np.random.Generator]
    """The front-end's random stream by name (e.g. ``"frontend/ga"``)."""


@dataclass
class Attempt:
    """One candidate pair tried: the registration ``pose`` maps the new submap's DR frame
    onto the candidate's; ``cov`` is its covariance (world parametrisation)."""

    other: MapEntry
    score: float
    accepted: bool
    pose: np.ndarray | None
    dz: float = 0.0
    cov: np.ndarray | None = None
    reason: str = ""


class Frontend(Protocol):
    def add(self, entry: MapEntry, bow: dict[int, float] | None = None) -> dict[int, float] | None:
        """Index a stored submap (from its BoW histogram when given); returns the histogram
        it indexed (``None`` for front-ends without an appearance index)."""
        ...

    def candidates(self, entry: MapEntry, view: FrontendView) -> list[tuple[MapEntry, float]]: ...
    def register(self, entry: MapEntry, other: MapEntry, view: FrontendView) -> Attempt: ...


def _verify(entry: MapEntry, other: MapEntry, pose: np.ndarray, dz: float, score: float,
            vcfg: VerifyConfig) -> Attempt:
    v = verify_alignment(entry.grid, other.grid, pose, dz, vcfg)
    return Attempt(other, score, v.accepted, v.pose, v.dz, v.covariance, v.reason)


def verify_config(cfg: FrontendConfig) -> VerifyConfig:
    return VerifyConfig(max_mse_m2=cfg.verify_rmse_m**2, min_overlap_fraction=cfg.min_overlap)


def _far_enough(entry: MapEntry, other_key: tuple[str, int], gap: int) -> bool:
    """Intra-vehicle candidates must be ``gap`` submaps apart (neighbours overlap by
    construction and are already linked by odometry)."""
    return other_key[0] != entry.vehicle or abs(other_key[1] - entry.key[1]) >= gap


def smooth_grid(grid: Grid, sigma_cells: float) -> Grid:
    """NaN-aware Gaussian smoothing (normalised convolution); holes stay holes."""
    if sigma_cells <= 0:
        return grid
    ok = grid.valid
    num = gaussian_filter(np.where(ok, grid.z, 0.0), sigma_cells)
    den = gaussian_filter(ok.astype(float), sigma_cells)
    return grid.with_z(np.where(ok, num / np.maximum(den, 1e-9), np.nan))


@FRONTENDS.register("ttt", config=FrontendConfig)
class TttFrontend:
    """Features + Shape BoW + TEASER-style registration + verification."""

    def __init__(self, cfg: FrontendConfig, postings: Postings | None = None) -> None:
        self.cfg = cfg
        self.index = ShapeBowIndex(postings=postings)
        self.reg_cfg = RegistrationConfig(noise_bound_m=cfg.noise_bound_m)
        self.vcfg = verify_config(cfg)
        self.fcfg = FeatureConfig(nms_radius_cells=cfg.nms_radius_cells)

    def features(self, entry: MapEntry) -> Features:
        if entry.features is None:
            entry.features = extract_features(smooth_grid(entry.grid, self.cfg.feature_smooth_cells), self.fcfg)
        return entry.features

    def add(self, entry: MapEntry, bow: dict[int, float] | None = None) -> dict[int, float]:
        if bow is None:
            bow = entry.cache.pop("bow", None)
        if bow is not None:
            return self.index.add_vector(entry.key, bow)
        return self.index.add_grid(entry.key, entry.grid)

    def candidates(self, entry: MapEntry, view: FrontendView) -> list[tuple[MapEntry, float]]:
        gap = self.cfg.min_candidate_gap
        pool = self.cfg.index_pool if self.cfg.gate_sigma is not None else self.cfg.top_n
        # the entry's vector is kept for ``add``, which follows the query
        vector = entry.cache["bow"] = self.index.grid_vector(entry.grid)
        hits = self.index.query_vector(vector, top_n=pool,
                                       exclude=lambda k: not _far_enough(entry, k, gap))
        out = []
        for k, s in hits:
            other = view.entries[k]
            if self.cfg.gate_sigma is None or plausible(entry, other, view, self.cfg.gate_sigma):
                out.append((other, s))
            if len(out) == self.cfg.top_n:
                break
        return out

    def register(self, entry: MapEntry, other: MapEntry, view: FrontendView) -> Attempt:
        fa, fb = self.features(entry), self.features(other)
        m = knn_correspondences(fa, fb, self.cfg.match_k)
        if len(m) < self.cfg.min_matches:
            return Attempt(other, 0.0, False, None, reason=f"{len(m)} feature matches")
        src = np.column_stack([fa.xy[m[:, 0]], fa.depth[m[:, 0]]])
        dst = np.column_stack([fb.xy[m[:, 1]], fb.depth[m[:, 1]]])
        res = register_correspondences(src, dst, self.reg_cfg)
        if res.success:
            att = _verify(entry, other, res.pose, res.dz, 0.0, self.vcfg)
        else:
            att = Attempt(other, 0.0, False, res.pose, res.dz, reason=res.message or "registration failed")
        if att.accepted or not self.cfg.hypotheses:
            return att
        return self._hypotheses(entry, other, fa, fb, m, att)

    def _hypotheses(self, entry: MapEntry, other: MapEntry, fa: Features, fb: Features,
                    m: np.ndarray, failed: Attempt) -> Attempt:
        """Fallback: single-match oriented hypotheses, best overlap fits verified."""
        ranked = rank_hypotheses(entry.grid, other.grid, oriented_poses(fa, fb, m),
                                 min_overlap_fraction=self.cfg.min_overlap)
        # a right pose stands out from the pair's other hypotheses (only judged with enough of them)
        gate = (self.cfg.hypotheses_max_mse_ratio * float(np.median([h.mse_m2 for h in ranked]))
                if len(ranked) >= MIN_HYPOTHESES_FOR_GATE else np.inf)
        for h in ranked[: self.cfg.hypotheses_verify]:
            if h.mse_m2 > gate:
                break  # ranked by MSE: the rest are worse
            att = _verify(entry, other, h.pose, h.dz, 0.0, self.vcfg)
            if att.accepted:
                return att
        return Attempt(other, 0.0, False, failed.pose, failed.dz,
                       reason=f"{failed.reason}; {len(ranked)} hypotheses refused")


def make_frontend(cfg: FrontendConfig, index_on_disk: bool = False) -> Frontend:
    """The front-end of ``cfg.kind``; with ``index_on_disk`` an appearance index keeps its
    posting lists in a temporary file (a server bounding its memory, ``cache_submaps``)."""
    factory = FRONTENDS.get(cfg.kind)
    if index_on_disk and factory is TttFrontend:
        return TttFrontend(cfg, postings=SqlitePostings())
    return factory(cfg)


def anchor_gap(entry: MapEntry, other: MapEntry, view: FrontendView, n_sigma: float) -> tuple[float, float]:
    """``(distance, reach)``: distance between the two current anchor estimates, and how far
    apart they may be and still overlap (``n_sigma`` DR standard deviations of both anchors
    plus both half-diagonals)."""
    est, o_est = view.anchor(entry), view.anchor(other)
    sigma = np.sqrt(np.trace(entry.anchor_cov[:2, :2]) + np.trace(other.anchor_cov[:2, :2]))
    half_diagonals = 0.5 * (np.hypot(entry.width_m, entry.height_m)
                            + np.hypot(other.width_m, other.height_m))
    return float(np.hypot(*(est[:2] - o_est[:2]))), float(n_sigma * sigma + half_diagonals)


def plausible(entry: MapEntry, other: MapEntry, view: FrontendView, n_sigma: float) -> bool:
    """Could the two submaps overlap, given the current estimates and DR uncertainty?"""
    d, reach = anchor_gap(entry, other, view, n_sigma)
    return d <= reach


class _EllipseFrontend:
    """Shared candidate search of the featureless baselines: every stored submap whose
    current estimated anchor lies within ``ellipse_sigma`` standard deviations (DR
    uncertainty of both anchors) plus the submaps' half-diagonals."""

    def __init__(self, cfg: FrontendConfig) -> None:
        self.cfg = cfg
        self.stored: list[MapEntry] = []
        self.vcfg = verify_config(cfg)

    def add(self, entry: MapEntry, bow: dict[int, float] | None = None) -> None:
        self.stored.append(entry)

    def candidates(self, entry: MapEntry, view: FrontendView) -> list[tuple[MapEntry, float]]:
        out = []
        for other in self.stored:
            if not _far_enough(entry, other.key, self.cfg.min_candidate_gap):
                continue
            d, reach = anchor_gap(entry, other, view, self.cfg.ellipse_sigma)
            if d <= reach:
                out.append((other, 1.0 / (1.0 + d)))
        out.sort(key=lambda t: -t[1])
        return out

    def predicted(self, entry: MapEntry, other: MapEntry, view: FrontendView) -> np.ndarray:
        """Transform new → candidate frame implied by the current estimate:
        ``T = C_dst⁻¹ ∘ C_src`` with ``C = est ⊕ dr⁻¹``."""
        c_src = se2.compose(view.anchor(entry), se2.inverse(entry.anchor_dr))
        c_dst = se2.compose(view.anchor(other), se2.inverse(other.anchor_dr))
        return se2.compose(se2.inverse(c_dst), c_src)


@FRONTENDS.register("ga", config=FrontendConfig)
class GaFrontend(_EllipseFrontend):
    def register(self, entry: MapEntry, other: MapEntry, view: FrontendView) -> Attempt:
        t_pred = self.predicted(entry, other, view)
        g = entry.grid
        centre = np.array([g.x0 + g.width_m / 2, g.y0 + g.height_m / 2])
        # genome [sx, sy, yaw] of T(x) = R(yaw)(x - c) + c + s for the predicted T
        shift = t_pred[:2] - centre + se2.rot2(t_pred[2]) @ centre
        sig = np.sqrt(np.trace(entry.anchor_cov[:2, :2]) + np.trace(other.anchor_cov[:2, :2]))
        half_xy = max(self.cfg.ellipse_sigma * sig, 10.0)
        half_yaw = max(self.cfg.ellipse_sigma * np.sqrt(entry.anchor_cov[2, 2] + other.anchor_cov[2, 2]),
                       np.deg2rad(3.0))
        box = np.array([[shift[0] - half_xy, shift[0] + half_xy],
                        [shift[1] - half_xy, shift[1] + half_xy],
                        [t_pred[2] - half_yaw, t_pred[2] + half_yaw]])
        if int(entry.grid.valid.sum()) < 10:
            return Attempt(other, 0.0, False, None, reason="too few cells")
        res = register_ga(entry.grid, other.grid, box, view.rng("frontend/ga"), GaConfig())
        return _verify(entry, other, res.pose, res.dz, 0.0, self.vcfg)


@FRONTENDS.register("icp", config=FrontendConfig)
class IcpFrontend(_EllipseFrontend):
    def register(self, entry: MapEntry, other: MapEntry, view: FrontendView) -> Attempt:
        t_pred = self.predicted(entry, other, view)
        res = register_icp(entry.cell_points(), other.cell_points(), init_pose=t_pred,
                           rng=view.rng("frontend/icp"))
        if not res.success:
            return Attempt(other, 0.0, False, res.pose, res.dz, reason=res.message or "icp failed")
        return _verify(entry, other, res.pose, res.dz, 0.0, self.vcfg)


@FRONTENDS.register("none", "dr", config=FrontendConfig)
class NoFrontend:
    """No loop closures: the server only chains odometry (the DR baseline)."""

    def __init__(self, cfg: FrontendConfig) -> None:
        self.cfg = cfg

    def add(self, entry: MapEntry, bow: dict[int, float] | None = None) -> None:
        return None

    def candidates(self, entry: MapEntry, view: FrontendView) -> list[tuple[MapEntry, float]]:
        return []

    def register(self, entry: MapEntry, other: MapEntry, view: FrontendView) -> Attempt:
        raise RuntimeError("the none front-end registers nothing")

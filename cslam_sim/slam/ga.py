"""GA CSLAM baseline: genetic-algorithm submap registration minimising the overlap MSE.

ID(O) paper section VIII-D ("GA CSLAM", after refs [5], [12]): a candidate submap pair is
registered "by minimizing the MSE between the overlapping regions of the two maps using
GA optimization through the adjustment of the 2-D vehicle pose (position and heading)";
"the crossover rate and mutation rate were adaptively adjusted based on the standard
population diversity during optimization, and simulated binary crossover operators with
polynomial mutation operators were implemented". This module implements that search:

* genome ``[sx, sy, yaw]``: the source grid is rotated by ``yaw`` about its own centre
  ``c`` and shifted by ``s`` (``T(x) = R(yaw)(x − c) + c + s``), so the search box is the
  DR uncertainty of the submap pose (identity = the DR estimate); the result is returned
  in the registration convention (``pose`` about the frame origin);
* fitness: MSE of ``z_dst(T(x_k)) − z_src(x_k) − dz`` over the overlapping source cells,
  ``dz`` fitted in closed form (mean difference) per individual; individuals with too
  little overlap get a penalty above every feasible MSE;
* binary tournament selection, elitism, simulated binary crossover (SBX, Deb & Agrawal,
  distribution index ``eta_crossover``) and polynomial mutation (``eta_mutation``), both
  bounded to the box;
* adaptive rates: with ``D`` the mean per-gene population standard deviation over the box
  width, relative to its initial value ``D0``, the crossover rate falls from ``pc_max``
  towards ``pc_min`` and the mutation rate rises from ``pm_min`` towards ``pm_max`` as
  the population loses diversity (``D/D0 → 0``), which keeps the search exploring;
* randomness only from the ``numpy.random.Generator`` passed in (same seed, same result).
"""

from __future__ import annotations

import time
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cslam_sim.core.grid import Grid
from cslam_sim.core.se2 import wrap_angle
from cslam_sim.errors import ConfigError
from cslam_sim.slam.registration import RegistrationResult
from cslam_sim.slam.verify import source_cells


class GaConfig(BaseModel):
    """Parameters of the genetic-algorithm registration."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["ga"] = Field("ga", description="Registration method.")
    population: int = Field(60, ge=4, description="Individuals per generation (paper: 400).")
    generations: int = Field(40, ge=1, description="Generation cap.")
    stall_generations: int = Field(
        12, ge=1, description="Stop after this many generations without a better best MSE."
    )
    elite: int = Field(2, ge=0, description="Best individuals copied unchanged each generation.")
    pc_min: float = Field(0.5, ge=0, le=1, description="Crossover rate at zero diversity.")
    pc_max: float = Field(0.95, ge=0, le=1, description="Crossover rate at full diversity.")
    pm_min: float = Field(0.05, ge=0, le=1, description="Per-gene mutation rate at full diversity.")
    pm_max: float = Field(0.5, ge=0, le=1, description="Per-gene mutation rate at zero diversity.")
    eta_crossover: float = Field(15.0, gt=0, description="SBX distribution index.")
    eta_mutation: float = Field(20.0, gt=0, description="Polynomial mutation distribution index.")
    max_cells: int = Field(
        1500, ge=10, description="Source cells evaluated per individual (deterministic stride)."
    )
    min_overlap_fraction: float = Field(
        0.2, gt=0, le=1,
        description="Individuals overlapping less than this share of the evaluated source "
        "cells are penalised.",
    )
    fit_dz: bool = Field(True, description="Fit the depth offset dz per individual.")
    accept_mse_m2: float = Field(
        1.0, gt=0, description="Success needs a best overlap MSE below this, m²."
    )


def _fitness(genomes: np.ndarray, xy: np.ndarray, z_src: np.ndarray, centre: np.ndarray,
             dst: Grid, cfg: GaConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P,) fitness (MSE or penalty), fitted dz and overlap counts of P genomes."""
    c, s = np.cos(genomes[:, 2]), np.sin(genomes[:, 2])
    rel = xy - centre
    x = c[:, None] * rel[None, :, 0] - s[:, None] * rel[None, :, 1] + centre[0] + genomes[:, 0:1]
    y = s[:, None] * rel[None, :, 0] + c[:, None] * rel[None, :, 1] + centre[1] + genomes[:, 1:2]
    d = dst.sample(x.ravel(), y.ravel()).reshape(x.shape) - z_src[None, :]
    ok = np.isfinite(d)
    n = ok.sum(axis=1)
    d0 = np.where(ok, d, 0.0)
    dz = d0.sum(axis=1) / np.maximum(n, 1) if cfg.fit_dz else np.zeros(len(n))
    mse = (np.where(ok, (d0 - dz[:, None]) ** 2, 0.0)).sum(axis=1) / np.maximum(n, 1)
    need = cfg.min_overlap_fraction * xy.shape[0]
    penalty = 1e6 + (need - n)  # above any feasible MSE, and graded towards overlap
    return np.where(n >= max(need, 1), mse, penalty), dz, n


def _sbx(p1: np.ndarray, p2: np.ndarray, lo: np.ndarray, hi: np.ndarray, eta: float,
         rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Simulated binary crossover of parent rows (each gene crossed with probability 0.5)."""
    u = rng.random(p1.shape)
    beta = np.where(u <= 0.5, (2.0 * u) ** (1.0 / (eta + 1.0)),
                    (1.0 / (2.0 * (1.0 - u) + 1e-300)) ** (1.0 / (eta + 1.0)))
    swap = rng.random(p1.shape) < 0.5
    beta = np.where(swap, beta, 1.0)
    c1 = 0.5 * ((1.0 + beta) * p1 + (1.0 - beta) * p2)
    c2 = 0.5 * ((1.0 - beta) * p1 + (1.0 + beta) * p2)
    return np.clip(c1, lo, hi), np.clip(c2, lo, hi)


def _polynomial_mutation(x: np.ndarray, lo: np.ndarray, hi: np.ndarray, rate: float, eta: float,
                         rng: np.random.Generator) -> np.ndarray:
    """Deb's polynomial mutation of each gene with probability ``rate``."""
    u = rng.random(x.shape)
    delta = np.where(u < 0.5, (2.0 * u) ** (1.0 / (eta + 1.0)) - 1.0,
                     1.0 - (2.0 * (1.0 - u)) ** (1.0 / (eta + 1.0)))
    mutate = rng.random(x.shape) < rate
    return np.clip(np.where(mutate, x + delta * (hi - lo), x), lo, hi)


def adaptive_rates(pop: np.ndarray, lo: np.ndarray, hi: np.ndarray, d0: float, cfg: GaConfig
                   ) -> tuple[float, float, float]:
    """(crossover rate, mutation rate, diversity ratio D/D0) from population diversity."""
    diversity = float(np.mean(pop.std(axis=0) / np.maximum(hi - lo, 1e-12)))
    ratio = float(np.clip(diversity / max(d0, 1e-12), 0.0, 1.0))
    pc = cfg.pc_min + (cfg.pc_max - cfg.pc_min) * ratio
    pm = cfg.pm_max - (cfg.pm_max - cfg.pm_min) * ratio
    return pc, pm, ratio


def _tournament(fit: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    a = rng.integers(0, fit.size, count)
    b = rng.integers(0, fit.size, count)
    return np.where(fit[a] <= fit[b], a, b)


def _next_generation(pop: np.ndarray, fit: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                     pc: float, pm: float, cfg: GaConfig, rng: np.random.Generator) -> np.ndarray:
    n = pop.shape[0]
    n_child = n - cfg.elite
    half = (n_child + 1) // 2
    p1 = pop[_tournament(fit, half, rng)]
    p2 = pop[_tournament(fit, half, rng)]
    c1, c2 = _sbx(p1, p2, lo, hi, cfg.eta_crossover, rng)
    cross = rng.random(half) < pc
    c1 = np.where(cross[:, None], c1, p1)
    c2 = np.where(cross[:, None], c2, p2)
    children = np.vstack([c1, c2])[:n_child]
    children = _polynomial_mutation(children, lo, hi, pm, cfg.eta_mutation, rng)
    elite = pop[np.argsort(fit, kind="stable")[: cfg.elite]]
    return np.vstack([elite, children])


def _check_box(search_box: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    box = np.asarray(search_box, dtype=float)
    if box.shape != (3, 2) or not np.all(np.isfinite(box)) or np.any(box[:, 1] < box[:, 0]):
        raise ConfigError(
            "register_ga.search_box",
            "must be [[sx_min, sx_max], [sy_min, sy_max], [yaw_min, yaw_max]] (m, m, rad)",
        )
    return box[:, 0].copy(), box[:, 1].copy()


def genome_to_pose(genome: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Registration pose (about the frame origin) of a genome rotating about ``centre``."""
    c, s = np.cos(genome[2]), np.sin(genome[2])
    rc = np.array([c * centre[0] - s * centre[1], s * centre[0] + c * centre[1]])
    t = centre + genome[:2] - rc
    return np.array([t[0], t[1], float(wrap_angle(genome[2]))])


def register_ga(
    src_grid: Grid, dst_grid: Grid, search_box: np.ndarray, rng: np.random.Generator,
    cfg: GaConfig | None = None,
) -> RegistrationResult:
    """GA search over the source grid's shift and yaw (about its centre) within
    ``search_box`` (3, 2), minimising the overlap MSE against ``dst_grid``.

    ``inliers`` are the flat indices (``i·cols + j``) of the evaluated source cells that
    overlap the destination at the best pose; ``cost`` is the best MSE (m²)."""
    cfg = cfg or GaConfig()
    t0 = time.perf_counter()
    lo, hi = _check_box(search_box)
    xy, z_src, flat = source_cells(src_grid, cfg.max_cells)
    if xy.shape[0] < 10:
        raise ConfigError("register_ga.src_grid", "needs at least 10 valid cells")
    centre = np.array([src_grid.x0 + src_grid.width_m / 2, src_grid.y0 + src_grid.height_m / 2])
    pop = lo + (hi - lo) * rng.random((cfg.population, 3))
    fit, dz, _ = _fitness(pop, xy, z_src, centre, dst_grid, cfg)
    d0 = float(np.mean(pop.std(axis=0) / np.maximum(hi - lo, 1e-12)))
    best_fit, stall, gen = float(fit.min()), 0, 0
    for gen in range(1, cfg.generations + 1):
        pc, pm, _ = adaptive_rates(pop, lo, hi, d0, cfg)
        pop = _next_generation(pop, fit, lo, hi, pc, pm, cfg, rng)
        fit, dz, _ = _fitness(pop, xy, z_src, centre, dst_grid, cfg)
        if fit.min() < best_fit - 1e-9:
            best_fit, stall = float(fit.min()), 0
        else:
            stall += 1
            if stall >= cfg.stall_generations:
                break
    k = int(np.argmin(fit))
    best, best_dz, mse = pop[k], float(dz[k]), float(fit[k])
    pose = genome_to_pose(best, centre)
    moved_x = np.cos(best[2]) * (xy[:, 0] - centre[0]) - np.sin(best[2]) * (xy[:, 1] - centre[1])
    moved_y = np.sin(best[2]) * (xy[:, 0] - centre[0]) + np.cos(best[2]) * (xy[:, 1] - centre[1])
    inside = np.isfinite(dst_grid.sample(moved_x + centre[0] + best[0],
                                         moved_y + centre[1] + best[1]))
    ok = bool(mse < cfg.accept_mse_m2)
    timing = {"total": time.perf_counter() - t0}
    return RegistrationResult(
        pose=pose, dz=best_dz, inliers=flat[inside], clique_size=0, success=ok,
        timing_s=timing, method="ga", cost=mse,
        message="" if ok else f"best overlap MSE {mse:.2f} m² after {gen} generations",
    )

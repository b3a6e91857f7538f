"""Solvers behind :meth:`PoseGraph.optimize`: batch GNC / LM and incremental iSAM2.

- **GNC** (``kind: gnc``): GTSAM's ``GncLMOptimizer`` with the TLS or Geman-McClure loss
  (Yang, Antonante, Tzoumas & Carlone, RA-L 2020; the ID(O) paper's ref. [24]) over the
  robust factors; priors, odometry and known-inlier factors are declared known inliers.
  Per-dimension gates (:mod:`cslam_sim.slam.backend.config`): when every robust factor
  has one dimension ``d``, GNC gets the scalar ``barcSq = 0.5·gate(d)`` (for ``Pose2``
  closures exactly ``0.5·inlier_threshold``, as before per-dimension gates existed); when
  robust factors of several dimensions are present, GNC gets one threshold *per factor*
  through ``setInlierCostThresholdsAtProbability(p)``, which sets
  ``barcSq_k = 0.5·χ²⁻¹(p, dim_k)`` — GTSAM's own per-factor thresholds, so no noise model
  is rescaled and every factor keeps its information. (Rescaling a 2-dof factor's
  information by ``gate(3)/gate(2)`` would map its gate onto one scalar ``barcSq`` but
  also weight it 1.23× in the solve.)
- **LM** (``kind: lm``): plain Levenberg-Marquardt, every factor trusted.
- **iSAM2** (``kind: isam2``, Kaess et al. 2012; the MSS paper's back-end, section III):
  each ``optimize()`` feeds the factors and variables added since the previous call to
  ``ISAM2.update`` and runs ``isam2.extra_updates`` further updates (relinearise,
  re-solve). There is no GNC: robust factors carry an M-estimator noise model (Cauchy by
  default) of width ``k = sqrt(gate(dim))``, whose weight ``k²/(k² + d²)`` drops below
  0.5 exactly when ``d²`` passes the chi-square gate; ``robust_loss: none`` trusts the
  front-end. A reported weight is the M-estimator's weight at the final residual.
  A factor replaced in the graph (:meth:`PoseGraph.add_pose_between` with ``replaces``;
  synthetic scan formation registers a re-rendered scan again) is removed from iSAM2 and
  its successor added in one ``ISAM2.update(newFactors, newValues, removeFactorIndices)``,
  so iSAM2 never holds both; without replacements each update is the call it always was.
"""

from __future__ import annotations

import os
import re
import sys
import tempfile
from collections.abc import Callable
from typing import TypeVar

import gtsam
import numpy as np

from cslam_sim.errors import ConfigError
from cslam_sim.slam.backend.config import BackendConfig

_T = TypeVar("_T")

NoiseBuilder = Callable[[gtsam.noiseModel.Base], gtsam.NonlinearFactor]
"""Re-creates one robust factor with another noise model (weighted or M-estimator)."""


def solve_lm(
    graph: gtsam.NonlinearFactorGraph, values: gtsam.Values, params: gtsam.LevenbergMarquardtParams
) -> tuple[gtsam.Values, int, np.ndarray]:
    """Plain LM; every weight 1."""
    opt = gtsam.LevenbergMarquardtOptimizer(graph, values, params)
    solved = opt.optimize()
    return solved, int(opt.iterations()), np.ones(graph.size())


def solve_gnc(
    cfg: BackendConfig,
    graph: gtsam.NonlinearFactorGraph,
    values: gtsam.Values,
    lm_params: gtsam.LevenbergMarquardtParams,
    known_inliers: list[int],
    robust_dims: dict[int, int],
    initial_weights: np.ndarray,
) -> tuple[gtsam.Values, int, np.ndarray]:
    """GNC over the factors in ``robust_dims`` (factor index -> dimension)."""
    params = gtsam.GncLMParams(lm_params)
    params.setLossType(gtsam.GncLossType.TLS if cfg.loss == "tls" else gtsam.GncLossType.GM)
    params.setLambdaStep(cfg.mu_step)
    params.setKnownInliers(known_inliers)
    params.setVerbosityGNC(gtsam.GncLMParams.Verbosity.SUMMARY)
    if cfg.gnc_max_iterations != params.maxIterations:
        # GTSAM prints a warning on std::cout for non-default values: keep it quiet.
        capture_stdout(lambda: params.setMaxIterations(cfg.gnc_max_iterations))
    opt = gtsam.GncLMOptimizer(graph, values, params)
    dims = sorted(set(robust_dims.values()))
    if len(dims) == 1:
        # GTSAM's barcSq bounds the factor error 0.5·d² (see config module docstring).
        opt.setInlierCostThresholds(0.5 * cfg.gate(dims[0]))
    else:
        p = cfg.gate_probability()
        if not 0.0 < p < 1.0:
            raise ConfigError(
                "server.backend", f"inlier gate probability {p!r} is not inside (0, 1)"
            )
        opt.setInlierCostThresholdsAtProbability(p)
    opt.setWeights(initial_weights)
    solved, summary = capture_stdout(opt.optimize)
    iterations = min(parse_gnc_iterations(summary), cfg.gnc_max_iterations)
    return solved, iterations, np.asarray(opt.getWeights(), dtype=float)


class Isam2Solver:
    """Incremental iSAM2 over a growing factor graph (see the module docstring)."""

    def __init__(self, cfg: BackendConfig) -> None:
        self.cfg = cfg
        params = gtsam.ISAM2Params()
        params.setRelinearizeThreshold(cfg.isam2.relinearize_threshold)
        params.relinearizeSkip = cfg.isam2.relinearize_skip
        self.isam = gtsam.ISAM2(params)
        self.fed_factors = 0
        """Factors of the PoseGraph's graph already given to iSAM2 (a prefix)."""
        self.fed_keys: set[int] = set()
        self._slot: dict[int, int] = {}
        """Graph factor index -> iSAM2 factor index where they differ (iSAM2 appends a
        replacement after every factor it holds, and numbers later factors on from it)."""
        self._replaced: set[int] = set()
        """Fed factors replaced in the graph since the last update."""

    def replace(self, index: int) -> None:
        """Factor ``index`` of the graph was replaced: the next :meth:`update` removes the
        one iSAM2 holds and adds the graph's new one (a factor not fed yet needs nothing)."""
        if index < self.fed_factors:
            self._replaced.add(int(index))

    def kernel(self, dim: int) -> gtsam.noiseModel.mEstimator.Base | None:
        """The M-estimator of a robust factor of dimension ``dim`` (None: plain Gaussian)."""
        width = float(np.sqrt(self.cfg.gate(dim)))
        loss = self.cfg.isam2.robust_loss
        if loss == "cauchy":
            return gtsam.noiseModel.mEstimator.Cauchy.Create(width)
        if loss == "huber":
            return gtsam.noiseModel.mEstimator.Huber.Create(width)
        return None

    def update(
        self,
        graph: gtsam.NonlinearFactorGraph,
        robust: dict[int, tuple[int, NoiseBuilder]],
        new_values: gtsam.Values,
    ) -> tuple[gtsam.Values, int, np.ndarray]:
        """Feed factors ``fed_factors…graph.size()-1`` and ``new_values``; returns the
        estimate, the number of update() calls and per-factor weights."""
        new_factors = gtsam.NonlinearFactorGraph()
        replaced = sorted(self._replaced)
        order = [*range(self.fed_factors, graph.size()), *replaced]
        for idx in order:
            factor = graph.at(idx)
            if idx in robust:
                dim, build = robust[idx]
                kernel = self.kernel(dim)
                if kernel is not None:
                    factor = build(gtsam.noiseModel.Robust.Create(kernel, factor.noiseModel()))
            new_factors.add(factor)
        if replaced or self._slot:
            removed = [self._slot.get(idx, idx) for idx in replaced]
            result = self.isam.update(new_factors, new_values, removed)
            for idx, slot in zip(order, result.getNewFactorsIndices(), strict=True):
                if int(slot) != idx:
                    self._slot[idx] = int(slot)
                else:
                    self._slot.pop(idx, None)
            self._replaced.clear()
        else:
            self.isam.update(new_factors, new_values)
        for _ in range(self.cfg.isam2.extra_updates):
            self.isam.update()
        self.fed_factors = int(graph.size())
        self.fed_keys.update(int(k) for k in new_values.keys())  # noqa: SIM118 (gtsam.Values)
        solved = self.isam.calculateEstimate()
        weights = np.ones(graph.size())
        for idx, (dim, _) in robust.items():
            kernel = self.kernel(dim)
            if kernel is not None:
                mahalanobis = float(np.sqrt(2.0 * graph.at(idx).error(solved)))
                weights[idx] = float(kernel.weight(mahalanobis))
        return solved, 1 + self.cfg.isam2.extra_updates, weights

    def marginal_covariance(self, key: int) -> np.ndarray:
        return np.asarray(self.isam.marginalCovariance(key))


def capture_stdout(fn: Callable[[], _T]) -> tuple[_T, str]:
    """Run ``fn`` with file descriptor 1 redirected, returning its result and the text
    the C++ side printed (GTSAM reports GNC's iteration count only on std::cout)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        os.dup2(tmp.fileno(), 1)
        try:
            result = fn()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
        tmp.seek(0)
        text = tmp.read().decode(errors="replace")
    return result, text


def parse_gnc_iterations(summary: str) -> int:
    """Outer iteration count from GNC's SUMMARY print (0 when it stopped at once)."""
    match = re.search(r"final iterations:\s*(\d+)", summary)
    # GTSAM prints the loop index of the converged pass (or the cap when none converged)
    return int(match.group(1)) + 1 if match else 0

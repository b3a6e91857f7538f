"""The bounded schedule's local cheap step (``server.backend.bounded.step: local``).

Between two full GNC solves the graph's robust factors are frozen at their weights
(:meth:`PoseGraph._solve_frozen`). A whole-graph LM solve of that graph costs what its
elimination costs: on a survey whose submaps overlap across many lines the Bayes tree's
root clique holds hundreds of poses, and every solve pays for it however small the change.
A new submap and its closures move the estimate near them, so this step solves only a
*region*: the nodes of the factors added since the last solve, their neighbours up to
``hops`` factors away, and every node the factors of the region reach held fixed at its
current estimate (a prior of σ = 1e-6 m / rad on each). After a solve, a held node whose
factors into the region have squared Mahalanobis residuals d² above their baselines by
more than ``tolerance`` in all is strained: it joins the region and the region is solved
again, until no held node is. The baseline is the factor's d² at the last full solve
(or, for a factor added since, at the end of its first solve), not at the previous step, so
small strains cannot add up over many steps unseen. A correction that has to travel far
(a vehicle back from a long stretch without closures) therefore spreads as far as it must,
and a region larger than ``max_nodes`` gives up: the caller then solves the whole graph.

The values of the nodes outside the region are left as they are, so the estimate the step
returns is not the whole graph's LM optimum but the region's, with everything beyond it
held. The next full GNC solve re-judges everything.
"""

from __future__ import annotations

import gtsam

FIXED_SIGMA = 1e-6
"""σ of the prior holding a boundary node at its estimate (m and rad; m for landmarks)."""


class LocalStep:
    """The frozen graph's adjacency and the current estimate of every node in it.

    ``frozen`` is the caller's frozen graph, extended in place by the caller (only
    appended to); ``values`` the estimate of every node at the start; ``points`` the keys
    that are ``Point2`` (landmarks), the others ``Pose2``."""

    def __init__(self, frozen: gtsam.NonlinearFactorGraph, values: gtsam.Values, points: set[int]) -> None:
        self._frozen = frozen
        self.values = values
        """The current estimate of every node (updated in place by :meth:`solve`)."""
        self._points = points
        self._factor_keys: list[tuple[int, ...]] = []
        self._adjacent: dict[int, list[int]] = {}
        """Node key -> positions of the frozen graph's factors on it."""
        self._baseline: dict[int, float] = {}
        """Position -> the factor's d² at the start (the factors there then) or at the end
        of the first region solve that held it (factors added later)."""
        self.region_nodes = 0
        """Nodes solved in the last round of every step, summed."""
        self.last: tuple[list[int], set[int], set[int]] | None = None
        """The last step's final round: its factors' positions (ascending), its held
        boundary nodes and its region's nodes (``None`` before the first step)."""

    def _at(self, values: gtsam.Values, key: int):  # noqa: ANN202 - a Pose2 or a Point2
        return values.atPoint2(key) if key in self._points else values.atPose2(key)

    def held(self, key: int) -> gtsam.NonlinearFactor:
        """The prior holding ``key`` at its current estimate."""
        if key in self._points:
            return gtsam.PriorFactorPoint2(key, self.values.atPoint2(key),
                                           gtsam.noiseModel.Isotropic.Sigma(2, FIXED_SIGMA))
        return gtsam.PriorFactorPose2(key, self.values.atPose2(key), gtsam.noiseModel.Isotropic.Sigma(3, FIXED_SIGMA))

    def insert(self, values: gtsam.Values, points: set[int]) -> None:
        """Add new nodes' initial values; ``points``: those of them that are ``Point2``."""
        self.values.insert(values)
        self._points |= points

    def _index(self) -> None:
        first = not self._factor_keys
        for pos in range(len(self._factor_keys), int(self._frozen.size())):
            factor = self._frozen.at(pos)
            keys = tuple(int(k) for k in factor.keys())
            self._factor_keys.append(keys)
            for k in keys:
                self._adjacent.setdefault(k, []).append(pos)
            if first:
                self._baseline[pos] = 2.0 * factor.error(self.values)

    def solve(
        self,
        seeds: set[int],
        lm_params: gtsam.LevenbergMarquardtParams,
        hops: int,
        tolerance: float,
        max_nodes: int,
    ) -> tuple[gtsam.Values, int] | None:
        """Solve the region grown from ``seeds``; ``(values, LM iterations)`` with
        :attr:`values` updated in place, or ``None`` when the region outgrew ``max_nodes``
        (nothing is changed then)."""
        self._index()
        region = set(seeds)
        frontier = set(seeds)
        for _ in range(hops):
            reached = {k for node in frontier for pos in self._adjacent.get(node, ()) for k in self._factor_keys[pos]}
            frontier = reached - region
            region |= frontier
        start = self.values  # the region's starting values (then the last round's solution)
        iterations = 0
        while True:
            if len(region) > max_nodes:
                return None
            factors = sorted({pos for node in region for pos in self._adjacent.get(node, ())})
            boundary = {k for pos in factors for k in self._factor_keys[pos]} - region
            graph, values = self._problem(factors, boundary, region, start, {})
            opt = gtsam.LevenbergMarquardtOptimizer(graph, values, lm_params)
            solved = opt.optimize()
            iterations += int(opt.iterations())
            for pos in factors:  # factors added since the start: d² after their first solve
                if pos not in self._baseline:
                    self._baseline[pos] = 2.0 * self._frozen.at(pos).error(solved)
            strained = self._strained(factors, boundary, solved, tolerance)
            if not strained:
                break
            region |= strained  # each strained node was held in ``solved``: it has a value there
            start = solved
        self.update(solved, region)
        self.region_nodes += len(region)
        self.last = (factors, boundary, region)
        return self.values, iterations

    def _problem(self, factors: list[int], boundary: set[int], region: set[int], start: gtsam.Values,
                 replace: dict[int, gtsam.NonlinearFactor],
                 ) -> tuple[gtsam.NonlinearFactorGraph, gtsam.Values]:
        """The region's graph (the factors at ``factors`` in that order, so the i-th is at
        slot i, those in ``replace`` swapped for the given ones; then a prior holding each
        boundary node) and its values (the region's from ``start``, the boundary's from
        :attr:`values`)."""
        graph = gtsam.NonlinearFactorGraph()
        for pos in factors:
            graph.add(replace[pos] if pos in replace else self._frozen.at(pos))
        values = gtsam.Values()
        for k in sorted(region | boundary):
            values.insert(k, self._at(start if k in region else self.values, k))
        for k in sorted(boundary):
            graph.add(self.held(k))
        return graph, values

    def last_problem(self, replace: dict[int, gtsam.NonlinearFactor],
                     ) -> tuple[gtsam.NonlinearFactorGraph, gtsam.Values]:
        """The last step's final round as a problem at the current estimate: its graph, the
        i-th of :attr:`last`'s factor positions at slot i (those in ``replace`` swapped for
        the given ones), and its values."""
        if self.last is None:
            raise RuntimeError("no local step has run yet")
        factors, boundary, region = self.last
        return self._problem(factors, boundary, region, self.values, replace)

    def update(self, solved: gtsam.Values, keys: set[int]) -> None:
        """Take the estimate of ``keys`` from ``solved``."""
        for k in keys:
            self.values.update(k, self._at(solved, k))

    def _strained(self, factors: list[int], boundary: set[int], values: gtsam.Values,
                  tolerance: float) -> set[int]:
        """The boundary nodes whose factors in ``factors`` have, at ``values``, d² above
        their baselines by more than ``tolerance`` in all (each factor's excess counted
        only when positive)."""
        strain: dict[int, float] = {}
        for pos in factors:
            outside = [k for k in self._factor_keys[pos] if k in boundary]
            if outside:
                excess = max(0.0, 2.0 * self._frozen.at(pos).error(values) - self._baseline[pos])
                for k in outside:
                    strain[k] = strain.get(k, 0.0) + excess
        return {k for k, excess in strain.items() if excess > tolerance}


__all__ = ["FIXED_SIGMA", "LocalStep"]

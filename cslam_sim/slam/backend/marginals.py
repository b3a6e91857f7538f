"""Every variable's marginal covariance in one pass over the Bayes tree.

GTSAM's ``Marginals.marginalCovariance(key)`` answers one key at a time: each call
eliminates the path from the key's clique to the root again (its shortcuts are not kept),
so asking for every anchor of a large graph costs about (variables × tree depth) dense
eliminations — minutes for the fleet's 24-hour graph of 4,000 anchors and as many loop
closures. :func:`all_marginal_covariances` eliminates the linearised graph once and walks
the Bayes tree from the root down (covariance recovery from the square-root information
matrix, as in Kaess & Dellaert's "Covariance recovery from a square root information
matrix for data association", 2009). A clique's conditional is the Gaussian

    R x_F + S x_S = d,

(frontal variables ``F``, separator ``S``, unit noise), so with the separator's joint
covariance Σ_SS known from the parent clique (the separator lies within the parent's
frontal and separator variables),

    Σ_FF = R⁻¹R⁻ᵀ + A Σ_SS Aᵀ,   Σ_FS = −A Σ_SS,   A = R⁻¹S,

and the clique keeps the joint covariance of ``F ∪ S`` for its children. The cost is a few
dense products per clique (its size cubed), once for the whole tree. The marginals are
those of the same linearisation and elimination as GTSAM's; they agree with
``Marginals.marginalCovariance`` to rounding (tested), not bit for bit.
"""

from __future__ import annotations

import gtsam
import numpy as np
from scipy.linalg import solve_triangular


def all_marginal_covariances(graph: gtsam.NonlinearFactorGraph, values: gtsam.Values,
                             dims: dict[int, int]) -> dict[int, np.ndarray]:
    """Marginal covariance (tangent space at ``values``, GTSAM's local frame) of every key
    of ``dims`` (key -> its variable's dimension; every variable of ``graph`` must be in
    it) that a factor of ``graph`` holds. Raises GTSAM's ``RuntimeError`` when the linear
    system is indeterminant (as ``gtsam.Marginals`` does)."""
    linear = graph.linearize(values)
    present = {int(k) for k in linear.keyVector()}
    dims = {k: d for k, d in dims.items() if k in present}  # a variable no factor holds has none
    tree = linear.eliminateMultifrontal()
    joint: dict[int, tuple[dict[int, slice], np.ndarray]] = {}
    """Clique (by its first frontal key) -> offsets of its frontal and separator keys in
    its joint covariance, and that covariance."""
    cliques = {}
    for key in dims:
        clique = tree[key]
        first = int(clique.conditional().keys()[0])
        cliques.setdefault(first, clique)
    depth: dict[int, int] = {}
    for first in cliques:
        _depth(first, cliques, depth)
    order = sorted(cliques, key=depth.__getitem__)  # parents before their children
    out: dict[int, np.ndarray] = {}
    pending: dict[int, int] = {}  # children of a kept joint not yet walked
    for first in order:
        clique = cliques[first]
        cond = clique.conditional()
        keys = np.asarray(cond.keys(), dtype=np.int64).tolist()
        r = np.asarray(cond.R(), dtype=float)
        n_f = r.shape[0]
        offsets, at, n_frontal_keys = {}, 0, 0
        for k in keys:
            if at >= n_f:
                break
            offsets[k] = slice(at, at + dims[k])
            at += dims[k]
            n_frontal_keys += 1
        r_inv = solve_triangular(r, np.eye(n_f), lower=False)
        cov_ff = r_inv @ r_inv.T
        sep = keys[n_frontal_keys:]
        if sep:
            parent = clique.parent()
            p_first = int(parent.conditional().keys()[0])
            p_offsets, p_cov = joint[p_first]
            idx = np.concatenate([np.arange(p_offsets[k].start, p_offsets[k].stop) for k in sep])
            cov_ss = p_cov[np.ix_(idx, idx)]
            a = r_inv @ np.asarray(cond.S(), dtype=float)
            cov_fs = -a @ cov_ss
            cov_ff = cov_ff - cov_fs @ a.T
            n_s = cov_ss.shape[0]
            full = np.empty((n_f + n_s, n_f + n_s))
            full[:n_f, :n_f] = cov_ff
            full[:n_f, n_f:] = cov_fs
            full[n_f:, :n_f] = cov_fs.T
            full[n_f:, n_f:] = cov_ss
            at_s = n_f
            for k in sep:
                offsets[k] = slice(at_s, at_s + dims[k])
                at_s += dims[k]
            pending[p_first] -= 1
            if pending[p_first] == 0:  # its last child: the parent's joint is done with
                del joint[p_first]
        else:
            full = cov_ff
        if clique.nrChildren() > 0:
            joint[first] = (offsets, full)
            pending[first] = clique.nrChildren()
        for k in keys[:n_frontal_keys]:
            s = offsets[k]
            block = full[s, s]
            out[k] = 0.5 * (block + block.T)
    return {k: out[k] for k in dims}


def _depth(first: int, cliques: dict, depth: dict[int, int]) -> None:
    """Record in ``depth`` the number of ancestors of the clique whose first frontal key is
    ``first`` (0 for a root), and of the cliques on its way up not recorded yet."""
    path = []
    while first not in depth:
        clique = cliques[first]
        if clique.isRoot():
            depth[first] = 0
            break
        path.append(first)
        first = int(clique.parent().conditional().keys()[0])
    d = depth[first]
    for k in reversed(path):
        d += 1
        depth[k] = d

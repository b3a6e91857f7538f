"""The consistency error's per-bin moments as a compiled loop (numba).

Same sums as ``consistency._bin_moments``'s numpy pass (the tested reference): for one
slice of points, each bin's point count and the sums of the shifted coordinates
``d = p - ref(bin)`` and of their products ``d_a·d_c``, each bin's terms added in point
order from zero, as ``np.bincount(bins, weights=...)`` adds them; the caller adds the
slices' partial sums in slice order, as the numpy pass does. One pass over the points
instead of ten, with no temporary per-point arrays: the same numbers bit for bit
(tested). Without numba the numpy pass runs (``cslam_sim.core.compiled``).
"""

from __future__ import annotations

import numpy as np

from cslam_sim.core import compiled


def _slice_moments(x, y, z, codes, bins, ref_x, ref_y, ref_z, ref_code, start, stop,
                   count, mixed, s1, s2):
    """Add points ``start..stop-1`` into the zeroed partial sums ``count`` (n_bins,),
    ``s1`` (3, n_bins) and ``s2`` (6, n_bins) (products in the order xx, xy, xz, yy, yz,
    zz), and flag in ``mixed`` the bins holding a point of another submap than their
    reference point's."""
    for i in range(start, stop):
        b = bins[i]
        count[b] += 1.0
        if codes[i] != ref_code[b]:
            mixed[b] = True
        dx = x[i] - ref_x[b]
        dy = y[i] - ref_y[b]
        dz = z[i] - ref_z[b]
        s1[0, b] += dx
        s1[1, b] += dy
        s1[2, b] += dz
        s2[0, b] += dx * dx
        s2[1, b] += dx * dy
        s2[2, b] += dx * dz
        s2[3, b] += dy * dy
        s2[4, b] += dy * dz
        s2[5, b] += dz * dz


_kernel = compiled.Kernel(_slice_moments)


def slice_moments(xyz: list[np.ndarray], codes: np.ndarray, bins: np.ndarray, ref_xyz: list[np.ndarray],
                  ref_code: np.ndarray, sl: slice, n_bins: int) -> tuple[np.ndarray, ...]:
    """``(count, mixed, s1, s2)`` of the points in ``sl``: partial sums as above."""
    count = np.zeros(n_bins)
    mixed = np.zeros(n_bins, dtype=bool)
    s1 = np.zeros((3, n_bins))
    s2 = np.zeros((6, n_bins))
    _kernel(*xyz, codes, bins, *ref_xyz, ref_code, sl.start, sl.stop, count, mixed, s1, s2)
    return count, mixed, s1, s2

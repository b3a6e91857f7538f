"""Association of side-scan landmarks across passes and vehicles, as candidate hypotheses.

The paper matches landmarks between side-scan images and merges matched ones into their
mean (C-SLAM for UUVs using side-scan sonar data, §6.1, "Merge landmarks into
L_new = (x_μ, y_μ)"). Here a pair of landmarks from *different* passes (or vehicles) is
a candidate when

- its positions pass a **Mahalanobis gate**: ``Δᵀ (Σ_a + Σ_b + Σ_nav)⁻¹ Δ ≤ gate_chi2``,
  ``Δ`` the difference of their navigation-frame positions, ``Σ`` their measurement
  covariances and ``Σ_nav = nav_sigma_m² I`` the navigation drift allowed between the
  passes (our default 9.21: the 99 % point of χ² with 2 degrees of freedom); and
- its **descriptors** agree: the normalised distance over size, height and intensity
  (``size_sigma_m``, ``height_sigma_m``, ``intensity_sigma_db``) is within
  ``descriptor_chi2`` (11.34: 99 % of χ² with 3).

Landmarks of one pass are never paired (two objects seen on one pass are two objects).
Where a landmark has more than one candidate, *all* of them are returned, each marked
``ambiguous``: the choice is left to the robust back-end (GNC), which weighs them against
everything else. ``fuse`` gives the information-weighted mean of landmarks taken to be
one object (the paper's merge, with covariances). Nothing here reads the truth.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cslam_sim.mapping.landmarks import Landmark


@dataclass(frozen=True)
class AssociationConfig:
    """Gates of the association (see the module docstring)."""

    gate_chi2: float = 9.21
    nav_sigma_m: float = 3.0
    """Navigation drift allowed between two sightings (m, per axis)."""
    descriptor_chi2: float = 11.34
    size_sigma_m: float = 0.6
    height_sigma_m: float = 0.25
    intensity_sigma_db: float = 3.0


@dataclass(frozen=True)
class Hypothesis:
    """A candidate match of landmark ``a`` with landmark ``b`` (indices in the input)."""

    a: int
    b: int
    mahalanobis2: float
    """Squared Mahalanobis distance of the positions."""
    descriptor2: float
    """Squared normalised descriptor distance."""
    ambiguous: bool
    """True when ``a`` or ``b`` has another candidate too."""

    @property
    def cost(self) -> float:
        """Sum of both squared distances: lower is more alike."""
        return self.mahalanobis2 + self.descriptor2


def _key(lm: Landmark) -> tuple[str, int]:
    return (lm.vehicle, lm.pass_id)


def associate(landmarks: Sequence[Landmark], cfg: AssociationConfig = AssociationConfig()
              ) -> list[Hypothesis]:
    """Every candidate pair ``a < b`` of ``landmarks`` from different passes, sorted by
    cost (see the module docstring)."""
    n = len(landmarks)
    if n < 2:
        return []
    xy = np.array([lm.xy for lm in landmarks])
    cov = np.array([lm.cov_xy for lm in landmarks])
    desc = np.array([lm.descriptor for lm in landmarks])
    keys = [_key(lm) for lm in landmarks]
    scale = np.array([cfg.size_sigma_m, cfg.height_sigma_m, cfg.intensity_sigma_db])
    nav = np.eye(2) * cfg.nav_sigma_m ** 2
    ia, ib = np.triu_indices(n, k=1)
    other = np.array([keys[i] != keys[j] for i, j in zip(ia, ib)], dtype=bool)
    ia, ib = ia[other], ib[other]
    d = xy[ib] - xy[ia]
    s = cov[ia] + cov[ib] + nav
    m2 = np.einsum("ki,kij,kj->k", d, np.linalg.inv(s), d)
    dd = (desc[ib] - desc[ia]) / scale
    q2 = np.einsum("ki,ki->k", dd, dd)
    ok = (m2 <= cfg.gate_chi2) & (q2 <= cfg.descriptor_chi2)
    ia, ib, m2, q2 = ia[ok], ib[ok], m2[ok], q2[ok]
    count = np.bincount(np.concatenate([ia, ib]), minlength=n)
    out = [Hypothesis(a=int(i), b=int(j), mahalanobis2=float(m), descriptor2=float(q),
                      ambiguous=bool(count[i] > 1 or count[j] > 1))
           for i, j, m, q in zip(ia, ib, m2, q2)]
    return sorted(out, key=lambda h: (h.cost, h.a, h.b))


def fuse(landmarks: Sequence[Landmark]) -> tuple[np.ndarray, np.ndarray]:
    """Information-weighted mean position of landmarks of one object and its covariance
    (navigation frame)."""
    if not landmarks:
        raise ValueError("nothing to fuse")
    info = np.zeros((2, 2))
    vec = np.zeros(2)
    for lm in landmarks:
        w = np.linalg.inv(lm.cov_xy)
        info += w
        vec += w @ lm.xy
    cov = np.linalg.inv(info)
    return cov @ vec, cov

"""DCT-PLS gap filling (cslam_sim.mapping.inpaint): fills holes in a known smooth field
within tolerance, keeps known cells, honours the mask, rejects outliers when robust."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.mapping.inpaint import dct_eigenvalues, inpaint_dctpls, nearest_fill


def _smooth_field(n: int = 100) -> np.ndarray:
    yy, xx = np.mgrid[0:n, 0:n] / n
    return 50.0 + 5.0 * np.sin(3 * xx) * np.cos(2 * yy) + 3.0 * xx**2


def _holed(f: np.ndarray, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = f.copy()
    z[rng.random(f.shape) < 0.3] = np.nan
    z[40:55, 30:50] = np.nan
    return z


@pytest.mark.parametrize("s", [1e-3, 1e-2, 0.1, None])
def test_fills_holes_of_smooth_field(s: float | None) -> None:
    """Holes (30 % random cells + a 15×20 block) of a 5 m-amplitude smooth field are
    filled to < 0.1 m; known cells move < 0.05 m."""
    f = _smooth_field()
    z = _holed(f)
    out = inpaint_dctpls(z, s=s)
    holes = ~np.isfinite(z)
    assert out.shape == f.shape and np.isfinite(out).all()
    assert np.abs(out - f)[holes].max() < 0.1
    assert np.abs(out - f)[~holes].max() < 0.05


def test_beats_nearest_neighbour_fill() -> None:
    """The PLS fill is much better than the nearest-neighbour initial guess."""
    f = _smooth_field()
    z = _holed(f)
    known = np.isfinite(z)
    nn = nearest_fill(np.where(known, z, 0.0), known)
    out = inpaint_dctpls(z, s=1e-2)
    assert np.abs(out - f)[~known].mean() < 0.3 * np.abs(nn - f)[~known].mean()


def test_mask_marks_unknown_and_keep_known() -> None:
    """Cells where mask is False are treated as unknown even if finite; keep_known copies
    the known inputs back exactly."""
    f = _smooth_field(60)
    z = f.copy()
    z[20:30, 20:30] = 1e4  # garbage values hidden by the mask
    mask = np.ones_like(f, dtype=bool)
    mask[20:30, 20:30] = False
    out = inpaint_dctpls(z, mask=mask, s=1e-2, keep_known=True)
    assert np.abs(out - f)[~mask].max() < 0.1
    np.testing.assert_array_equal(out[mask], f[mask])


def test_robust_ignores_outliers() -> None:
    """With robust=True spikes on known cells do not pull the filled surface."""
    f = _smooth_field(60)
    z = f.copy()
    rng = np.random.default_rng(1)
    spikes = rng.random(f.shape) < 0.03
    z[spikes] += 50.0
    z[25:35, 25:35] = np.nan
    plain = inpaint_dctpls(z, s=1.0)
    robust = inpaint_dctpls(z, s=1.0, robust=True)
    ok = ~spikes & np.isfinite(z)
    assert np.abs(robust - f)[ok].mean() < 0.3 * np.abs(plain - f)[ok].mean()


def test_large_s_smooths_known_cells() -> None:
    """Without holes, s acts as a smoother: noise variance drops, small s changes little."""
    f = _smooth_field(80)
    noisy = f + np.random.default_rng(2).normal(0, 0.5, f.shape)
    assert np.abs(inpaint_dctpls(noisy, s=1e-4) - noisy).max() < 0.05
    assert np.std(inpaint_dctpls(noisy, s=10.0) - f) < 0.5 * np.std(noisy - f)


def test_eigenvalues_and_errors() -> None:
    """Λ is 0 at DC and 8 at the highest 2-D frequency limit; bad inputs raise."""
    lam = dct_eigenvalues((4, 5))
    assert lam[0, 0] == 0.0 and lam.max() < 8.0 and lam.shape == (4, 5)
    with pytest.raises(ValueError):
        inpaint_dctpls(np.full((5, 5), np.nan))
    with pytest.raises(ValueError):
        inpaint_dctpls(np.zeros(5))

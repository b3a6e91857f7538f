"""Gap filling and robust smoothing by DCT-based penalised least squares (DCT-PLS).

Garcia's "smoothn" (D. Garcia, *Robust smoothing of gridded data in one and higher
dimensions with missing values*, CSDA 2010; gap filling as in Wang, Garcia et al. 2012).
The ID(O) paper (§V, eqs. 9–11, and the hole filling before encoding, §III) uses it to
fill the gaps left between rotated blocks and the holes inside a swath.

The smoother minimises ``||sqrt(W)(y − ẑ)||² + s·||Δẑ||²`` on a regular grid. With
reflective boundaries the discrete Laplacian is diagonalised by the type-II DCT, so the
unweighted solution is ``ẑ = IDCT(Γ · DCT(y))`` with ``Γ = 1 / (1 + s·Λ²)`` and
``Λ = Σ_d (2 − 2 cos(π k_d / n_d))``. Missing cells (weight 0) are handled by the
fixed-point iteration ``ẑ ← IDCT(Γ · DCT(W⊙(y − ẑ) + ẑ))`` with Garcia's over-relaxation
(factor 1.75). The iteration starts from a nearest-neighbour fill
(``scipy.ndimage.distance_transform_edt``) so that a few dozen iterations suffice.

``s`` fixed: fast path (a 100×100 grid takes a few milliseconds). ``s=None``: ``s`` is
chosen by generalised cross-validation (GCV) on ``log10 s`` at every iteration, as in
smoothn. ``robust=True`` re-weights known cells with bisquare weights of the
studentised residuals (three outer passes), so outliers do not pull the surface.
"""

from __future__ import annotations

import numpy as np
from scipy import fft, ndimage

_RELAX = 1.75
"""Garcia's over-relaxation factor for weighted (gap-filling) iterations."""
_LOG_S_BOUNDS = (-6.0, 6.0)
"""Search interval of log10(s) for GCV."""
_GCV_PREFILL_S = 0.01
"""Fixed s of the hole pre-fill run before GCV iterations."""
_S_START = 100.0
"""Initial s of the gap-filling schedule (see ``_s_schedule``)."""


def dct_eigenvalues(shape: tuple[int, ...]) -> np.ndarray:
    """``Λ`` of the DCT-II-diagonalised discrete Laplacian for an array of ``shape``."""
    lam = np.zeros(shape)
    for axis, n in enumerate(shape):
        k = np.arange(n, dtype=float)
        view = [1] * len(shape)
        view[axis] = n
        lam = lam + (2.0 - 2.0 * np.cos(np.pi * k / n)).reshape(view)
    return lam


def nearest_fill(z: np.ndarray, known: np.ndarray) -> np.ndarray:
    """Copy of ``z`` with every unknown cell set to its nearest known cell's value."""
    idx = ndimage.distance_transform_edt(~known, return_distances=False, return_indices=True)
    return z[tuple(idx)]


def _gcv_score(log_s: float, dct_y: np.ndarray, lam: np.ndarray, y: np.ndarray,
               w: np.ndarray, n_known: int) -> float:
    s = 10.0 ** log_s
    gamma = 1.0 / (1.0 + s * lam**2)
    z = fft.idctn(gamma * dct_y, norm="ortho")
    rss = float(np.sum(w * (y - z) ** 2))
    trace_h = float(np.sum(gamma))
    denom = max(1.0 - trace_h / y.size, 1e-12)
    return rss / max(n_known, 1) / denom**2


def _choose_s(dct_y: np.ndarray, lam: np.ndarray, y: np.ndarray, w: np.ndarray) -> float:
    from scipy import optimize  # here: a run that needs no smoothing choice skips its import

    n_known = int(np.count_nonzero(w))
    res = optimize.minimize_scalar(
        _gcv_score, bounds=_LOG_S_BOUNDS, method="bounded",
        args=(dct_y, lam, y, w, n_known), options={"xatol": 0.1},
    )
    return float(10.0 ** res.x)


def _bisquare_weights(y: np.ndarray, z: np.ndarray, known: np.ndarray, s: float) -> np.ndarray:
    """Garcia's robust weights: bisquare of residuals studentised by MAD and leverage."""
    r = (y - z)[known]
    mad = float(np.median(np.abs(r - np.median(r))))
    if mad <= 0.0:
        return known.astype(float)
    d = y.ndim
    h = np.sqrt(1.0 + 16.0 * s)
    h = (np.sqrt(1.0 + h) / np.sqrt(2.0) / h) ** d
    u = np.zeros_like(y)
    u[known] = r / (1.4826 * mad * np.sqrt(max(1.0 - h, 1e-6))) / 4.685
    w = (1.0 - u**2) ** 2
    w[np.abs(u) >= 1.0] = 0.0
    w[~known] = 0.0
    return w


def _s_schedule(s: float, n_iter: int, all_known: bool, s_start: float = _S_START) -> np.ndarray:
    """Per-iteration s: for gap filling, start smooth (large s, which propagates the
    low frequencies into holes quickly) and decrease geometrically to the target over
    the first half of the iterations, as in Garcia's inpainting; then hold it."""
    if all_known:
        return np.array([s])
    n_decay = max(n_iter // 2, 1)
    s_start = max(s, s_start)
    decay = np.logspace(np.log10(s_start), np.log10(s), n_decay)
    return np.concatenate([decay, np.full(max(n_iter - n_decay, 0), s)])


def _pls_iterations(y: np.ndarray, z: np.ndarray, w: np.ndarray, lam: np.ndarray,
                    s: float | None, n_iter: int, tol: float,
                    s_start: float = _S_START) -> tuple[np.ndarray, float]:
    """Weighted DCT-PLS fixed-point iterations; returns the surface and the final s."""
    all_known = bool(np.all(w == 1.0))
    relax = 1.0 if all_known else _RELAX
    scale = max(float(np.std(y[w > 0])), 1e-12)
    schedule = _s_schedule(1.0 if s is None else float(s), max(n_iter, 1), all_known, s_start)
    s_cur = float(schedule[0])
    for k, s_k in enumerate(schedule):
        dct_y = fft.dctn(w * (y - z) + z, norm="ortho")
        s_cur = _choose_s(dct_y, lam, y, w) if s is None else float(s_k)
        gamma = 1.0 / (1.0 + s_cur * lam**2)
        z_new = relax * fft.idctn(gamma * dct_y, norm="ortho") + (1.0 - relax) * z
        change = float(np.sqrt(np.mean((z_new - z) ** 2))) / scale
        z = z_new
        settled = s is None or s_k == schedule[-1]
        if all_known or (settled and change < tol):
            break
    return z, s_cur


def _fast_shape(shape: tuple[int, ...]) -> tuple[int, ...]:
    """Each axis grown to a length whose DCT is fast (prime lengths are ~5× slower)."""
    return tuple(fft.next_fast_len(int(n), real=True) for n in shape)


def inpaint_dctpls(
    z: np.ndarray,
    mask: np.ndarray | None = None,
    s: float | None = None,
    n_iter: int = 100,
    robust: bool = False,
    *,
    tol: float = 1e-4,
    keep_known: bool = False,
    s_start: float = _S_START,
) -> np.ndarray:
    """Fill unknown cells of a 2-D array by DCT-PLS (Garcia's smoothn).

    Cells are unknown where ``z`` is not finite or ``mask`` is False. With a small fixed
    ``s`` (≲ 0.1) known cells stay nearly unchanged and holes get a smooth membrane/thin
    plate-like fill; a larger ``s`` smooths the known cells too. ``s=None`` picks ``s`` by
    GCV (slower). ``robust`` down-weights outliers (bisquare, 3 passes). ``keep_known``
    copies the known input values back into the result. With holes and a fixed ``s``,
    the iterations start at ``s_start`` and decrease geometrically to ``s`` over the
    first half (``s_start <= s`` disables this; good for tiny gaps). Returns a new
    float64 array of the same shape, finite everywhere; raises ValueError if no cell is
    known.
    """
    y = np.asarray(z, dtype=float)
    if y.ndim != 2:
        raise ValueError(f"inpaint_dctpls needs a 2-D array, got shape {y.shape}")
    known = np.isfinite(y)
    if mask is not None:
        known &= np.asarray(mask, dtype=bool)
    if not known.any():
        raise ValueError("inpaint_dctpls: no known cell to fill from")
    if s is not None and not s > 0:
        raise ValueError("inpaint_dctpls: s must be > 0")
    shape = y.shape
    if not known.all():
        # Grow to a fast DCT length; the extra cells are unknown and cropped at the end.
        fast = _fast_shape(shape)
        if fast != shape:
            y = np.pad(y, [(0, f - n) for f, n in zip(fast, shape)])
            known = np.pad(known, [(0, f - n) for f, n in zip(fast, shape)])
    y_filled = nearest_fill(np.where(known, y, 0.0), known)
    lam = dct_eigenvalues(y.shape)
    w = known.astype(float)
    out = y_filled.copy()
    if s is None and not known.all():
        # GCV tends to pick a small s, with which holes converge slowly: pre-fill them.
        out, _ = _pls_iterations(y_filled, out, w, lam, _GCV_PREFILL_S, n_iter, tol, s_start)
    for _ in range(3 if robust else 1):
        out, s_used = _pls_iterations(y_filled, out, w, lam, s, n_iter, tol, s_start)
        if robust:
            w = _bisquare_weights(y_filled, out, known, s_used)
    if keep_known:
        out[known] = y[known]
    return out[: shape[0], : shape[1]].copy()

"""Sparse Gaussian process baseline codec (ID(O) paper §II-A [12] and Table I "SGP",
inducing set size 10:10:100).

Model: depth = m + f(x), f ~ GP(0, s²·exp(−|x−x'|²/2ℓ²)) with i.i.d. noise σn², x in cell
units. Compression (deterministic, no random draws):

1. ``M`` inducing cells are chosen on the covered cells by farthest-point sampling from
   the cell nearest the centroid, refined by a few k-means (Lloyd) steps and snapped to
   the nearest covered cell.
2. ``ℓ, s², σn²`` maximise the DTC sparse-GP marginal likelihood (given those inducing
   points) of ≤ ``FIT_POINTS`` evenly strided covered cells (L-BFGS-B on
   log-parameters, bounded iterations); ``m`` is the mean covered depth.
3. With ``α = (σn²K_uu + K_uf K_fu)⁻¹ K_uf (y − m)`` (all covered cells), the DTC/SoR
   posterior mean at the inducing cells is ``μ_u = K_uu α`` and the predictive mean
   ``f* = K_*u α``. The transmitted values are ``u = m + μ_u + λ s² α``.

Restoration: ``f(x*) = m + R_*u (R_uu + λI)⁻¹ (u − m)`` with the unit-variance kernel
``R`` and ``λ = max(σn²/s², λ_min)``; with the ``λ s² α`` shift this is exactly the SoR
predictive mean (``s²`` and ``σn²`` need not be sent), and the λ-regularised solve keeps
the quantisation of ``u`` from being amplified by an ill-conditioned ``R_uu``. It is
evaluated only on covered cells.

Body (after the common header and coverage mask)::

    M u16 | ℓ_cells f32 | λ f32 | m f32 | u_offset f32 | u_step f32 |
    M inducing cell indices (row-major, u16 if rows·cols ≤ 65536 else u32) |
    M inducing values u16 (u = u_offset + q·u_step)
"""

from __future__ import annotations

import struct
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field
from scipy import linalg
from threadpoolctl import threadpool_limits

from cslam_sim.codecs.base import CODECS, CodecContext
from cslam_sim.codecs.common import prepare_grid, range_scale, read_frame, restore_grid, write_frame
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError

CODEC_ID = 4
VERSION = 1
MAX_INDUCING = 4096
FIT_POINTS = 300
"""Cells used for the marginal-likelihood fit of the hyper-parameters."""
FIT_MAXITER = 30
FIT_STARTS = (1.0, 3.0)
"""Initial length scales of the fit, in units of the inducing-point spacing."""
NOISE_FLOOR = 1e-4
"""Smallest noise variance of the fit, relative to the fitted cells' depth variance (σn at
least 1 % of their standard deviation)."""
LLOYD_STEPS = 5
LAMBDA_MIN = 1e-6
_PREDICT_BLOCK = 1 << 16
"""Kernel entries evaluated at once by ``predict`` (0.5 MiB per float64 temporary): the
decoder's working memory stays bounded by the payload's declared sizes whatever M is."""


class SgpParams(BaseModel):
    """Sparse GP: inducing cells, their values and the kernel length scale."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["sgp"] = Field("sgp", description="Codec kind.")
    inducing: int = Field(
        100, ge=1, le=MAX_INDUCING,
        description="Number M of inducing points transmitted (Table I sweeps 10:10:100).",
    )


def rbf(a: np.ndarray, b: np.ndarray, length: float) -> np.ndarray:
    """Unit-variance squared-exponential kernel between point sets (n,2) and (m,2)."""
    d2 = np.sum(a * a, 1)[:, None] + np.sum(b * b, 1)[None, :] - 2.0 * a @ b.T
    return np.exp(-np.maximum(d2, 0.0) / (2.0 * length * length))


def select_inducing(points: np.ndarray, m: int) -> np.ndarray:
    """Indices into ``points`` of ``m`` well-spread inducing points (deterministic)."""
    n = len(points)
    if m >= n:
        return np.arange(n)
    start = int(np.argmin(np.sum((points - points.mean(0)) ** 2, 1)))
    chosen = [start]
    dist = np.sum((points - points[start]) ** 2, 1)
    for _ in range(m - 1):
        nxt = int(np.argmax(dist))
        chosen.append(nxt)
        dist = np.minimum(dist, np.sum((points - points[nxt]) ** 2, 1))
    centres = points[chosen].astype(float)
    for _ in range(LLOYD_STEPS):
        label = np.argmin(_sqdist(points, centres), axis=1)
        for k in range(m):
            members = points[label == k]
            if len(members):
                centres[k] = members.mean(0)
    snapped = np.argmin(_sqdist(centres, points), axis=1)
    return np.unique(snapped)


def _sqdist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * a, 1)[:, None] + np.sum(b * b, 1)[None, :] - 2.0 * a @ b.T


def dtc_nll(theta: np.ndarray, xf: np.ndarray, y: np.ndarray, xu: np.ndarray) -> float:
    """Negative log marginal likelihood of the DTC sparse GP, ``y ~ N(0, Q + σn²I)`` with
    ``Q = K_fu K_uu⁻¹ K_uf``, in (log ℓ, log s², log σn²), by the Woodbury identity."""
    length, s2, n2 = np.exp(theta)
    kuu = s2 * rbf(xu, xu, length) + 1e-8 * s2 * np.eye(len(xu))
    try:
        luu = linalg.cholesky(kuu, lower=True)
        v = linalg.solve_triangular(luu, s2 * rbf(xu, xf, length), lower=True).T  # (n, M)
        b = linalg.cholesky(n2 * np.eye(len(xu)) + v.T @ v, lower=True)
    except linalg.LinAlgError:
        return 1e30
    c = linalg.solve_triangular(b, v.T @ y, lower=True)
    quad = (y @ y - c @ c) / n2
    logdet = (len(y) - len(xu)) * np.log(n2) + 2.0 * np.sum(np.log(np.diag(b)))
    return float(0.5 * (quad + logdet))


def fit_hyper(points: np.ndarray, y: np.ndarray, xu: np.ndarray) -> tuple[float, float, float]:
    """``(ℓ, s², σn²)`` maximising the DTC marginal likelihood (given the inducing points
    ``xu``) of a strided subsample of ≤ ``FIT_POINTS`` cells; bounded L-BFGS-B."""
    idx = np.unique(np.linspace(0, len(y) - 1, min(FIT_POINTS, len(y))).astype(int))
    p, yy = points[idx].astype(float), y[idx]
    var = float(np.var(yy)) + 1e-9
    extent = float(np.max(np.ptp(points, axis=0))) + 1.0
    spacing = max(np.sqrt(len(points) / max(len(xu), 1)), 1.0)
    # ℓ below half the inducing spacing only lets the noise term explain the data (the
    # SoR mean decays between inducing points): the likelihood has a spurious optimum
    # there, so it is excluded, and the fit starts from several length scales.
    # The noise is never below NOISE_FLOOR·var: on a smooth, noise-free surface the
    # likelihood drives σn² down to its bound, and with 1e-8 the fit ended where R_uu was
    # too ill-conditioned for the quantised u (MSE 8x worse at M = 100) and, since the
    # objective's (yᵀy − |c|²)/σn² is then mostly rounding, where it did depended on the
    # machine.
    lo = np.log(max(0.5, 0.5 * spacing))
    bounds = [(lo, max(np.log(2.0 * extent), lo + 1.0)),
              (np.log(1e-6 * var), np.log(10.0 * var)),
              (np.log(NOISE_FLOOR * var), np.log(var))]
    from scipy import optimize  # here: importing the codec registry skips it

    best = None
    for factor in FIT_STARTS:
        x0 = np.array([np.log(factor * spacing), np.log(var), np.log(1e-2 * var)])
        x0 = np.clip(x0, [b[0] for b in bounds], [b[1] for b in bounds])
        res = optimize.minimize(dtc_nll, x0, args=(p, yy, xu), method="L-BFGS-B",
                                bounds=bounds, options={"maxiter": FIT_MAXITER})
        if best is None or res.fun < best.fun:
            best = res
    length, s2, n2 = np.exp(best.x)
    return float(length), float(s2), float(n2)


def inducing_values(xu: np.ndarray, xf: np.ndarray, y: np.ndarray, length: float,
                    s2: float, n2: float, lam: float) -> np.ndarray:
    """The transmitted inducing values ``v`` (``y`` has the mean removed).

    DTC/SoR: ``μ_u = K_uu α`` with ``α = (σn²K_uu + K_uf K_fu)⁻¹ K_uf y`` is the posterior
    mean at the inducing points and ``f* = K_*u α`` the predictive mean. The decoder
    computes ``R_*u (R_uu + λI)⁻¹ v``; ``v = μ_u + λ s² α`` makes that equal to the SoR
    mean exactly, while the λ-regularised solve bounds the effect of quantising ``v``."""
    kuu = s2 * rbf(xu, xu, length)
    kuf = s2 * rbf(xu, xf, length)
    a = n2 * kuu + kuf @ kuf.T + 1e-10 * s2 * s2 * len(xf) * np.eye(len(xu))
    alpha = linalg.solve(a, kuf @ y, assume_a="pos")
    return kuu @ alpha + lam * s2 * alpha


def predict(xu: np.ndarray, u: np.ndarray, xs: np.ndarray, length: float, lam: float) -> np.ndarray:
    """SoR mean at ``xs`` from inducing values ``u`` (mean removed), chunked."""
    w = linalg.solve(rbf(xu, xu, length) + lam * np.eye(len(xu)), u, assume_a="pos")
    out = np.empty(len(xs))
    chunk = max(1, _PREDICT_BLOCK // len(xu))  # rows are independent: same values any chunk
    for s in range(0, len(xs), chunk):
        out[s:s + chunk] = rbf(xs[s:s + chunk], xu, length) @ w
    return out


def _cells(shape: tuple[int, int]) -> np.ndarray:
    ii, jj = np.indices(shape)
    return np.column_stack([ii.ravel(), jj.ravel()]).astype(float)


@CODECS.register("sgp", config=SgpParams)
class SgpCodec:
    """Sparse GP regression: M inducing cells + values + length scale."""

    codec_id = CODEC_ID

    def __init__(self, params: SgpParams | None = None) -> None:
        self.params = params or SgpParams()
        self.label = "sgp"

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        # The matrices are small: multi-threaded BLAS only adds contention (a 300x300
        # Cholesky took 0.2 s instead of 1 ms with two busy cores).
        with threadpool_limits(limits=1, user_api="blas"):
            return self._encode(grid)

    def _encode(self, grid: Grid) -> bytes:
        filled, mask = prepare_grid(grid)
        shape = filled.shape
        sel = np.flatnonzero(mask.ravel()) if mask.any() else np.arange(filled.size)
        pts = _cells(shape)[sel]
        y = filled.ravel()[sel]
        mean = float(np.float32(y.mean()))
        ind = sel[select_inducing(pts, min(self.params.inducing, len(sel)))]
        xu = _cells(shape)[ind]
        length, s2, n2 = fit_hyper(pts, y - mean, xu)
        length = float(np.float32(length))
        lam = float(np.float32(max(n2 / s2, LAMBDA_MIN)))
        mu = inducing_values(xu, pts, y - mean, length, s2, n2, lam)
        q, u_off, u_step = range_scale(mean + mu, 65536)
        idx_dtype = "<u2" if filled.size <= 65536 else "<u4"
        body = (struct.pack("<Hfffff", len(ind), length, lam, mean, u_off, u_step)
                + ind.astype(idx_dtype).tobytes() + q.astype("<u2").tobytes())
        return write_frame(CODEC_ID, VERSION, grid, mask, body)

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        with threadpool_limits(limits=1, user_api="blas"):
            return self._decode(data)

    def _decode(self, data: bytes) -> Grid:
        hdr, mask, body = read_frame(data, CODEC_ID, VERSION)
        m, length, lam, mean, u_off, u_step = body.unpack("Hfffff")
        n_cells = hdr.rows * hdr.cols
        if not (1 <= m <= min(MAX_INDUCING, n_cells) and length > 0 and lam >= 0.99 * LAMBDA_MIN and u_step > 0):
            raise DecodeError(f"bad SGP parameters (M={m}, l={length}, lambda={lam}, step={u_step})")
        ind = body.array("u2" if n_cells <= 65536 else "u4", m).astype(np.int64)
        q = body.array("u2", m).astype(float)
        body.finish()
        if ind.max() >= n_cells:
            raise DecodeError("SGP inducing cell index outside the grid")
        cells = _cells((hdr.rows, hdr.cols))
        covered = np.flatnonzero(mask.ravel())
        z = np.full(n_cells, np.nan)
        u = u_off + q * u_step - mean
        with np.errstate(all="ignore"):
            try:
                z[covered] = mean + predict(cells[ind], u, cells[covered], length, lam)
            except (linalg.LinAlgError, ValueError) as exc:
                raise DecodeError(f"SGP prediction failed: {exc}") from None
        return restore_grid(hdr, z.reshape(hdr.rows, hdr.cols), mask)

"""Fourier-based 2-D registration of two sonar scan images, with a covariance from the
correlation peaks (MSS paper section IV: spectral registration of 128 × 128 scans).

This is **not** the paper's FS2D (Fourier-SOFT in 2-D) implementation, nor its peak
detection by persistent homology; it is the classic Fourier–Mellin scheme with the scale
fixed (Reddy & Chatterji 1996), which shares FS2D's idea — rotation from the magnitude
spectra, where a shift does not show, then translation by phase correlation:

1. **Rotation.** The magnitude spectrum ``|F|`` of a real image ignores translations and
   turns with the image. Both spectra are resampled to polar coordinates (radius ×
   angle over 180°, ``|F|`` being point-symmetric) and circularly cross-correlated along
   the angle, summed over the radii: the peak is the rotation modulo 180°.
2. **The 180° ambiguity** is resolved by testing both: scan b is rotated by each
   candidate and phase-correlated with scan a; the higher translation peak wins.
3. **Translation** from the normalised cross-power spectrum's inverse FFT (phase
   correlation), its peak refined to a sub-pixel by a parabola through its neighbours.

Our choices (the paper does not give them): a radial Hann window on both images (a
rotation-invariant window, so the window's own spectrum does not pull the rotation
towards the axes); the mean removed first; the Reddy–Chatterji high-pass
``(1 − X)(2 − X)``, ``X = cos(πξ)cos(πη)``, on the magnitude spectra, sampled over a band
of radii; a Gaussian low-pass on the cross-power spectrum (phase correlation without one
peaks on pixel noise); and an optional **DR gate**: with a prior relative yaw, only
rotations within ``rotation_gate_rad`` of it are searched and kept, and with a prior
translation, only shifts within ``translation_gate_m`` of it (a scene with a repeating
structure, a row of pillars, correlates as well one period away).

**Covariance** in the spirit of the paper (a PCA in a circle around each peak): the
second moments of each correlation surface, weighted by its height above half the peak
(half-way between the surface's median and the peak), within ``peak_radius_px`` of the
translation peak and ``rotation_radius`` samples of the rotation peak, give the
translation's 2 × 2 covariance (pixels² → m²) and the rotation's variance (rad²); a
quantisation floor of 1/12 of a sample² is added. A sharp peak gives a small covariance; a
weak one among clutter that rises above its half height, a broad one. It describes the
peaks' shapes and is conservative where scans match well (docs/mss.md gives the
measured calibration). The
3 × 3 result is in GTSAM's ``Pose2`` tangent at the measurement (x, y in the frame of
scan b's reference, then θ), ready for ``PoseGraph.add_pose_between``. See docs/mss.md.

Conventions: images are ``(rows = y, columns = x)`` in their scan's reference frame,
centred on the reference pose (``cslam_sim.mapping.ssf.ScanGrid``). The result
``delta = [dx_m, dy_m, dyaw_rad]`` is the pose of scan b's reference seen from scan a's
(``between(p_a, p_b)``): scan a ≈ scan b rotated by ``dyaw`` and shifted by ``(dx, dy)``.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import ndimage

from cslam_sim.core import se2


@dataclass(frozen=True)
class FourierParams:
    """Parameters of :func:`register_scans` (our choices; docs/mss.md)."""

    window: bool = True
    """Apply a radial Hann window to both images."""
    highpass: bool = True
    """Reddy–Chatterji high-pass on the magnitude spectra."""
    n_angles: int = 360
    """Polar samples of the magnitude spectra over 180° (0.5° each)."""
    radius_band: tuple[float, float] = (0.04, 0.45)
    """Radii of the spectra used for the rotation, as fractions of the image size."""
    lowpass: float = 0.25
    """Standard deviation (cycles per pixel) of the Gaussian weight on the cross-power
    spectrum (0: none)."""
    peak_radius_px: float = 3.0
    """Radius (pixels) of the circle around the translation peak whose moments give its
    covariance."""
    rotation_radius: float = 8.0
    """Half-width (angle samples) of the window around the rotation peak for its variance."""
    rotation_gate_rad: float | None = None
    """DR gate: with a prior yaw, search rotations only within this of it (None: all)."""
    translation_gate_m: float | None = None
    """DR gate: with a prior translation, search shifts only within this of it (None: all)."""


@dataclass(frozen=True, eq=False)  # identity equality: holds arrays
class Registration:
    """The relative pose of two scans' references, with its uncertainty."""

    delta: np.ndarray
    """``between(p_a, p_b)`` = [dx_m, dy_m, dyaw_rad]."""
    cov: np.ndarray
    """3 × 3 covariance, Pose2 tangent at ``delta`` (m², m·rad, rad²)."""
    peak: float
    """Normalised phase-correlation peak of the chosen rotation (1: identical images)."""
    other_peak: float
    """The same for the candidate 180° away (NaN when the DR gate excluded it)."""
    rotation_peak: float
    """Correlation coefficient of the polar spectra at the rotation found (−1..1)."""


def radial_hann(n: int) -> np.ndarray:
    """(n, n) raised cosine of the distance from the image centre, 0 beyond n/2 (made once
    per size; read-only)."""
    return _radial_hann(int(n))


@functools.lru_cache(maxsize=8)
def _radial_hann(n: int) -> np.ndarray:
    c = 0.5 * n - 0.5
    r = np.hypot(*np.meshgrid(np.arange(n) - c, np.arange(n) - c)) / (0.5 * n)
    w = np.where(r < 1.0, 0.5 * (1.0 + np.cos(np.pi * r)), 0.0)
    w.setflags(write=False)
    return w


def _prepare(img: np.ndarray, params: FourierParams) -> np.ndarray:
    a = np.asarray(img, dtype=float)
    a = a - a.mean()
    return a * radial_hann(a.shape[0]) if params.window else a


def _read_only(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


@functools.lru_cache(maxsize=8)
def _frequencies(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Frequency (cycles per pixel) of each FFT sample along x (columns) and y (rows)
    (made once per size; read-only)."""
    f = np.fft.fftfreq(n)
    fx, fy = np.meshgrid(f, f)
    _read_only(fx, fy)
    return fx, fy


@functools.lru_cache(maxsize=8)
def _highpass(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The high-pass's two factors ``1 − X`` and ``2 − X`` (applied one after the other)."""
    fx, fy = _frequencies(n)
    x = np.cos(np.pi * fx) * np.cos(np.pi * fy)
    one, two = 1.0 - x, 2.0 - x
    _read_only(one, two)
    return one, two


@functools.lru_cache(maxsize=8)
def _lowpass(n: int, sigma: float) -> tuple[np.ndarray, float]:
    """The Gaussian weight on the cross-power spectrum and its mean."""
    fx, fy = _frequencies(n)
    weight = np.exp(-0.5 * (fx**2 + fy**2) / sigma**2)
    _read_only(weight)
    return weight, weight.mean()


@functools.lru_cache(maxsize=8)
def _polar_samples(n: int, radius_band: tuple[float, float], n_angles: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows, columns) of the polar samples in the centred spectrum."""
    lo, hi = radius_band
    radii = np.arange(max(lo * n, 1.0), hi * n, 1.0)
    ang = np.arange(n_angles) * np.pi / n_angles
    rows = 0.5 * n + radii[:, None] * np.sin(ang)[None, :]
    cols = 0.5 * n + radii[:, None] * np.cos(ang)[None, :]
    _read_only(rows, cols)
    return rows, cols


@functools.lru_cache(maxsize=8)
def _pixel_grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Column and row index of every pixel of an (n, n) image."""
    jj, ii = np.meshgrid(np.arange(n), np.arange(n))
    _read_only(jj, ii)
    return jj, ii


def _polar_of_spectrum(spectrum: np.ndarray, params: FourierParams) -> np.ndarray:
    """:func:`polar_spectrum` from the prepared image's FFT."""
    n = spectrum.shape[0]
    mag = np.abs(spectrum)
    if params.highpass:
        one, two = _highpass(n)
        mag = mag * one * two
    mag = np.fft.fftshift(mag)
    rows, cols = _polar_samples(n, params.radius_band, params.n_angles)
    return ndimage.map_coordinates(mag, [rows, cols], order=1, mode="wrap")


def polar_spectrum(img: np.ndarray, params: FourierParams = FourierParams()) -> np.ndarray:
    """(radii, n_angles) high-passed magnitude spectrum of the prepared image, sampled at
    angles ``m·pi/n_angles`` (from +x towards +y) over the radius band."""
    return _polar_of_spectrum(np.fft.fft2(_prepare(img, params)), params)


class _Spectra(NamedTuple):
    """What registering an image needs of it alone (see :func:`_spectra_of`)."""

    prepared: np.ndarray
    """The image, its mean removed and windowed (phase correlation)."""
    polar: np.ndarray
    """Its polar spectrum, each radius' mean removed."""
    polar_power: float
    """Sum of the squares of that polar spectrum."""


SPECTRA_CACHED = 48
"""Images whose :class:`_Spectra` are kept: a scan takes part in several registrations
(a local one on each side, global ones), which reuse them."""
_spectra_cache: OrderedDict[tuple, _Spectra] = OrderedDict()


def _spectra(a: np.ndarray, params: FourierParams) -> _Spectra:
    prepared = _prepare(a, params)
    polar = _polar_of_spectrum(np.fft.fft2(prepared), params)
    polar = polar - polar.mean(axis=1, keepdims=True)
    out = _Spectra(prepared, polar, float((polar**2).sum()))
    _read_only(out.prepared, out.polar)
    return out


def _spectra_of(a: np.ndarray, params: FourierParams) -> _Spectra:
    """An image's :class:`_Spectra`, kept for the last ``SPECTRA_CACHED`` images (by their
    exact bytes, so equal images share them and a changed image never does)."""
    key = (a.dtype.str, a.shape, a.tobytes(), params)
    hit = _spectra_cache.get(key)
    if hit is not None:
        _spectra_cache.move_to_end(key)
        return hit
    out = _spectra_cache[key] = _spectra(a, params)
    while len(_spectra_cache) > SPECTRA_CACHED:
        _spectra_cache.popitem(last=False)
    return out


def _rotation_correlation(sa: _Spectra, sb: _Spectra, params: FourierParams) -> np.ndarray:
    # one expression, as numpy evaluates it: its product of two temporaries is computed in
    # place (temporary elision), which rounds differently from a product of kept arrays
    cross = np.fft.ifft(np.fft.fft(sa.polar, axis=1) * np.conj(np.fft.fft(sb.polar, axis=1)), axis=1).real
    norm = np.sqrt(sa.polar_power * sb.polar_power)
    return cross.sum(axis=0) / norm if norm > 0 else np.zeros(params.n_angles)


def rotation_correlation(img_a: np.ndarray, img_b: np.ndarray,
                         params: FourierParams = FourierParams()) -> np.ndarray:
    """(n_angles,) correlation coefficient of the polar spectra of a and of b turned by
    ``s·pi/n_angles``, for each s: it peaks at the rotation of b onto a, modulo 180°."""
    return _rotation_correlation(_spectra(np.asarray(img_a, dtype=float), params),
                                 _spectra(np.asarray(img_b, dtype=float), params), params)


def rotate_image(img: np.ndarray, yaw_rad: float) -> np.ndarray:
    """Image turned counter-clockwise by ``yaw_rad`` about its centre:
    ``out(p) = img(R(yaw)ᵀ p)`` (bilinear, 0 outside)."""
    n = img.shape[0]
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    m = np.array([[c, -s], [s, c]])  # (row = y, col = x) ordering of R(yaw)ᵀ
    centre = np.full(2, 0.5 * n - 0.5)
    return ndimage.affine_transform(np.asarray(img, dtype=float), m, offset=centre - m @ centre,
                                    order=1, mode="constant", cval=0.0)


def phase_correlation(img_a: np.ndarray, img_b: np.ndarray,
                      params: FourierParams = FourierParams(),
                      allowed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """Shift ``t`` (pixels, [x, y]) with ``a(p) ≈ b(p - t)``: returns the centred
    correlation surface (zero shift at ``[n//2, n//2]``), ``t`` to a sub-pixel, and the
    peak normalised so that identical images give 1. ``allowed`` (n, n, bool, centred
    like the surface) limits where the peak is searched."""
    return _phase_correlation(_prepare(img_a, params), img_b, params, allowed)


def _phase_correlation(prepared_a: np.ndarray, img_b: np.ndarray, params: FourierParams,
                       allowed: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`phase_correlation` with a's prepared image given."""
    b = _prepare(img_b, params)
    n = b.shape[0]
    cross = np.fft.fft2(prepared_a) * np.conj(np.fft.fft2(b))  # one expression (see above)
    mag = np.abs(cross)
    cross /= np.maximum(mag, 1e-12 * mag.max() + 1e-300)
    weight, weight_mean = _lowpass(n, params.lowpass) if params.lowpass > 0 else (np.ones((n, n)), 1.0)
    surface = np.fft.fftshift(np.fft.ifft2(cross * weight).real) / weight_mean
    search = surface if allowed is None else np.where(allowed, surface, -np.inf)
    iy, ix = np.unravel_index(int(np.argmax(search)), surface.shape)
    dx = _parabola(surface[iy, (ix - 1) % n], surface[iy, ix], surface[iy, (ix + 1) % n])
    dy = _parabola(surface[(iy - 1) % n, ix], surface[iy, ix], surface[(iy + 1) % n, ix])
    shift = np.array([ix + dx - n // 2, iy + dy - n // 2], dtype=float)
    return surface, shift, float(surface[iy, ix])


def _parabola(left: float, mid: float, right: float) -> float:
    """Offset (−0.5..0.5) of the vertex of the parabola through three samples."""
    den = left - 2.0 * mid + right
    return float(np.clip(0.5 * (left - right) / den, -0.5, 0.5)) if den < 0 else 0.0


def peak_covariance(surface: np.ndarray, peak: np.ndarray, radius: float) -> np.ndarray:
    """Second moments (samples²) of ``surface`` within ``radius`` of ``peak`` (a 1-D curve
    or a 2-D surface, ``peak`` in its index order), weighted by the height above half the
    peak (half-way from the surface's median), plus the quantisation floor 1/12 per axis."""
    s = np.asarray(surface, dtype=float)
    top = s[tuple(np.clip(np.rint(peak).astype(int), 0, np.array(s.shape) - 1))]
    half = 0.5 * (np.median(s) + top)
    # only the box around the peak holds samples within the radius (row-major like s)
    lo = [max(int(np.floor(p - radius)), 0) for p in peak]
    hi = [min(int(np.ceil(p + radius)) + 1, k) for p, k in zip(peak, s.shape, strict=True)]
    grids = np.meshgrid(*[np.arange(a, b) for a, b in zip(lo, hi, strict=True)], indexing="ij")
    offs = np.stack([g - p for g, p in zip(grids, peak, strict=True)], axis=-1)
    inside = np.linalg.norm(offs, axis=-1) <= radius
    box = s[tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))]
    w = np.where(inside, np.maximum(box - half, 0.0), 0.0)
    dim = s.ndim
    if w.sum() <= 0:
        return np.eye(dim) * radius**2
    d = offs[inside]
    wk = w[inside]
    mu = (wk[:, None] * d).sum(axis=0) / wk.sum()
    d = d - mu
    return (wk[:, None, None] * d[:, :, None] * d[:, None, :]).sum(axis=0) / wk.sum() + np.eye(dim) / 12.0


def register_scans(img_a: np.ndarray, img_b: np.ndarray, cell_m: float,
                   params: FourierParams = FourierParams(),
                   prior_yaw_rad: float | None = None,
                   prior_xy_m: np.ndarray | None = None) -> Registration:
    """Register scan b onto scan a (same grid, ``cell_m`` metres per pixel): the pose of
    b's reference in a's frame with its covariance (see the module docstring).
    ``prior_yaw_rad`` (the navigation's relative yaw) with ``params.rotation_gate_rad``
    restricts the rotation search to the gate, ``prior_xy_m`` (its relative position, in
    a's frame) with ``params.translation_gate_m`` the shift's."""
    a = np.asarray(img_a, dtype=float)
    b = np.asarray(img_b, dtype=float)
    if a.shape != b.shape or a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"need two equal square images, got {a.shape} and {b.shape}")
    n_ang = params.n_angles
    step = np.pi / n_ang
    spectra_a = _spectra_of(a, params)
    corr = _rotation_correlation(spectra_a, _spectra_of(b, params), params)
    gate = params.rotation_gate_rad if prior_yaw_rad is not None else None
    prior_yaw = float(prior_yaw_rad) if prior_yaw_rad is not None else 0.0
    n = a.shape[0]
    allowed = None
    if prior_xy_m is not None and params.translation_gate_m is not None:
        centre = n // 2 + np.asarray(prior_xy_m, dtype=float) / cell_m
        jj, ii = _pixel_grid(n)
        allowed = np.hypot(jj - centre[0], ii - centre[1]) <= params.translation_gate_m / cell_m
        if not allowed.any():
            raise ValueError(f"the translation gate around {prior_xy_m} m lies outside the image")
    search = corr.copy()
    if gate is not None:
        off = (np.arange(n_ang) * step - prior_yaw + 0.5 * np.pi) % np.pi - 0.5 * np.pi
        search[np.abs(off) > gate] = -np.inf
    k = int(np.argmax(search))
    theta = (k + _parabola(corr[(k - 1) % n_ang], corr[k], corr[(k + 1) % n_ang])) * step
    scored: list[tuple[float, tuple[np.ndarray, np.ndarray, float]]] = []
    for candidate in (theta, theta + np.pi):
        yaw = float(se2.wrap_angle(candidate))
        # the sub-sample refinement may step just past the gate: allow one sample more
        if gate is not None and abs(float(se2.wrap_angle(yaw - prior_yaw))) > gate + step:
            continue
        scored.append((yaw, _phase_correlation(spectra_a.prepared, rotate_image(b, yaw), params, allowed)))
    scored.sort(key=lambda c: -c[1][2])
    yaw, (surface, shift, peak) = scored[0]
    other_peak = float(scored[1][1][2]) if len(scored) > 1 else float("nan")
    cov_px = peak_covariance(surface, np.array([shift[1], shift[0]]) + n // 2, params.peak_radius_px)
    cov_xy = cov_px[::-1, ::-1] * cell_m**2  # (y, x) index order -> (x, y)
    var_yaw = float(peak_covariance(np.roll(corr, n_ang // 2 - k), np.array([n_ang // 2]),
                                    params.rotation_radius)[0, 0]) * step**2
    rot = se2.rot2(yaw)
    cov = np.zeros((3, 3))
    cov[:2, :2] = rot.T @ cov_xy @ rot  # translation error in a's frame -> b's (tangent)
    cov[2, 2] = var_yaw
    delta = np.array([shift[0] * cell_m, shift[1] * cell_m, yaw])
    return Registration(delta=delta, cov=cov, peak=float(peak), other_peak=other_peak,
                        rotation_peak=float(corr[k]))

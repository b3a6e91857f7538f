"""Side-scan sonar physics on across-track ground profiles: line of sight, facet echoes,
slant-range binning, noise, and the uint8 dB quantisation of the waterfall.

A ping looks sideways along a vertical plane across track. Along it the seabed (with the
objects' tops) is sampled at ground ranges ``g_k`` (a fixed step, ``ground_m``) as the
depth below the transducer ``z_k`` (positive down). Everything here works on rows of such
profiles, many rows at once (one per ping side and along-track ray), and is pure:

- **Line of sight** (``line_of_sight``): a sample is seen when the tangent of its
  depression angle ``z_k / g_k`` is no larger than that of every nearer sample — the
  running maximum of the elevation angle along the profile. What lies behind an object
  is in its shadow; no echo is painted there.
- **Facets** (``facet_echo``): the segment between two neighbouring samples is a facet
  of length ``ℓ = hypot(Δg, Δz)``, seen when both ends are. Its echo energy (after a
  time-varying gain, below) is ``σ · cos^n(i) · ℓ · B(θ)`` with ``σ`` the backscatter of
  the shallower end (an object's face belongs to the object), ``i`` the incidence angle
  between the ray to the facet's middle and its normal (``cos i = (z·Δg − g·Δz) / (s·ℓ)``
  in the profile plane, clipped at 0), ``n`` the Lambert exponent (``n = 2``: Lambert's
  law ``σ·cos²i``), and ``B`` the two-way vertical beam pattern at the depression angle
  ``θ = atan2(z, g)``: a Gaussian, −3 dB one way at ``±vertical_beam/2`` about the
  depression axis, floored at ``beam_floor_db`` (side lobes).
- **Gain**: the receiver's time-varying gain is ``tvg_spreading_db_per_decade·log10 s +
  2·α·s``; two-way spherical spreading (40 log s) and absorption, less the 10 log s
  growth of the along-track footprint, leave the echo times ``s^((tvg − 30)/10)`` (1 at
  the default 30). Noise enters before the gain: ``noise_floor_db`` after it
  (range-independent) plus ambient noise that reads ``ambient_noise_db`` at the maximum
  range and falls with the gain towards the transducer (``noise_floor``).
- **Binning** (``bin_facets``): a facet spreads its energy uniformly over its slant-range
  span ``[s_a, s_b]`` (at least one bin wide, so a short facet shares its energy with its
  two nearest bins by linear weights). The uniform spreads are summed exactly by
  depositing their densities at both ends of each span with linear weights into a
  difference array and taking one cumulative sum: bin ``j`` of the cumulative sum holds
  ``∫_j^{j+1}`` of every spread. A vertical object face spans the slant ranges from its
  top to its foot; bins nearer than the first bottom return (the water column) and
  shadowed bins get no echo.
- **Quantisation** (``quantise_db``): intensity ``I`` (linear, dimensionless: echo energy
  per metre of slant range, re a unit-backscatter facet at normal incidence on the beam
  axis) maps to ``code = clip(round((10·log10 I − db_min) / (db_max − db_min) · 254) + 1,
  1, 255)`` (read through a table within 0.001 dB); code 0 means *no data* (the profile left the terrain or ran into a hole).
  Noise keeps every bin with data at code 1 or more, shadows included.

This is our model: the paper (C-SLAM for UUVs using side-scan sonar data, §3.1 and §7)
takes real side-scan images as given; docs/sidescan.md says what is ours.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from cslam_sim.core.arrays import small_index
from cslam_sim.core.sonar_codes import (  # noqa: F401  (the measurement's encoding, re-exported)
    CODE_LEVELS,
    CODE_NO_DATA,
    dequantise_db,
    ground_to_slant_flat,
    quantise_db,
    slant_to_ground_flat,
)


def _floats(a: np.ndarray) -> np.ndarray:
    """``a`` as a float array, float32 kept (the sensor's profiles), else float64."""
    arr = np.asarray(a)
    return arr if arr.dtype in (np.float32, np.float64) else arr.astype(float)


_LUT_SIZE = 4096
"""Samples of the beam pattern over the sine of the depression angle, -1..1."""


@dataclass(frozen=True)
class EchoModel:
    """The per-facet echo law (see the module docstring)."""

    depression_rad: float
    """Depression of the vertical beam's axis below the horizontal."""
    vertical_beam_rad: float
    """Full one-way -3 dB width of the vertical beam."""
    beam_floor: float
    """Least two-way beam gain (linear), the side lobes."""
    lambert_exponent: float
    """Exponent ``n`` of ``cos^n(incidence)``."""
    range_exponent: float = 0.0
    """Echo after the gain grows as ``s**range_exponent`` (``(tvg - 30)/10``)."""

    def beam_gain(self, depression_rad: np.ndarray) -> np.ndarray:
        """Two-way vertical beam gain (linear) at depression angles (rad)."""
        half = 0.5 * self.vertical_beam_rad
        k = 0.6 * np.log(10.0) / (half * half)  # two-way: -6 dB at the one-way -3 dB edge
        off = np.asarray(depression_rad, dtype=float) - self.depression_rad
        return np.maximum(np.exp(-k * off * off), self.beam_floor)

    @cached_property
    def _gain_table(self) -> tuple[np.ndarray, np.ndarray]:
        """The two-way gain sampled uniformly in ``sin(depression)`` and its steps."""
        u = np.linspace(-1.0, 1.0, _LUT_SIZE + 1)
        table = self.beam_gain(np.arcsin(u))
        return table, np.append(np.diff(table), 0.0)

    def beam_gain_sin(self, sin_depression: np.ndarray) -> np.ndarray:
        """:meth:`beam_gain` at depression angles given by their sines, by linear
        interpolation in a table of 4097 samples (depression steps under 0.03 deg near
        the horizontal, where side-scan rays run). NaN gives an arbitrary finite gain."""
        table, step = self._gain_table
        u = _floats(sin_depression) * (0.5 * _LUT_SIZE)
        u += 0.5 * _LUT_SIZE
        with np.errstate(invalid="ignore"):
            whole = np.trunc(u)
            i = small_index(whole)
        u -= whole  # the fraction (exact)
        if u.dtype != table.dtype:
            table, step = table.astype(u.dtype), step.astype(u.dtype)
        return table.take(i, mode="clip") + u * step.take(i, mode="clip")


def line_of_sight(ground_m: np.ndarray, below_m: np.ndarray,
                  nearer_tan: np.ndarray | None = None) -> np.ndarray:
    """(R, K) True where sample ``k`` of each row is seen from the transducer: its
    ``z / g`` is no larger than that of every nearer sample (the sample at ``g = 0`` is
    seen when it has data). NaN (no data) hides everything beyond it. ``nearer_tan``
    (R,): the least ``z / g`` of the samples nearer than the first one, when the rows
    are windows of longer profiles (their first ground range is then > 0)."""
    below = _floats(below_m)
    with np.errstate(invalid="ignore", divide="ignore"):
        if nearer_tan is not None:
            t = below / ground_m[None, :]
            nearest = np.minimum.accumulate(np.column_stack([nearer_tan, t]), axis=1)
            prev = nearest[:, :-1]
            return t <= prev + 1e-12 * np.abs(prev)
        vis = np.empty(below.shape, dtype=bool)
        vis[:, 0] = np.isfinite(below[:, 0])
        t = below[:, 1:] / ground_m[None, 1:]
        nearest = np.minimum.accumulate(t, axis=1)  # NaN spreads outwards: hidden beyond
        prev = np.empty_like(nearest)
        prev[:, 0] = np.inf
        prev[:, 1:] = nearest[:, :-1]
        vis[:, 1:] = t <= prev + 1e-12 * np.abs(prev)
    vis[:, 1:] &= vis[:, :1]
    return vis


def slant_ranges(ground_m: np.ndarray, below_m: np.ndarray) -> np.ndarray:
    """(R, K) slant range of every profile sample, ``sqrt(g² + z²)`` (NaN: no data)."""
    z = _floats(below_m)
    with np.errstate(invalid="ignore"):
        return np.sqrt(ground_m[None, :] ** 2 + z * z)


def facet_echo(ground_m: np.ndarray, below_m: np.ndarray, backscatter: np.ndarray | float,
               visible: np.ndarray, model: EchoModel, slant_m: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per facet (R, K-1): the middle of its slant-range span ``s_m``, the span's length
    ``|s_b − s_a|`` and the echo energy (metres of facet times the echo law; 0 where
    unseen, facing away or without data). The law is evaluated at ``s_m``:
    ``cos i = (z_m·Δg − g_m·Δz) / (s_m·ℓ)``, the depression angle's sine ``z_m / s_m``.
    ``backscatter``: (R, K) per sample, or one value for all; ``slant_m``: the samples'
    slant ranges if already known (:func:`slant_ranges`)."""
    z = _floats(below_m)
    s = slant_ranges(ground_m, z) if slant_m is None else slant_m
    with np.errstate(invalid="ignore"):
        s_a, s_b = s[:, :-1], s[:, 1:]
        s_m = s_a + s_b
        s_m *= 0.5
        span = np.abs(s_b - s_a)
        dg = np.diff(ground_m)[None, :]
        gm = 0.5 * (ground_m[None, 1:] + ground_m[None, :-1])
        dz = z[:, 1:] - z[:, :-1]
        zm = 0.5 * dz
        zm += z[:, :-1]
        num = zm * dg
        num -= gm * dz  # s_m·ℓ·cos(i)
        np.maximum(num, 0.0, out=num)  # facing away: no echo
        length = dz * dz
        length += dg * dg
        np.sqrt(length, out=length)
        n = model.lambert_exponent
        if n == 2.0:  # sigma·cos²i·ℓ = sigma·num² / (s_m²·ℓ)
            energy = num * num
            energy /= s_m * s_m * length
        else:
            cos_i = np.minimum(num / (s_m * length), 1.0)
            energy = cos_i ** n * length
        if isinstance(backscatter, np.ndarray) and backscatter.ndim == 2:
            # the shallower end's material: an object's face is the object's
            energy *= np.where(dz > 0, backscatter[:, :-1], backscatter[:, 1:])
        else:
            energy *= float(backscatter)
        zm /= s_m
        energy *= model.beam_gain_sin(zm)
        if model.range_exponent != 0.0:
            energy *= s_m ** model.range_exponent
    seen = visible[:, 1:] & visible[:, :-1]
    energy = np.where(seen, energy, 0.0)
    return s_m, span, energy


def bin_facets(s_mid: np.ndarray, s_span: np.ndarray, energy: np.ndarray, bin_m: float,
               bins: int, first_bin: int = 0) -> np.ndarray:
    """(R, bins) echo energy per slant-range bin, bins ``first_bin .. first_bin + bins``
    (bin ``j`` covers ``[j, j+1)·bin_m``): each facet's energy spread uniformly over its
    span (middle ``s_mid``, length ``s_span``), at least one bin wide (see the module
    docstring). Energy outside these bins is dropped (a caller binning part of a profile
    into a part of the bins gets the same sums as over all of them there). A facet under
    one bin wide (nearly all) is a one-bin box at its span's middle, two linear-weight
    deposits; a wider one is a ramp pair in a difference array summed by one cumulative
    sum."""
    rows = energy.shape[0]
    width = bins + 2  # slot 0 and slot bins+1 catch what falls outside
    base = (np.arange(rows) * width)[:, None]
    with np.errstate(invalid="ignore"):
        wide = s_span >= bin_m
        wide &= energy > 0
        u = s_mid * (1.0 / bin_m)
        u += 0.5  # one-bin box at the middle: its left edge, in slots of all the bins
        np.fmax(u, -1.0, out=u)  # (NaN, no data: outside, with no energy)
        np.fmin(u, bins + first_bin + 2.0, out=u)
        i = np.floor(u)
    u -= i  # the box's share in the next slot (the same whatever ``first_bin`` is)
    idx = np.empty((2, *u.shape), dtype=np.intp)  # each box's slot, then the next slot
    idx[0] = small_index(i)
    idx[0] -= first_bin
    np.add(idx[0], 1, out=idx[1])
    np.clip(idx, 0, width - 1, out=idx)
    idx += base
    e = np.where(wide, 0.0, energy)
    left = e * (1.0 - u)
    e *= u
    w = np.concatenate([left.ravel(), e.ravel()])
    out = np.bincount(idx.ravel(), weights=w, minlength=rows * width).reshape(rows, width)
    if wide.any():
        r, k = np.nonzero(wide)  # (in float64: the ramp pairs must cancel past their ends)
        half = 0.5 * s_span[r, k].astype(np.float64) / bin_m
        mid = s_mid[r, k].astype(np.float64) / bin_m
        lo_end, hi_end = float(first_bin), float(first_bin + bins)
        ends = np.clip(np.concatenate([mid - half, mid + half]), lo_end, hi_end)
        density = energy[r, k].astype(np.float64) / (2.0 * half)
        sign = np.concatenate([density, -density])
        j = np.floor(ends)
        g = ends - j
        col = j.astype(np.intp) - first_bin
        rr = np.concatenate([r, r]) * width
        diff = np.bincount(np.concatenate([rr + col, rr + np.minimum(col + 1, width - 1)]),
                           weights=np.concatenate([sign * (1.0 - g), sign * g]),
                           minlength=rows * width).reshape(rows, width)
        ramps = np.cumsum(diff, axis=1)
        out[:, 1:bins + 1] += np.maximum(ramps[:, :bins], 0.0)  # round-off where they cancel
    return out[:, 1:bins + 1]


def noise_floor(bin_centres_m: np.ndarray, range_m: float, noise_floor_db: float,
                ambient_noise_db: float, tvg_spreading_db_per_decade: float,
                absorption_db_per_km: float) -> np.ndarray:
    """Noise intensity per bin after the gain (linear): the range-independent floor plus
    ambient noise raised by the time-varying gain, ``ambient_noise_db`` at ``range_m``."""
    s = np.maximum(np.asarray(bin_centres_m, dtype=float), 1e-3)
    gain_db = (tvg_spreading_db_per_decade * np.log10(s / range_m)
               + 2.0 * absorption_db_per_km * (s - range_m) / 1000.0)
    return 10.0 ** (noise_floor_db / 10.0) + 10.0 ** ((ambient_noise_db + gain_db) / 10.0)

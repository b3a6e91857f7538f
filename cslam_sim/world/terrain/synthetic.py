"""Synthetic seabeds with exact ground truth: plane, sine, fractal (spectral fBm), ripples
(sand waves), reef, seamount, canyon and mix (a sum of these).

Every kind is ``depth = mean_depth_m + background + feature`` on a lattice of
``resolution_m`` cells covering ``extent_m`` (the lattice has round(extent / resolution)
cells, so the true extent is that count times the resolution). The background is spectral
fractional Brownian motion: complex white noise shaped by the amplitude filter
``(k^2 + k0^2)^-(1+H)/2`` (power ``(k^2 + k0^2)^-(1+H)``, H = 1 - roughness,
k0 = 2*pi / corner_wavelength_m) and transformed back by one inverse real FFT, then scaled
to a peak-to-peak range of ``relief_m``. Slowly varying helper fields (ripple crest
wander and amplitude modulation, reef patch edges) are drawn on a coarse lattice and
interpolated. Random draws come only from the ``rng`` passed in (or from ``seed``); the
background is drawn first, then the feature.

These terrains stand in for the paper's sea-trial areas (ID(O) paper §VIII: Ripples and
Reef datasets for Shape BoW, Antarctica, Sheldrake seamount), giving the high terrain
standard deviation that terrain-gradient features need (§III-A, §VII).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import scipy.fft

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError

from .base import TERRAINS, Terrain, apply_origin
from .config import (
    CanyonConfig,
    FractalConfig,
    MixConfig,
    PlaneConfig,
    ReefConfig,
    RipplesConfig,
    SeamountConfig,
    SineConfig,
    SyntheticBase,
)

Lattice = tuple[np.ndarray, np.ndarray, float, float]
"""(X (1, nx), Y (ny, 1) cell-centre coordinates from the SW corner, width_m, height_m)."""


def fbm_field(
    shape: tuple[int, int],
    resolution_m: float,
    hurst: float,
    corner_wavelength_m: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Zero-mean spectral fBm on ``shape`` cells with peak-to-peak range 1 (0 if flat)."""
    ny, nx = shape
    # pad by a corner wavelength so opposite edges are not continuations (FFT periodicity)
    pad = int(min(corner_wavelength_m / resolution_m, max(ny, nx)))
    fy = scipy.fft.next_fast_len(max(ny + pad, 2), real=True)
    fx = scipy.fft.next_fast_len(max(nx + pad, 2), real=True)
    ky = 2 * np.pi * np.fft.fftfreq(fy, d=resolution_m)
    kx = 2 * np.pi * np.fft.rfftfreq(fx, d=resolution_m)
    k0 = 2 * np.pi / corner_wavelength_m
    amp = (ky[:, None] ** 2 + kx[None, :] ** 2 + k0**2) ** (-(1.0 + hurst) / 2.0)
    amp[0, 0] = 0.0  # no mean
    spec = rng.standard_normal((fy, kx.size)) + 1j * rng.standard_normal((fy, kx.size))
    field = scipy.fft.irfft2(spec * amp, s=(fy, fx))[:ny, :nx]
    field -= field.mean()
    ptp = float(field.max() - field.min())
    return field / ptp if ptp > 0 else np.zeros_like(field)


def _interp_axis(field: np.ndarray, fine: np.ndarray, coarse: np.ndarray, axis: int) -> np.ndarray:
    """Linear interpolation of ``field`` along ``axis`` from ``coarse`` to ``fine`` coordinates."""
    idx = np.interp(fine, coarse, np.arange(coarse.size, dtype=float))
    i0 = np.minimum(idx.astype(np.intp), coarse.size - 2)
    t = idx - i0
    lo = np.take(field, i0, axis=axis)
    hi = np.take(field, i0 + 1, axis=axis)
    t = t[None, :] if axis == 1 else t[:, None]
    return lo + (hi - lo) * t


def smooth_field(
    lat: Lattice,
    resolution_m: float,
    hurst: float,
    corner_wavelength_m: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """A smooth fBm (range 1) drawn on a coarse lattice (corner / 32 cells, at least the
    terrain's) and linearly interpolated to the terrain's cells: the slowly varying fields
    (ripple crest wander, amplitude modulation, reef edge noise) need no fine FFT."""
    x, y, w, h = lat
    coarse_m = max(resolution_m, corner_wavelength_m / 32.0)
    nx = max(2, int(np.ceil(w / coarse_m)) + 1)
    ny = max(2, int(np.ceil(h / coarse_m)) + 1)
    coarse = fbm_field((ny, nx), coarse_m, hurst, corner_wavelength_m, rng)
    cx = np.arange(nx) * coarse_m
    cy = np.arange(ny) * coarse_m
    return _interp_axis(_interp_axis(coarse, y[:, 0], cy, axis=0), x[0], cx, axis=1)


def _standardised(field: np.ndarray) -> np.ndarray:
    """Scale a zero-mean field to unit standard deviation (0 stays 0)."""
    std = float(field.std())
    return field / std if std > 0 else field


def _lattice(cfg: SyntheticBase) -> Lattice:
    r = cfg.resolution_m
    nx = max(1, round(cfg.extent_m[0] / r))
    ny = max(1, round(cfg.extent_m[1] / r))
    if nx * ny > 64_000_000:
        raise ConfigError("terrain.resolution_m", f"{nx} x {ny} cells is too large (max 64e6)")
    x = ((np.arange(nx) + 0.5) * r)[None, :]
    y = ((np.arange(ny) + 0.5) * r)[:, None]
    return x, y, nx * r, ny * r


def _axes(lat: Lattice, direction_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """Along (s) and across (c) coordinates from the centre for a direction CCW from east."""
    x, y, w, h = lat
    th = np.radians(direction_deg)
    dx, dy = x - w / 2, y - h / 2
    return dx * np.cos(th) + dy * np.sin(th), -dx * np.sin(th) + dy * np.cos(th)


def _background(cfg: SyntheticBase, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    shape = (lat[1].shape[0], lat[0].shape[1])
    if cfg.relief_m <= 0:
        return np.zeros(shape)
    hurst = 1.0 - cfg.roughness
    return cfg.relief_m * fbm_field(shape, cfg.resolution_m, hurst, cfg.corner_wavelength_m, rng)


# -- features (depth anomalies, positive down) ---------------------------------------------
def _plane(cfg: PlaneConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    s, _ = _axes(lat, cfg.direction_deg)
    return np.tan(np.radians(cfg.slope_deg)) * s


def _sine(cfg: SineConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    s, _ = _axes(lat, cfg.direction_deg)
    return cfg.amplitude_m * np.sin(2 * np.pi * s / cfg.wavelength_m + np.radians(cfg.phase_deg))


def _fractal(cfg: FractalConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    return np.zeros((lat[1].shape[0], lat[0].shape[1]))  # the fBm background is the terrain


def _ripples(cfg: RipplesConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    s, _ = _axes(lat, cfg.direction_deg)
    slow = 8.0 * cfg.wavelength_m
    wander = _standardised(smooth_field(lat, cfg.resolution_m, 0.9, slow, rng))
    modulation = smooth_field(lat, cfg.resolution_m, 0.9, 2 * slow, rng)  # range <= 1
    phase = 2 * np.pi * (s / cfg.wavelength_m + cfg.sinuosity * wander) + rng.uniform(0, 2 * np.pi)
    profile = np.sin(phase + cfg.asymmetry * np.sin(phase))  # skewed: steep lee faces
    # crests are shallower: a positive profile lifts the seabed
    return -cfg.amplitude_m * (1.0 + 2.0 * cfg.amplitude_variation * modulation) * profile


def _reef(cfg: ReefConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    x, y, w, h = lat
    r = cfg.resolution_m
    shape = (y.shape[0], x.shape[1])
    edge_noise = _standardised(smooth_field(lat, r, 0.8, cfg.patch_radius_m, rng))
    texture = fbm_field(shape, r, 0.3, max(4 * r, cfg.patch_radius_m / 4), rng)
    centres = rng.uniform((0.0, 0.0), (w, h), size=(cfg.patch_count, 2))
    radii = cfg.patch_radius_m * np.exp(0.35 * rng.standard_normal(cfg.patch_count))
    mask = np.zeros(shape)
    for (cx, cy), rad in zip(centres, radii):
        reach = 1.4 * rad  # the noisy edge can push a patch beyond its radius
        j0, j1 = np.searchsorted(x[0], [cx - reach, cx + reach])
        i0, i1 = np.searchsorted(y[:, 0], [cy - reach, cy + reach])
        if j0 >= j1 or i0 >= i1:
            continue
        d = np.hypot(x[:, j0:j1] - cx, y[i0:i1] - cy) / rad + 0.2 * edge_noise[i0:i1, j0:j1]
        dome = np.clip(1.0 - d**2, 0.0, 1.0)
        mask[i0:i1, j0:j1] = np.maximum(mask[i0:i1, j0:j1], dome)
    rough = cfg.patch_roughness_m * texture * np.minimum(1.0, 3.0 * mask)
    return -(cfg.patch_height_m * mask + rough)


def _seamount(cfg: SeamountConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    x, y, w, h = lat
    cx, cy = cfg.center_m if cfg.center_m is not None else (w / 2, h / 2)
    sigma = cfg.radius_m / 2.0
    r2 = (x - cx) ** 2 + (y - cy) ** 2
    return -cfg.height_m * np.exp(-0.5 * r2 / sigma**2)


def _canyon(cfg: CanyonConfig, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    s, c = _axes(lat, cfg.direction_deg)
    k = 2 * np.pi / cfg.meander_wavelength_m
    phase0 = rng.uniform(0, 2 * np.pi)
    axis = cfg.meander_amplitude_m * np.sin(k * s + phase0)
    axis_slope = cfg.meander_amplitude_m * k * np.cos(k * s + phase0)
    across = (c - axis) / np.sqrt(1.0 + axis_slope**2)  # ~ perpendicular distance to the axis
    profile = np.exp(-np.log(2.0) * np.abs(2.0 * across / cfg.width_m) ** cfg.wall_sharpness)
    incision = np.maximum(cfg.depth_m + cfg.axis_gradient * s, 0.25 * cfg.depth_m)
    return incision * profile


Feature = Callable[[Any, np.random.Generator, Lattice], np.ndarray]
_FEATURES: dict[str, Feature] = {
    "plane": _plane,
    "sine": _sine,
    "fractal": _fractal,
    "ripples": _ripples,
    "reef": _reef,
    "seamount": _seamount,
    "canyon": _canyon,
}


def synthetic_anomaly(cfg: SyntheticBase, rng: np.random.Generator, lat: Lattice) -> np.ndarray:
    """Depth minus ``mean_depth_m`` of one synthetic kind on ``lat`` (background + feature)."""
    if cfg.seed is not None:
        rng = np.random.default_rng(cfg.seed)
    elif rng is None:
        raise ConfigError("terrain.seed", "no random generator was given: set terrain.seed")
    background = _background(cfg, rng, lat)
    if isinstance(cfg, MixConfig):
        children = rng.spawn(len(cfg.components))
        for comp, child in zip(cfg.components, children):
            background = background + synthetic_anomaly(comp, child, lat)
        return background
    return background + _FEATURES[cfg.kind](cfg, rng, lat)


def build_synthetic(
    cfg: SyntheticBase, rng: np.random.Generator, base_dir: Path | None = None
) -> Terrain:
    """Generate a synthetic terrain (see the module docstring)."""
    lat = _lattice(cfg)
    depth = cfg.mean_depth_m + synthetic_anomaly(cfg, rng, lat)
    shallowest = float(depth.min())
    if shallowest <= 0:
        raise ConfigError(
            "terrain.mean_depth_m",
            f"the {cfg.kind} seabed reaches the surface (min depth {shallowest:.1f} m); "
            "increase mean_depth_m or reduce the relief",
        )
    x0, y0 = apply_origin(0.0, 0.0, cfg.origin)
    grid = Grid(z=depth, x0=x0, y0=y0, resolution_m=cfg.resolution_m)
    geo = {"crs": "local", "origin_lonlat": None, "kind": cfg.kind}
    return Terrain(grid=grid, name=cfg.kind, geo=geo)


for _kind, _model in (("plane", PlaneConfig), ("sine", SineConfig), ("fractal", FractalConfig),
                      ("ripples", RipplesConfig), ("reef", ReefConfig), ("seamount", SeamountConfig),
                      ("canyon", CanyonConfig), ("mix", MixConfig)):
    TERRAINS.register(_kind, config=_model)(build_synthetic)

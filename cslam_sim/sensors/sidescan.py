"""Side-scan sonar: port and starboard intensity over slant-range bins, ping by ping.

Each ping is simulated from the vehicle's **true** pose against the true world (seabed,
objects, walls; ``cslam_sim.world.terrain.Terrain``), by profiles rather than ray casts:

1. Along each side's across-track line the seabed depth is sampled at a fixed ground
   step (``bin_m``: the slant-range bin, so a far bin holds at least one sample) out to
   ``range_m``, by the terrain's bilinear query. Objects and walls are sampled exactly
   (``Scene.piece_tops``) on ``along_track_rays`` lines that fan across the horizontal
   beam (two-way Gaussian pattern, -3 dB one way at ``±horizontal_beam_deg/2``; the rays
   at the centres of equal slices of ±0.75 beamwidths, weighted by the pattern there,
   by default three at 0 and ±0.5 beamwidths): the 0.3° beam is 0.39 m wide at 75 m, wider than the 0.15 m
   between pings, so an object shows in several pings, blurred as at sea. Only a ping
   side with an object in its fan pays for the extra rays (their echoes are averaged by
   beam weight), and only over the window from the object to the end of its shadow
   (outside it every ray sees what the axis sees); the seabed is taken as uniform
   across the fan's width.
2. ``sidescan_physics`` turns each profile into echo energy per slant-range bin: line of
   sight (shadows: a running maximum of the elevation angle), Lambert-type facets with
   the object's or seabed's ``backscatter`` (and the sediment layer where the terrain has
   one), the vertical beam pattern about its depression angle, the time-varying gain.
3. Noise (a floor plus ambient noise raised by the gain) is added, Rayleigh speckle
   multiplies each bin's power by a unit exponential draw (one per bin: port then
   starboard, ping after ping), and the intensity is quantised to uint8 dB codes.

Bins nearer than the first bottom return hold water-column noise; shadowed bins hold the
noise floor (codes >= 1, never 0); code 0 marks bins without data (the profile left the
terrain or met a hole). A ``SidescanPing`` carries the two channels, the altitude read
from the first bottom return and the quantisation — no object identities.

The ping interval is ``2·range_m / sound_speed_mps`` (0.1 s at 75 m). ``measure_many``
gives exactly the pings that consecutive ``measure`` calls give (same draws). The paper
(C-SLAM for UUVs using side-scan sonar data, §3.1) works on recorded side-scan images;
this sensor model and its defaults are ours (docs/sidescan.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from cslam_sim.core.plugins import PluginConfig
from cslam_sim.sensors.base import SENSORS
from cslam_sim.sensors.sidescan_physics import (
    EchoModel,
    bin_facets,
    dequantise_db,
    facet_echo,
    line_of_sight,
    noise_floor,
    quantise_db,
    slant_ranges,
)
from cslam_sim.world.terrain import Terrain

RAY_SPAN_BEAMWIDTHS = 0.75
"""The along-track rays sample ±0.75 horizontal beamwidths (-13.5 dB two way at the
edges), one at the centre of each of ``along_track_rays`` equal slices."""
CHUNK_PINGS = 32
"""Pings whose axis profiles are simulated together (a few hundred kB per array)."""
BLOCK_PINGS = 512
"""Pings whose object rays are simulated together."""
WINDOW_STEP = 32
"""Windows of the rows that see objects start and end at multiples of this many samples."""
_MAX_PAIRS = 2_000_000
"""Ping sides x pieces tested at a time for objects in the fan."""


class SidescanConfig(PluginConfig):
    """Side-scan sonar: port and starboard intensity over slant-range bins per ping."""

    kind: Literal["sidescan"] = "sidescan"
    products: ClassVar[tuple[str, ...]] = ("landmarks", "waterfall")
    """The product kinds its pings build (``mapping.products.PRODUCTS``)."""
    range_m: float = Field(75.0, gt=0, le=1000, description="Maximum slant range per side (m).")
    bins: int = Field(1000, ge=16, le=16384, description="Slant-range bins per side.")
    sound_speed_mps: float = Field(1500.0, gt=1000, lt=2000, description="Sound speed (m/s); "
                                   "the ping interval is 2 * range_m / sound_speed_mps.")
    horizontal_beam_deg: float = Field(0.3, gt=0, le=20, description="Horizontal (along-"
                                       "track) one-way -3 dB beam width (deg).")
    vertical_beam_deg: float = Field(50.0, gt=0, le=180, description="Vertical (across-"
                                     "track) one-way -3 dB beam width (deg).")
    depression_deg: float = Field(15.0, ge=0, le=90, description="Depression of the "
                                  "vertical beam's axis below the horizontal (deg).")
    beam_floor_db: float = Field(-20.0, le=0, description="Least two-way vertical beam gain "
                                 "(side lobes), dB.")
    lambert_exponent: float = Field(2.0, ge=0, le=10, description="Backscatter law "
                                    "sigma * cos^n(incidence); 2 is Lambert's law.")
    tvg_spreading_db_per_decade: float = Field(
        30.0, ge=0, le=60, description="Time-varying gain slope (dB per decade of range); 30 "
        "compensates two-way spreading less the footprint's growth.")
    absorption_db_per_km: float = Field(100.0, ge=0, le=1000, description="Sound absorption "
                                        "(dB/km), compensated by the gain.")
    noise_floor_db: float = Field(-70.0, description="Range-independent noise after the gain "
                                  "(dB re the intensity unit, docs/sidescan.md).")
    ambient_noise_db: float = Field(-62.0, description="Ambient noise after the gain at "
                                    "range_m (dB); it falls with the gain towards the sonar.")
    db_min: float = Field(-80.0, description="Intensity of code 1 (dB): the quantisation's "
                          "lower end.")
    db_max: float = Field(-5.0, description="Intensity of code 255 (dB): the upper end.")
    along_track_rays: int = Field(3, ge=1, le=33, description="Rays across the horizontal "
                                  "beam that sample objects (odd: one on the axis), at the "
                                  "centres of equal slices of +-0.75 beam widths.")
    slant_correction: Literal["flat", "bathymetry"] = Field(
        "flat", description="Slant-to-ground conversion of the products: 'flat' (flat seabed "
        "at the measured altitude) or 'bathymetry' (along a depth model).")
    relief_sigma_m: float = Field(
        0.0, ge=0, le=100, description="Standard deviation (m) of the seabed's height at a "
        "landmark relative to the seabed under the vehicle, which the flat-bed slant-to-ground "
        "conversion cannot see: it widens each landmark's across-track uncertainty by "
        "altitude / ground range times this (0: a flat bed).")

    @model_validator(mode="after")
    def _consistent(self) -> SidescanConfig:
        if self.db_max <= self.db_min:
            raise ValueError("db_max must be greater than db_min")
        if self.along_track_rays % 2 == 0:
            raise ValueError("along_track_rays must be odd (one ray on the beam axis)")
        return self

    @property
    def bin_m(self) -> float:
        """Slant range per bin (m)."""
        return self.range_m / self.bins

    @property
    def ping_interval_s(self) -> float:
        """Time between pings: the two-way travel time to ``range_m`` (s)."""
        return 2.0 * self.range_m / self.sound_speed_mps


@dataclass(frozen=True, eq=False)  # identity equality: fields hold arrays
class SidescanPing:
    """One ping: both channels as uint8 dB codes, nearest bin first (no object identities)."""

    port: np.ndarray
    """(bins,) uint8 codes of the port side (left of the heading)."""
    starboard: np.ndarray
    """(bins,) uint8 codes of the starboard side."""
    altitude_m: float
    """Slant range of the first bottom return (the sonar's altitude reading; NaN: none)."""
    bin_m: float
    """Slant range per bin (m); bin ``j`` covers ``[j, j+1)·bin_m``."""
    db_min: float
    """Intensity of code 1 (dB)."""
    db_max: float
    """Intensity of code 255 (dB)."""

    def intensity_db(self) -> tuple[np.ndarray, np.ndarray]:
        """Port and starboard intensities in dB (NaN: no data)."""
        return (dequantise_db(self.port, self.db_min, self.db_max),
                dequantise_db(self.starboard, self.db_min, self.db_max))


@dataclass(frozen=True, eq=False)
class _Rows:
    """Echo of profile rows and what a window of them needs from the whole rows."""

    echo: np.ndarray
    """(R, bins) echo intensity per bin."""
    first: np.ndarray
    """(R,) nearest seen slant range (inf: none)."""
    s_mid: np.ndarray
    s_span: np.ndarray
    energy: np.ndarray
    """(R, K-1) the facets (``sidescan_physics.facet_echo``)."""
    seen_s: np.ndarray
    """(R, K) slant range of each seen sample, inf where unseen."""
    below: np.ndarray


@dataclass(frozen=True, eq=False)
class _ObjectRays:
    """The rows (ping sides) whose along-track rays meet objects, and those objects."""

    rich: np.ndarray
    """(M,) row indices."""
    top_below: np.ndarray
    """(M·J, K) depth of the objects' top below the transducer on each ray (+inf: none)."""
    sigma: np.ndarray
    """(M·J, K) the objects' backscatter there."""
    k_first: np.ndarray
    """(M,) first sample with an object on any ray."""
    k_last: np.ndarray
    """(M,) last such sample."""
    tan_min: np.ndarray
    """(M,) least ``z / g`` over the object samples of the row's rays."""


@dataclass(frozen=True, eq=False)
class EchoBatch:
    """Noise-free echo of P pings (before noise, speckle and quantisation)."""

    echo: np.ndarray
    """(P, 2, bins) echo intensity per bin (linear; side 0 port, 1 starboard)."""
    has_data: np.ndarray
    """(P, 2, bins) False where the bin has no data (beyond where the profile stopped)."""
    altitude_m: np.ndarray
    """(P,) slant range of the first bottom return (NaN: none)."""


class Sidescan:
    """Profile-based side-scan sonar for one vehicle; draws from its own random stream."""

    products = SidescanConfig.products
    """Its pings build landmark products (``mapping.products``)."""
    measure_block = 128
    """Pings the engine asks ``measure_many`` for at once (fewer calls: each has a fixed
    cost, the objects near the pings' fans are found once per call)."""

    def __init__(self, cfg: SidescanConfig, terrain: Terrain, rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.terrain = terrain
        self.rng = rng
        self.bin_m = cfg.bin_m
        k = int(np.ceil(cfg.range_m / self.bin_m)) + 1
        self.ground_m = np.arange(k) * self.bin_m
        """Ground ranges of the profile samples (m), nadir first."""
        self.ground32 = self.ground_m.astype(np.float32)
        self.bin_centres_m = (np.arange(cfg.bins) + 0.5) * self.bin_m
        self.model = EchoModel(
            depression_rad=float(np.deg2rad(cfg.depression_deg)),
            vertical_beam_rad=float(np.deg2rad(cfg.vertical_beam_deg)),
            beam_floor=float(10.0 ** (cfg.beam_floor_db / 10.0)),
            lambert_exponent=float(cfg.lambert_exponent),
            range_exponent=(cfg.tvg_spreading_db_per_decade - 30.0) / 10.0)
        self.noise = noise_floor(self.bin_centres_m, cfg.range_m, cfg.noise_floor_db,
                                 cfg.ambient_noise_db, cfg.tvg_spreading_db_per_decade,
                                 cfg.absorption_db_per_km)
        """(bins,) noise intensity per bin after the gain (linear)."""
        beam = np.deg2rad(cfg.horizontal_beam_deg)
        j = cfg.along_track_rays  # the centres of j equal slices of ±RAY_SPAN beamwidths
        offsets = ((np.arange(j) + 0.5) / j * 2.0 - 1.0) * RAY_SPAN_BEAMWIDTHS
        self.ray_angles_rad = offsets * beam
        """Horizontal angles of the along-track rays (rad, + forward)."""
        w = 10.0 ** (-0.6 * (2.0 * offsets) ** 2)  # two-way Gaussian, -6 dB at ±beam/2
        self.ray_weights = w / w.sum()

    @property
    def rate_hz(self) -> float:
        return 1.0 / self.cfg.ping_interval_s

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> SidescanPing:
        """The ``Sensor`` interface: one ping from the true ``pose`` [x, y, yaw]."""
        return self.measure_many(np.asarray(pose, dtype=float)[None, :],
                                 np.array([vehicle_depth_m], dtype=float))[0]

    def measure_many(self, poses: np.ndarray, vehicle_depths_m: np.ndarray) -> list[SidescanPing]:
        """P consecutive pings, exactly as P ``measure`` calls give them: every ping's
        arithmetic is its own (the pings share only the array passes) and the speckle is
        drawn in the same order (ping by ping, port then starboard, nearest bin first)."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        depths = np.asarray(vehicle_depths_m, dtype=float).reshape(-1)
        cfg = self.cfg
        codes = np.empty((len(poses), 2, cfg.bins), dtype=np.uint8)
        altitude = np.empty(len(poses))
        for start in range(0, len(poses), BLOCK_PINGS):
            block = slice(start, start + BLOCK_PINGS)
            echo, has_data, altitude[block] = self._echo_block(poses[block], depths[block])
            for c in range(0, len(echo), CHUNK_PINGS):
                e, ok = echo[c:c + CHUNK_PINGS], has_data[c:c + CHUNK_PINGS]
                e += self.noise
                e *= self.rng.standard_exponential(e.shape)  # Rayleigh speckle (power)
                e[~ok] = np.nan
                codes[start + c:start + c + len(e)] = quantise_db(e, cfg.db_min, cfg.db_max)
        codes.flags.writeable = False
        return [SidescanPing(port=codes[p, 0], starboard=codes[p, 1],
                             altitude_m=float(altitude[p]), bin_m=self.bin_m,
                             db_min=cfg.db_min, db_max=cfg.db_max) for p in range(len(codes))]

    # -- the noise-free echo -------------------------------------------------------------
    def echo_many(self, poses: np.ndarray, vehicle_depths_m: np.ndarray) -> EchoBatch:
        """Noise-free echo intensity per bin of P pings (see the module docstring)."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        depths = np.asarray(vehicle_depths_m, dtype=float).reshape(-1)
        n_pings, bins = len(poses), self.cfg.bins
        echo = np.empty((n_pings, 2, bins))
        has_data = np.empty((n_pings, 2, bins), dtype=bool)
        altitude = np.empty(n_pings)
        for start in range(0, n_pings, BLOCK_PINGS):
            sl = slice(start, start + BLOCK_PINGS)
            echo[sl], has_data[sl], altitude[sl] = self._echo_block(poses[sl], depths[sl])
        return EchoBatch(echo=echo, has_data=has_data, altitude_m=altitude)

    def _echo_block(self, poses: np.ndarray, depths: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`echo_many` of up to ``BLOCK_PINGS`` pings: echo (P, 2, bins), has_data,
        altitude (P,). The axis profiles run ``CHUNK_PINGS`` pings at a time (their arrays
        stay in cache); the rows that see objects are then redone together."""
        n_pings, bins = len(poses), self.cfg.bins
        n_rows, k_max = 2 * n_pings, self.ground_m.size
        x, y, yaw = poses[:, 0], poses[:, 1], poses[:, 2]
        fwd = np.stack([np.cos(yaw), np.sin(yaw)], axis=1)  # (P, 2)
        port = np.stack([-fwd[:, 1], fwd[:, 0]], axis=1)
        side = np.stack([port, -port], axis=1).reshape(-1, 2)  # rows: ping-major, port first
        ox, oy = np.repeat(x, 2), np.repeat(y, 2)
        row_depth = np.repeat(depths, 2)
        objects = self._object_rays(ox, oy, np.repeat(fwd, 2, axis=0), side, row_depth)
        layered = "backscatter" in self.terrain.layers
        echo = np.empty((n_rows, bins))
        first = np.empty(n_rows, dtype=np.float32)
        stop = np.empty(n_rows)
        rich_at = np.full(n_rows, -1, dtype=np.intp)
        if objects is not None:  # the axis profiles of the rows that see objects, kept
            m = objects.rich.size
            rich_at[objects.rich] = np.arange(m)
            keep = {"below": np.empty((m, k_max), np.float32),
                    "s_mid": np.empty((m, k_max - 1), np.float32),
                    "s_span": np.empty((m, k_max - 1), np.float32),
                    "energy": np.empty((m, k_max - 1), np.float32),
                    "seen_s": np.empty((m, k_max), np.float32)}
            sigma_keep = np.empty((m, k_max), np.float32) if layered else None
        g = self.ground_m
        for c in range(0, n_rows, 2 * CHUNK_PINGS):
            r = slice(c, c + 2 * CHUNK_PINGS)
            px = ox[r, None] + g[None, :] * side[r, 0:1]
            py = oy[r, None] + g[None, :] * side[r, 1:2]
            below64 = self.terrain.seabed_depth(px, py)
            below64 -= row_depth[r, None]
            below64[~(below64[:, 0] > 0)] = np.nan  # the vehicle is not above the seabed
            below = below64.astype(np.float32)  # the echo arithmetic runs in float32
            sigma: np.ndarray | float = (
                self.terrain.seabed_backscatter_at(px, py).astype(np.float32) if layered
                else float(self.terrain.seabed_backscatter))
            rows = self._echo_rows(self.ground32, below, sigma)
            echo[r], first[r], stop[r] = rows.echo, rows.first, self._data_stop(below64)
            if objects is not None:
                here = np.flatnonzero(rich_at[r] >= 0)
                at = rich_at[r][here]
                keep["below"][at] = below[here]
                for name in ("s_mid", "s_span", "energy", "seen_s"):
                    keep[name][at] = getattr(rows, name)[here]
                if sigma_keep is not None:
                    sigma_keep[at] = sigma[here]  # type: ignore[index]
        if objects is not None:
            rich = objects.rich
            central = _Rows(echo=echo[rich], first=first[rich], s_mid=keep["s_mid"],
                            s_span=keep["s_span"], energy=keep["energy"],
                            seen_s=keep["seen_s"], below=keep["below"])
            self._object_echo(objects, keep["below"],
                              sigma_keep if sigma_keep is not None
                              else float(self.terrain.seabed_backscatter), central)
            echo[rich], first[rich] = central.echo, central.first
        has_data = self.bin_centres_m[None, :] <= stop[:, None]
        first = np.where(np.isfinite(first), first, np.nan)
        with np.errstate(invalid="ignore"):
            altitude = np.fmin(first[0::2], first[1::2])
        return (echo.reshape(n_pings, 2, bins), has_data.reshape(n_pings, 2, bins), altitude)

    def _bins_reached(self, ground_m: np.ndarray, *belows: np.ndarray) -> tuple[int, int]:
        """First and end bin (a range) that facets over ``ground_m`` can reach, given the
        depths below the transducer of every row concerned."""
        lo, hi = np.inf, -np.inf
        for z in belows:
            s = slant_ranges(ground_m, z)
            if np.isfinite(s).any():
                lo, hi = min(lo, float(np.nanmin(s))), max(hi, float(np.nanmax(s)))
        if not np.isfinite(lo):
            return 0, 0
        bins = self.cfg.bins
        b0 = int(np.clip(np.floor(lo / self.bin_m) - 2, 0, bins))
        b1 = int(np.clip(np.ceil(hi / self.bin_m) + 2, b0, bins))
        return b0, b1

    def _echo_rows(self, ground_m: np.ndarray, below: np.ndarray, sigma: np.ndarray | float,
                   nearer_tan: np.ndarray | None = None, first_bin: int = 0,
                   n_bins: int | None = None) -> _Rows:
        """Echo of profile rows over the samples ``ground_m`` (a whole profile, or a window
        of it beyond samples whose least ``z / g`` is ``nearer_tan``) in the bins
        ``first_bin .. first_bin + n_bins`` (default all)."""
        vis = line_of_sight(ground_m, below, nearer_tan)
        s = slant_ranges(ground_m, below)
        s_mid, s_span, energy = facet_echo(ground_m, below, sigma, vis, self.model, slant_m=s)
        n = self.cfg.bins if n_bins is None else n_bins
        echo = bin_facets(s_mid, s_span, energy, self.bin_m, n, first_bin)
        echo *= 1.0 / self.bin_m
        seen_s = np.where(vis, s, np.inf)
        return _Rows(echo=echo, first=seen_s.min(axis=1), s_mid=s_mid, s_span=s_span,
                     energy=energy, seen_s=seen_s, below=below)

    def _object_echo(self, obj: _ObjectRays, below: np.ndarray, sigma: np.ndarray | float,
                     central: _Rows) -> None:
        """Replace the echo (and first return) of the rows that see objects by the
        beam-weighted mean over their along-track rays (``below``, ``sigma``, ``central``:
        those rows' axis profiles, in the order of ``obj.rich``).

        The rays agree with the central profile up to the first object sample, and again
        from where the central profile's least ``z / g`` so far drops to the objects'
        least (their shadows have ended: the same samples are seen). So each such row is
        recomputed over a window ``[k_s, k_e)`` only (its ends rounded outwards to
        ``WINDOW_STEP`` samples: functions of the row alone, so a batch gives the single
        ping's sums): echo = central echo − the central facets inside the window + the
        beam-weighted rays' facets inside it."""
        n_rays, k_max = self.ray_angles_rad.size, self.ground_m.size
        g = self.ground32
        k_start = (np.maximum(obj.k_first - 1, 0) // WINDOW_STEP) * WINDOW_STEP
        with np.errstate(invalid="ignore", divide="ignore"):
            tan_c = below / g[None, :]
            tan_c[:, 0] = np.inf
            run_c = np.minimum.accumulate(tan_c, axis=1)
            ended = (run_c <= obj.tan_min[:, None]) & (np.arange(k_max)[None, :] > obj.k_last[:, None])
        k_cross = np.where(ended.any(axis=1), np.argmax(ended, axis=1), k_max)
        k_end = np.minimum(-(-(k_cross + 2) // WINDOW_STEP) * WINDOW_STEP, k_max)
        layered = np.ndim(sigma) == 2
        for k_s, k_e in np.unique(np.stack([k_start, k_end], axis=1), axis=0):
            sel = np.flatnonzero((k_start == k_s) & (k_end == k_e))
            rows = sel
            ray_rows = (sel[:, None] * n_rays + np.arange(n_rays)[None, :]).ravel()
            win = slice(k_s, k_e)
            b = np.repeat(below[rows, win], n_rays, axis=0)
            t = obj.top_below[ray_rows, win]
            on_obj = t < b
            b = np.where(on_obj, t, b)
            sig_seabed = (np.repeat(sigma[rows, win], n_rays, axis=0) if layered  # type: ignore[index]
                          else float(sigma))  # type: ignore[arg-type]
            sig = np.where(on_obj, obj.sigma[ray_rows, win], sig_seabed)
            tan_near = np.repeat(run_c[sel, k_s - 1], n_rays) if k_s > 0 else None
            # the bins the window's facets reach, central and rays alike (the same sums
            # as over all bins there: deposits land in the same bins in the same order)
            b0, b1 = self._bins_reached(g[win], b, below[rows, win])
            rays = self._echo_rows(g[win], b, sig, tan_near, first_bin=b0, n_bins=b1 - b0)
            facets = slice(k_s, k_e - 1)
            inside = bin_facets(central.s_mid[rows, facets], central.s_span[rows, facets],
                                central.energy[rows, facets], self.bin_m, b1 - b0, b0)
            echo = central.echo[rows, b0:b1] - inside * (1.0 / self.bin_m)
            e = rays.echo.reshape(rows.size, n_rays, -1)
            for j in range(n_rays):  # a fixed order: the same sums in any batch
                echo += self.ray_weights[j] * e[:, j]
            central.echo[rows, b0:b1] = np.maximum(echo, 0.0)
            near_first = central.seen_s[rows, :k_s].min(axis=1, initial=np.inf)
            far_first = central.seen_s[rows, k_e:].min(axis=1, initial=np.inf)
            axis_first = rays.first.reshape(rows.size, n_rays)[:, n_rays // 2]
            central.first[rows] = np.minimum(np.minimum(near_first, far_first), axis_first)

    def _data_stop(self, below: np.ndarray) -> np.ndarray:
        """(R,) slant range up to which a row has data: +inf when the whole profile has
        data, else the slant range of its last sample before it first meets no data
        (-inf when even the nadir sample has none)."""
        bad = ~np.isfinite(below)
        first_bad = np.argmax(bad, axis=1)
        last = np.maximum(first_bad - 1, 0)
        s_last = np.hypot(self.ground_m[last], below[np.arange(len(below)), last])
        return np.where(~bad.any(axis=1), np.inf, np.where(first_bad > 0, s_last, -np.inf))

    def _object_rays(self, ox: np.ndarray, oy: np.ndarray, fwd: np.ndarray, side: np.ndarray,
                     row_depth: np.ndarray) -> _ObjectRays | None:
        """The rows whose fan meets an object or wall, with the objects on each of their
        along-track rays (``_ObjectRays``); ``None`` when no row's does."""
        scene = self.terrain.scene
        n_rays, k_max = self.ray_angles_rad.size, self.ground_m.size
        empty = None
        if scene is None or not len(ox):
            return empty
        reach = self.ground_m[-1]
        rho = np.hypot(scene.hu, scene.hv)
        near = np.flatnonzero((scene.cx + rho >= ox.min() - reach) & (scene.cx - rho <= ox.max() + reach)
                              & (scene.cy + rho >= oy.min() - reach) & (scene.cy - rho <= oy.max() + reach))
        if not near.size:
            return empty
        tan_fan = np.tan(np.abs(self.ray_angles_rad).max())
        rows_l, pieces_l = [], []
        chunk = max(1, _MAX_PAIRS // near.size)
        for start in range(0, len(ox), chunk):
            sl = slice(start, start + chunk)
            rx = scene.cx[near][None, :] - ox[sl, None]
            ry = scene.cy[near][None, :] - oy[sl, None]
            u = rx * fwd[sl, 0:1] + ry * fwd[sl, 1:2]
            v = rx * side[sl, 0:1] + ry * side[sl, 1:2]
            r = rho[near][None, :]
            hit = (v >= -r) & (v <= reach + r) & (np.abs(u) <= r + (np.maximum(v, 0) + r) * tan_fan)
            rr, qq = np.nonzero(hit)
            rows_l.append(rr + start)
            pieces_l.append(near[qq])
        rows, pieces = np.concatenate(rows_l), np.concatenate(pieces_l)
        if not rows.size:
            return empty
        rich, slot = np.unique(rows, return_inverse=True)
        # every (row, piece) pair on every ray: the samples inside the piece's circle
        cos_a, sin_a = np.cos(self.ray_angles_rad), np.sin(self.ray_angles_rad)
        pr, pj = np.repeat(rows, n_rays), np.tile(np.arange(n_rays), rows.size)
        pq, ps = np.repeat(pieces, n_rays), np.repeat(slot, n_rays)
        dx = cos_a[pj] * side[pr, 0] + sin_a[pj] * fwd[pr, 0]
        dy = cos_a[pj] * side[pr, 1] + sin_a[pj] * fwd[pr, 1]
        rx, ry = scene.cx[pq] - ox[pr], scene.cy[pq] - oy[pr]
        t = rx * dx + ry * dy
        w2 = rx * rx + ry * ry - t * t
        half = np.sqrt(np.maximum(rho[pq] ** 2 - w2, 0.0))
        k_lo = np.clip(np.ceil((t - half) / self.bin_m), 0, k_max).astype(np.intp)
        k_hi = np.clip(np.floor((t + half) / self.bin_m) + 1, 0, k_max).astype(np.intp)
        count = np.where(w2 <= rho[pq] ** 2, np.maximum(k_hi - k_lo, 0), 0)
        pair = np.repeat(np.arange(count.size), count)
        k = np.arange(pair.size) - np.repeat(np.cumsum(count) - count, count) + k_lo[pair]
        gk = self.ground_m[k]
        top = scene.piece_tops(pq[pair], ox[pr[pair]] + gk * dx[pair], oy[pr[pair]] + gk * dy[pair])
        cell = (ps[pair] * n_rays + pj[pair]) * k_max + k
        inside = np.isfinite(top)
        cell, top, piece = cell[inside], top[inside], pq[pair][inside]
        order = np.lexsort((top, cell))  # the shallowest piece first in each cell
        cell, top, piece = cell[order], top[order], piece[order]
        firsts = np.ones(cell.size, dtype=bool)
        firsts[1:] = cell[1:] != cell[:-1]
        cell, top, piece = cell[firsts], top[firsts], piece[firsts]
        # keep the rows where a ray met an object (the circles only bound the pieces)
        slot_of = cell // (n_rays * k_max)
        present = np.unique(slot_of)
        renumber = np.full(rich.size, -1, dtype=np.intp)
        renumber[present] = np.arange(present.size)
        rich = rich[present]
        slot_of = renumber[slot_of]
        cell = slot_of * (n_rays * k_max) + cell % (n_rays * k_max)
        kk = cell % k_max
        tops = np.full(rich.size * n_rays * k_max, np.inf, dtype=np.float32)
        sig = np.zeros(rich.size * n_rays * k_max, dtype=np.float32)
        tops[cell] = top - row_depth[rich[slot_of]]
        sig[cell] = scene.backscatter[piece]
        k_first = np.full(rich.size, k_max, dtype=np.intp)
        k_last = np.zeros(rich.size, dtype=np.intp)
        tan_min = np.full(rich.size, np.inf)
        np.minimum.at(k_first, slot_of, kk)
        np.maximum.at(k_last, slot_of, kk)
        with np.errstate(divide="ignore"):
            np.minimum.at(tan_min, slot_of, tops[cell] / self.ground32[kk])
        return _ObjectRays(rich=rich, top_below=tops.reshape(-1, k_max),
                           sigma=sig.reshape(-1, k_max), k_first=k_first, k_last=k_last,
                           tan_min=tan_min)


@SENSORS.register("sidescan", config=SidescanConfig)  # type: ignore[arg-type]
def build_sidescan(cfg: SidescanConfig, world: Terrain, rng: np.random.Generator) -> Sidescan:
    """``SENSORS`` factory of the side-scan sonar (the world is the ``Terrain``)."""
    if not isinstance(world, Terrain):
        raise TypeError("the side-scan sonar needs a Terrain (seabed, objects and walls)")
    return Sidescan(cfg, world, rng)

"""Mechanical scanning sonar (MSS, a Ping360-like rotating single beam): one scan-line per
measurement (MSS paper section II, Fig. 1; settings of Tables 1 and 3).

The transducer sits at the vehicle's pose and depth and points its beam at the angle
``gamma`` from the bow (counter-clockwise, like yaw), tilted ``tilt_deg`` below the
horizontal. It steps ``gamma`` by ``step_deg`` per ping from ``gamma_min_deg`` to
``gamma_max_deg``: round and round when the sector is the full circle (the paper's
setting, section V), back and forth across a smaller sector (the reversal angle pinged
once), as the Ping360 does. ``k = (gamma_max - gamma_min) / step`` lines form one scan
(Table 1: 400 at 0.9°, 80 at 4.5°).

**Line time.** One ping listens for the two-way travel time to ``max_range_m`` and the head
then steps: ``T_line = 2·d_max/c + t0 + t_step·(step_deg / 0.9°)`` (the Ping360 steps in
gradians, 0.9°). The defaults ``t0 = 36 ms`` and ``t_step = 9.75 ms`` solve Table 3's scan
times of settings A (3 m, 0.9°: 20 s) and C (30 m, 4.5°: 10 s) with Table 1's k (19.90 s
and 9.98 s; the exact solution has t0 = 36.25 ms); setting B (20 m, 0.9°) then takes
28.97 s, 9.5 % short of Table 3's 32 s. The sensor's rate is ``1 / T_line``.

**Echo.** Each ping casts ``rays_horizontal × rays_vertical`` rays spread evenly across the
horizontal and vertical beam widths (the shared ray query, ``cslam_sim.world.raycast``:
seabed, objects and walls, with incidence angle and backscatter). A ray returns
``w · backscatter · cos^n(incidence)`` (Lambert's law for n = 2) into the range bins on
either side of its hit range (linear split); ``w`` is the two-way Gaussian beam pattern
(half power at the beam's half width, one way), normalised over the rays, so a surface
filling the beam head-on returns its backscatter. The sonar applies its own time-varied
gain, so there is no spreading loss. Noise: multiplicative speckle
``1 + speckle·N(0, 1)`` (clipped at 0) and an additive floor ``noise_floor·|N(0, 1)|``;
intensities are clipped to 0..1 and returned as float32. Bins nearer than
``min_range_m`` read 0 (the transducer's ring-down). A measurement carries the line's
index, its beam angle and intensities only: no identities of what was hit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from cslam_sim.core.plugins import PluginConfig
from cslam_sim.sensors.base import SENSORS
from cslam_sim.world.raycast import cast_rays
from cslam_sim.world.terrain import Terrain

GRADIAN_DEG = 0.9
"""The Ping360's angular unit (400 per circle): one motor step."""


class OnboardSsfConfig(BaseModel):
    """SSF on the vehicle itself and a compact scan message over the modem (the
    ``mss_onboard`` product, docs/mss.md, "Two vehicles")."""

    model_config = ConfigDict(extra="forbid")

    send_every_s: float = Field(45.0, gt=0, description="Seconds between two compact scan messages "
                                "of the vehicle (its latest complete scan each time): size it to the "
                                "channel (at setting C a message is about 0.26 kB, 11 s at 200 bps: two "
                                "vehicles every 45 s keep the channel about 42 % busy).")
    peaks_per_line: int = Field(3, ge=1, le=15, description="Strongest returns kept per scan-line "
                                "in the message.")
    min_intensity: float = Field(0.2, ge=0, le=1, description="A return is sent only from this "
                                 "intensity (0..1) on.")


class MssConfig(PluginConfig):
    """Mechanical scanning sonar: a single beam stepped around, one scan-line per ping."""

    kind: Literal["mss"] = "mss"
    products: ClassVar[tuple[str, ...]] = ("mss_scan",)
    """The product kind its scan-lines build (``mapping.products.PRODUCTS``)."""
    gamma_min_deg: float = Field(0.0, ge=-360, le=360, description="First beam angle of the "
                                 "sector, degrees CCW from the bow.")
    gamma_max_deg: float = Field(360.0, ge=-360, le=720, description="Last beam angle of the "
                                 "sector (deg); gamma_max - gamma_min = 360 scans round and round, "
                                 "less sweeps back and forth.")
    step_deg: float = Field(0.9, gt=0, le=90, description="Beam step per ping (deg); the Ping360 "
                            "steps in gradians (0.9 deg).")
    max_range_m: float = Field(3.0, gt=0, le=200, description="Maximum range d_max (m).")
    min_range_m: float = Field(0.0, ge=0, description="Minimum range d_min (m): nearer bins read 0.")
    bins: int = Field(200, ge=8, le=4096, description="Range bins per scan-line, evenly over 0..d_max.")
    horizontal_beam_deg: float = Field(2.0, gt=0, le=60, description="Horizontal beam width (deg, "
                                       "-3 dB one way).")
    vertical_beam_deg: float = Field(25.0, gt=0, le=90, description="Vertical beam width (deg, "
                                     "-3 dB one way).")
    tilt_deg: float = Field(0.0, ge=-90, le=90, description="Beam axis below the horizontal (deg, "
                            "positive down).")
    t0_s: float = Field(0.036, ge=0, description="Fixed time per ping besides the echo (s); "
                        "default from Tables 1/3 settings A and C (docs/mss.md).")
    t_step_s: float = Field(0.00975, ge=0, description="Head time per 0.9 deg of step (s); default "
                            "from Tables 1/3 settings A and C (docs/mss.md).")
    sound_speed_mps: float = Field(1500.0, gt=1000, lt=2000, description="Speed of sound (m/s).")
    rays_horizontal: int = Field(3, ge=1, le=64, description="Rays across the horizontal beam width.")
    rays_vertical: int = Field(9, ge=1, le=256, description="Rays across the vertical beam width.")
    lambert_exponent: float = Field(2.0, ge=0, le=10, description="n in backscatter·cos^n(incidence) "
                                    "(2: Lambert's law).")
    gain: float = Field(1.0, gt=0, description="Linear gain applied to the echo before noise and "
                        "clipping to 0..1.")
    speckle: float = Field(0.3, ge=0, le=5, description="Relative standard deviation of the "
                           "multiplicative speckle.")
    noise_floor: float = Field(0.02, ge=0, le=1, description="Scale of the additive noise "
                               "|N(0, 1)| (intensity units 0..1).")
    onboard_ssf: OnboardSsfConfig | None = Field(None, description="Run SSF on the vehicle and send "
                                                 "compact scans (product mss_onboard) instead of every "
                                                 "scan-line (product mss_scan).")

    def product_kinds(self) -> tuple[str, ...]:
        """The product kind this sensor's lines build: ``mss_onboard`` with ``onboard_ssf``,
        else ``mss_scan``."""
        return ("mss_onboard",) if self.onboard_ssf is not None else self.products

    @model_validator(mode="after")
    def _sector(self) -> MssConfig:
        span = self.gamma_max_deg - self.gamma_min_deg
        if not 0 < span <= 360:
            raise ValueError("gamma_max_deg - gamma_min_deg must be in (0, 360]")
        if self.step_deg > span:
            raise ValueError("step_deg must not exceed the sector gamma_max_deg - gamma_min_deg")
        if self.min_range_m >= self.max_range_m:
            raise ValueError("min_range_m must be below max_range_m")
        if self.onboard_ssf is not None and not np.isclose(span, 360.0):
            raise ValueError("onboard_ssf needs the full circle (gamma_max_deg - gamma_min_deg = 360): a compact "
                             "scan gives each line's beam angle as first angle + line number x step")
        if self.onboard_ssf is not None and self.bins > 4096:
            raise ValueError("onboard_ssf: a compact scan holds at most 4096 range bins")
        return self


def line_time_s(cfg: MssConfig) -> float:
    """Time of one scan-line: ``2·d_max/c + t0 + t_step·(step/0.9°)`` (s)."""
    return (2.0 * cfg.max_range_m / cfg.sound_speed_mps + cfg.t0_s
            + cfg.t_step_s * cfg.step_deg / GRADIAN_DEG)


def lines_per_scan(cfg: MssConfig) -> int:
    """``k``: scan-lines of one full rotation or one sweep across the sector."""
    return max(round((cfg.gamma_max_deg - cfg.gamma_min_deg) / cfg.step_deg), 1)


def scan_time_s(cfg: MssConfig) -> float:
    """The sonar's own time for one scan: ``k · T_line`` (s; Table 3's sonar columns)."""
    return lines_per_scan(cfg) * line_time_s(cfg)


def is_full_circle(cfg: MssConfig) -> bool:
    return bool(np.isclose(cfg.gamma_max_deg - cfg.gamma_min_deg, 360.0))


def beam_angle_rad(cfg: MssConfig, index: int | np.ndarray) -> np.ndarray:
    """Beam angle ``gamma`` (rad, from the bow, CCW, wrapped to [-pi, pi)) of scan-line
    ``index``: round and round over the full circle, else back and forth."""
    j = np.asarray(index, dtype=np.int64)
    k = lines_per_scan(cfg)
    if is_full_circle(cfg):
        pos = j % k
    else:
        p = j % (2 * k)
        pos = np.where(p <= k, p, 2 * k - p)
    gamma = np.deg2rad(cfg.gamma_min_deg + pos * cfg.step_deg)
    return (gamma + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True, eq=False)  # identity equality: holds an array
class MssLine:
    """One scan-line ``sl_t``: backscatter intensity by range along one beam."""

    index: int
    """Line number since the sensor started (0, 1, ...)."""
    gamma_rad: float
    """Beam angle from the bow, CCW (rad)."""
    intensity: np.ndarray
    """(bins,) float32 intensities 0..1; bin ``i`` covers ranges ``[i, i+1)·bin_m``."""
    bin_m: float
    """Range covered by one bin (m): ``max_range_m / bins``."""


class Mss:
    """Ray-traced mechanical scanning sonar on one vehicle; draws from its own stream."""

    products = MssConfig.products
    """Its scan-lines build MSS scan products (``mapping.products``)."""

    def __init__(self, cfg: MssConfig, world: Terrain, rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.world = world
        self.rng = rng
        self.next_index = 0
        """Index of the next scan-line (the head's position in its stepping sequence)."""
        self.bin_m = cfg.max_range_m / cfg.bins
        dh = _spread(np.deg2rad(cfg.horizontal_beam_deg), cfg.rays_horizontal)
        dv = _spread(np.deg2rad(cfg.vertical_beam_deg), cfg.rays_vertical)
        self._dh, self._dv = (a.ravel() for a in np.meshgrid(dh, dv))
        one_way = (_pattern(self._dh, np.deg2rad(cfg.horizontal_beam_deg))
                   * _pattern(self._dv, np.deg2rad(cfg.vertical_beam_deg)))
        self._weight = one_way**2 / np.sum(one_way**2)  # two-way pattern, normalised

    @property
    def rate_hz(self) -> float:
        """Scan-lines per second: ``1 / line_time_s``."""
        return 1.0 / line_time_s(self.cfg)

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> MssLine:
        """The ``Sensor`` interface: the next scan-line from the true ``pose``."""
        return self.measure_many(np.asarray(pose, dtype=float)[None, :],
                                 np.array([vehicle_depth_m], dtype=float))[0]

    def measure_many(self, poses: np.ndarray, vehicle_depths_m: np.ndarray) -> list[MssLine]:
        """The next P scan-lines from the true ``poses`` (P, 3) at ``vehicle_depths_m``
        (P,): their rays are cast together, the noise drawn line by line, so a batch gives
        what P calls of :meth:`measure` give."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 3)
        depths = np.asarray(vehicle_depths_m, dtype=float).reshape(-1)
        index = self.next_index + np.arange(len(poses))
        gammas = beam_angle_rad(self.cfg, index)
        echo = self.echo(poses, depths, gammas)
        cfg, out = self.cfg, []
        for p in range(len(poses)):
            speckle = np.maximum(1.0 + cfg.speckle * self.rng.standard_normal(cfg.bins), 0.0)
            floor = cfg.noise_floor * np.abs(self.rng.standard_normal(cfg.bins))
            line = np.clip(cfg.gain * echo[p] * speckle + floor, 0.0, 1.0).astype(np.float32)
            line[: self._first_bin] = 0.0
            out.append(MssLine(int(index[p]), float(gammas[p]), line, self.bin_m))
        self.next_index += len(poses)
        return out

    @property
    def _first_bin(self) -> int:
        return int(np.ceil(self.cfg.min_range_m / self.bin_m - 1e-9))

    def echo(self, poses: np.ndarray, vehicle_depths_m: np.ndarray, gammas_rad: np.ndarray
             ) -> np.ndarray:
        """Noise-free echo (P, bins) of beams at ``gammas_rad`` from ``poses`` (before gain)."""
        cfg = self.cfg
        n_rays = self._dh.size
        azimuth = (poses[:, 2] + gammas_rad)[:, None] + self._dh[None, :]
        elevation = -np.deg2rad(cfg.tilt_deg) + self._dv[None, :] + np.zeros((len(poses), 1))
        ce = np.cos(elevation)
        dirs = np.stack([ce * np.cos(azimuth), ce * np.sin(azimuth), np.sin(elevation)], axis=2)
        origins = np.repeat(np.column_stack([poses[:, :2], -vehicle_depths_m]), n_rays, axis=0)
        hits = cast_rays(self.world, origins, dirs.reshape(-1, 3), cfg.max_range_m)
        cos_inc = np.cos(np.where(hits.hit, hits.incidence_rad, np.pi / 2))
        strength = np.where(hits.hit, hits.backscatter * np.clip(cos_inc, 0.0, 1.0)
                            ** cfg.lambert_exponent, 0.0)
        strength = strength.reshape(len(poses), n_rays) * self._weight[None, :]
        pos = np.where(hits.hit, hits.range_m, 0.0).reshape(len(poses), n_rays) / self.bin_m - 0.5
        lo = np.floor(pos).astype(np.int64)
        frac = pos - lo
        echo = np.zeros((len(poses), cfg.bins))
        rows = np.repeat(np.arange(len(poses)), n_rays).reshape(len(poses), n_rays)
        for b, w in ((lo, 1.0 - frac), (lo + 1, frac)):
            ok = (strength > 0) & (b >= 0) & (b < cfg.bins)
            np.add.at(echo, (rows[ok], b[ok]), (strength * w)[ok])
        return echo


def _spread(width_rad: float, n: int) -> np.ndarray:
    """``n`` ray offsets spread evenly across a beam of ``width_rad`` (0 for one ray)."""
    if n == 1:
        return np.zeros(1)
    return (np.arange(n) + 0.5) / n * width_rad - 0.5 * width_rad


def _pattern(offset_rad: np.ndarray, width_rad: float) -> np.ndarray:
    """One-way Gaussian beam pattern, 0.5 (-3 dB) at half the width."""
    return np.exp(-np.log(2.0) * (2.0 * offset_rad / width_rad) ** 2)


@SENSORS.register("mss", config=MssConfig)  # type: ignore[arg-type]  # rays need a Terrain
def build_mss(cfg: MssConfig, world: Terrain, rng: np.random.Generator) -> Mss:
    """``SENSORS`` factory of the mechanical scanning sonar (``world``: a ``Terrain``)."""
    return Mss(cfg, world, rng)

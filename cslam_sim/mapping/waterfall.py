"""Side-scan waterfalls: pings stacked with their navigation, and straight-pass segmentation.

A ``Waterfall`` is what the side-scan products and the landmark detector read: both
channels as uint8 dB codes (pings down, slant range across, nearest bin first), each
ping's navigation pose (the pose the caller places the data with: dead reckoning on the
vehicle, the estimate on the server; never the truth), time and altitude reading, and the
quantisation needed to turn codes back into dB (``core.sonar_codes``).

``segment_passes`` splits a ping sequence into straight passes, the paper's path
segmentation (C-SLAM for UUVs using side-scan sonar data, §6.2): the heading is smoothed
by a scalar Kalman filter (random-walk heading, ``process_deg2_per_s`` process noise,
``measurement_deg2`` measurement noise), a pass ends where the smoothed heading leaves
the pass's mean heading by more than ``heading_threshold_deg`` (5 deg by default: our
choice; the paper gives no number), and passes shorter than ``min_pings`` (1000, as in
the paper) are dropped.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from cslam_sim.core.se2 import wrap_angle
from cslam_sim.core.sonar_codes import dequantise_db


@dataclass(frozen=True, eq=False)  # identity equality: fields hold arrays
class Waterfall:
    """N pings of one side-scan sonar with their navigation."""

    port: np.ndarray
    """(N, bins) uint8 codes, port side, nearest bin first (0: no data)."""
    starboard: np.ndarray
    """(N, bins) uint8 codes, starboard side."""
    poses: np.ndarray
    """(N, 3) navigation pose [x, y, yaw] of each ping (local ENU m, rad)."""
    t_s: np.ndarray
    """(N,) ping times (s)."""
    altitude_m: np.ndarray
    """(N,) the sonar's altitude reading (first bottom return) per ping."""
    bin_m: float
    """Slant range per bin (m)."""
    db_min: float
    """Intensity of code 1 (dB)."""
    db_max: float
    """Intensity of code 255 (dB)."""

    def __len__(self) -> int:
        return int(self.port.shape[0])

    @property
    def bins(self) -> int:
        return int(self.port.shape[1])

    def side(self, name: str) -> np.ndarray:
        """The codes of ``"port"`` or ``"starboard"``."""
        if name not in ("port", "starboard"):
            raise ValueError(f"side must be 'port' or 'starboard', got {name!r}")
        return self.port if name == "port" else self.starboard

    def side_db(self, name: str) -> np.ndarray:
        """(N, bins) intensity of one side in dB (NaN: no data)."""
        return dequantise_db(self.side(name), self.db_min, self.db_max)

    def slice(self, start: int, stop: int) -> Waterfall:
        """Pings ``start:stop`` (views)."""
        sl = slice(start, stop)
        return Waterfall(port=self.port[sl], starboard=self.starboard[sl], poses=self.poses[sl],
                         t_s=self.t_s[sl], altitude_m=self.altitude_m[sl], bin_m=self.bin_m,
                         db_min=self.db_min, db_max=self.db_max)

    def pose_at(self, ping: float) -> np.ndarray:
        """Navigation pose at a fractional ping index (linear, yaw along the short arc)."""
        k = int(np.clip(np.floor(ping), 0, len(self) - 1))
        k1 = min(k + 1, len(self) - 1)
        f = float(np.clip(ping - k, 0.0, 1.0))
        a, b = self.poses[k], self.poses[k1]
        xy = a[:2] + f * (b[:2] - a[:2])
        return np.array([xy[0], xy[1], wrap_angle(a[2] + f * wrap_angle(b[2] - a[2]))])

    def value_at(self, values: np.ndarray, ping: float) -> float:
        """A per-ping series (such as ``altitude_m``) at a fractional ping index."""
        return float(np.interp(ping, np.arange(len(self)), values))


def waterfall_from_pings(pings: Sequence[object], poses: np.ndarray, t_s: np.ndarray) -> Waterfall:
    """Stack ``SidescanPing``s (``cslam_sim.sensors.sidescan``) with their navigation poses
    (N, 3) and times (N,) into a ``Waterfall``."""
    if not len(pings):
        raise ValueError("a waterfall needs at least one ping")
    poses = np.asarray(poses, dtype=float).reshape(-1, 3)
    t_s = np.asarray(t_s, dtype=float).reshape(-1)
    if len(poses) != len(pings) or len(t_s) != len(pings):
        raise ValueError(f"{len(pings)} pings but {len(poses)} poses and {len(t_s)} times")
    first = pings[0]
    return Waterfall(port=np.stack([p.port for p in pings]),  # type: ignore[attr-defined]
                     starboard=np.stack([p.starboard for p in pings]),  # type: ignore[attr-defined]
                     poses=poses, t_s=t_s,
                     altitude_m=np.array([p.altitude_m for p in pings], dtype=float),  # type: ignore[attr-defined]
                     bin_m=float(first.bin_m), db_min=float(first.db_min),  # type: ignore[attr-defined]
                     db_max=float(first.db_max))  # type: ignore[attr-defined]


@dataclass(frozen=True)
class PassConfig:
    """Straight-pass segmentation parameters (see the module docstring)."""

    heading_threshold_deg: float = 5.0
    """A pass ends where the smoothed heading leaves the pass's mean by more than this."""
    min_pings: int = 1000
    """Shorter passes are dropped (the paper keeps segments of at least 1000 pings)."""
    process_deg2_per_s: float = 0.5
    """Heading random-walk variance per second of the Kalman filter (deg²/s)."""
    measurement_deg2: float = 1.0
    """Heading measurement variance of the Kalman filter (deg²)."""


class PassSegmenter:
    """Straight-pass segmentation one ping at a time (what a vehicle runs while it pings):
    ``step`` filters the heading (the causal Kalman filter of :func:`smoothed_heading`) and
    says whether the ping starts a new pass. :func:`segment_passes` is this run over a
    whole sequence."""

    def __init__(self, cfg: PassConfig = PassConfig()) -> None:
        self.cfg = cfg
        self._q = np.deg2rad(1.0) ** 2 * cfg.process_deg2_per_s
        self._r = np.deg2rad(1.0) ** 2 * cfg.measurement_deg2
        self._limit = np.deg2rad(cfg.heading_threshold_deg)
        self._z: float | None = None  # last unwrapped heading measurement
        self._t = 0.0
        self._x = self._p = 0.0
        self._n = 0  # pings in the current pass
        self._total = 0.0  # sum of their smoothed headings

    def smooth(self, yaw_rad: float, t_s: float) -> float:
        """The filtered, unwrapped heading after this measurement (rad)."""
        if self._z is None:
            self._z = float(yaw_rad)
            self._x, self._p = self._z, self._r
        else:
            self._z += float(wrap_angle(float(yaw_rad) - self._z))
            self._p += self._q * max(float(t_s) - self._t, 0.0)  # predict: the heading may wander
            gain = self._p / (self._p + self._r)  # update with the measured heading
            self._x += gain * (self._z - self._x)
            self._p *= 1.0 - gain
        self._t = float(t_s)
        return self._x

    def step(self, yaw_rad: float, t_s: float) -> bool:
        """Add one ping's heading; True when it starts a new pass (it left the current
        pass's mean smoothed heading by more than the threshold)."""
        h = self.smooth(yaw_rad, t_s)
        new = bool(self._n and abs(h - self._total / self._n) > self._limit)
        if new:
            self._n, self._total = 0, 0.0
        self._n += 1
        self._total += h
        return new


def smoothed_heading(yaw_rad: np.ndarray, t_s: np.ndarray, cfg: PassConfig = PassConfig()
                     ) -> np.ndarray:
    """Kalman-filtered (causal) heading, unwrapped (rad)."""
    seg = PassSegmenter(cfg)
    return np.array([seg.smooth(y, t) for y, t in zip(np.asarray(yaw_rad, dtype=float),
                                                       np.asarray(t_s, dtype=float))])


def segment_passes(yaw_rad: np.ndarray, t_s: np.ndarray, cfg: PassConfig = PassConfig()
                   ) -> list[tuple[int, int]]:
    """Straight passes of a ping sequence as ``(start, stop)`` index ranges (stop
    exclusive), in order; see the module docstring."""
    seg = PassSegmenter(cfg)
    starts = [k for k, (y, t) in enumerate(zip(np.asarray(yaw_rad, dtype=float), np.asarray(t_s, dtype=float)))
              if seg.step(y, t)]
    bounds = [0, *starts, len(np.asarray(yaw_rad))]
    return [(a, b) for a, b in zip(bounds[:-1], bounds[1:]) if b - a >= cfg.min_pings]


def decimate_rows(image: np.ndarray, max_rows: int = 2000) -> np.ndarray:
    """Average consecutive rows in groups so at most ``max_rows`` remain (the along-track
    decimation of waterfall images); NaN-aware for float input."""
    n = image.shape[0]
    group = max(1, int(np.ceil(n / max_rows)))
    if group == 1:
        return image
    rows = int(np.ceil(n / group))
    if np.issubdtype(image.dtype, np.integer):
        # exact integer sums (equal to the float ones), then the same division and rounding
        full = n // group
        sums = image[:full * group].reshape(full, group, *image.shape[1:]).sum(axis=1, dtype=np.int64)
        mean = sums / group
        if rows > full:
            mean = np.concatenate([mean, image[full * group:].sum(axis=0, dtype=np.int64)[None]
                                   / (n - full * group)])
        return np.rint(mean).astype(image.dtype)
    pad = rows * group - n
    data = np.asarray(image, dtype=float)
    if pad:
        data = np.concatenate([data, np.full((pad,) + data.shape[1:], np.nan)])
    with np.errstate(invalid="ignore"):
        return np.nanmean(data.reshape(rows, group, *data.shape[1:]), axis=1)

"""The compact MSS scan (the ``mss_onboard`` kind's product and message): a vehicle that
runs synthetic scan formation on board (``cslam_sim.slam.mss_onboard``) sends, every
``onboard_ssf.send_every_s``, its latest complete scan in a few hundred bytes, so that two
or more MSS vehicles can share scans through a 200 bps modem (docs/mss.md, "Two
vehicles").

What the server needs to form the scan again and register it across vehicles:

- the navigation header (44 bytes): its anchor is the scan's **reference line** (the
  middle line), and the anchor pose is the vehicle's **on-board SSF estimate** of that
  line when the message was made (its navigation solution, not raw DR), with the
  cumulative DR covariance there;
- a 24-byte scan header ``<HHHIfHff``: lines in the scan, the reference line's position
  among them, range bins, the number of the first line, bin length (m), the first line's
  beam angle (u16, 2π/65536 rad), the beam step (f32 rad: 4.5° is no whole number of
  2π/65536 units, and the error would add up over the scan) and the intensity of the
  lowest level;
- the poses of the scan's first and last line relative to the reference line, from the
  on-board estimates (2 × 3 × f32: m, m, rad): the server places the lines between them
  piecewise linearly in line number (the scan's start-to-end motion, a few metres at
  most);
- per line the number of returns kept (u8), then per return one u16: its range bin in
  the low 12 bits (the sonar's own bins, ``max_range_m / bins``: 10 cm at setting C — no
  coarser range quantisation) and its intensity in the high 4 bits (16 levels evenly over
  ``min_intensity``..1).

A return is a local maximum of the line at or above ``min_intensity``; the
``peaks_per_line`` strongest are kept. At setting C (80 lines, walls and pillars) a scan
is about 0.3-0.5 kB. The full circle only: the beam angle of line ``j`` is
``gamma_0 + j·step``.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cslam_sim.core import se2
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.products.base import MessageContext, Received
from cslam_sim.mapping.products.mss_scan import GAMMA_UNIT, gamma_code
from cslam_sim.mapping.products.navheader import NavHeader, pack_nav, unpack_nav

KIND = "mss_onboard"
WIRE_ID = 4
"""The product type of a compact scan message (navigation header, first byte)."""
NODE_OFFSET = 400_000
"""Compact scans' anchors are nodes ``NODE_OFFSET + index + 1`` of their vehicle's chain."""
_SCAN = struct.Struct("<HHHIfHff")
_POSES = struct.Struct("<6f")
BIN_BITS = 12
"""Bits of a return's range bin (the sonar may have up to 4096 bins)."""
LEVELS = 16
"""Intensity levels of a return (4 bits)."""


@dataclass(frozen=True, eq=False)  # identity equality: holds arrays
class CompactScan:
    """One scan as a vehicle sends it: its lines' strongest returns and their placement."""

    vehicle: str
    index: int
    """Its number among the vehicle's compact scans (0, 1, ...)."""
    t_ref_s: float
    """Time of the reference line."""
    ref_pose: np.ndarray
    """(3,) the vehicle's on-board SSF estimate of the reference line (world)."""
    ref_cov: np.ndarray
    """(3, 3) cumulative DR covariance at the reference line."""
    first_line: int
    """Number of the scan's first line among the vehicle's lines."""
    ref_offset: int
    """Position of the reference line in the scan (0-based)."""
    n_lines: int
    bins: int
    bin_m: float
    gamma0_rad: float
    """Beam angle of the first line (rad from the bow)."""
    step_rad: float
    """Beam step per line (rad)."""
    rel_first: np.ndarray
    """(3,) pose of the first line relative to the reference line."""
    rel_last: np.ndarray
    """(3,) pose of the last line relative to the reference line."""
    counts: np.ndarray
    """(n_lines,) returns kept per line."""
    peak_bin: np.ndarray
    """(m,) range bin of each return, line by line."""
    peak_level: np.ndarray
    """(m,) intensity level 0..LEVELS-1 of each return."""
    min_intensity: float
    """Intensity of level 0 (level ``LEVELS - 1`` is 1.0)."""
    product: ClassVar[str] = KIND

    def gammas(self) -> np.ndarray:
        """(n_lines,) beam angle of each line, wrapped to [-π, π)."""
        return se2.wrap_angle(self.gamma0_rad + self.step_rad * np.arange(self.n_lines))

    def line_poses(self) -> np.ndarray:
        """(n_lines, 3) each line's pose relative to the reference line: piecewise linear
        in line number from the first line through the reference (identity) to the last."""
        j = np.arange(self.n_lines, dtype=float)
        r = float(self.ref_offset)
        out = np.zeros((self.n_lines, 3))
        before, after = j < r, j > r
        if r > 0:
            out[before] = np.outer((r - j[before]) / r, self.rel_first)
        last = self.n_lines - 1 - r
        if last > 0:
            out[after] = np.outer((j[after] - r) / last, self.rel_last)
        return out

    def returns_xy(self) -> np.ndarray:
        """(m, 2) each kept return in the reference line's frame."""
        rows = np.repeat(np.arange(self.n_lines), self.counts)
        poses = self.line_poses()[rows]
        r = (self.peak_bin + 0.5) * self.bin_m
        phi = poses[:, 2] + self.gammas()[rows]
        return np.column_stack([poses[:, 0] + r * np.cos(phi), poses[:, 1] + r * np.sin(phi)])

    def intensities(self) -> np.ndarray:
        """(n_lines, bins) float32: the kept returns at their bins, 0 elsewhere."""
        out = np.zeros((self.n_lines, self.bins), dtype=np.float32)
        rows = np.repeat(np.arange(self.n_lines), self.counts)
        out[rows, self.peak_bin] = level_intensity(self.peak_level, self.min_intensity)
        return out


def level_intensity(level: np.ndarray, min_intensity: float) -> np.ndarray:
    """Intensity of a return's level: evenly from ``min_intensity`` (0) to 1 (LEVELS - 1)."""
    return (min_intensity + (1.0 - min_intensity) * np.asarray(level, dtype=np.float32) / (LEVELS - 1)
            ).astype(np.float32)


def line_peaks(intensity: np.ndarray, peaks: int, min_intensity: float) -> tuple[np.ndarray, np.ndarray]:
    """The ``peaks`` strongest local maxima of one line at or above ``min_intensity``: their
    bins (ascending) and levels (0..LEVELS-1)."""
    x = np.asarray(intensity, dtype=np.float32)
    left = np.concatenate([[-1.0], x[:-1]])
    right = np.concatenate([x[1:], [-1.0]])
    cand = np.flatnonzero((x >= left) & (x > right) & (x >= min_intensity))
    if len(cand) > peaks:
        order = np.argsort(-x[cand], kind="stable")[:peaks]
        cand = np.sort(cand[order])
    span = max(1.0 - min_intensity, 1e-9)
    level = np.clip(np.round((x[cand] - min_intensity) / span * (LEVELS - 1)), 0, LEVELS - 1).astype(np.int64)
    return cand.astype(np.int64), level


def compact_scan(vehicle: str, index: int, t_ref_s: float, ref_pose: np.ndarray, ref_cov: np.ndarray,
                 first_line: int, ref_offset: int, gamma_rad: np.ndarray, intensity: np.ndarray, bin_m: float,
                 rel_poses: np.ndarray, peaks: int, min_intensity: float) -> CompactScan:
    """A compact scan of ``len(gamma_rad)`` lines: ``rel_poses`` their poses relative to the
    reference line (only the first and the last are kept), ``intensity`` (n, bins)."""
    n, bins = intensity.shape
    if bins > 1 << BIN_BITS:
        raise ValueError(f"a compact scan holds at most {1 << BIN_BITS} range bins, not {bins}")
    found = [line_peaks(intensity[j], peaks, min_intensity) for j in range(n)]
    step = float(se2.wrap_angle(gamma_rad[1] - gamma_rad[0])) if n > 1 else 0.0
    return CompactScan(
        vehicle=vehicle, index=index, t_ref_s=float(t_ref_s), ref_pose=np.asarray(ref_pose, dtype=float),
        ref_cov=np.asarray(ref_cov, dtype=float), first_line=int(first_line), ref_offset=int(ref_offset),
        n_lines=n, bins=bins, bin_m=float(bin_m), gamma0_rad=float(gamma_rad[0]), step_rad=step,
        rel_first=np.asarray(rel_poses[0], dtype=float), rel_last=np.asarray(rel_poses[-1], dtype=float),
        counts=np.array([len(b) for b, _ in found], dtype=np.int64),
        peak_bin=np.concatenate([b for b, _ in found]) if found else np.zeros(0, np.int64),
        peak_level=np.concatenate([lv for _, lv in found]) if found else np.zeros(0, np.int64),
        min_intensity=float(min_intensity))


def _nav(p: CompactScan, vehicle_index: int) -> NavHeader:
    return NavHeader(WIRE_ID, vehicle_index, p.index, p.t_ref_s, p.ref_pose, p.ref_cov)


def encode_compact_scan(p: CompactScan, ctx: MessageContext) -> bytes:
    """Navigation header + scan header + first/last line poses + per line its returns:
    exactly what is sent."""
    words = (p.peak_bin.astype(np.uint16) | (p.peak_level.astype(np.uint16) << BIN_BITS)).astype("<u2")
    return b"".join([
        pack_nav(WIRE_ID, ctx.vehicle_index, p.index, p.t_ref_s, p.ref_pose, p.ref_cov),
        _SCAN.pack(p.n_lines, p.ref_offset, p.bins, p.first_line, p.bin_m, gamma_code(p.gamma0_rad), p.step_rad,
                   p.min_intensity),
        _POSES.pack(*map(float, p.rel_first), *map(float, p.rel_last)),
        p.counts.astype(np.uint8).tobytes(), words.tobytes()])


def decode_compact_scan(message: bytes, ctx: MessageContext) -> Received:
    """The header, the payload and the decoded :class:`CompactScan` (vehicle left empty: the
    server names it from the header's index); ``DecodeError`` on bad bytes."""
    nav, payload = unpack_nav(message)
    fixed = _SCAN.size + _POSES.size
    if len(payload) < fixed:
        raise DecodeError("mss_onboard payload is shorter than its scan header")
    n, ref, bins, first, bin_m, g0, step, min_i = _SCAN.unpack_from(payload, 0)
    poses = np.array(_POSES.unpack_from(payload, _SCAN.size), dtype=float)
    if n < 1 or not 0 <= ref < n or bins < 1 or len(payload) < fixed + n:
        raise DecodeError(f"mss_onboard scan header is inconsistent ({n} lines, reference {ref}, {bins} bins)")
    counts = np.frombuffer(payload, np.uint8, n, fixed).astype(np.int64)
    m = int(counts.sum())
    if len(payload) != fixed + n + 2 * m:
        raise DecodeError(f"mss_onboard payload of {len(payload)} bytes does not hold {m} returns on {n} lines")
    words = np.frombuffer(payload, "<u2", m, fixed + n).astype(np.int64)
    peak_bin, level = words & ((1 << BIN_BITS) - 1), words >> BIN_BITS
    if np.any(peak_bin >= bins) or not (np.isfinite(bin_m) and bin_m > 0 and np.all(np.isfinite(poses))
                                         and np.isfinite(step) and 0.0 <= min_i < 1.0):
        raise DecodeError("mss_onboard scan out of range")
    scan = CompactScan("", nav.index, nav.t_anchor_s, nav.anchor_dr, nav.anchor_cov, int(first), int(ref), int(n),
                       int(bins), float(bin_m), float(se2.wrap_angle(g0 * GAMMA_UNIT)), float(step),
                       poses[:3], poses[3:], counts, peak_bin, level, float(min_i))
    return Received(nav, payload, scan)


def own_compact_scan(p: CompactScan, vehicle_index: int) -> Received:
    """The server vehicle's own compact scan: its exact values."""
    return Received(_nav(p, vehicle_index), None, p)

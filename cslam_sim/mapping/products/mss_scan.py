"""The MSS scan-line product (the ``mss_scan`` kind's builder and message): a vehicle's
mechanical-scanning-sonar lines in blocks of a quarter scan (MSS paper section II: scans
are formed, and local registrations tried, every quarter of a rotation).

A block (:class:`ScanLines`) holds ``hop = k / 4`` consecutive scan-lines (``k`` the
lines of one scan, Table 1) with each line's time, DR pose and beam angle and its
intensities; the server makes every line a scan-line node of the pose graph and forms
scans from the last ``k`` lines (``cslam_sim.slam.mss_scan``: the kind's ingest, which
needs the registration and the back-end, is registered at the SLAM floor). Its truth
(scoring only) is every line's true pose.

The message: the 44-byte navigation header (its anchor: the block's first line, its DR
pose, time and cumulative DR covariance), then a 20-byte block header (``<IHHHHff``:
first line number, lines in the block, lines per scan, range bins, a spare zero, bin
length in metres, the vehicle's DR noise level) and per line 20 bytes — its time after
the anchor (f32 s), its DR pose relative to the anchor (3 × f32: m, m, rad) and its beam
angle (u16, 2π/65536 rad) with a spare u16 — followed by its intensities quantised to
8 bits (0..255 for 0..1). The range keeps the sonar's own bins (``max_range_m / bins``,
1.5 cm at setting A): no further range quantisation. At setting A a block of 100 lines
is about 22 kB; that is a lot for a 200 bps modem, so a vehicle that is the server
hands its blocks over uncompressed (``own``) and only what crosses the channel is coded.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.truth import ProductTruth
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.products.base import BuildContext, MessageContext, Received
from cslam_sim.mapping.products.navheader import NavHeader, pack_nav, unpack_nav

KIND = "mss_scan"
WIRE_ID = 3
"""The product type of a scan-line block message (navigation header, first byte)."""
NODE_OFFSET = 300_000
"""Block anchors are nodes ``NODE_OFFSET + index + 1`` of their vehicle's chain."""
_BLOCK = struct.Struct("<IHHHHff")
_LINE = struct.Struct("<ffffHH")
GAMMA_UNIT = 2.0 * np.pi / 65536.0
"""A beam angle on the wire: a u16 in units of 2π/65536 rad."""


@dataclass(frozen=True, eq=False)  # identity equality: holds arrays
class ScanLines:
    """A block of consecutive scan-lines of one vehicle's MSS, as built or as received."""

    vehicle: str
    index: int
    """Block number among the vehicle's blocks (0, 1, ...)."""
    first_line: int
    """Number of its first line among the vehicle's lines."""
    t_s: np.ndarray
    """(n,) line times (s)."""
    dr: np.ndarray
    """(n, 3) DR pose of each line (world)."""
    gamma_rad: np.ndarray
    """(n,) beam angles from the bow (rad)."""
    intensity: np.ndarray
    """(n, bins) float32 intensities 0..1."""
    bin_m: float
    lines_per_scan: int
    """``k``: lines of one scan."""
    noise_level: float
    """The vehicle's DR noise level (the server weighs line-to-line DR with it)."""
    anchor_cov: np.ndarray
    """(3, 3) cumulative DR covariance at the first line (world frame)."""
    product: ClassVar[str] = KIND

    @property
    def n_lines(self) -> int:
        return len(self.t_s)


def lines_per_scan(sensor) -> int:  # noqa: ANN001 - an MSS sensor's parameters
    """``k`` of the sensor's parameters: lines of one rotation or one sweep of the sector
    (the rule of ``cslam_sim.sensors.mss.lines_per_scan``, which this floor may not import)."""
    return max(round((sensor.gamma_max_deg - sensor.gamma_min_deg) / sensor.step_deg), 1)


def block_lines(lines_per_scan: int) -> int:
    """Lines per block: a quarter scan (at least one line)."""
    return max(lines_per_scan // 4, 1)


class ScanLinesBuilder:
    """Accumulates one vehicle's MSS lines and closes a block every quarter scan; records
    each block's true line poses in the truth table."""

    def __init__(self, ctx: BuildContext) -> None:
        self.ctx = ctx
        self.k = lines_per_scan(ctx.sensor)
        self.hop = block_lines(self.k)
        self.count = 0
        self.first_line = 0
        self.rows: list[tuple] = []

    def add(self, t_s: float, dr_pose: np.ndarray, true_pose: np.ndarray, dr_cov: np.ndarray,
            measurement, dt_s: float) -> ScanLines | None:  # noqa: ANN001 - an MssLine
        self.rows.append((float(t_s), np.array(dr_pose, dtype=float), np.array(true_pose, dtype=float),
                          np.array(dr_cov, dtype=float), measurement))
        return self.finish() if len(self.rows) == self.hop else None

    def finish(self, final: bool = False) -> ScanLines | None:
        rows, self.rows = self.rows, []
        if not rows:
            return None
        true = np.array([r[2] for r in rows])
        self.ctx.truth.record((self.ctx.vehicle, KIND, self.count),
                              ProductTruth(anchor_true=true[0], extra={"line_true": true}))
        out = ScanLines(
            vehicle=self.ctx.vehicle, index=self.count, first_line=self.first_line,
            t_s=np.array([r[0] for r in rows]), dr=np.array([r[1] for r in rows]),
            gamma_rad=np.array([float(r[4].gamma_rad) for r in rows]),
            intensity=np.stack([np.asarray(r[4].intensity, dtype=np.float32) for r in rows]),
            bin_m=float(rows[0][4].bin_m), lines_per_scan=self.k, noise_level=float(self.ctx.dr.noise_level),
            anchor_cov=rows[0][3])
        self.count += 1
        self.first_line += len(rows)
        return out


def build_scan_lines(ctx: BuildContext) -> ScanLinesBuilder:
    return ScanLinesBuilder(ctx)


def gamma_code(gamma_rad: float) -> int:
    """A beam angle's u16 code (``GAMMA_UNIT`` steps from 0, modulo the circle)."""
    return int(np.round((float(gamma_rad) % (2 * np.pi)) / GAMMA_UNIT)) % 65536


def _nav(p: ScanLines, vehicle_index: int) -> NavHeader:
    return NavHeader(WIRE_ID, vehicle_index, p.index, float(p.t_s[0]), p.dr[0], p.anchor_cov)


def encode_scan_lines(p: ScanLines, ctx: MessageContext) -> bytes:
    """Navigation header + block header + per line its timing, relative DR pose, beam
    angle and 8-bit intensities: exactly what is sent."""
    nav = _nav(p, ctx.vehicle_index)
    rel = se2.between(p.dr[0][None, :], p.dr)
    bins = p.intensity.shape[1]
    out = [pack_nav(WIRE_ID, nav.vehicle_index, nav.index, nav.t_anchor_s, nav.anchor_dr, nav.anchor_cov),
           _BLOCK.pack(p.first_line, p.n_lines, p.lines_per_scan, bins, 0, p.bin_m, p.noise_level)]
    codes = np.clip(np.round(np.asarray(p.intensity, dtype=float) * 255.0), 0, 255).astype(np.uint8)
    for j in range(p.n_lines):
        out.append(_LINE.pack(float(p.t_s[j] - p.t_s[0]), *map(float, rel[j]), gamma_code(float(p.gamma_rad[j])), 0))
        out.append(codes[j].tobytes())
    return b"".join(out)


def decode_scan_lines(message: bytes, ctx: MessageContext) -> Received:
    """The header, the payload and the decoded :class:`ScanLines` (vehicle left empty: the
    server names it from the header's index); ``DecodeError`` on bad bytes."""
    nav, payload = unpack_nav(message)
    if len(payload) < _BLOCK.size:
        raise DecodeError("mss_scan payload is shorter than its block header")
    first, n, k, bins, _, bin_m, noise = _BLOCK.unpack_from(payload, 0)
    per_line = _LINE.size + bins
    if n < 1 or bins < 1 or k < 1 or len(payload) != _BLOCK.size + n * per_line:
        raise DecodeError(f"mss_scan payload of {len(payload)} bytes does not hold {n} lines of {bins} bins")
    t = np.empty(n)
    rel = np.empty((n, 3))
    gamma = np.empty(n)
    inten = np.empty((n, bins), dtype=np.float32)
    for j in range(n):
        at = _BLOCK.size + j * per_line
        dt, x, y, yaw, g, _ = _LINE.unpack_from(payload, at)
        t[j], rel[j], gamma[j] = dt, (x, y, yaw), se2.wrap_angle(g * GAMMA_UNIT)
        inten[j] = np.frombuffer(payload, np.uint8, bins, at + _LINE.size) / np.float32(255.0)
    if not (np.all(np.isfinite(rel)) and np.isfinite(bin_m) and bin_m > 0 and np.isfinite(noise)):
        raise DecodeError("non-finite mss_scan block")
    lines = ScanLines("", nav.index, int(first), nav.t_anchor_s + t, se2.compose(nav.anchor_dr[None, :], rel),
                      gamma, inten, float(bin_m), int(k), float(noise), nav.anchor_cov)
    return Received(nav, payload, lines)


def own_scan_lines(p: ScanLines, vehicle_index: int) -> Received:
    """The server vehicle's own block: its exact values, uncompressed."""
    return Received(_nav(p, vehicle_index), None, p)

"""Side-scan outputs: per-pass waterfall images, XTF files, and ground-range mosaics.

- ``waterfall_image`` / ``write_waterfall_png``: one pass as an 8-bit image, slant range
  across (port on the left, mirrored so both sides grow outwards from the track in the
  middle), pings down, rows averaged in groups so at most ``max_rows`` (2000) remain.
- ``write_xtf`` / ``read_xtf``: the eXtended Triton Format through the maintained
  ``pyxtf`` library. One file header with two sonar channels (port, starboard; one byte
  per sample, the waterfall's codes), then one sonar packet per ping with its navigation
  in metres (``NavUnits`` meters: ``SensorXcoordinate`` east, ``SensorYcoordinate`` north
  of the local frame), heading (degrees clockwise from north), altitude, depth, time and
  both channels' samples. The dB span of the codes is written in the header's note
  (``cslam_sim uint8 dB codes 1..255 = <db_min>..<db_max> dB``) so ``read_xtf`` gives the
  waterfall back, codes, navigation and quantisation.
- ``build_mosaic`` / ``write_mosaic_geotiff``: a ground-range mosaic at ``resolution_m``
  (0.25 m by default) from waterfalls and the poses they are placed with. Each bin's slant
  range is turned into a ground range either on a flat seabed at the measured altitude
  (``flat``: ``sqrt(s² − a²)``) or along a depth model (``bathymetry``: the first ground
  range on the ping's across-track line where ``hypot(g, D(g) − d_v) = s``, ``D`` the
  given depth function, ``d_v`` the vehicle depth), placed with the ping's pose, and the
  intensities falling in a cell are averaged in linear power (empty cells NaN). The
  GeoTIFF is tiled float32 dB through ``cslam_sim.io.raster.write_geotiff``.

The paper's deliverable includes 2D maps of the surveyed seabed (C-SLAM for UUVs using
side-scan sonar data, §1, §9); the formats and the mosaic's rules are ours
(docs/sidescan.md).
"""

from __future__ import annotations

import ctypes
import datetime as dt
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import cv2
import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.core.sonar_codes import dequantise_db, slant_to_ground_flat
from cslam_sim.mapping.waterfall import Waterfall, decimate_rows

DepthFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
XTF_EPOCH = dt.datetime(2000, 1, 1, tzinfo=dt.UTC)
"""Calendar time of ``t_s = 0`` in the XTF files (simulated time has no date)."""
_NOTE = re.compile(r"uint8 dB codes 1\.\.255 = (-?[\d.]+)\.\.(-?[\d.]+) dB")


# -- waterfall images --------------------------------------------------------------------
def waterfall_image(wf: Waterfall, max_rows: int = 2000) -> np.ndarray:
    """(rows <= max_rows, 2·bins) uint8: port mirrored on the left, starboard on the right."""
    img = np.concatenate([wf.port[:, ::-1], wf.starboard], axis=1)
    return decimate_rows(img, max_rows)


def write_waterfall_png(path: str | Path, wf: Waterfall, max_rows: int = 2000) -> np.ndarray:
    """Write :func:`waterfall_image` as a PNG; returns the image."""
    img = waterfall_image(wf, max_rows)
    if not cv2.imwrite(str(path), img):
        raise OSError(f"could not write {path}")
    return img


# -- XTF -----------------------------------------------------------------------------------
def write_xtf(path: str | Path, wf: Waterfall, *, vehicle_depth_m: np.ndarray | None = None,
              range_m: float | None = None, sound_speed_mps: float = 1500.0,
              sonar_name: str = "cslam_sim sss", horizontal_beam_deg: float = 0.3,
              depression_deg: float = 15.0, vertical_beam_deg: float = 50.0) -> None:
    """Write a waterfall as an XTF file (see the module docstring)."""
    import pyxtf

    n, bins = len(wf), wf.bins
    range_m = float(range_m if range_m is not None else wf.bin_m * bins)
    depth = (np.zeros(n) if vehicle_depth_m is None
             else np.asarray(vehicle_depth_m, dtype=float).reshape(-1))
    if depth.size != n:
        raise ValueError(f"{n} pings but {depth.size} vehicle depths")
    fh = pyxtf.XTFFileHeader()
    fh.SonarName = sonar_name.encode()[:15]
    fh.NoteString = (f"cslam_sim uint8 dB codes 1..255 = {wf.db_min:g}..{wf.db_max:g} dB"
                     .encode()[:63])
    fh.NavUnits = int(pyxtf.XTFNavUnits.meters)
    fh.NumberOfSonarChannels = 2
    for k, (kind, name) in enumerate(((pyxtf.XTFChannelType.port, b"port"),
                                      (pyxtf.XTFChannelType.stbd, b"starboard"))):
        info = fh.ChanInfo[k]
        info.TypeOfChannel = int(kind)
        info.SubChannelNumber = k
        info.BytesPerSample = 1
        info.SampleFormat = int(pyxtf.XTFSampleFormat.byte)
        info.ChannelName = name
        info.HorizBeamAngle = float(horizontal_beam_deg)
        info.TiltAngle = float(depression_deg)
        info.BeamWidth = float(vertical_beam_deg)
    interval = 2.0 * range_m / sound_speed_mps
    with open(path, "wb") as f:
        f.write(fh.to_bytes())
        f.writelines(_ping_packets(pyxtf, wf.slice(a, a + XTF_CHUNK_PINGS), a,
                                   depth[a:a + XTF_CHUNK_PINGS], range_m, sound_speed_mps,
                                   interval).tobytes() for a in range(0, n, XTF_CHUNK_PINGS))


XTF_CHUNK_PINGS = 4096
"""Pings whose XTF packets are made at once."""


def _ping_packets(pyxtf, wf: Waterfall, first: int, depth_m: np.ndarray, range_m: float,  # type: ignore[no-untyped-def]
                  sound_speed_mps: float, interval_s: float) -> np.ndarray:
    """(N, packet bytes) the XTF sonar packets (both channels) of the waterfall's pings,
    numbered from ``first``: one packet's fixed fields written by pyxtf, then each field
    that changes from ping to ping written at its offset for all the pings at once."""
    n, bins = len(wf), wf.bins
    head = pyxtf.XTFPingHeader()
    head.SoundVelocity = float(sound_speed_mps)
    head.NumChansToFollow = 2
    head_size, chan_size = ctypes.sizeof(pyxtf.XTFPingHeader), ctypes.sizeof(pyxtf.XTFPingChanHeader)
    head.NumBytesThisRecord = head_size + 2 * (chan_size + bins)
    parts = [bytes(head)]
    for k in range(2):
        ch = pyxtf.XTFPingChanHeader()
        ch.ChannelNumber = k
        ch.SlantRange = range_m
        ch.TimeDuration = interval_s
        ch.SecondsPerPing = interval_s
        ch.NumSamples = bins
        parts += [bytes(ch), bytes(bins)]
    out = np.tile(np.frombuffer(b"".join(parts), dtype=np.uint8), (n, 1))

    def put(field: str, values: np.ndarray | list, dtype: str) -> None:
        at = getattr(pyxtf.XTFPingHeader, field).offset
        raw = np.ascontiguousarray(values, dtype=dtype).view(np.uint8).reshape(n, -1)
        out[:, at:at + raw.shape[1]] = raw

    when = [XTF_EPOCH + dt.timedelta(seconds=float(t)) for t in wf.t_s]
    for field, dtype, value in (("Year", "<u2", lambda w: w.year), ("Month", "u1", lambda w: w.month),
                                ("Day", "u1", lambda w: w.day), ("Hour", "u1", lambda w: w.hour),
                                ("Minute", "u1", lambda w: w.minute), ("Second", "u1", lambda w: w.second),
                                ("HSeconds", "u1", lambda w: min(w.microsecond // 10_000, 99)),
                                ("JulianDay", "<u2", lambda w: w.timetuple().tm_yday)):
        put(field, [value(w) for w in when], dtype)
    put("PingNumber", np.arange(first, first + n), "<u4")
    x, y, yaw = wf.poses[:, 0], wf.poses[:, 1], wf.poses[:, 2]
    for field, v in (("SensorXcoordinate", x), ("SensorYcoordinate", y), ("ShipXcoordinate", x),
                     ("ShipYcoordinate", y)):
        put(field, v, "<f8")
    put("SensorHeading", (90.0 - np.degrees(yaw)) % 360.0, "<f4")
    alt = np.asarray(wf.altitude_m, dtype=float)
    put("SensorPrimaryAltitude", np.where(np.isfinite(alt), alt, 0.0), "<f4")
    put("SensorDepth", depth_m, "<f4")
    for k, side in enumerate((wf.port, wf.starboard)):
        at = head_size + chan_size + k * (chan_size + bins)
        out[:, at:at + bins] = side
    return out


@dataclass(frozen=True, eq=False)
class XtfContents:
    """What :func:`read_xtf` gives back."""

    waterfall: Waterfall
    vehicle_depth_m: np.ndarray
    """(N,) sensor depth per ping (m)."""
    range_m: float
    sound_speed_mps: float


def read_xtf(path: str | Path) -> XtfContents:
    """Read an XTF file written by :func:`write_xtf` (or any two-channel side-scan XTF
    with byte samples) back into a ``Waterfall``."""
    import pyxtf

    fh, packets = pyxtf.xtf_read(str(path), types=[pyxtf.XTFHeaderType.sonar])
    pings = packets.get(pyxtf.XTFHeaderType.sonar, [])
    if not pings:
        raise ValueError(f"{path}: no sonar pings")
    note = _NOTE.search(bytes(fh.NoteString).decode(errors="replace"))
    db_min, db_max = (float(note.group(1)), float(note.group(2))) if note else (0.0, 255.0)
    kinds = [int(fh.ChanInfo[k].TypeOfChannel) for k in range(2)]
    port_k = kinds.index(int(pyxtf.XTFChannelType.port))
    stbd_k = kinds.index(int(pyxtf.XTFChannelType.stbd))
    port = np.stack([np.asarray(p.data[port_k], dtype=np.uint8) for p in pings])
    stbd = np.stack([np.asarray(p.data[stbd_k], dtype=np.uint8) for p in pings])
    yaw = np.deg2rad(90.0 - np.array([p.SensorHeading for p in pings], dtype=float))
    poses = np.stack([np.array([p.SensorXcoordinate for p in pings]),
                      np.array([p.SensorYcoordinate for p in pings]),
                      np.arctan2(np.sin(yaw), np.cos(yaw))], axis=1)
    t = np.array([(p.get_time() - np.datetime64(XTF_EPOCH.replace(tzinfo=None)))
                  / np.timedelta64(1, "s") for p in pings], dtype=float)
    range_m = float(pings[0].ping_chan_headers[0].SlantRange)
    wf = Waterfall(port=port, starboard=stbd, poses=poses, t_s=t,
                   altitude_m=np.array([p.SensorPrimaryAltitude for p in pings], dtype=float),
                   bin_m=range_m / port.shape[1], db_min=db_min, db_max=db_max)
    return XtfContents(waterfall=wf,
                       vehicle_depth_m=np.array([p.SensorDepth for p in pings], dtype=float),
                       range_m=range_m, sound_speed_mps=float(pings[0].SoundVelocity))


# -- ground-range mosaics ------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Mosaic:
    """A ground-range side-scan mosaic."""

    grid: Grid
    """Mean intensity per cell in dB (NaN: no sample); rows run north."""
    count: np.ndarray
    """(rows, cols) samples averaged per cell."""


def ground_ranges(wf: Waterfall, slant_correction: Literal["flat", "bathymetry"] = "flat",
                  depth_fn: DepthFn | None = None, vehicle_depth_m: np.ndarray | None = None,
                  side: str = "starboard") -> np.ndarray:
    """(N, bins) ground range of each bin's centre (NaN in the water column or where the
    slant range meets no seabed), see the module docstring."""
    s = (np.arange(wf.bins) + 0.5) * wf.bin_m
    if slant_correction == "flat":
        return slant_to_ground_flat(s[None, :], wf.altitude_m[:, None])
    if slant_correction != "bathymetry":
        raise ValueError(f"slant_correction must be 'flat' or 'bathymetry', got {slant_correction!r}")
    if depth_fn is None or vehicle_depth_m is None:
        raise ValueError("the bathymetry correction needs depth_fn and vehicle_depth_m")
    sign = 1.0 if side == "port" else -1.0
    g = np.arange(int(np.ceil(wf.bins * 1.05)) + 1) * wf.bin_m  # samples out past the range
    yaw = wf.poses[:, 2]
    dx, dy = -np.sin(yaw)[:, None] * sign, np.cos(yaw)[:, None] * sign
    depth = depth_fn(wf.poses[:, 0:1] + g[None, :] * dx, wf.poses[:, 1:2] + g[None, :] * dy)
    below = depth - np.asarray(vehicle_depth_m, dtype=float).reshape(-1, 1)
    slant = np.fmax.accumulate(np.hypot(g[None, :], below), axis=1)  # first crossing
    out = np.full((len(wf), wf.bins), np.nan)
    for p in range(len(wf)):
        ok = np.isfinite(slant[p])
        if ok.sum() < 2:
            continue
        sp, gp = slant[p, ok], g[ok]
        keep = np.concatenate([[True], np.diff(sp) > 0])
        sp, gp = sp[keep], gp[keep]
        inside = (s >= sp[0]) & (s <= sp[-1])
        out[p, inside] = np.interp(s[inside], sp, gp)
    return out


MOSAIC_CHUNK_PINGS = 256
"""Pings placed at once while mosaicking (bounds the memory to the grid and one chunk)."""


def build_mosaic(waterfalls: Sequence[Waterfall], resolution_m: float = 0.25,
                 slant_correction: Literal["flat", "bathymetry"] = "flat",
                 depth_fn: DepthFn | None = None,
                 vehicle_depths_m: Sequence[np.ndarray] | None = None) -> Mosaic:
    """Ground-range mosaic of waterfalls placed with their poses (see the module
    docstring); ``vehicle_depths_m``: one (N,) array per waterfall for ``bathymetry``.
    The grid covers the pings' positions widened by the slant range; pings are placed ``MOSAIC_CHUNK_PINGS`` at a
    time, so memory holds the grid and one chunk, never every sample of a mission."""
    r = float(resolution_m)
    # the grid: the ping positions widened by the slant range (no ground range is longer)
    lo, hi = np.array([np.inf, np.inf]), np.array([-np.inf, -np.inf])
    for wf in waterfalls:
        if len(wf):
            reach = wf.bins * wf.bin_m
            lo = np.minimum(lo, wf.poses[:, :2].min(axis=0) - reach)
            hi = np.maximum(hi, wf.poses[:, :2].max(axis=0) + reach)
    if not np.all(np.isfinite(lo)):
        raise ValueError("no samples to mosaic")
    x0, y0 = np.floor(lo[0] / r) * r, np.floor(lo[1] / r) * r
    cols = int(np.floor((hi[0] - x0) / r)) + 1
    rows = int(np.floor((hi[1] - y0) / r)) + 1
    total = np.zeros((rows, cols))
    count = np.zeros((rows, cols), dtype=np.int64)
    for pw, x, y in _mosaic_samples(waterfalls, slant_correction, depth_fn, vehicle_depths_m):
        if not pw.size:
            continue
        j, j0, j1 = _cells(x, x0, r, cols)
        i, i0, i1 = _cells(y, y0, r, rows)
        # sum the chunk over its own bounding box of cells, then add that box to the grid
        # (a chunk covers a few hundred cells a side; the whole grid may hold millions)
        h, w = i1 - i0 + 1, j1 - j0 + 1
        flat = i
        flat *= w
        flat += j
        flat -= i0 * w + j0
        total[i0:i0 + h, j0:j0 + w] += np.bincount(flat, weights=pw, minlength=h * w).reshape(h, w)
        count[i0:i0 + h, j0:j0 + w] += np.bincount(flat, minlength=h * w).reshape(h, w)
    with np.errstate(divide="ignore", invalid="ignore"):
        db = np.where(count > 0, 10.0 * np.log10(total / np.maximum(count, 1)), np.nan)
    return Mosaic(grid=Grid(z=db.astype(np.float32), x0=float(x0), y0=float(y0),
                            resolution_m=r), count=count)


def _cells(v: np.ndarray, v0: float, r: float, n: int) -> tuple[np.ndarray, int, int]:
    """The cell index along one axis of coordinates ``v`` (grid origin ``v0``, cell ``r``,
    ``n`` cells: the last holds anything beyond), and its least and greatest value."""
    c = v - v0
    c /= r
    idx = c.astype(np.intp)
    lo, hi = int(idx.min()), int(idx.max())
    if hi > n - 1:
        np.minimum(idx, n - 1, out=idx)
        lo, hi = min(lo, n - 1), n - 1
    return idx, lo, hi


def _mosaic_samples(waterfalls: Sequence[Waterfall], slant_correction: Literal["flat", "bathymetry"],
                    depth_fn: DepthFn | None, vehicle_depths_m: Sequence[np.ndarray] | None):  # noqa: ANN202
    """``(power, x, y)`` of every seen bin, a chunk of pings of one side at a time."""
    for k, wf in enumerate(waterfalls):
        depth = vehicle_depths_m[k] if vehicle_depths_m is not None else None
        power_of = _power_table(wf.db_min, wf.db_max)
        for a in range(0, len(wf), MOSAIC_CHUNK_PINGS):
            part = wf.slice(a, a + MOSAIC_CHUNK_PINGS)
            d = None if depth is None else np.asarray(depth)[a:a + MOSAIC_CHUNK_PINGS]
            yaw = part.poses[:, 2:3]
            for side, sign in (("port", 1.0), ("starboard", -1.0)):
                g = ground_ranges(part, slant_correction, depth_fn, d, side)
                power = power_of.take(part.side(side))
                ok = np.isfinite(g)
                ok &= np.isfinite(power)
                px = part.poses[:, 0:1] - np.sin(yaw) * sign * g
                py = part.poses[:, 1:2] + np.cos(yaw) * sign * g
                yield power[ok], px[ok], py[ok]


def _power_table(db_min: float, db_max: float) -> np.ndarray:
    """Linear power of every code's dB level (NaN for code 0, no data)."""
    return 10.0 ** (dequantise_db(np.arange(256), db_min, db_max) / 10.0)


def write_mosaic_geotiff(path: str | Path, mosaic: Mosaic, geo: dict | None = None) -> None:
    """The mosaic as a tiled float32 GeoTIFF of dB values (no data: NaN, the one rule of
    every raster the package writes); ``geo`` is the terrain's georeferencing."""
    from cslam_sim.io.raster import write_geotiff

    write_geotiff(path, mosaic.grid, geo, tile=(256, 256))


def mosaic_image(mosaic: Mosaic, db_range: tuple[float, float] | None = None) -> np.ndarray:
    """8-bit image of the mosaic, north up (empty cells black)."""
    z = np.asarray(mosaic.grid.z, dtype=float)[::-1]
    lo, hi = db_range if db_range is not None else (np.nanpercentile(z, 1), np.nanpercentile(z, 99))
    img = np.clip((z - lo) / max(hi - lo, 1e-9) * 254.0 + 1.0, 1.0, 255.0)
    return np.where(np.isfinite(z), img, 0.0).astype(np.uint8)

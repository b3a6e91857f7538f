"""Side-scan files (cslam_sim.mapping.sidescan_io): the XTF written through pyxtf reads
back with pyxtf (ping count, navigation, both channels' samples equal the waterfall) and
holds, ping by ping, the packet pyxtf's own structures give; the per-pass waterfall PNG
keeps at most 2000 rows, the mean of each group of rows rounded."""

from __future__ import annotations

import ctypes
import datetime as dt

import cv2
import numpy as np
import pytest

from cslam_sim.mapping.sidescan_io import (
    XTF_EPOCH,
    read_xtf,
    waterfall_image,
    write_waterfall_png,
    write_xtf,
)
from cslam_sim.mapping.waterfall import waterfall_from_pings
from cslam_sim.sensors.sidescan import Sidescan, SidescanConfig
from cslam_sim.world.terrain import build_terrain

pyxtf = pytest.importorskip("pyxtf")


def _waterfall(n=150, bins=400):
    world = build_terrain({"kind": "plane", "slope_deg": 0.5, "extent_m": [200, 200],
                           "resolution_m": 0.5, "mean_depth_m": 30.0, "seabed_backscatter": 0.001,
                           "objects": [{"kind": "box", "position_m": [100, 130], "length_m": 3,
                                        "width_m": 2, "height_m": 1, "backscatter": 0.01}]},
                          np.random.default_rng(0))
    sonar = Sidescan(SidescanConfig(bins=bins), world, np.random.default_rng(4))
    poses = np.stack([np.linspace(90, 112, n), np.linspace(100, 101, n), np.full(n, 0.05)], 1)
    depth = world.seabed_depth(poses[:, 0], poses[:, 1]) - 10.0
    pings = sonar.measure_many(poses, depth)
    return waterfall_from_pings(pings, poses, 12.3 + np.arange(n) * 0.1), depth


def test_xtf_reads_back_with_pyxtf(tmp_path):
    wf, depth = _waterfall()
    path = tmp_path / "auv1.xtf"
    write_xtf(path, wf, vehicle_depth_m=depth, range_m=75.0)
    # pyxtf itself: the file header, one sonar packet per ping, both channels
    fh, packets = pyxtf.xtf_read(str(path))
    sonar = packets[pyxtf.XTFHeaderType.sonar]
    assert fh.NumberOfSonarChannels == 2 and len(sonar) == len(wf)
    assert [int(fh.ChanInfo[k].TypeOfChannel) for k in range(2)] == [1, 2]  # port, starboard
    np.testing.assert_array_equal(np.stack([p.data[0] for p in sonar]), wf.port)
    np.testing.assert_array_equal(np.stack([p.data[1] for p in sonar]), wf.starboard)
    np.testing.assert_allclose([p.SensorXcoordinate for p in sonar], wf.poses[:, 0])
    np.testing.assert_allclose([p.SensorYcoordinate for p in sonar], wf.poses[:, 1])
    assert sonar[0].SensorHeading == pytest.approx(90.0 - np.degrees(0.05), abs=1e-4)
    # and our reader gives the waterfall back
    back = read_xtf(path)
    w2 = back.waterfall
    np.testing.assert_array_equal(w2.port, wf.port)
    np.testing.assert_array_equal(w2.starboard, wf.starboard)
    np.testing.assert_allclose(w2.poses, wf.poses, atol=1e-5)
    np.testing.assert_allclose(w2.altitude_m, wf.altitude_m, atol=1e-4)
    np.testing.assert_allclose(w2.t_s, wf.t_s, atol=0.011)  # hundredths of a second
    np.testing.assert_allclose(back.vehicle_depth_m, depth, atol=1e-4)
    assert (w2.db_min, w2.db_max) == (wf.db_min, wf.db_max)
    assert w2.bin_m == pytest.approx(wf.bin_m) and back.range_m == pytest.approx(75.0)


def _pyxtf_packet(wf, p, depth_m, range_m=75.0, sound_speed_mps=1500.0):
    """Ping ``p``'s sonar packet made field by field with pyxtf's structures."""
    ping = pyxtf.XTFPingHeader()
    when = XTF_EPOCH + dt.timedelta(seconds=float(wf.t_s[p]))
    ping.Year, ping.Month, ping.Day = when.year, when.month, when.day
    ping.Hour, ping.Minute, ping.Second = when.hour, when.minute, when.second
    ping.HSeconds = min(int(when.microsecond // 10_000), 99)
    ping.JulianDay = when.timetuple().tm_yday
    ping.PingNumber = p
    ping.SoundVelocity = sound_speed_mps
    x, y, yaw = (float(v) for v in wf.poses[p])
    ping.SensorXcoordinate, ping.SensorYcoordinate = x, y
    ping.ShipXcoordinate, ping.ShipYcoordinate = x, y
    ping.SensorHeading = float((90.0 - np.degrees(yaw)) % 360.0)
    alt = float(wf.altitude_m[p])
    ping.SensorPrimaryAltitude = alt if np.isfinite(alt) else 0.0
    ping.SensorDepth = float(depth_m)
    ping.NumChansToFollow = 2
    interval = 2.0 * range_m / sound_speed_mps
    chans = []
    for k in range(2):
        ch = pyxtf.XTFPingChanHeader()
        ch.ChannelNumber, ch.SlantRange, ch.NumSamples = k, range_m, wf.bins
        ch.TimeDuration = ch.SecondsPerPing = interval
        chans.append(ch)
    ping.ping_chan_headers = chans
    ping.data = [np.ascontiguousarray(wf.port[p]), np.ascontiguousarray(wf.starboard[p])]
    ping.NumBytesThisRecord = (ctypes.sizeof(pyxtf.XTFPingHeader)
                               + 2 * (ctypes.sizeof(pyxtf.XTFPingChanHeader) + wf.bins))
    return ping.to_bytes()


def test_xtf_packets_are_pyxtfs_own(tmp_path):
    wf, depth = _waterfall(n=40, bins=64)
    alt = wf.altitude_m.copy()
    alt[5] = np.nan  # no bottom return: altitude 0 in the file
    wf = type(wf)(**{**wf.__dict__, "altitude_m": alt, "t_s": wf.t_s + 86_399.5})  # over midnight
    path = tmp_path / "auv1.xtf"
    write_xtf(path, wf, vehicle_depth_m=depth, range_m=75.0)
    raw = path.read_bytes()
    head = ctypes.sizeof(pyxtf.XTFFileHeader)
    packets = [_pyxtf_packet(wf, p, depth[p]) for p in range(len(wf))]
    assert raw[head:] == b"".join(packets)


def test_waterfall_png_is_decimated_to_at_most_2000_rows(tmp_path):
    wf, _ = _waterfall(n=150, bins=64)
    img = waterfall_image(wf, max_rows=2000)
    np.testing.assert_array_equal(img[:, 64:], wf.starboard)  # nothing to decimate
    np.testing.assert_array_equal(img[:, :64], wf.port[:, ::-1])  # port mirrored, left
    long = type(wf)(port=np.repeat(wf.port, 30, axis=0), starboard=np.repeat(wf.starboard, 30, axis=0),
                    poses=np.repeat(wf.poses, 30, axis=0), t_s=np.arange(4500) * 0.1,
                    altitude_m=np.repeat(wf.altitude_m, 30), bin_m=wf.bin_m, db_min=wf.db_min,
                    db_max=wf.db_max)
    path = tmp_path / "auv1_pass000.png"
    out = write_waterfall_png(path, long)
    read = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert read.shape == out.shape and read.shape[0] <= 2000 and read.shape[1] == 128
    np.testing.assert_array_equal(read, out)
    # each row the rounded mean of its group of rows (groups of 3 here)
    full = np.concatenate([long.port[:, ::-1], long.starboard], axis=1).astype(float)
    groups = [full[a:a + 3] for a in range(0, len(full), 3)]
    np.testing.assert_array_equal(out, np.rint([g.mean(axis=0) for g in groups]).astype(np.uint8))

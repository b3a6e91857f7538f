"""``cslam-sim export-bag RUN_DIR --out run.mcap``: a run as a ROS 2 bag in MCAP storage
(docs/outputs.md#ros-2-bag-export-bag), for Foxglove, RViz and ROS tools.

Written with ``rosbags`` (pure Python, no ROS installation): its rosbag2 writer with the
MCAP storage plugin writes a bag folder, whose single ``.mcap`` file becomes ``--out``
(Foxglove opens it directly; ``ros2 bag play run.mcap`` plays it). Every stamp is
simulated time (``t_s`` seconds as ``sec``/``nanosec`` from the mission start), every
frame id is ``map`` (the run's local ENU frame) or a vehicle's child frame in ``/tf``.

Topics (``TOPICS`` documents each one's type, frame and source rows):

- ``/<vehicle>/pose/{true,dr,estimate}`` ``geometry_msgs/msg/PoseStamped``: one per
  ``trajectories.csv`` row (``estimate``: the rows with an estimate — the final one);
- ``/<vehicle>/online_estimate`` ``nav_msgs/msg/Path``: after each optimisation that moved
  the vehicle's anchors, all of its anchors as the server knew them then (one per distinct
  ``t_s`` of the vehicle in ``estimates.csv``; each pose stamped with its anchor's time);
- ``/tf`` ``tf2_msgs/msg/TFMessage``: one per ``trajectories.csv`` row, ``map`` to
  ``<vehicle>/true``, ``<vehicle>/dr`` and (when estimated) ``<vehicle>/estimate``;
- ``/server_map`` ``sensor_msgs/msg/PointCloud2``: one cloud per grid the server holds
  (``map.sqlite``), at the time it got it, its cells placed with the final anchor estimate
  (fields ``x, y, z`` float32, z up: ``-depth``);
- ``/loop_closures`` ``visualization_msgs/msg/MarkerArray``: one per accepted row of
  ``loop_closures.csv`` — a line between the two anchors' final estimates, blue for a true
  inlier, red for a false one, half transparent when GNC rejected it;
- ``/packets`` ``cslam_sim_msgs/msg/Packet`` (``PACKET_MSG``, our own type): one per
  ``packets.csv`` row, stamped at ``t_tx_s``.
"""

from __future__ import annotations

import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.replay import message_events, read_run_scenario, stored_products

PACKET_TYPE = "cslam_sim_msgs/msg/Packet"
PACKET_MSG = """\
# One row of packets.csv: a frame (or a whole message that never reached the air) and its fate.
std_msgs/Header header      # stamp = t_tx_s (simulated time), frame_id = "map"
float64 t_tx_s              # transmission start (or offer time for map_loss, end time for pending)
float64 t_rx_s              # reception time; NaN when not received
string src                  # sending vehicle
string dst                  # intended receiver
uint32 msg_id               # message id (unique in the run)
int32 frame_idx             # fragment index in the message; -1 for a message row
string kind                 # data | control
uint32 bytes                # whole frame on air (header + payload); a message row: its payload
float64 range_m             # 3-D distance at t_tx_s
bool delivered
string cause                # ok loss out_of_range collision half_duplex crc queue_drop map_loss pending
string product              # product kind of the message (e.g. bathy); empty for control frames
int32 index                 # product index; -1 when none
"""
TOPICS = (
    ("/<vehicle>/pose/true", "geometry_msgs/msg/PoseStamped", "map", "trajectories.csv rows"),
    ("/<vehicle>/pose/dr", "geometry_msgs/msg/PoseStamped", "map", "trajectories.csv rows"),
    ("/<vehicle>/pose/estimate", "geometry_msgs/msg/PoseStamped", "map", "trajectories.csv rows with an estimate"),
    ("/<vehicle>/online_estimate", "nav_msgs/msg/Path", "map", "distinct t_s of the vehicle in estimates.csv"),
    ("/tf", "tf2_msgs/msg/TFMessage", "map → <vehicle>/{true,dr,estimate}", "trajectories.csv rows"),
    ("/server_map", "sensor_msgs/msg/PointCloud2", "map", "grids in map.sqlite"),
    ("/loop_closures", "visualization_msgs/msg/MarkerArray", "map", "accepted rows of loop_closures.csv"),
    ("/packets", PACKET_TYPE, "map", "packets.csv rows"),
)
"""``(topic, type, frame, one message per ...)`` — the table of docs/outputs.md."""


def _stamp(types, t_s: float):  # noqa: ANN001, ANN202 - rosbags' generated classes
    ns = round(float(t_s) * 1e9)
    return types["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _ns(t_s: float) -> int:
    return round(float(t_s) * 1e9)


def _typestore():  # noqa: ANN202
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(PACKET_MSG, PACKET_TYPE))
    return store


def _pose(T, x: float, y: float, yaw: float, z: float = 0.0):  # noqa: ANN001, ANN202
    return T["geometry_msgs/msg/Pose"](
        position=T["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z)),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0)))


def export_bag(run_dir: str | Path, out: str | Path) -> dict[str, int]:
    """Write the run folder ``run_dir`` as one MCAP file ``out``; returns the message count
    per topic. ``ConfigError`` (exit 2) when ``run_dir`` is not a finished run or ``out``
    cannot be written."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    run_dir, out = Path(run_dir), Path(out)
    if not run_dir.is_dir() or not (run_dir / "run.json").is_file():
        raise ConfigError(str(run_dir), "is not a run folder (no run.json); give a folder written by cslam-sim run")
    scenario = read_run_scenario(run_dir)
    for name in ("trajectories.csv", "packets.csv", "loop_closures.csv"):
        if not (run_dir / name).is_file():
            raise ConfigError(str(run_dir / name), "missing: not a complete run folder")
    if out.exists() and out.is_dir():
        raise ConfigError(str(out), "is a folder; give the .mcap file to write")
    store = _typestore()
    counts: dict[str, int] = {}
    with tempfile.TemporaryDirectory(dir=out.parent if out.parent.is_dir() else None) as tmp:
        bag = Path(tmp) / "bag"
        writer = Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        try:
            _write_all(writer, store, run_dir, scenario, counts)
        finally:
            writer.close()
        try:
            shutil.move(str(bag / "bag.mcap"), str(out))
        except OSError as exc:
            raise ConfigError(str(out), f"cannot be written ({exc.strerror or exc})") from None
    return counts


class _Topics:
    """Connections by topic, created on first use, counting messages."""

    def __init__(self, writer, store, counts: dict[str, int]) -> None:  # noqa: ANN001
        self.writer, self.store, self.counts, self.conns = writer, store, counts, {}

    def write(self, topic: str, msgtype: str, t_s: float, msg) -> None:  # noqa: ANN001
        conn = self.conns.get(topic)
        if conn is None:
            conn = self.conns[topic] = self.writer.add_connection(topic, msgtype, typestore=self.store)
        self.writer.write(conn, _ns(t_s), bytes(self.store.serialize_cdr(msg, msgtype)))
        self.counts[topic] = self.counts.get(topic, 0) + 1


def _write_all(writer, store, run_dir: Path, scenario: dict, counts: dict[str, int]) -> None:  # noqa: ANN001
    T = store.types
    topics = _Topics(writer, store, counts)
    traj = pd.read_csv(run_dir / "trajectories.csv")
    header = T["std_msgs/msg/Header"]
    for v, g in traj.groupby("vehicle", sort=False):
        cols = {k: g[c].to_numpy(float) for k, c in (
            ("t", "t_s"), ("xt", "x_true_m"), ("yt", "y_true_m"), ("at", "yaw_true_rad"), ("xd", "x_dr_m"),
            ("yd", "y_dr_m"), ("ad", "yaw_dr_rad"), ("xe", "x_est_m"), ("ye", "y_est_m"), ("ae", "yaw_est_rad"))}
        for i in range(len(g)):
            t = cols["t"][i]
            h = header(stamp=_stamp(T, t), frame_id="map")
            tfs = []
            for name, (x, y, a) in (("true", ("xt", "yt", "at")), ("dr", ("xd", "yd", "ad")),
                                    ("estimate", ("xe", "ye", "ae"))):
                px, py, pa = cols[x][i], cols[y][i], cols[a][i]
                if not (np.isfinite(px) and np.isfinite(py) and np.isfinite(pa)):
                    continue
                pose = _pose(T, px, py, pa)
                topics.write(f"/{v}/pose/{name}", "geometry_msgs/msg/PoseStamped", t,
                             T["geometry_msgs/msg/PoseStamped"](header=h, pose=pose))
                tfs.append(T["geometry_msgs/msg/TransformStamped"](
                    header=h, child_frame_id=f"{v}/{name}",
                    transform=T["geometry_msgs/msg/Transform"](
                        translation=T["geometry_msgs/msg/Vector3"](x=pose.position.x, y=pose.position.y, z=0.0),
                        rotation=pose.orientation)))
            topics.write("/tf", "tf2_msgs/msg/TFMessage", t, T["tf2_msgs/msg/TFMessage"](transforms=tfs))
    stored = stored_products(run_dir)
    _write_online(topics, T, run_dir, stored)
    _write_server_map(topics, T, run_dir, scenario, stored)
    _write_closures(topics, T, run_dir, stored)
    _write_packets(topics, T, run_dir)


def _write_online(topics: _Topics, T, run_dir: Path, stored: list) -> None:  # noqa: ANN001
    path = run_dir / "estimates.csv"
    if not path.is_file():
        return
    est = pd.read_csv(path)
    t_anchor = {(sm.vehicle, sm.product, int(sm.idx)): float(sm.t_anchor_s) for sm in stored}
    known: dict[str, dict[tuple, tuple]] = {}
    for (t, v), g in est.groupby(["t_s", "vehicle"], sort=True):
        mine = known.setdefault(v, {})
        for r in g.itertuples(index=False):
            mine[(r.product, int(r.index))] = (float(r.x_m), float(r.y_m), float(r.yaw_rad))
        poses = []
        for (product, idx), (x, y, a) in sorted(mine.items(), key=lambda kv: t_anchor.get((v, *kv[0]), t)):
            stamp = _stamp(T, t_anchor.get((v, product, idx), t))
            poses.append(T["geometry_msgs/msg/PoseStamped"](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="map"),
                                                           pose=_pose(T, x, y, a)))
        msg = T["nav_msgs/msg/Path"](header=T["std_msgs/msg/Header"](stamp=_stamp(T, t), frame_id="map"), poses=poses)
        topics.write(f"/{v}/online_estimate", "nav_msgs/msg/Path", float(t), msg)


def _write_server_map(topics: _Topics, T, run_dir: Path, scenario: dict, stored: list) -> None:  # noqa: ANN001
    from cslam_sim.core import se2

    packets = pd.read_csv(run_dir / "packets.csv")
    messages = message_events(packets, scenario)
    server = scenario.get("server", {}).get("vehicle")
    got = messages[messages["delivered"].astype(bool) & (messages["dst"] == server)]
    t_got = {(r.src, str(r.product), int(r.index)): float(r.t_delivered_s) for r in got.itertuples()
             if isinstance(r.product, str)}
    half_s = float(scenario.get("submaps", {}).get("pings", 300)) / 2.0
    PF = T["sensor_msgs/msg/PointField"]
    fields = [PF(name=n, offset=4 * k, datatype=PF.FLOAT32, count=1) for k, n in enumerate("xyz")]
    for sm in sorted(stored, key=lambda s: (s.vehicle, s.idx)):
        if sm.grid is None or not sm.has_depth_grid:
            continue
        g = sm.grid
        i, j = np.nonzero(np.isfinite(g.z))
        pts = np.column_stack([g.x0 + (j + 0.5) * g.resolution_m, g.y0 + (i + 0.5) * g.resolution_m])
        corr = se2.compose(np.asarray(sm.anchor, float), se2.inverse(np.asarray(sm.anchor_dr, float)))
        xy = se2.transform_points(corr, pts)
        cloud = np.column_stack([xy, -np.asarray(g.z, float)[i, j]]).astype("<f4")
        t = t_got.get((sm.vehicle, sm.product, int(sm.idx)), float(sm.t_anchor_s) + half_s)
        msg = T["sensor_msgs/msg/PointCloud2"](
            header=T["std_msgs/msg/Header"](stamp=_stamp(T, t), frame_id="map"), height=1, width=len(cloud),
            fields=fields, is_bigendian=False, point_step=12, row_step=12 * len(cloud),
            data=np.frombuffer(cloud.tobytes(), dtype=np.uint8), is_dense=True)
        topics.write("/server_map", "sensor_msgs/msg/PointCloud2", t, msg)


def _write_closures(topics: _Topics, T, run_dir: Path, stored: list) -> None:  # noqa: ANN001
    lc = pd.read_csv(run_dir / "loop_closures.csv")
    anchor = {(sm.vehicle, int(sm.idx)): np.asarray(sm.anchor, float) for sm in stored if sm.product == "bathy"}
    acc = lc[lc["accepted"].astype(bool)]
    for n, r in enumerate(acc.itertuples(index=False)):
        a, b = anchor.get((r.vehicle_a, int(r.submap_a))), anchor.get((r.vehicle_b, int(r.submap_b)))
        pts = [] if a is None or b is None else [T["geometry_msgs/msg/Point"](x=float(p[0]), y=float(p[1]), z=0.0)
                                                 for p in (a, b)]
        rejected = pd.notna(r.gnc_weight) and r.gnc_weight < 0.5
        color = T["std_msgs/msg/ColorRGBA"](r=0.0 if r.true_inlier else 0.85, g=0.2, b=0.6 if r.true_inlier else 0.15,
                                            a=0.4 if rejected else 1.0)
        h = T["std_msgs/msg/Header"](stamp=_stamp(T, r.t_s), frame_id="map")
        marker = T["visualization_msgs/msg/Marker"](
            header=h, ns=f"{r.kind}{'/gnc_rejected' if rejected else ''}", id=n, type=5, action=0,
            pose=_pose(T, 0.0, 0.0, 0.0), scale=T["geometry_msgs/msg/Vector3"](x=2.0, y=0.0, z=0.0), color=color,
            lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False, points=pts,
            colors=[], texture_resource="", texture=T["sensor_msgs/msg/CompressedImage"](
                header=h, format="", data=np.zeros(0, dtype=np.uint8)),
            uv_coordinates=[], text=f"{r.vehicle_a}:{int(r.submap_a)} - {r.vehicle_b}:{int(r.submap_b)}",
            mesh_resource="", mesh_file=T["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, dtype=np.uint8)),
            mesh_use_embedded_materials=False)
        topics.write("/loop_closures", "visualization_msgs/msg/MarkerArray", float(r.t_s),
                     T["visualization_msgs/msg/MarkerArray"](markers=[marker]))


def _write_packets(topics: _Topics, T, run_dir: Path) -> None:  # noqa: ANN001
    p = pd.read_csv(run_dir / "packets.csv")
    P = T[PACKET_TYPE]
    for r in p.itertuples(index=False):
        t = float(r.t_tx_s)
        topics.write("/packets", PACKET_TYPE, t, P(
            header=T["std_msgs/msg/Header"](stamp=_stamp(T, t), frame_id="map"), t_tx_s=t,
            t_rx_s=float(r.t_rx_s) if pd.notna(r.t_rx_s) else math.nan, src=str(r.src), dst=str(r.dst),
            msg_id=int(r.msg_id), frame_idx=int(r.frame_idx) if pd.notna(r.frame_idx) else -1, kind=str(r.kind),
            bytes=int(r.bytes), range_m=float(r.range_m), delivered=bool(r.delivered), cause=str(r.cause),
            product=r.product if isinstance(r.product, str) else "", index=int(r.index) if pd.notna(r.index) else -1))

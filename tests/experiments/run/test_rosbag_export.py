"""``cslam-sim export-bag``: the MCAP file reads back with two independent readers — the
writing library's (rosbags) and mcap + mcap-ros2-support — with one message per source row
on every topic, final-estimate poses equal to trajectories.csv, packets equal to
packets.csv; a folder that is not a run exits 2 naming it."""

from __future__ import annotations

import csv
import math
import sqlite3
from collections import Counter, defaultdict
from pathlib import Path

import pytest

from cslam_sim.cli import main

pytest.importorskip("rosbags")


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def bag(protocol_run, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("bag") / "run.mcap"
    assert main(["export-bag", str(protocol_run), "--out", str(out)]) == 0
    return out


def _expected_counts(run: Path) -> dict[str, int]:
    """Each topic's message count from the run's files, counted here."""
    want: Counter = Counter()
    for r in _rows(run / "trajectories.csv"):
        v = r["vehicle"]
        want[f"/{v}/pose/true"] += 1
        want[f"/{v}/pose/dr"] += 1
        want[f"/{v}/pose/estimate"] += r["x_est_m"] != ""
        want["/tf"] += 1
    optimisations = {(r["vehicle"], r["t_s"]) for r in _rows(run / "estimates.csv")}
    for v, _t in optimisations:
        want[f"/{v}/online_estimate"] += 1
    with sqlite3.connect(run / "map.sqlite") as db:
        want["/server_map"] = db.execute("SELECT COUNT(*) FROM submaps WHERE grid_z IS NOT NULL").fetchone()[0]
    want["/loop_closures"] = sum(r["accepted"] == "true" for r in _rows(run / "loop_closures.csv"))
    want["/packets"] = len(_rows(run / "packets.csv"))
    return {k: v for k, v in want.items() if v}


def _yaw(q) -> float:  # noqa: ANN001
    return 2.0 * math.atan2(q.z, q.w)


def _check_messages(messages: dict[str, list], run: Path) -> None:
    """Final estimates and packets equal their CSV rows; stamps are simulated time."""
    est = defaultdict(list)
    for r in _rows(run / "trajectories.csv"):
        if r["x_est_m"]:
            est[r["vehicle"]].append(r)
    for v, rows in est.items():
        msgs = messages[f"/{v}/pose/estimate"]
        assert len(msgs) == len(rows)
        for (t_ns, m), r in zip(msgs, rows):
            assert t_ns == round(float(r["t_s"]) * 1e9)
            assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t_ns and m.header.frame_id == "map"
            assert (m.pose.position.x, m.pose.position.y) == (float(r["x_est_m"]), float(r["y_est_m"]))
            d = _yaw(m.pose.orientation) - float(r["yaw_est_rad"])
            assert abs(math.atan2(math.sin(d), math.cos(d))) < 1e-12
    for (_t, m), r in zip(messages["/packets"], _rows(run / "packets.csv"), strict=True):
        assert (m.src, m.dst, m.msg_id, m.bytes, m.cause, m.delivered) == \
            (r["src"], r["dst"], int(r["msg_id"]), int(r["bytes"]), r["cause"], r["delivered"] == "true")
        assert m.t_tx_s == float(r["t_tx_s"]) and (math.isnan(m.t_rx_s) if r["t_rx_s"] == "" else
                                                  m.t_rx_s == float(r["t_rx_s"]))
    cloud = messages["/server_map"][0][1]
    assert cloud.width > 0 and cloud.point_step == 12 and [f.name for f in cloud.fields] == ["x", "y", "z"]


def test_rosbags_reads_every_topic_back(bag, protocol_run):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from cslam_sim.experiments.run.rosbag_export import PACKET_MSG, PACKET_TYPE

    store = get_typestore(Stores.ROS2_HUMBLE)
    store.register(get_types_from_msg(PACKET_MSG, PACKET_TYPE))
    messages: dict[str, list] = defaultdict(list)
    with Reader(bag) as reader:
        for conn, t_ns, raw in reader.messages():
            messages[conn.topic].append((t_ns, store.deserialize_cdr(raw, conn.msgtype)))
        types = {c.topic: c.msgtype for c in reader.connections}
    assert {k: len(v) for k, v in messages.items()} == _expected_counts(protocol_run)
    assert types["/packets"] == PACKET_TYPE and types["/tf"] == "tf2_msgs/msg/TFMessage"
    _check_messages(messages, protocol_run)


def test_mcap_ros2_reads_every_topic_back(bag, protocol_run):
    """A reader that shares no code with the writer: it decodes with the message
    definitions stored in the file."""
    mcap_reader = pytest.importorskip("mcap.reader")
    decoder = pytest.importorskip("mcap_ros2.decoder")
    messages: dict[str, list] = defaultdict(list)
    with open(bag, "rb") as fh:
        reader = mcap_reader.make_reader(fh, decoder_factories=[decoder.DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            messages[channel.topic].append((message.log_time, decoded))
    assert {k: len(v) for k, v in messages.items()} == _expected_counts(protocol_run)
    _check_messages(messages, protocol_run)
    marker = messages["/loop_closures"][0][1].markers[0]
    assert marker.type == 5 and len(marker.points) == 2  # a line between the two anchors


def test_export_bag_on_a_folder_that_is_not_a_run_exits_2_naming_it(tmp_path, capsys):
    (tmp_path / "notes").mkdir()
    assert main(["export-bag", str(tmp_path / "notes"), "--out", str(tmp_path / "x.mcap")]) == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "notes") in err and not (tmp_path / "x.mcap").exists()

"""Exact timing, propagation, the ideal channel and the packets.csv contract."""

import csv
import math

import numpy as np
import pytest

from cslam_sim.comms import CommsConfig, Network, frame_airtime_s
from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.link import LINK_HEADER_BYTES
from cslam_sim.comms.trace import CAUSES
from cslam_sim.io.tables import PACKET_COLUMNS as COLUMNS

PERFECT = {"channel": {"kind": "protocol", "p_detection": 1.0, "p_decoding": 1.0}}
PAPER_LINK = {"a": (0.0, 0.0, -500.0), "b": (7000.0, 0.0, -500.0)}


def test_frame_airtime_formula():
    cfg = CommsConfig().modem
    # A 64-byte frame (8-byte header + 56-byte payload) at 200 bps with 0.2 s preamble.
    assert frame_airtime_s(56, cfg) == pytest.approx(2.76, abs=1e-12)
    assert frame_airtime_s(0, cfg.control) == pytest.approx(0.2 + 64 / 200)


def test_single_link_delivery_time_is_exact():
    """64-byte frame on air 2.76 s, 7 km at 1500 m/s adds 4.667 s."""
    env, net = build_network(PERFECT, PAPER_LINK)
    got = []
    net.subscribe("b", got.append)
    payload = bytes(range(64 - 8 - LINK_HEADER_BYTES))
    net.send("a", "b", payload)
    env.run(until=100)
    assert len(got) == 1 and got[0].payload == payload
    assert got[0].t_delivered_s == pytest.approx(2.76 + 7000.0 / 1500.0, abs=1e-9)
    (row,) = net.packet_rows()
    assert row["bytes"] == 64 and row["range_m"] == pytest.approx(7000.0)
    assert row["t_rx_s"] - row["t_tx_s"] == pytest.approx(7.426667, abs=1e-6)


def test_two_frames_back_to_back_and_control_kind():
    env, net = build_network({**PERFECT, "mac": {"kind": "aloha"}}, PAPER_LINK)
    got = []
    net.subscribe("b", got.append)
    chunk = 512 - 8 - LINK_HEADER_BYTES
    net.send("a", "b", bytes(chunk + 10))
    env.run(until=100)
    t1 = frame_airtime_s(chunk + LINK_HEADER_BYTES, net.cfg.modem)
    t2 = frame_airtime_s(10 + LINK_HEADER_BYTES, net.cfg.modem)
    assert got[0].t_delivered_s == pytest.approx(t1 + t2 + 7000 / 1500)


def test_moving_receiver_uses_arrival_time_range():
    """Receiver receding at v: delay d solves c d = R0 + v (t + d)."""
    c, v, r0 = 1500.0, 5.0, 3000.0

    def pos(node, t):
        return np.array([0.0, 0.0, -10.0]) if node == "a" else np.array([r0 + v * t, 0.0, -10.0])

    env, net = build_network(PERFECT, pos, nodes=["a", "b"])
    got = []
    net.subscribe("b", got.append)
    net.send("a", "b", b"x" * 20)
    env.run(until=100)
    air = frame_airtime_s(20 + LINK_HEADER_BYTES, net.cfg.modem)
    assert got[0].t_delivered_s == pytest.approx(r0 / (c - v) + air, abs=1e-7)
    assert net.packet_rows()[0]["range_m"] == pytest.approx(r0)  # contract: range at t_tx


def test_mackenzie_sound_speed_sets_delay():
    cfg = {"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1,
                       "sound_speed": {"kind": "mackenzie", "temperature_c": 10, "salinity_ppt": 35,
                                       "depth_m": 1000}}}
    env, net = build_network(cfg, PAPER_LINK)
    got = []
    net.subscribe("b", got.append)
    net.send("a", "b", bytes(48))
    env.run(until=100)
    assert got[0].t_delivered_s == pytest.approx(2.76 + 7000.0 / 1506.26, abs=1e-4)


def test_ideal_channel_delivers_at_send_time_in_order():
    env, net = build_network({"channel": {"kind": "ideal"}}, {**PAPER_LINK, "c": (1e6, 0, 0)})
    got = []
    net.subscribe("b", got.append)
    net.subscribe("c", got.append)

    def proc():
        yield env.timeout(5.0)
        net.send("a", "b", b"first" * 1000)
        net.send("a", None, b"second")

    env.process(proc())
    env.run(until=10)
    assert [(d.dst, d.payload[:5], d.t_delivered_s) for d in got] == [
        ("b", b"first", 5.0), ("b", b"secon", 5.0), ("c", b"secon", 5.0)]
    s = net.summary()
    assert s["offered"] == 3 and s["delivered"] == 3 and s["lost"] == 0 and s["latency_s"] == 0.0


def test_out_of_range_and_detected_zone():
    nodes = {"a": (0, 0, 0), "near": (1000, 0, 0), "mid": (8500, 0, 0), "far": (20000, 0, 0)}
    env, net = build_network({**PERFECT, "mac": {"kind": "aloha"}}, nodes)
    net.send("a", None, b"hello")
    env.run(until=100)
    causes = {r["dst"]: r["cause"] for r in net.packet_rows()}
    assert causes == {"near": "ok", "mid": "out_of_range", "far": "out_of_range"}
    # The mid node (Rc < R <= Rd) senses the frame: receive energy, carrier sense.
    assert net.medium.rx_intervals["mid"] and not net.medium.rx_intervals["far"]


def test_packet_rows_and_csv_follow_contract(tmp_path):
    env, net = build_network({}, {"a": (0, 0, 0), "b": (2000, 0, 0), "c": (0, 3000, 0)}, seed=3)
    for i in range(20):
        net.send("a" if i % 2 else "b", None if i % 3 == 0 else "c", bytes(100 + 37 * i),
                 tag=("bathy", i) if i % 4 else None)
    env.run(until=5000)
    rows = net.packet_rows()
    assert rows and all(tuple(r) == COLUMNS for r in rows)
    assert all(r["cause"] in CAUSES and r["kind"] in ("data", "control") for r in rows)
    assert all(r["delivered"] == (r["cause"] == "ok") for r in rows)
    assert all((r["t_rx_s"] is None) != r["delivered"] for r in rows)
    assert [r["t_tx_s"] for r in rows] == sorted(r["t_tx_s"] for r in rows)
    # a data frame names the product and index of the message it belongs to (none untagged)
    for r in rows:
        tagged = r["kind"] == "data" and r["msg_id"] % 4 != 0
        assert (r["product"], r["index"]) == (("bathy", r["msg_id"]) if tagged else (None, None))
    path = tmp_path / "packets.csv"
    net.write_packets_csv(path)
    with open(path) as fh:
        read = list(csv.DictReader(fh))
    assert list(read[0]) == list(COLUMNS) and len(read) == len(rows)
    assert {r["delivered"] for r in read} <= {"true", "false"}
    s = net.summary()
    for key in ("offered", "delivered", "lost", "bytes_delivered", "latency_s", "frames_sent",
                "frames_delivered", "energy_j"):
        assert key in s
    assert s["frames_delivered"] == sum(r["delivered"] for r in rows)
    assert s["offered"] == s["delivered"] + s["lost"]
    assert s["energy_j"] > 0 and math.isfinite(s["energy_j"])


def test_every_offered_message_has_a_row():
    """Messages dropped by ``map_loss`` and messages pending at the end get one row per
    receiver (``frame_idx`` empty, ``bytes`` = payload), so packets.csv accounts for every
    offered (message, receiver) pair; the summary's frame counts do not include them."""
    env, net = build_network({"map_loss": 0.5}, {"a": (0, 0, 0), "b": (2000, 0, 0), "c": (0, 3000, 0)}, seed=5)
    for i in range(12):
        net.send("a" if i % 2 else "b", "c", bytes(200 + i), droppable_map=True, tag=("bathy", i))
    env.run(until=60.0)  # a 200 bps modem sends about four 200-byte messages in a minute
    rows = net.packet_rows()
    s = net.summary()
    pairs = {(r["msg_id"], r["dst"]) for r in rows if r["src"] == ("a" if r["msg_id"] % 2 else "b")}
    assert len(pairs) == s["offered"] == 12
    lost = [r for r in rows if r["cause"] == "map_loss"]
    pending = [r for r in rows if r["cause"] == "pending"]
    assert len(lost) == s["map_dropped"] > 0 and pending
    for r in lost + pending:
        assert r["frame_idx"] is None and r["t_rx_s"] is None and not r["delivered"]
        assert r["bytes"] == 200 + r["msg_id"] and (r["product"], r["index"]) == ("bathy", r["msg_id"])
    assert all(r["t_tx_s"] == 60.0 for r in pending)
    assert sum(s["frame_causes"].values()) == len(rows) - len(lost) - len(pending)


def _run(seed):
    env, net = build_network({}, {"a": (0, 0, 0), "b": (2000, 0, 0), "c": (0, 3000, 0)}, seed=seed)
    rng = np.random.default_rng(99)
    for i in range(30):
        net.send(["a", "b", "c"][i % 3], None, rng.bytes(int(rng.integers(10, 900))))
    env.run(until=20000)
    return net.packet_rows(), net.summary()


def test_same_seed_is_bit_identical_and_seed_matters():
    a, b, c = _run(1), _run(1), _run(2)
    assert a == b
    assert a[0] != c[0]


def test_delivered_payload_is_exactly_what_was_sent():
    env, net = build_network({"link": {"mode": "arq", "max_retries": 8}}, PAPER_LINK, seed=4)
    got = []
    net.subscribe("b", got.append)
    sent = {}
    rng = np.random.default_rng(0)
    for _ in range(10):
        p = rng.bytes(int(rng.integers(1, 1800)))
        sent[net.send("a", "b", p)] = p
    env.run(until=1e5)
    assert got and all(d.payload == sent[d.msg_id] for d in got)


def test_moving_vehicles_future_queries_are_bounded_and_summary_is_json():
    """position_fn is asked about t + delay at most (delay <= range / c) ahead of now."""
    import json

    asked = []

    def pos(node, t):
        asked.append(t - env.now)
        k = {"auv1": 0.0, "auv2": 1.0, "server": 2.0}[node]
        return np.array([1500.0 * k + 1.5 * t, 300.0 * math.sin(t / 200.0 + k), -100.0 * (k + 1)])

    cfg = CommsConfig.model_validate({"link": {"mode": "arq"}})
    import simpy

    from cslam_sim.core.rng import RngStreams

    env = simpy.Environment()
    net = Network(env, cfg, ["auv1", "auv2", "server"], pos, RngStreams(5).get)

    def client(name):
        for _ in range(10):
            yield env.timeout(300.0)
            net.send(name, "server", bytes(900), droppable_map=True)

    env.process(client("auv1"))
    env.process(client("auv2"))
    env.run(until=4000)
    assert max(asked) <= 3100.0 / 1500.0 + 1e-6 and min(asked) >= 0.0
    s = net.summary()
    assert s["delivered"] > 0
    json.dumps(s, allow_nan=False)

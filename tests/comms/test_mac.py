"""MAC oracles: pure ALOHA throughput, TDMA without collisions, CSMA, half-duplex."""

import math

import numpy as np
import pytest

from cslam_sim.comms import frame_airtime_s
from cslam_sim.comms.helpers import build_network, poisson_source, star_throughput
from cslam_sim.core.rng import RngStreams

N_SENDERS = 40
PAYLOAD = 48  # 8 link + 48 + 8 modem header = 64-byte frames: 2.76 s at 200 bps


def _aloha_throughput(load_g: float, frames: int = 20_000, seed: int = 1) -> tuple[float, int]:
    """S at the sink for N_SENDERS Poisson senders with aggregate load G (frames per frame time)."""
    return star_throughput("aloha", load_g, frames, senders=N_SENDERS, payload_bytes=PAYLOAD, seed=seed,
                           queue_limit_frames=1000, drain_s=100.0, stream_prefix="test")


@pytest.mark.parametrize("load_g", [0.25, 0.5, 1.0])
def test_pure_aloha_throughput_matches_g_exp_minus_2g(load_g):
    thr, sent = _aloha_throughput(load_g)
    assert sent >= 19_000  # ~20,000 frames offered (Poisson count)
    assert thr == pytest.approx(load_g * math.exp(-2 * load_g), rel=0.10)
    if load_g == 0.5:
        assert thr == pytest.approx(0.184, rel=0.10)


def _busy_broadcast(mac: str, seed: int = 3, n: int = 8, until_s: float = 20000.0):
    rng = np.random.default_rng(seed)
    nodes = {f"n{i}": (*rng.uniform(0, 3500, 2), -100.0) for i in range(n)}
    cfg = {"mac": {"kind": mac}, "modem": {"queue_limit_frames": 10000},
           "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}
    env, net = build_network(cfg, nodes, seed=seed)
    streams = RngStreams(seed)
    for name in nodes:
        env.process(poisson_source(env, net, name, None, 1 / 120.0, 300, streams.get(f"t/{name}"), until_s))
    env.run(until=until_s * 3)
    return net


def test_tdma_never_collides_and_delivers_everything():
    net = _busy_broadcast("tdma")
    s = net.summary()
    c = s["frame_causes"]
    assert c["collision"] == 0 and c["half_duplex"] == 0 and c["queue_drop"] == 0
    assert c["ok"] > 1000 and s["lost"] == 0
    # Slots: each node starts frames only at its own slot starts.
    mac = net.macs["n3"]
    starts = sorted({r["t_tx_s"] for r in net.packet_rows() if r["src"] == "n3"})
    phase = [((t - mac.offset_s) / mac.cycle_s) % 1.0 for t in starts]
    assert max(min(p, 1 - p) for p in phase) < 1e-6
    assert mac.guard_s == pytest.approx(10000.0 / 1500.0)


def test_same_traffic_collides_with_aloha_and_less_with_csma():
    a = _busy_broadcast("aloha").summary()["frame_causes"]
    c = _busy_broadcast("csma").summary()["frame_causes"]
    assert a["collision"] + a["half_duplex"] > 100
    assert c["collision"] + c["half_duplex"] < 0.5 * (a["collision"] + a["half_duplex"])


def test_half_duplex_node_never_decodes_while_transmitting():
    nodes = {"a": (0, 0, 0), "b": (1500, 0, 0)}
    cfg = {"mac": {"kind": "aloha"}, "modem": {"queue_limit_frames": 10000},
           "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}
    env, net = build_network(cfg, nodes, seed=2)
    streams = RngStreams(2)
    for src, dst in (("a", "b"), ("b", "a")):
        env.process(poisson_source(env, net, src, dst, 1 / 8.0, 40, streams.get(f"hd/{src}"), 20000.0))
    env.run(until=30000)
    rows = net.packet_rows()
    air = {r["src"]: [] for r in rows}
    for r in rows:
        air[r["src"]].append((r["t_tx_s"], r["t_tx_s"] + frame_airtime_s(r["bytes"] - 8, net.cfg.modem)))
    decoded = [r for r in rows if r["delivered"]]
    assert decoded and sum(r["cause"] == "half_duplex" for r in rows) > 100
    for r in decoded:
        end = r["t_rx_s"]
        start = end - frame_airtime_s(r["bytes"] - 8, net.cfg.modem)
        for s, e in air[r["dst"]]:
            assert not (s < end - 1e-9 and start + 1e-9 < e), "decoded a frame while transmitting"


def test_csma_defers_until_the_sensed_frame_ends():
    """b is offered a frame while a's frame is arriving: it waits, no collision at rx."""
    nodes = {"a": (0, 0, 0), "b": (1500, 0, 0), "rx": (750, 1000, 0)}
    env, net = build_network({"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1},
                              "mac": {"kind": "csma", "initial_backoff_max_s": 0}}, nodes)
    air = frame_airtime_s(48 + 8, net.cfg.modem)

    def offer_b():
        yield env.timeout(2.0)  # a's frame reached b at 1.0 s and is still arriving
        net.send("b", "rx", bytes(48))

    net.send("a", "rx", bytes(48))
    env.process(offer_b())
    env.run(until=100)
    rows = {r["src"]: r for r in net.packet_rows()}
    assert rows["a"]["cause"] == rows["b"]["cause"] == "ok"
    t_b = rows["b"]["t_tx_s"]
    lo = 1.0 + air + net.cfg.mac.backoff_min_s
    assert lo - 1e-9 <= t_b <= 1.0 + air + net.cfg.mac.backoff_max_s
    assert net.macs["b"].busy_senses == 1


def test_csma_initial_backoff_separates_simultaneous_senders():
    """Two nodes ready at the same instant: with plain CSMA both sense idle and collide at
    the receiver; the random initial backoff lets the later one hear the first and defer."""
    nodes = {"a": (0, 0, 0), "b": (300, 0, 0), "rx": (2000, 1500, 0)}
    causes = {}
    for wait in (0.0, 20.0):
        outcomes = []
        for seed in range(20):
            env, net = build_network({"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1},
                                      "mac": {"kind": "csma", "initial_backoff_max_s": wait}}, nodes, seed=seed)
            net.send("a", "rx", bytes(300))
            net.send("b", "rx", bytes(300))
            env.run(until=400)
            outcomes += [r["cause"] for r in net.packet_rows()]
        causes[wait] = outcomes.count("ok") / len(outcomes)
    assert causes[0.0] == 0.0
    assert causes[20.0] > 0.7


def test_broadcast_reaches_every_node_and_is_flagged():
    nodes = {"a": (0, 0, 0), "b": (1000, 0, 0), "c": (0, 2000, 0), "d": (3000, 3000, 0)}
    env, net = build_network({"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}, nodes)
    got = []
    for n in "bcd":
        net.subscribe(n, got.append)
    net.send("a", None, b"hello all" * 100)
    env.run(until=200)
    assert sorted(d.dst for d in got) == ["b", "c", "d"] and all(d.broadcast for d in got)
    assert net.summary()["offered"] == 3 and net.summary()["frames_sent"] == 2


def test_energy_split_of_one_frame():
    env, net = build_network({"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}},
                             {"a": (0, 0, 0), "b": (1500, 0, 0)})
    net.send("a", "b", bytes(48))
    env.run(until=100)
    s = net.summary()
    air = 2.76
    ea, eb = s["energy_by_node"]["a"], s["energy_by_node"]["b"]
    assert ea["tx_j"] == pytest.approx(20.0 * air) and ea["rx_j"] == 0.0
    assert eb["rx_j"] == pytest.approx(1.0 * air) and eb["tx_j"] == 0.0
    assert ea["idle_j"] == pytest.approx(0.1 * (100 - air))
    assert s["energy_j"] == pytest.approx(ea["total_j"] + eb["total_j"])
    assert s["energy_per_delivered_byte_j"] == pytest.approx(s["energy_j"] / 48)
    assert s["utilisation"] == pytest.approx(air / 100)


def test_control_messages_use_control_frames():
    env, net = build_network({"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}},
                             {"a": (0, 0, 0), "b": (1500, 0, 0)})
    got = []
    net.subscribe("b", got.append)
    net.send("a", "b", bytes(100), kind="control")  # 48-byte control payload chunks -> 3 frames
    env.run(until=100)
    rows = net.packet_rows()
    assert [r["kind"] for r in rows] == ["control"] * 3 and max(r["bytes"] for r in rows) <= 64
    assert got[0].payload == bytes(100)

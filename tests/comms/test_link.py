"""Link layer: Reed-Solomon erasure code, ARQ, reassembly, queue bound."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import binom

from cslam_sim.comms import erasure
from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.link import fragment, parity_count, rebuild

PAPER = {"a": (0.0, 0.0, -500.0), "b": (7000.0, 0.0, -500.0)}


def test_gf256_field_axioms_on_the_table():
    a = np.arange(1, 256)
    inv = np.array([erasure.gf_inv(int(x)) for x in a])
    assert np.all(erasure.MUL[a, inv] == 1)
    x, y, z = 0x53, 0xCA, 0x1F
    assert erasure.MUL[x, y ^ z] == erasure.MUL[x, y] ^ erasure.MUL[x, z]
    assert erasure.MUL[2, 0x80] == 0x1D  # x * x^7 = x^8 = x^4 + x^3 + x^2 + 1 mod 0x11D
    assert erasure.MUL[erasure.MUL[x, y], z] == erasure.MUL[x, erasure.MUL[y, z]]


def test_erasure_rebuilds_from_every_k_subset_and_not_from_fewer():
    rng = np.random.default_rng(0)
    k, m, size = 4, 3, 37
    data = [rng.bytes(size) for _ in range(k)]
    frags = data + erasure.encode(data, m)
    for subset in itertools.combinations(range(k + m), k):
        assert erasure.decode({i: frags[i] for i in subset}, k, m) == data
    for subset in itertools.combinations(range(k + m), k - 1):
        with pytest.raises(ValueError):
            erasure.decode({i: frags[i] for i in subset}, k, m)


def test_k_minus_1_fragments_leave_the_message_undetermined():
    """Fewer than k fragments are consistent with two different messages (no decoder can)."""
    k, m = 3, 2
    g = erasure.generator_matrix(k, m)
    rows = g[[0, 3]]  # any k-1 = 2 rows
    # Find a non-zero message in the null space of the two rows: it changes nothing seen.
    found = None
    for v in itertools.product(range(256), repeat=2):
        msg = np.array([v[0], v[1], 1], dtype=np.uint8)[:, None]
        if not np.any(erasure._matmul(rows, msg)):
            found = msg
            break
    assert found is not None


@settings(derandomize=True, deadline=None, max_examples=40)
@given(st.binary(min_size=1, max_size=3000), st.floats(0.0, 1.0), st.data())
def test_fragment_rebuild_roundtrip_with_random_losses(payload, extra, data):
    chunk = 100
    frags, k = fragment(payload, chunk, "erasure", extra)
    n = len(frags)
    assert n == k + parity_count(k, extra) and all(len(f) == chunk for f in frags)
    keep = data.draw(st.lists(st.sampled_from(range(n)), min_size=k, max_size=n, unique=True))
    got = {i: frags[i] for i in keep}
    assert rebuild(got, n, len(payload), chunk, True) == payload
    if k > 1:
        fewer = dict(list(got.items())[: k - 1])
        assert rebuild(fewer, n, len(payload), chunk, True) is None


def _arq_delivery(max_retries, n_msgs, frames_per_msg, seed):
    cfg = {"link": {"mode": "arq", "max_retries": max_retries}, "modem": {"queue_limit_frames": 100000}}
    env, net = build_network(cfg, PAPER, seed=seed)
    chunk = 512 - 16
    for _ in range(n_msgs):
        net.send("a", "b", bytes(frames_per_msg * chunk))
    env.run()
    return net.summary()


def test_arq_with_10_retries_delivers_999_per_mille_on_36_percent_loss():
    s = _arq_delivery(10, 1000, 2, seed=1)
    assert s["frames_delivered"] < 0.7 * s["frames_sent"]  # the channel really loses 36%
    assert s["delivered"] >= 0.999 * s["offered"]
    assert s["arq_retransmissions"] > 0 and s["frame_causes"]["ok"] > 0


def test_arq_with_3_retries_matches_theory():
    """Each fragment gets 1 + R transmissions: P(msg) = (1 - 0.36^(R+1))^n, ACK loss included."""
    n_msgs, frags = 1500, 2
    s = _arq_delivery(3, n_msgs, frags, seed=2)
    p = (1 - 0.36 ** 4) ** frags
    lo, hi = binom.interval(0.999, n_msgs, p)
    assert lo <= s["delivered"] <= hi
    assert s["arq_gave_up"] >= n_msgs - s["delivered"]


def test_no_retries_arq_equals_mode_none():
    s = _arq_delivery(0, 1500, 1, seed=3)
    lo, hi = binom.interval(0.999, 1500, 0.64)
    assert lo <= s["delivered"] <= hi


def test_erasure_mode_over_the_channel_matches_binomial_tail():
    """k = 4, n = 8 at 36% frame loss: P(msg) = P(Binomial(8, 0.64) >= 4)."""
    cfg = {"link": {"mode": "erasure", "extra": 1.0}, "modem": {"queue_limit_frames": 100000}}
    env, net = build_network(cfg, PAPER, seed=4)
    got = []
    net.subscribe("b", got.append)
    rng = np.random.default_rng(1)
    sent = {}
    chunk = 512 - 16
    for _ in range(600):
        p = rng.bytes(4 * chunk - 17)
        sent[net.send("a", "b", p)] = p
    env.run()
    s = net.summary()
    assert s["frames_sent"] == 600 * 8
    p_msg = 1 - binom.cdf(3, 8, 0.64)
    lo, hi = binom.interval(0.999, 600, p_msg)
    assert lo <= s["delivered"] <= hi
    assert all(d.payload == sent[d.msg_id] for d in got)


def test_queue_bound_drops_tail_and_records_rows():
    cfg = {"modem": {"queue_limit_frames": 3}, "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}
    env, net = build_network(cfg, PAPER)
    for _ in range(10):
        net.send("a", "b", bytes(30))
    env.run()
    rows = net.packet_rows()
    drops = [r for r in rows if r["cause"] == "queue_drop"]
    # All ten are offered at t = 0, before the modem takes one: 3 queue, 7 are refused.
    assert len(drops) == 7 and all(r["t_rx_s"] is None for r in drops)
    s = net.summary()
    assert s["delivered"] == 3 and s["queue_drops"] == 7 and s["frame_causes"]["queue_drop"] == 7


def test_drop_head_keeps_the_newest():
    cfg = {"modem": {"queue_limit_frames": 2, "drop_policy": "drop_head"},
           "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}
    env, net = build_network(cfg, PAPER)
    got = []
    net.subscribe("b", got.append)
    ids = []

    def offer():
        ids.append(net.send("a", "b", bytes(20)))
        yield env.timeout(0.1)  # the first frame is on air now
        ids.extend(net.send("a", "b", bytes([i]) * 20) for i in range(1, 6))

    env.process(offer())
    env.run()
    assert [d.msg_id for d in got] == [ids[0], ids[4], ids[5]]


def test_reassembly_timeout_discards_stale_fragments():
    from cslam_sim.comms.link import Reassembler

    r = Reassembler(chunk_bytes=10, timeout_s=100.0)
    assert r.add("a", 7, 0, 2, 0, 20, b"0" * 10, 0.0) == (None, {0})
    msg, held = r.add("a", 7, 1, 2, 0, 20, b"1" * 10, 150.0)
    assert msg is None and held == {1} and r.expired == 1
    msg, _ = r.add("a", 7, 0, 2, 0, 20, b"0" * 10, 160.0)
    assert msg == b"0" * 10 + b"1" * 10


def test_too_large_message_is_refused_before_anything_is_queued():
    _env, net = build_network({}, PAPER)
    with pytest.raises(ValueError, match="fragments"):
        net.send("a", "b", bytes(256 * 496))
    assert net.summary()["offered"] == 0 and not net.modems["a"].queue
    net.send("a", "b", bytes(255 * 496))  # the largest that fits
    assert len(net.modems["a"].queue) == 255


@pytest.mark.parametrize("mode", ["none", "arq"])
def test_a_higher_priority_message_overtakes_queued_data_but_not_its_own_rank(mode) -> None:
    """Five bulk messages (two frames each) are queued; once the first frame is on air two
    priority messages and one more bulk one are offered. On a lossless channel the
    priority messages arrive first, in the order offered — without ARQ their frames go
    ahead of the first bulk message's second frame; under ARQ they wait for the message
    the link is already sending — and the bulk ones keep their order."""
    cfg = {"link": {"mode": mode}, "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1},
           "modem": {"queue_limit_frames": 1000}}
    env, net = build_network(cfg, PAPER)
    got = []
    net.subscribe("b", got.append)
    chunk = 512 - 16
    ids = {}

    def offer():
        ids["bulk"] = [net.send("a", "b", bytes(2 * chunk)) for _ in range(5)]
        yield env.timeout(0.1)
        ids["urgent"] = [net.send("a", "b", bytes(40), priority=1), net.send("a", "b", bytes(60), priority=1)]
        ids["late"] = [net.send("a", "b", bytes(2 * chunk))]

    env.process(offer())
    env.run()
    bulk, urgent, late = ids["bulk"], ids["urgent"], ids["late"]
    expected = [*urgent, *bulk, *late] if mode == "none" else [bulk[0], *urgent, *bulk[1:], *late]
    assert [d.msg_id for d in got] == expected


@pytest.mark.parametrize("max_overtakes", [None, 0, 1, 2])
def test_bounded_overtaking_lets_waiting_messages_take_their_turn(max_overtakes) -> None:
    """Under ARQ, three bulk messages wait behind the one on the link while a stream of six
    priority messages is offered. Strict priority (None) sends every priority message
    before the waiting bulk; with ``max_overtakes`` k each bulk message is passed at most k
    times, then goes (k = 0: first come, first served); the priority messages keep their
    order among themselves and so do the bulk ones."""
    cfg = {"link": {"mode": "arq", "max_overtakes": max_overtakes},
           "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}
    env, net = build_network(cfg, PAPER)
    got = []
    net.subscribe("b", got.append)
    ids = {}

    def offer():
        ids["bulk"] = [net.send("a", "b", bytes(300)) for _ in range(4)]
        yield env.timeout(0.1)
        ids["urgent"] = [net.send("a", "b", bytes(40), priority=1) for _ in range(6)]

    env.process(offer())
    env.run()
    bulk, urgent = ids["bulk"], ids["urgent"]
    order = [d.msg_id for d in got]
    expected = {
        None: [bulk[0], *urgent, *bulk[1:]],
        0: [*bulk, *urgent],
        1: [bulk[0], urgent[0], bulk[1], bulk[2], bulk[3], *urgent[1:]],
        2: [bulk[0], urgent[0], urgent[1], bulk[1], bulk[2], bulk[3], *urgent[2:]],
    }[max_overtakes]
    assert order == expected


def test_priority_zero_keeps_the_order_messages_were_offered() -> None:
    """Without priorities the queue is first in, first out (the behaviour every
    bathymetric scenario keeps)."""
    cfg = {"link": {"mode": "arq"}, "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}
    env, net = build_network(cfg, PAPER)
    got = []
    net.subscribe("b", got.append)
    ids = [net.send("a", "b", bytes(100 + i)) for i in range(6)]
    env.run()
    assert [d.msg_id for d in got] == ids

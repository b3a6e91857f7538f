"""The ``snr`` channel: sonar equation, CRC-caught bit errors, SINR interference."""

import math

import numpy as np
import pytest
from scipy.stats import binom

from cslam_sim.comms import acoustics as ac
from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.modem import build_frame, check_frame
from tests.comms.conftest import PAPER, _sl_for_ebn0

def _snr_cfg(**kw):
    ch = {"kind": "snr", "detection_threshold_db": -10.0}
    ch.update(kw)
    return {"channel": ch, "modem": {"queue_limit_frames": 100000}, "mac": {"kind": "aloha"}}


def test_crc_detects_every_single_bit_flip():
    wire = build_frame(1, 2, "data", bytes(range(100)), 8)
    assert check_frame(wire, 8) == bytes(range(100))
    for bit in range(0, 8 * len(wire), 7):
        bad = bytearray(wire)
        bad[bit // 8] ^= 1 << (bit % 8)
        assert check_frame(bytes(bad), 8) is None


def test_snr_channel_frame_error_rate_matches_per_of_ber():
    ebn0_db = 6.8
    env, net = build_network(_snr_cfg(source_level_db=_sl_for_ebn0(ebn0_db)), PAPER, seed=5)
    got = []
    net.subscribe("b", got.append)
    rng = np.random.default_rng(3)
    sent = {}
    n = 3000
    for _ in range(n):
        p = rng.bytes(48)
        sent[net.send("a", "b", p)] = p
    env.run()
    ber = ac.bit_error_rate("bpsk", "awgn", ebn0_db)
    per = ac.packet_error_rate(ber, 8 * 64)
    lo, hi = binom.interval(0.999, n, 1 - per)
    s = net.summary()
    assert 0.2 < per < 0.6
    assert lo <= s["frames_delivered"] <= hi
    assert s["frame_causes"]["crc"] == n - s["frames_delivered"]
    # Corrupted frames are never passed up: every delivery is byte-exact.
    assert len(got) == s["delivered"] and all(d.payload == sent[d.msg_id] for d in got)


def test_snr_below_detection_threshold_is_out_of_range():
    env, net = build_network(_snr_cfg(source_level_db=_sl_for_ebn0(0.0), detection_threshold_db=3.0), PAPER)
    net.send("a", "b", bytes(10))
    env.run()
    assert [r["cause"] for r in net.packet_rows()] == ["out_of_range"]
    assert net.channel.snr_db(7000.0) < 3.0


def test_snr_matches_sonar_equation_and_francois_garrison_option():
    _env, net = build_network({"channel": {"kind": "snr", "absorption": "francois_garrison", "depth_m": 1000,
                                          "ph": 8.1, "source_level_db": 170.0}}, PAPER)
    ch = net.channel
    a = ac.francois_garrison_db_per_km(10.0, 10.0, 35.0, 1000.0, 8.1)
    expect = 170.0 - (15 * math.log10(5000.0) + 5 * a) - (29.35 + 10 * math.log10(4000.0))
    assert ch.snr_db(5000.0) == pytest.approx(expect, abs=0.01)


def test_sinr_interference_collides_equal_powers_and_captures_a_weak_interferer():
    sl = _sl_for_ebn0(30.0, range_m=1000.0)
    cfg = _snr_cfg(source_level_db=sl, detection_threshold_db=5.0)
    env, net = build_network(cfg, {"a": (0, 0, 0), "b": (2000, 0, 0), "rx": (1000, 0, 0)})
    net.send("a", "rx", bytes(40))
    net.send("b", "rx", bytes(40))
    env.run()
    assert {r["cause"] for r in net.packet_rows()} == {"collision"}
    # An interferer 12 km away is ~30 dB weaker: the near frame survives.
    env, net = build_network(cfg, {"a": (0, 0, 0), "b": (13000, 0, 0), "rx": (1000, 0, 0)})
    net.send("a", "rx", bytes(40))
    net.send("b", "rx", bytes(40))
    env.run()
    causes = {r["src"]: r["cause"] for r in net.packet_rows()}
    assert causes["a"] == "ok" and causes["b"] in ("collision", "out_of_range")


def test_fading_costs_frames():
    def delivered(fading):
        env, net = build_network(_snr_cfg(source_level_db=_sl_for_ebn0(12.0), fading=fading), PAPER, seed=9)
        for _ in range(400):
            net.send("a", "b", bytes(48))
        env.run()
        return net.summary()["frames_delivered"]

    assert delivered("awgn") > 390 > delivered("rician") > delivered("rayleigh")

"""Statistical oracles of the probabilistic channels."""


import numpy as np
import pytest
from scipy.stats import binom

from cslam_sim.comms.helpers import build_network

PAPER = {"a": (0.0, 0.0, -500.0), "b": (7000.0, 0.0, -500.0)}
BIG_QUEUE = {"queue_limit_frames": 100000}


def _interval(n, p, level=0.999):
    lo, hi = binom.interval(level, n, p)
    return lo, hi


def test_protocol_delivered_fraction_is_p_det_times_p_dec():
    """10,000 frames at p_d = p_c = 0.8: delivered count in the binomial 99.9% interval of 0.64."""
    env, net = build_network({"modem": BIG_QUEUE}, PAPER, seed=11)
    n = 10_000
    for _ in range(n):
        net.send("a", "b", bytes(20))
    env.run()
    s = net.summary()
    lo, hi = _interval(n, 0.64)
    assert s["frames_sent"] == n
    assert lo <= s["frames_delivered"] <= hi
    assert s["frame_causes"]["loss"] == n - s["frames_delivered"]
    assert s["delivered"] == s["frames_delivered"]  # one frame per message


def test_ten_frame_message_arrives_whole_with_probability_064_pow_10():
    env, net = build_network({"modem": BIG_QUEUE}, PAPER, seed=12)
    chunk = 512 - 16
    n_msgs = 2000
    for _ in range(n_msgs):
        net.send("a", "b", bytes(10 * chunk))
    env.run()
    s = net.summary()
    assert s["frames_sent"] == 10 * n_msgs
    p = 0.64 ** 10
    assert p == pytest.approx(0.0115, abs=5e-4)
    lo, hi = _interval(n_msgs, p)
    assert lo <= s["delivered"] <= hi


def test_collisions_lose_both_frames_inside_interference_range():
    nodes = {"a": (0, 0, 0), "b": (3000, 0, 0), "rx": (1500, 0, 0)}
    cfg = {"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}, "mac": {"kind": "aloha"}}
    env, net = build_network(cfg, nodes)
    net.send("a", "rx", bytes(40))
    net.send("b", "rx", bytes(40))
    env.run(until=100)
    assert [r["cause"] for r in net.packet_rows()] == ["collision", "collision"]
    # The same pair beyond the interference range of each other's receiver does not collide.
    far = {"a": (0, 0, 0), "rx": (1000, 0, 0), "b": (12000, 0, 0), "rx2": (11000, 0, 0)}
    env, net = build_network(cfg, far)
    net.send("a", "rx", bytes(40))
    net.send("b", "rx2", bytes(40))
    env.run(until=100)
    assert [r["cause"] for r in net.packet_rows()] == ["ok", "ok"]


def test_link_matrix_is_asymmetric():
    cfg = {"modem": BIG_QUEUE, "mac": {"kind": "aloha"},
           "channel": {"kind": "link_matrix", "links": [
               {"src": "a", "dst": "b", "p_detection": 1.0, "p_decoding": 0.9},
               {"src": "b", "dst": "a", "p_detection": 0.5, "p_decoding": 0.4}]}}
    env, net = build_network(cfg, PAPER, seed=5)

    def proc():
        for i in range(4000):
            net.send("a" if i % 2 == 0 else "b", "b" if i % 2 == 0 else "a", bytes(10))
            yield env.timeout(30.0)

    env.process(proc())
    env.run()
    rows = net.packet_rows()
    ab = np.mean([r["delivered"] for r in rows if r["src"] == "a"])
    ba = np.mean([r["delivered"] for r in rows if r["src"] == "b"])
    assert ab == pytest.approx(0.9, abs=0.03) and ba == pytest.approx(0.2, abs=0.03)


def test_link_matrix_unknown_node_is_a_config_error():
    from cslam_sim.errors import ConfigError

    cfg = {"channel": {"kind": "link_matrix", "links": [
        {"src": "a", "dst": "zz", "p_detection": 1.0, "p_decoding": 1.0}]}}
    with pytest.raises(ConfigError, match=r"comms.channel.links.0.dst"):
        build_network(cfg, PAPER)


def test_gilbert_elliott_losses_are_bursty_with_the_stationary_rate():
    cfg = {"modem": BIG_QUEUE, "channel": {"kind": "gilbert_elliott", "mean_good_s": 200.0, "mean_bad_s": 100.0,
                                            "p_loss_good": 0.0, "p_loss_bad": 1.0,
                                            "base": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}}}
    env, net = build_network(cfg, PAPER, seed=8)
    for _ in range(20000):
        net.send("a", "b", bytes(2))  # 0.2 + 8*18/200 = 0.92 s per frame
    env.run()
    ok = np.array([r["delivered"] for r in net.packet_rows()])
    loss = 1.0 - ok.mean()
    assert loss == pytest.approx(1.0 / 3.0, abs=0.08)
    # Burstiness: P(loss | previous loss) far above the marginal loss rate.
    prev, cur = ok[:-1], ok[1:]
    p_ll = np.mean(~cur[~prev])
    assert p_ll > 0.95 > loss


def test_map_loss_draws_are_identical_across_payload_sizes():
    """The same submap sequence loses the same submaps whatever the codec's sizes."""
    def lost_ids(size, seed=21):
        env, net = build_network({"map_loss": 0.4, "channel": {"kind": "ideal"}}, PAPER, seed=seed)
        ids = [net.send("a", "b", bytes(size + i), droppable_map=True) for i in range(300)]
        net.send("a", "b", b"nav")  # non-droppable traffic in between draws nothing
        ids += [net.send("a", "b", bytes(size), droppable_map=True) for i in range(100)]
        env.run()
        got = {d.msg_id for d in net.deliveries}
        return [i for i in ids if i not in got], net.summary()

    l_small, s_small = lost_ids(170)
    l_big, _ = lost_ids(1700)
    assert l_small == l_big
    frac = len(l_small) / 400
    lo, hi = binom.interval(0.999, 400, 0.4)
    assert lo <= len(l_small) <= hi and s_small["map_dropped"] == len(l_small)
    assert lost_ids(170, seed=22)[0] != l_small and 0 < frac < 1


def test_gilbert_elliott_on_link_matrix_base_keeps_base_losses():
    cfg = {"modem": BIG_QUEUE, "channel": {"kind": "gilbert_elliott", "p_loss_good": 0.0, "p_loss_bad": 0.0,
                                            "base": {"kind": "link_matrix", "default_p_detection": 0.5,
                                                     "default_p_decoding": 1.0}}}
    env, net = build_network(cfg, PAPER, seed=2)
    for _ in range(4000):
        net.send("a", "b", bytes(2))
    env.run()
    lo, hi = binom.interval(0.999, 4000, 0.5)
    assert lo <= net.summary()["frames_delivered"] <= hi

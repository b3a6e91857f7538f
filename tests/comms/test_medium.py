"""Medium invariants on random traffic, checked against an independent recomputation of
every arrival interval from the positions (protocol channel, static nodes)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cslam_sim.comms import frame_airtime_s
from cslam_sim.comms.helpers import build_network, poisson_source
from cslam_sim.core.rng import RngStreams
from cslam_sim.io.tables import MESSAGE_CAUSES


@settings(derandomize=True, deadline=None, max_examples=12)
@given(st.integers(0, 10_000), st.sampled_from(["aloha", "csma", "tdma"]), st.integers(3, 6),
       st.booleans())
def test_causes_agree_with_recomputed_overlaps(seed, mac, n_nodes, broadcast):
    rng = np.random.default_rng(seed)
    pos = {f"n{i}": (*rng.uniform(0, 6000, 2), -rng.uniform(0, 500)) for i in range(n_nodes)}
    cfg = {"mac": {"kind": mac}, "modem": {"queue_limit_frames": 10000},
           "channel": {"kind": "protocol", "comm_range_m": 5000, "detection_range_m": 6000,
                       "interference_range_m": 7000}}
    env, net = build_network(cfg, pos, seed=seed)
    streams = RngStreams(seed)
    names = list(pos)
    for i, n in enumerate(names):
        dst = None if broadcast else names[(i + 1) % n_nodes]
        env.process(poisson_source(env, net, n, dst, 1 / 40.0, int(rng.integers(10, 700)),
                                   streams.get(f"p/{n}"), 3000.0))
    env.run(until=20000)
    # frame rows only: messages still queued at the end (TDMA with many nodes) get a
    # message row each, which was never on the air
    rows = [r for r in net.packet_rows() if r["cause"] not in MESSAGE_CAUSES]
    c = net.channel.sound_speed_mps
    tx = {}
    for r in rows:
        air = frame_airtime_s(r["bytes"] - 8, net.cfg.modem)
        tx[(r["src"], r["t_tx_s"])] = air
    # Every frame on air at every node: (start, end, src, range).
    arrivals = {n: [] for n in names}
    for (src, t), air in tx.items():
        for n in names:
            if n != src:
                d = math.dist(pos[src], pos[n])
                arrivals[n].append((t + d / c, t + d / c + air, src, d))
    for r in rows:
        dst, src, t = r["dst"], r["src"], r["t_tx_s"]
        air = tx[(src, t)]
        d = math.dist(pos[src], pos[dst])
        s, e = t + d / c, t + d / c + air
        assert abs(r["range_m"] - d) < 1e-6
        overlapping = [a for a in arrivals[dst] if a[2] != src or abs(a[0] - s) > 1e-9]
        overlapping = [a for a in overlapping if a[0] < e - 1e-9 and s + 1e-9 < a[1] and a[3] <= 7000]
        own_tx = [(t2, t2 + a2) for (s2, t2), a2 in tx.items() if s2 == dst and t2 < e - 1e-9 and s + 1e-9 < t2 + a2]
        if d > 5000:
            assert r["cause"] == "out_of_range"
        elif own_tx:
            assert r["cause"] == "half_duplex"
        elif overlapping:
            assert r["cause"] == "collision"
        else:
            assert r["cause"] in ("ok", "loss")
        assert (r["t_rx_s"] is not None) == (r["cause"] == "ok")
        if r["cause"] == "ok":
            assert abs(r["t_rx_s"] - e) < 1e-6
    if mac == "tdma":
        assert not any(r["cause"] in ("collision", "half_duplex") for r in rows)

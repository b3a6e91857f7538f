"""A TDMA cycle sized to the fleet: slots only for the nodes that send, guards from the
client-to-server distances the plans allow, and ten clients delivered without a collision."""

import math

import numpy as np
import pytest

from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.mac import tdma_schedule
from cslam_sim.comms.modem import frame_airtime_s
from cslam_sim.errors import ConfigError
from cslam_sim.scenario import load_scenario

CLIENTS = [f"c{i:02d}" for i in range(10)]
RANGE_M = 3400.0


def _ten_clients_network(seed: int = 4, moving: bool = False):
    """Ten clients scattered within RANGE_M of a hub, a lossless channel, a 10-slot cycle."""
    rng = np.random.default_rng(seed)
    r = RANGE_M * np.sqrt(rng.uniform(0.0, 1.0, len(CLIENTS)))
    a = rng.uniform(0.0, 2 * np.pi, len(CLIENTS))
    home = {n: np.array([ri * math.cos(ai), ri * math.sin(ai), -80.0]) for n, ri, ai in zip(CLIENTS, r, a)}
    home["hub"] = np.array([0.0, 0.0, -80.0])

    def position(node: str, t_s: float) -> np.ndarray:
        if not moving or node == "hub":
            return home[node]
        # each client drifts in and out along its bearing, staying within RANGE_M
        p = home[node].copy()
        scale = 0.5 + 0.5 * math.cos(t_s / 900.0 + hash(node) % 7)
        p[:2] *= scale
        return p

    cfg = {"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1},
           "modem": {"max_frame_bytes": 400},
           "mac": {"kind": "tdma", "max_range_m": RANGE_M, "slots": [{"node": n} for n in CLIENTS]}}
    return build_network(cfg, position, nodes=["hub", *CLIENTS], seed=seed)


@pytest.mark.parametrize("moving", [False, True], ids=["static", "moving"])
def test_ten_clients_every_frame_delivered_without_collision(moving):
    env, net = _ten_clients_network(moving=moving)
    rng = np.random.default_rng(7)
    for n in CLIENTS:
        phase = float(rng.uniform(0.0, 200.0))

        def source(n=n, phase=phase):
            yield env.timeout(phase)
            for _ in range(12):  # one ~370-byte message (one frame) every 200 s
                net.send(n, "hub", bytes(int(rng.integers(300, 384))))
                yield env.timeout(200.0)
        env.process(source())
    env.run(until=12 * 200.0 + 400.0)
    s = net.summary()
    causes = s["frame_causes"]
    assert s["offered"] == 120 and s["delivered"] == 120 and s["lost"] == 0
    assert causes["collision"] == 0 and causes["half_duplex"] == 0 and causes["queue_drop"] == 0
    # the hub never transmits and has no slot; each client starts frames only at its slot
    assert net.macs["hub"].offset_s is None and net.modems["hub"].frames_sent == 0
    for n in CLIENTS:
        mac = net.macs[n]
        starts = [r["t_tx_s"] for r in net.packet_rows() if r["src"] == n]
        assert len(starts) == 12
        phase = [((t - mac.offset_s) / mac.cycle_s) % 1.0 for t in starts]
        assert max(min(p, 1 - p) for p in phase) < 1e-9
    # cycle = 10 x (400-byte frame + range / c)
    slot = frame_airtime_s(400 - 8, net.cfg.modem) + RANGE_M / 1500.0
    assert net.macs["c00"].cycle_s == pytest.approx(10 * slot)
    assert net.macs["c03"].offset_s == pytest.approx(3 * slot)


def test_a_too_short_guard_collides():
    """The same traffic with a guard far below the propagation spread does collide: the
    guard is what keeps the slots apart at the hub."""
    env2, net2 = build_network(
        {"channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}, "modem": {"max_frame_bytes": 400},
         "mac": {"kind": "tdma", "guard_s": 0.0, "slots": [{"node": n} for n in CLIENTS]}},
        {"hub": (0, 0, -80), **{n: ((-1) ** k * (200 + 3000 * (k % 2)), 0, -80) for k, n in enumerate(CLIENTS)}},
        seed=1)
    for n in CLIENTS:
        for _ in range(3):
            net2.send(n, "hub", bytes(380))
    env2.run(until=3000)
    assert net2.summary()["frame_causes"]["collision"] > 0


def _two_vehicle_scenario(**comms):
    return {
        "name": "pair", "duration_s": 600,
        "terrain": {"kind": "fractal", "extent_m": [3000, 3000]},
        "vehicles": [
            {"name": "srv", "plan": {"kind": "waypoints", "points": [[1000, 1000], [1200, 1000]]}},
            {"name": "a", "plan": {"kind": "waypoints", "points": [[2000, 1000], [2000, 2500]]}},
            {"name": "b", "plan": {"kind": "waypoints", "points": [[500, 500], [600, 500]]}},
        ],
        "server": {"vehicle": "srv"},
        "comms": {"mac": {"kind": "tdma", "slots": "auto", "max_range_m": "auto"}, **comms},
    }


def test_auto_sizing_from_the_plans():
    """slots: the two clients (the server only receives); range: the farthest corner pair of
    the plans' boxes, each grown by two turning radii (1.5 m/s at 3 deg/s), plus the margin."""
    sc = load_scenario(_two_vehicle_scenario())
    mac = sc.comms.mac
    assert [(s.node, s.frames) for s in mac.slots] == [("a", "data"), ("b", "data")]
    grow = 2 * 1.5 / math.radians(3.0)
    # a's box x 2000, y 1000..2500; srv's box x 1000..1200, y 1000: farthest corners
    far = math.hypot(2000 + grow - (1000 - grow), 2500 + grow - (1000 - grow))
    assert mac.max_range_m == pytest.approx(far + 100.0)
    schedule = tdma_schedule(mac, ["srv", "a", "b"], sc.comms.modem, 1500.0)
    assert [frame_s for _, _, frame_s, _ in schedule] == [pytest.approx(20.68)] * 2  # 512-byte frames
    assert schedule[0][3] == pytest.approx((far + 100.0) / 1500.0)
    # the resolved scenario (what run.json records) loads back to the same schedule
    assert load_scenario(sc.model_dump(mode="json")).comms.mac == mac


def test_auto_sizing_gives_the_server_a_control_slot_under_arq():
    sc = load_scenario(_two_vehicle_scenario(link={"mode": "arq"}))
    assert [(s.node, s.frames) for s in sc.comms.mac.slots] == [("srv", "control"), ("a", "data"), ("b", "data")]
    schedule = {n: f for n, _, f, _ in tdma_schedule(sc.comms.mac, ["srv", "a", "b"], sc.comms.modem, 1500.0)}
    assert schedule["srv"] == pytest.approx(frame_airtime_s(64 - 8, sc.comms.modem.control))


def test_auto_sizing_with_broadcast_covers_client_to_client():
    """Broadcasts reach the other clients too: the guard covers a to b, farther than a to srv."""
    sc = load_scenario({**_two_vehicle_scenario(), "server": {"vehicle": "srv", "broadcast": True}})
    grow = 2 * 1.5 / math.radians(3.0)
    far = math.hypot(2000 + grow - (500 - grow), 2500 + grow - (500 - grow))
    assert sc.comms.mac.max_range_m == pytest.approx(far + 100.0)


def test_explicit_slots_must_cover_every_sender():
    data = _two_vehicle_scenario()
    data["comms"]["mac"]["slots"] = [{"node": "a"}]
    with pytest.raises(ConfigError, match=r"comms\.mac\.slots.*'b' sends data"):
        load_scenario(data)
    data["comms"]["mac"]["slots"] = [{"node": "a"}, {"node": "b"}, {"node": "zed"}]
    with pytest.raises(ConfigError, match=r"comms\.mac\.slots\.2\.node"):
        load_scenario(data)


def test_auto_needs_a_scenario_and_a_slotless_sender_is_named():
    with pytest.raises(ConfigError, match=r"comms\.mac\.max_range_m"):
        build_network({"mac": {"kind": "tdma", "max_range_m": "auto"}}, {"a": (0, 0, 0), "b": (10, 0, 0)})
    env, net = build_network({"mac": {"kind": "tdma", "slots": [{"node": "a"}]},
                              "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}},
                             {"a": (0, 0, 0), "b": (10, 0, 0)})
    net.send("b", "a", bytes(10))
    with pytest.raises(RuntimeError, match=r"'b' has a data frame to send"):
        env.run(until=100)

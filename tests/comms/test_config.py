"""``comms:`` section: contract keys and defaults, validation, JSON Schema, paper setting."""

import math

import pytest
from pydantic import ValidationError

from cslam_sim.comms import CommsConfig, frame_airtime_s
from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.link import LINK_HEADER_BYTES


def test_defaults_follow_contract_and_paper_case_study():
    cfg = CommsConfig()
    assert cfg.channel.kind == "protocol"
    assert (cfg.channel.p_detection, cfg.channel.p_decoding) == (0.8, 0.8)
    assert cfg.channel.sound_speed.speed_mps == 1500.0
    # The paper's link: 7000 m horizontal, 500 m vertical, inside the communication range.
    assert cfg.channel.comm_range_m >= math.hypot(7000.0, 500.0)
    m = cfg.modem
    assert (m.data_rate_bps, m.preamble_s, m.header_bytes, m.max_frame_bytes) == (200.0, 0.2, 8, 512)
    assert m.control.data_rate_bps == 200.0 and m.control.header_bytes == 8
    assert cfg.mac.kind == "csma" and cfg.link.mode == "none" and cfg.link.max_retries == 3
    assert cfg.map_loss == 0.0


@pytest.mark.parametrize("kind", ["ideal", "protocol", "link_matrix", "gilbert_elliott", "snr"])
def test_every_channel_kind_validates_and_builds(kind):
    cfg = CommsConfig.model_validate({"channel": {"kind": kind}})
    env, net = build_network(cfg, {"a": (0, 0, 0), "b": (1000, 0, 0)}, seed=1)
    net.send("a", "b", bytes(100))
    env.run(until=1000)
    assert net.summary()["offered"] == 1


@pytest.mark.parametrize("bad", [
    {"channel": {"kind": "protocol", "p_detection": 1.5}},
    {"channel": {"kind": "protocol", "comm_range_m": 5000, "detection_range_m": 4000}},
    {"channel": {"kind": "nope"}},
    {"modem": {"data_rate_bps": 0}},
    {"modem": {"header_bytes": 4}},
    {"mac": {"kind": "csma", "backoff_min_s": 3, "backoff_max_s": 1}},
    {"link": {"mode": "fec"}},
    {"map_loss": 1.2},
    {"unknown": 1},
    {"modem": {"baud": 9600}},
])
def test_bad_input_is_rejected(bad):
    with pytest.raises(ValidationError):
        CommsConfig.model_validate(bad)


def test_sound_speed_number_shorthand_and_mackenzie():
    cfg = CommsConfig.model_validate({"channel": {"kind": "protocol", "sound_speed": 1480}})
    assert cfg.channel.sound_speed.kind == "fixed" and cfg.channel.sound_speed.speed_mps == 1480.0
    cfg = CommsConfig.model_validate({"channel": {"sound_speed": {"kind": "mackenzie", "temperature_c": 10,
                                                                  "salinity_ppt": 35, "depth_m": 1000}}})
    _env, net = build_network(cfg, {"a": (0, 0, 0), "b": (1, 0, 0)})
    assert net.channel.sound_speed_mps == pytest.approx(1506.26, abs=0.01)


def test_json_schema_describes_every_field():
    schema = CommsConfig.model_json_schema()

    def walk(node):
        if isinstance(node, dict):
            for name, prop in node.get("properties", {}).items():
                if name != "kind":
                    assert prop.get("description"), f"field {name} lacks a description"
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(schema)
    assert "ProtocolChannelConfig" in schema["$defs"]


def test_submap_airtime_ido_vs_png_at_200_bps():
    """A ~170 B IDO submap fits one frame (~7 s on air); a ~1.7 kB PNG one needs four (~70 s)."""
    m = CommsConfig().modem
    chunk = m.max_frame_bytes - m.header_bytes - LINK_HEADER_BYTES

    def airtime(nbytes):
        n = math.ceil(nbytes / chunk)
        return sum(frame_airtime_s(min(chunk, nbytes - i * chunk) + LINK_HEADER_BYTES, m) for i in range(n)), n

    t_ido, n_ido = airtime(170)
    t_png, n_png = airtime(1700)
    assert n_ido == 1 and 7.0 < t_ido < 8.0
    assert n_png == 4 and 68.0 < t_png < 73.0


def test_paper_link_delivers_064_of_single_frame_submaps():
    env, net = build_network({"modem": {"queue_limit_frames": 5000}},
                             {"auv": (0, 0, -500), "server": (7000, 0, -1000)}, seed=3)

    def client():
        for _ in range(1500):
            net.send("auv", "server", bytes(170), droppable_map=True)
            yield env.timeout(30.0)

    env.process(client())
    env.run()
    s = net.summary()
    assert s["delivered"] / s["offered"] == pytest.approx(0.64, abs=0.045)
    assert s["latency_s"] == pytest.approx(frame_airtime_s(178, net.cfg.modem) + math.hypot(7000, 500) / 1500, abs=1e-6)

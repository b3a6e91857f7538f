"""``comms.modem.preset``: every named modem profile resolves to its figures, explicit keys
override it, unknown names are refused, and the resolved rate is what the network uses."""

from pathlib import Path

import pytest
from pydantic import ValidationError

from cslam_sim.comms import CommsConfig, frame_airtime_s
from cslam_sim.comms.config import MODEM_PRESETS
from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.link import LINK_HEADER_BYTES
from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.identity import scenario_hash
from cslam_sim.scenario import load_scenario

DEFAULT = Path(__file__).resolve().parents[2] / "scenarios" / "default.yaml"


@pytest.mark.parametrize("name", sorted(MODEM_PRESETS))
def test_each_preset_resolves_to_its_figures(name):
    p = MODEM_PRESETS[name]
    cfg = CommsConfig.model_validate({"modem": {"preset": name}, "channel": {"kind": "snr"}})
    m, ch = cfg.modem, cfg.channel
    assert m.preset == name
    assert (m.data_rate_bps, m.preamble_s) == (p.data_rate_bps, p.preamble_s)
    assert (m.tx_power_w, m.rx_power_w, m.idle_power_w) == (p.tx_power_w, p.rx_power_w, p.idle_power_w)
    # control frames share the modulation; their size stays the control default
    assert (m.control.data_rate_bps, m.control.preamble_s) == (p.data_rate_bps, p.preamble_s)
    assert m.control.max_frame_bytes == CommsConfig().modem.control.max_frame_bytes
    assert (ch.frequency_khz, ch.bandwidth_hz) == (p.frequency_khz, p.bandwidth_hz)
    assert (ch.source_level_db, ch.modulation) == (p.source_level_db, p.modulation)
    # a real modem's operational rate differs from the simulator's 200 bps default
    assert m.data_rate_bps != CommsConfig().modem.data_rate_bps


def test_janus_is_the_standard_80_bps_in_its_band():
    p = MODEM_PRESETS["janus"]
    assert p.data_rate_bps == 80.0
    lo = p.frequency_khz * 1000 - p.bandwidth_hz / 2
    hi = p.frequency_khz * 1000 + p.bandwidth_hz / 2
    assert (lo, hi) == pytest.approx((9440.0, 13600.0))


def test_explicit_keys_override_the_preset():
    cfg = CommsConfig.model_validate({
        "modem": {"preset": "whoi_micromodem_psk", "data_rate_bps": 300, "tx_power_w": 12,
                  "control": {"data_rate_bps": 80}},
        "channel": {"kind": "snr", "source_level_db": 170, "modulation": "bfsk"},
    })
    p = MODEM_PRESETS["whoi_micromodem_psk"]
    assert cfg.modem.data_rate_bps == 300 and cfg.modem.tx_power_w == 12
    assert cfg.modem.rx_power_w == p.rx_power_w and cfg.modem.preamble_s == p.preamble_s
    assert cfg.modem.control.data_rate_bps == 80 and cfg.modem.control.preamble_s == p.preamble_s
    assert cfg.channel.source_level_db == 170 and cfg.channel.modulation == "bfsk"
    assert cfg.channel.frequency_khz == p.frequency_khz


def test_preset_leaves_other_channels_alone():
    base = CommsConfig.model_validate({"channel": {"kind": "protocol"}}).channel
    cfg = CommsConfig.model_validate({"modem": {"preset": "janus"}, "channel": {"kind": "protocol"}})
    assert cfg.channel == base
    assert cfg.modem.data_rate_bps == 80.0


def test_unknown_preset_is_refused_naming_the_key():
    with pytest.raises(ValidationError):
        CommsConfig.model_validate({"modem": {"preset": "acme_9000"}})
    with pytest.raises(ConfigError) as err:
        load_scenario(DEFAULT, ["comms.modem.preset=acme_9000"])
    assert "comms.modem.preset" in str(err.value)


def test_set_override_and_unchanged_identity_without_preset():
    sc = load_scenario(DEFAULT, ["comms.modem.preset=benthos_atm925", "comms.modem.preamble_s=1.0"])
    assert sc.comms.modem.data_rate_bps == MODEM_PRESETS["benthos_atm925"].data_rate_bps
    assert sc.comms.modem.preamble_s == 1.0
    plain = load_scenario(DEFAULT)
    assert "preset" not in plain.model_dump(mode="json")["comms"]["modem"]
    assert scenario_hash(sc) != scenario_hash(plain)


def test_network_uses_the_preset_rate():
    cfg = CommsConfig.model_validate({"modem": {"preset": "janus"},
                                      "channel": {"kind": "protocol", "p_detection": 1, "p_decoding": 1}})
    env, net = build_network(cfg, {"a": (0, 0, -10), "b": (1500, 0, -10)}, seed=1)
    got = []
    net.subscribe("b", got.append)
    net.send("a", "b", bytes(40))
    env.run(until=600)
    assert len(got) == 1
    latency = got[0].t_delivered_s - got[0].t_sent_s
    # one frame on air: preamble + 8 * (modem header + link header + payload) / 80 bps,
    # then 1 s of propagation over 1500 m
    expected = frame_airtime_s(LINK_HEADER_BYTES + 40, cfg.modem) + 1500.0 / 1500.0
    assert expected > 6.0  # 8 * 56 / 80 = 5.6 s of bits: the preset's rate, not 200 bps
    assert latency == pytest.approx(expected, abs=0.05)

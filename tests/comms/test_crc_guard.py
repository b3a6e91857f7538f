"""The frame CRC is the guard for bit flips a codec cannot detect: over the ``snr`` channel
with real bit errors, no frame with a flipped bit ever reaches the link layer, and every
message a decoder gets (real codec payloads, fragmented, with ARQ) is byte-identical to
what was sent, so it decodes exactly as the original does."""

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec
from cslam_sim.comms.helpers import build_network
from cslam_sim.comms.modem import check_frame
from cslam_sim.core.grid import Grid
from tests.comms.conftest import PAPER, _sl_for_ebn0


def _grid(seed: int) -> Grid:
    rng = np.random.default_rng(seed)
    i, j = np.mgrid[0:40, 0:36].astype(float)
    z = 140.0 + 5.0 * np.sin(j / (4.0 + seed)) + 3.0 * np.cos(i / 6.0) + rng.normal(0, 0.2, i.shape)
    z[:, :4] = np.nan
    return Grid(z=z, x0=0.0, y0=0.0, resolution_m=5.0)


def test_no_corrupted_frame_reaches_a_decoder():
    # Eb/N0 8.4 dB, BPSK/AWGN: BER ~ 1e-4, so a 512-byte frame has a bit error ~ 1/3 of the time
    cfg = {
        "channel": {"kind": "snr", "detection_threshold_db": -10.0,
                    "source_level_db": _sl_for_ebn0(8.4)},
        "modem": {"queue_limit_frames": 100000, "max_frame_bytes": 512},
        "mac": {"kind": "aloha"},
        "link": {"mode": "arq", "max_retries": 20},
    }
    env, net = build_network(cfg, PAPER, seed=11)
    channel, medium = net.channel, net.medium

    corrupted: list[bytes] = []
    resolve = channel.resolve

    def spy_resolve(arrival, wire):
        cause, out = resolve(arrival, wire)
        if out != wire:
            corrupted.append(out)
        return cause, out

    channel.resolve = spy_resolve
    handed_up: list[tuple[bytes, bytes]] = []
    deliver = medium._deliver

    def spy_deliver(node, frame, payload, t_s):
        handed_up.append((payload, frame.wire))
        deliver(node, frame, payload, t_s)

    medium._deliver = spy_deliver

    codecs = [build_codec({"kind": "png"}), build_codec({"kind": "quadtree"})]
    ctx = CodecContext()
    sent: dict[int, tuple[bytes, object]] = {}
    for k in range(4):
        payload = codecs[k % 2].encode(_grid(k), ctx)
        sent[net.send("a", "b", payload)] = (payload, codecs[k % 2])
    got = []
    net.subscribe("b", got.append)
    env.run()

    s = net.summary()
    assert s["frame_causes"].get("crc", 0) > 0 and len(corrupted) > 0
    # every corrupted wire is rejected by the CRC-32 itself (not by any later comparison)
    assert all(check_frame(w, 8) is None for w in corrupted)
    # every frame handed to the link layer carries exactly the transmitted bytes
    header = cfg["modem"].get("header_bytes", 8)
    assert handed_up and all(p == wire[header:] for p, wire in handed_up)
    # every message arrives whole and byte-identical, and decodes as the original does
    assert len(got) == len(sent)
    for d in got:
        original, codec = sent[d.msg_id]
        assert d.payload == original
        a = codec.decode(d.payload, ctx).z
        b = codec.decode(original, ctx).z
        assert np.array_equal(a, b, equal_nan=True)
    assert any(len(p) > 512 for p, _ in sent.values())  # the messages were fragmented

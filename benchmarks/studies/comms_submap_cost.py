"""What a 200 bps modem does to submap traffic: PNG (~1.7 kB) vs IDO (~170 B) submaps.

The ID(O) paper's UnetStack case study (VIII-C): clients 7 km from the server (500 m
deeper), p_detection = p_decoding = 0.8, 200 bps, c = 1500 m/s. Each client offers one
submap every 300 s (300 pings at 1 Hz) for a 3 h mission; sizes are the typical packet
sizes of each codec at 5 m resolution. For each codec x link mode x client count we
report delivered submaps, mean latency, mean queueing delay, channel utilisation and
energy per delivered byte (idle power included). Simulated, not timed: deterministic for the seed.

    python benchmarks/studies/comms_submap_cost.py

writes results/comms/submap_cost.md.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import simpy

from cslam_sim.comms import CommsConfig, Network, frame_airtime_s
from cslam_sim.comms.helpers import static_positions
from cslam_sim.comms.link import LINK_HEADER_BYTES
from cslam_sim.core.rng import RngStreams

CODEC_BYTES = {"png": 1700, "pca-f": 210, "ido": 170}
MISSION_S = 3 * 3600.0
SUBMAP_PERIOD_S = 300.0


def airtime_s(nbytes: int, cfg: CommsConfig) -> float:
    m = cfg.modem
    chunk = m.max_frame_bytes - m.header_bytes - LINK_HEADER_BYTES
    n = max(1, math.ceil(nbytes / chunk))
    return sum(frame_airtime_s(min(chunk, nbytes - i * chunk) + LINK_HEADER_BYTES, m) for i in range(n))


def run(codec: str, mode: str, clients: int, mac: str = "csma", seed: int = 1) -> dict:
    cfg = CommsConfig.model_validate({"link": {"mode": mode}, "mac": {"kind": mac}})
    names = [f"auv{i}" for i in range(clients)]
    pos = {"server": (0.0, 0.0, -1000.0)}
    for i, n in enumerate(names):
        a = math.radians(20.0 * i)  # clients 2.4 km apart: they hear each other
        pos[n] = (7000.0 * math.cos(a), 7000.0 * math.sin(a), -500.0)
    env = simpy.Environment()
    net = Network(env, cfg, names + ["server"], static_positions(pos), RngStreams(seed).get)

    def client(name: str, offset_s: float):
        yield env.timeout(SUBMAP_PERIOD_S + offset_s)
        while env.now <= MISSION_S:
            net.send(name, "server", bytes(CODEC_BYTES[codec]), droppable_map=True)
            yield env.timeout(SUBMAP_PERIOD_S)

    for i, n in enumerate(names):
        env.process(client(n, 37.0 * i))
    env.run(until=MISSION_S + 1800.0)  # let the last submaps drain
    s = net.summary()
    return {"codec": codec, "mode": mode, "clients": clients, "mac": mac, "bytes": CODEC_BYTES[codec],
            "airtime_s": airtime_s(CODEC_BYTES[codec], cfg), **s}


def main() -> None:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    rows = [run(c, m, 1) for c in CODEC_BYTES for m in ("none", "arq", "erasure")]
    rows += [run(c, m, 3, mac) for mac in ("csma", "tdma") for c in CODEC_BYTES for m in ("none", "arq")]
    out = [
        "# Submap traffic over the paper's 200 bps UnetStack-like link",
        "",
        "Command: `python benchmarks/studies/comms_submap_cost.py` (simulated time, seed 1).",
        "Clients 7 km from the server (and 2.4 km apart), p_d = p_c = 0.8, one submap per client every 300 s",
        "for 3 h; erasure extra 0.5, ARQ max_retries 3. Airtime = one copy of the submap on air.",
        "",
        ("| clients | mac | codec | bytes | airtime s | link | delivered/offered | latency s | queueing s | "
         "utilisation | frames sent | J per delivered byte |"),
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lat = "-" if r["latency_s"] is None else f"{r['latency_s']:.1f}"
        q = "-" if r["queueing_delay_s"] is None else f"{r['queueing_delay_s']:.1f}"
        e = "-" if r["energy_per_delivered_byte_j"] is None else f"{r['energy_per_delivered_byte_j']:.2f}"
        out.append(
            f"| {r['clients']} | {r['mac']} | {r['codec']} | {r['bytes']} | {r['airtime_s']:.1f} | {r['mode']} | "
            f"{r['delivered']}/{r['offered']} | {lat} | {q} | {r['utilisation']:.3f} | {r['frames_sent']} | {e} |"
        )
    Path("results/comms").mkdir(parents=True, exist_ok=True)
    Path("results/comms/submap_cost.md").write_text("\n".join(out) + "\n")
    print("\n".join(out))


if __name__ == "__main__":
    main()

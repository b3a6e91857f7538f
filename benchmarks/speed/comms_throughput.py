"""Frame-event throughput of the acoustic network simulator (target: >= 1e5/s).

A busy 10-node network (nodes on a 3 km grid, protocol channel with the paper's
p_detection = p_decoding = 0.8, CSMA, 200 bps, 0.2 s preamble): every node offers
Poisson traffic, half broadcasts and half unicasts, of 1-3 frame messages, at an
aggregate load above the channel capacity. A frame event is a transmission or a
reception: an arrival processed at a node -- at an intended receiver (one packets.csv
row) or overheard by another node in range (carrier sense, energy, half-duplex and
collision bookkeeping). Wall-clock and CPU time cover the simulation only.

    python benchmarks/speed/comms_throughput.py [--sim-s 200000] [--repeat 3]

writes results/comms/throughput.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np
import simpy

from cslam_sim.comms import CommsConfig, Network
from cslam_sim.core.rng import RngStreams


def run_once(sim_s: float, mac: str, seed: int = 7) -> dict:
    nodes = [f"auv{i}" for i in range(9)] + ["server"]
    grid = {n: np.array([3000.0 * (i % 4), 3000.0 * (i // 4), -100.0]) for i, n in enumerate(nodes)}
    cfg = CommsConfig.model_validate(
        {"mac": {"kind": mac}, "modem": {"queue_limit_frames": 64}, "channel": {"kind": "protocol"}}
    )
    env = simpy.Environment()
    streams = RngStreams(seed)
    net = Network(env, cfg, nodes, lambda n, t: grid[n], streams.get)

    def traffic(node: str):
        rng = streams.get(f"bench/traffic/{node}")
        while True:
            yield env.timeout(float(rng.exponential(300.0)))
            size = int(rng.integers(50, 1400))
            dst = None if rng.random() < 0.5 else nodes[int(rng.integers(len(nodes)))]
            net.send(node, None if dst == node else dst, bytes(size))

    for n in nodes:
        env.process(traffic(n))
    t0, c0 = time.perf_counter(), time.process_time()
    env.run(until=sim_s)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    s = net.summary()
    events = net.frames_sent + net.medium.receptions + net.medium.overheard
    return {"mac": mac, "sim_s": sim_s, "wall_s": wall, "cpu_s": cpu, "frames_sent": net.frames_sent,
            "receptions": net.medium.receptions, "overheard": net.medium.overheard, "events": events,
            "events_per_s": events / wall, "events_per_cpu_s": events / cpu,
            "rows_per_s": (net.frames_sent + net.medium.receptions) / wall,
            "utilisation": s["utilisation"], "delivered": s["delivered"], "offered": s["offered"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-s", type=float, default=200000.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default="results/comms/throughput.md")
    args = ap.parse_args()
    rows = []
    for mac in ("csma", "aloha", "tdma"):
        best = max((run_once(args.sim_s, mac) for _ in range(args.repeat)), key=lambda r: r["events_per_s"])
        rows.append(best)
        print(best)
    lines = [
        "# Acoustic network throughput (frame events per wall-clock second)",
        "",
        f"Command: `python benchmarks/speed/comms_throughput.py --sim-s {args.sim_s:g} --repeat {args.repeat}`",
        f"Machine: {platform.processor() or platform.machine()}, Python {platform.python_version()}; best of {args.repeat}.",
        "Busy 10-node network, protocol channel (p_d = p_c = 0.8), 200 bps; a frame event is a",
        "transmission or a reception (an arrival processed at a node: intended receiver = a packets.csv",
        "row, or overheard by a node in range). Target >= 100,000/s. Load average during the run:",
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (shared machine).",
        "",
        ("| mac | sim s | wall s | cpu s | tx | rx (rows) | rx (overheard) | events/wall s | events/cpu s | "
         "(tx+rows)/wall s | utilisation | delivered/offered |"),
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['mac']} | {r['sim_s']:.0f} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['frames_sent']} | "
            f"{r['receptions']} | {r['overheard']} | {r['events_per_s']:,.0f} | {r['events_per_cpu_s']:,.0f} | "
            f"{r['rows_per_s']:,.0f} | {r['utilisation']:.2f} | {r['delivered']}/{r['offered']} |"
        )
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()

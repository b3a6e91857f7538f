"""Throughput S vs offered load G: simulated pure ALOHA against G e^(-2G), and CSMA.

40 senders 100 m around a sink (propagation 0.07 s << 2.76 s frame time), equal Poisson
rates, 64-byte frames at 200 bps, perfect channel (p_d = p_c = 1) so only collisions
lose frames. S = delivered frames x frame time / duration.

    python benchmarks/studies/comms_aloha_curve.py [--frames 10000]

writes results/comms/aloha_curve.csv and results/comms/aloha_curve.png.
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

import numpy as np

from cslam_sim.comms.helpers import star_throughput

N_SENDERS = 40
PAYLOAD = 48


def throughput(mac: str, load_g: float, frames: int, seed: int = 1) -> float:
    return star_throughput(mac, load_g, frames, senders=N_SENDERS, payload_bytes=PAYLOAD, seed=seed,
                           queue_limit_frames=100000, stream_prefix="bench")[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10000)
    args = ap.parse_args()
    loads = [0.1, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0]
    rows = []
    for g in loads:
        rows.append({"G": g, "theory_aloha": g * math.exp(-2 * g), "aloha": throughput("aloha", g, args.frames),
                     "csma": throughput("csma", g, args.frames)})
        print(rows[-1])
    out = Path("results/comms")
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "aloha_curve.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 3.5))
    gg = np.linspace(0.02, 2.1, 200)
    ax.plot(gg, gg * np.exp(-2 * gg), "k-", label="G e^(-2G)")
    ax.plot(loads, [r["aloha"] for r in rows], "o", label="simulated ALOHA")
    ax.plot(loads, [r["csma"] for r in rows], "s", label="simulated CSMA")
    ax.set_xlabel("offered load G (frames per frame time)")
    ax.set_ylabel("throughput S")
    ax.set_title(f"{N_SENDERS} nodes, {args.frames} frames per point")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "aloha_curve.png", dpi=120)


if __name__ == "__main__":
    main()

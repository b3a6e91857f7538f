"""Front-end time per submap along a 4-hour mission: Shape BoW (ttt) vs the GA
baseline's brute-force ellipse search.

    python benchmarks/speed/frontend_scaling.py [--hours 4] [--frontends ttt ga]

Times only the server's front-end (candidate search + registration + verification) per
received submap, not the sonar simulation. Writes results/cslam/frontend_scaling.md and
.png: the median front-end time per submap in each hour and the ratio last hour / first.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline

ROOT = Path(__file__).resolve().parents[2]


def curve(frontend: str, hours: float) -> tuple[np.ndarray, np.ndarray]:
    sc = load_scenario(ROOT / "benchmarks" / "cslam" / "long.yaml",
                       [f"server.frontend.kind={frontend}", f"duration_s={hours * 3600}"])
    m = Mission(sc)
    p = attach_pipeline(m)
    m.run(progress=True)
    data = np.array(p.server.frontend_wall_per_submap)
    return data[:, 0], data[:, 1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=4.0)
    ap.add_argument("--frontends", nargs="+", default=["ttt", "ga"])
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lines = ["# Front-end time per submap along a mission", "",
             f"Command: `python benchmarks/speed/frontend_scaling.py --hours {args.hours:g}` "
             "(scenario benchmarks/speed/long_mission.yaml: 3 AUVs, ideal channel, IDO)", "",
             "| front-end | " + " | ".join(f"hour {h + 1} median (ms)" for h in range(int(np.ceil(args.hours))))
             + " | last / first hour |", "|---|" + "---|" * (int(np.ceil(args.hours)) + 1)]
    fig, ax = plt.subplots(figsize=(7, 4))
    for fe in args.frontends:
        t, w = curve(fe, args.hours)
        hours = np.floor(t / 3600.0).astype(int)
        med = [float(np.median(w[hours == h])) * 1e3 if np.any(hours == h) else float("nan")
               for h in range(int(np.ceil(args.hours)))]
        ratio = med[-1] / med[0] if med[0] > 0 else float("nan")
        lines.append(f"| {fe} | " + " | ".join(f"{v:.1f}" for v in med) + f" | {ratio:.2f} |")
        ax.plot(t / 3600.0, w * 1e3, ".", ms=3, alpha=0.5, label=f"{fe} (per submap)")
        ax.plot(np.arange(len(med)) + 0.5, med, "-o", label=f"{fe} hourly median")
        write(fig, ax, lines)  # after each front-end, so a long GA run loses nothing


def write(fig, ax, lines: list[str]) -> None:  # noqa: ANN001
    ax.set_xlabel("mission time (h)")
    ax.set_ylabel("front-end wall time per submap (ms)")
    ax.set_yscale("log")
    ax.legend(fontsize="small")
    out = ROOT / "results" / "cslam"
    out.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out / "frontend_scaling.png", dpi=110)
    text = lines + ["", "Target: ttt last-hour / first-hour ≤ 1.5; GA's grows with the searched ellipse.",
                    "", "![curve](frontend_scaling.png)"]
    (out / "frontend_scaling.md").write_text("\n".join(text) + "\n")
    print("\n".join(text), flush=True)


if __name__ == "__main__":
    main()

"""Back-end cost of the server's incremental use: optimize() after every accepted loop
closure, on a ~200-node two-vehicle survey with 30 closures (20 % of them false).

Nodes arrive in submap order (both vehicles interleaved); a closure is added as soon as
both of its nodes exist, then the graph is optimised (warm start from the last optimum).
Writes ``results/backend/incremental.md``.

Run: ``python benchmarks/speed/backend_incremental.py [--seed 0]``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cslam_sim.slam.backend import BackendConfig, PoseGraph
from cslam_sim.testing.outliers import (
    position_rmse,
    replace_with_false_closures,
    synthetic_multi_vehicle,
)

OUT = Path(__file__).resolve().parents[2] / "results" / "backend" / "incremental.md"


def run(seed: int, cfg: BackendConfig) -> tuple[list[tuple[int, int, float, int]], float, float]:
    """Per optimize call: (nodes, closures, wall s, GNC iterations); final ATE; DR ATE."""
    spec, truth = synthetic_multi_vehicle(
        np.random.default_rng(seed), n_vehicles=2, step_m=16.0, lc_radius_m=30.0, max_closures=30
    )
    spec = replace_with_false_closures(spec, 0.2, np.random.default_rng(seed + 1))
    pg = PoseGraph(cfg)
    for v in spec.vehicles:
        pg.add_vehicle(v.name, v.char, v.prior_pose, v.prior_cov)
    odo = {(o[0], o[2]): o for o in spec.odometry}
    order = sorted((k for k in spec.nodes if k[1] > 0), key=lambda k: (k[1], k[0]))
    pending = list(spec.closures)
    present = {(v.name, 0) for v in spec.vehicles}
    calls = []
    for label in order:
        pg.add_node(label[0], label[1], spec.nodes[label])
        name, i, j, delta, cov = odo[label]
        pg.add_odometry(name, i, j, delta, cov)
        present.add(label)
        for c in [c for c in pending if c.node_a in present and c.node_b in present]:
            pending.remove(c)
            pg.add_loop_closure(*c.node_a, *c.node_b, c.delta, c.cov)
            res = pg.optimize()
            calls.append((len(present), len(pg.loop_closures()), res.wall_s, res.iterations))
    return calls, position_rmse(pg.poses(), truth), position_rmse(dict(spec.nodes), truth)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    lines = [
        "# Back-end cost of incremental optimisation",
        "",
        f"Command: `python benchmarks/speed/backend_incremental.py --seed {args.seed}`",
        "",
        ("Two-vehicle synthetic survey (`synthetic_multi_vehicle`, step 16 m), 30 closures of which"
        " 20 % replaced by random false ones; optimize() after each closure. Shared 2-core machine."),
        "",
        "| mu_step | calls | nodes at end | median wall s | max wall s | last call wall s | median GNC iterations | final ATE m | DR ATE m |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for mu_step in (1.4, 2.0):
        calls, ate, ate_dr = run(args.seed, BackendConfig(mu_step=mu_step))
        walls = np.array([c[2] for c in calls])
        iters = np.array([c[3] for c in calls])
        lines.append(
            f"| {mu_step} | {len(calls)} | {calls[-1][0]} | {np.median(walls):.3f} | {walls.max():.3f} |"
            f" {walls[-1]:.3f} | {np.median(iters):.0f} | {ate:.2f} | {ate_dr:.2f} |"
        )
        print(lines[-1], flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Back-end benchmark on GTSAM's shipped ``w10000.graph`` with random outlier closures.

Target: with 10 % random outlier loop closures added, the GNC-TLS back-end's
position RMSE against the outlier-free optimum is ≤ 0.05 graph units and ≥ 95 % of the
outliers get weight < 0.5.

1. Load the graph (TORO-style ``EDGE2`` information, unit) with ``gtsam.load2D``.
2. Reference: plain LM on the outlier-free graph, gauge fixed by a tight prior on node 0.
3. Add ``round(0.10 · n_loop_closures)`` outliers: random node pairs, random relative
   poses (translation uniform in ± the map extent, yaw uniform), unit noise like the rest.
4. Solve the corrupted graph through :class:`cslam_sim.slam.backend.PoseGraph`
   (``kind: gnc``, TLS): edges between consecutive ids are odometry (known inliers), all
   others loop closures; and with plain LM for comparison.
5. Write ``results/backend/w10000.md``.

Run: ``python benchmarks/speed/backend_w10000.py [--seed 0] [--fraction 0.1]``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gtsam
import numpy as np
from scipy.spatial import cKDTree

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig, PoseGraph

OUT = Path(__file__).resolve().parents[2] / "results" / "backend" / "w10000.md"
PRIOR_COV = np.eye(3) * 1e-6


def load_w10000() -> tuple[list[tuple[int, int, np.ndarray, np.ndarray]], np.ndarray]:
    """Edges ``(i, j, delta, cov)`` and initial poses (N, 3) of w10000."""
    path = gtsam.findExampleDataFile("w10000")
    graph, values = gtsam.load2D(path, None, 0, False, True, gtsam.NoiseFormat.NoiseFormatTORO)
    n = values.size()
    initial = np.array([[values.atPose2(k).x(), values.atPose2(k).y(), values.atPose2(k).theta()] for k in range(n)])
    edges = []
    for idx in range(graph.size()):
        f = graph.at(idx)
        i, j = f.keys()
        m = f.measured()
        cov = np.asarray(f.noiseModel().covariance()) if hasattr(f.noiseModel(), "covariance") else np.eye(3)
        edges.append((int(i), int(j), np.array([m.x(), m.y(), m.theta()]), cov))
    return edges, initial


def add_outliers(
    edges: list, positions_ref: np.ndarray, fraction: float, rng: np.random.Generator,
    pair_radius: float,
) -> tuple[list, int]:
    """Edges plus random outlier closures; returns (edges, number of original edges).

    Node ``i`` is uniform over all nodes; ``j`` is uniform over the other nodes within
    ``pair_radius`` of ``i`` (in the outlier-free optimum), or over all nodes when
    ``pair_radius <= 0``, never ``i`` or its id neighbours (those edges count as odometry). The relative pose is uniform: translation in ± ``pair_radius``
    (± the map extent for global pairs) per axis, yaw in [−π, π)."""
    n_lc = sum(1 for i, j, _, _ in edges if abs(i - j) != 1)
    n_out = round(fraction * n_lc)
    n = len(positions_ref)
    extent = float(max(np.ptp(positions_ref[:, 0]), np.ptp(positions_ref[:, 1])))
    half = pair_radius if pair_radius > 0 else extent
    tree = cKDTree(positions_ref) if pair_radius > 0 else None
    out = list(edges)
    for _ in range(n_out):
        i = int(rng.integers(n))
        if tree is None:
            j = int(rng.choice(np.delete(np.arange(n), range(max(i - 1, 0), min(i + 2, n)))))
        else:
            near = [k for k in tree.query_ball_point(positions_ref[i], pair_radius) if abs(k - i) > 1]
            j = int(near[rng.integers(len(near))])
        delta = np.array([rng.uniform(-half, half), rng.uniform(-half, half), rng.uniform(-np.pi, np.pi)])
        out.append((i, j, delta, np.eye(3)))
    return out, len(edges)


def build(edges: list, initial: np.ndarray, cfg: BackendConfig) -> tuple[PoseGraph, list[int]]:
    """PoseGraph with one generic key family ``x``; returns it and the lc id per edge (-1
    for odometry)."""
    pg = PoseGraph(cfg)
    pg.add_node_generic("x", 0, initial[0])
    pg.add_prior_generic("x", 0, initial[0], PRIOR_COV)
    for k in range(1, len(initial)):
        pg.add_node_generic("x", k, initial[k])
    ids = []
    for i, j, delta, cov in edges:
        odometry = abs(i - j) == 1
        ident = pg.add_between("x", i, "x", j, delta, cov, known_inlier=odometry)
        ids.append(-1 if odometry else ident)
    return pg, ids


def edge_d2(poses: dict, edges: list) -> np.ndarray:
    """Squared Mahalanobis residual ``d²`` of every edge at ``poses``."""
    out = np.empty(len(edges))
    for k, (i, j, delta, cov) in enumerate(edges):
        pred = se2.between(poses[("x", i)], poses[("x", j)])
        r = pred - delta
        r[2] = float(se2.wrap_angle(r[2]))
        out[k] = float(r @ np.linalg.solve(cov, r))
    return out


def positions(poses: dict, n: int) -> np.ndarray:
    return np.array([poses[("x", k)][:2] for k in range(n)])


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=1))))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fraction", type=float, default=0.10)
    ap.add_argument("--pair-radius", type=float, default=5.0,
                    help="outlier node pairs within this distance (graph units); <= 0: any pair")
    ap.add_argument("--inlier-thresholds", type=lambda v: [float(x) for x in v.split(",")],
                    default=[0.05, 0.017, 0.1, 0.5],
                    help="comma list of BackendConfig.inlier_threshold values (d², unitless) to run")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    edges, initial = load_w10000()
    n = len(initial)
    t0 = time.perf_counter()
    ref_pg, _ = build(edges, initial, BackendConfig(kind="lm"))
    ref_res = ref_pg.optimize()
    ref = positions(ref_res.poses, n)
    t_ref = time.perf_counter() - t0
    d2 = edge_d2(ref_res.poses, edges)
    noise = (float(np.max(d2)), float(np.mean(d2)) / 3.0)
    bad_edges, n_orig = add_outliers(edges, ref, args.fraction, np.random.default_rng(args.seed), args.pair_radius)
    rows = []
    runs = [(f"gnc-tls, threshold {t:g}", BackendConfig(inlier_threshold=t)) for t in args.inlier_thresholds]
    for label, cfg in [*runs, ("lm (no robustness)", BackendConfig(kind="lm"))]:
        pg, ids = build(bad_edges, initial, cfg)
        t0 = time.perf_counter()
        res = pg.optimize()
        wall = time.perf_counter() - t0
        w_out = np.array([res.lc_weights[i] for i in ids[n_orig:]])
        w_in = np.array([res.lc_weights[i] for i in ids[:n_orig] if i >= 0])
        rows.append((label, rmse(positions(res.poses, n), ref), float(np.mean(w_out < 0.5)),
                     float(np.mean(w_in >= 0.5)), res.iterations, wall))
        print(rows[-1], flush=True)
    n_lc = sum(1 for i, j, _, _ in edges if abs(i - j) != 1)
    write_report(args, n, len(edges), n_lc, len(bad_edges) - n_orig, t_ref, rows, noise)
    return 0


def reading(thresholds: list[float], rows: list) -> list[str]:
    """How the result depends on the threshold, from the GNC rows of this run."""
    out = ["Reading: GNC-TLS needs its threshold within the inliers' residual envelope. Looser, false",
           "closures between nearby nodes can be satisfied by bending the graph a little along the",
           "way (each true edge still below the threshold) and GNC settles in that wrong basin;",
           "tighter, true closures are dropped. In this run:"]
    for t, (_, err, rej, kept, _, _) in zip(thresholds, rows):
        out.append(f"- threshold {t:g}: RMSE {err:.4g}; {1 - rej:.2%} of the outliers kept,"
                   f" {1 - kept:.2%} of the true closures dropped.")
    return out + [""]


def write_report(args: argparse.Namespace, n: int, n_edges: int, n_lc: int, n_out: int,
                 t_ref: float, rows: list, noise: tuple[float, float]) -> None:
    gnc = rows[0]  # the first threshold (0.05 by default) is the one judged
    lines = [
        "# Back-end on w10000 with random outlier loop closures",
        "",
        (f"Command: `python benchmarks/speed/backend_w10000.py --seed {args.seed} --fraction {args.fraction}"
         f" --pair-radius {args.pair_radius} --inlier-thresholds {','.join(f'{t:g}' for t in args.inlier_thresholds)}`"),
        "",
        (f"- Graph: {n} poses, {n_edges} edges ({n_edges - n_lc} odometry = consecutive ids,"
        f" {n_lc} loop closures); unit information on every edge (TORO format)."),
        (f"- Outliers added: {n_out} ({args.fraction:.0%} of the loop closures), seed {args.seed}:"
         f" node i uniform, node j uniform among nodes within {args.pair_radius} graph units of i"
         " (not i's id neighbours), relative pose uniform (translation ± that radius, yaw ± π),"
         " unit noise like the true edges. Pairs are drawn locally (true closures span ≈ 1 unit)"
         " because thousands of edges between arbitrary far-apart nodes destroy the graph's"
         " sparsity: the Cholesky factor of every inner LM solve becomes nearly dense"
         " (`--pair-radius 0` draws such global pairs; a run was stopped after 20 min, >2.7 GB)."),
        f"- Reference: plain LM on the outlier-free graph, {t_ref:.1f} s (build + solve).",
        (f"- Inlier threshold: w10000's edges carry *unit* information, but at the optimum their"
         f" residuals are far smaller: every true edge has d² ≤ {noise[0]:.3f} (largest) and the"
         f" per-axis variance is σ̂² ≈ {noise[1]:.4f} (mean d² / 3), so the file's covariance overstates the"
         f" noise ≈ {1 / noise[1]:.0f}×. The default χ²₃(0.99) = 11.345 on unit information then accepts any"
         " closure within ≈ 3.4 units, which a false closure between nearby nodes often is."
         f" The thresholds run (d², unitless, on the file's unit information): 0.05 ≈ the largest"
         f" true-edge residual; 0.017 = χ²₃(0.99)·σ̂², the calibrated 99 % gate; 0.1 and 0.5 looser."
         " Otherwise `BackendConfig()` defaults: GNC-TLS, μ step 2.0, odometry and the node-0 prior"
         " known inliers."),
        "",
        "| solver | position RMSE vs outlier-free optimum | outliers weighted < 0.5 | true closures weighted ≥ 0.5 | GNC iterations | solve wall s |",
        "|---|---|---|---|---|---|",
    ]
    for label, err, rej, kept, iters, wall in rows:
        lines.append(f"| {label} | {err:.4g} | {rej:.2%} | {kept:.2%} | {iters} | {wall:.1f} |")
    lines += [
        "",
        (f"Targets (first row, `{gnc[0]}`): RMSE ≤ 0.05 → **{'met' if gnc[1] <= 0.05 else 'missed'}** ({gnc[1]:.4g});"
        f" outliers rejected ≥ 95 % → **{'met' if gnc[2] >= 0.95 else 'missed'}** ({gnc[2]:.2%})."),
        "Wall times are on a shared 2-core machine.",
        "",
    ]
    lines += reading(args.inlier_thresholds, rows[: len(args.inlier_thresholds)])
    lines += [
        "Two diagnostics of the wrong basin (GNC started from the outlier-free optimum; closures",
        "added in 1000-node batches) are not repeated here; their results are in docs/backend.md.",
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))


if __name__ == "__main__":
    raise SystemExit(main())

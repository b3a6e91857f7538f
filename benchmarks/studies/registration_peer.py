"""Peer comparison: our TEASER-style solver vs Open3D's RANSAC on the same correspondences.

Target: "on the same correspondences, the TEASER-style solver is at least as
accurate as open3d's ``registration_ransac_based_on_correspondence`` and degrades less
when the inlier share drops".

Each trial draws ``--correspondences`` putative matches between a source keypoint set
(x, y in ±200 m, depth 80-140 m) and its image under a random planar transform (any yaw,
±300 m, depth offset ±5 m) with 1 m horizontal / 0.3 m depth noise; a share of them is
replaced by random outliers. Both solvers get identical inputs as 3-D points
``(x, y, depth)``; Open3D estimates a full rigid 3-D transform (its rotation error is the
full 3-D angle, which includes any tilt; the yaw-only error is reported too), ours the
planar pose + depth offset. Success =
rotation error < 2° and translation error < 5 m (one 5 m grid cell).

    python benchmarks/studies/registration_peer.py --out results/registration

writes ``peer.md`` (summary tables), ``peer.csv`` (one row per trial and solver),
``peer.json``, and — second table — both solvers on the *feature* correspondences of
submap pairs (fractal, canyon, Monterey; ``--top-k`` nearest descriptors per feature)
in ``peer_features.csv``. Without Open3D (``pip install open3d``; it needs the system library
libusb-1.0-0) the script reports that and compares nothing (exit 0).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from cslam_sim.core.se2 import rot2
from cslam_sim.mapping.features import extract_features, knn_correspondences
from cslam_sim.testing.registration_peer import (
    BOUND_M,
    NOISE_DEPTH_M,
    NOISE_XY_M,
    ROT_OK_DEG,
    TRANS_OK_M,
    errors,
    run,
    solve_open3d,
    solve_ours,
    summarise,
)
from cslam_sim.world.terrain import build_terrain

def load_open3d():
    """The open3d module, or None if it cannot be imported."""
    try:
        import open3d
    except (ImportError, OSError) as err:  # OSError: e.g. a missing libusb-1.0
        print(f"open3d unavailable ({type(err).__name__}: {err}); peer comparison skipped")
        return None
    return open3d


def feature_correspondences(pair, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Each source feature matched to its ``k`` nearest descriptors (best first)."""
    fa, fb = extract_features(pair.src), extract_features(pair.dst)
    if len(fa) == 0 or len(fb) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3))
    ia, ib = knn_correspondences(fa, fb, k).T
    return (np.column_stack([fa.xy[ia], fa.depth[ia]]),
            np.column_stack([fb.xy[ib], fb.depth[ib]]))


def run_features(o3d, pairs_per_kind: int, k: int, seed: int) -> list[dict]:
    """Both solvers on feature correspondences of real submap pairs (no refinement): one
    row per pair and solver; errors as the displacement at the source submap centre."""
    from cslam_sim.testing import registration_pairs as pm
    rows = []
    for kind in ("fractal", "canyon", "monterey"):
        terrain = (build_terrain({"kind": "grid", "path": "builtin:monterey"},
                                 np.random.default_rng(0)) if kind == "monterey"
                   else pm.terrain_of(kind))
        rng = np.random.default_rng([seed, 7])
        for trial in range(pairs_per_kind):
            pair = pm.make_pair(terrain, rng)
            src, dst = feature_correspondences(pair, k)
            if len(src) < 3:
                continue
            true = np.eye(4)
            true[:2, :2] = rot2(pair.true_pose[2])
            true[:3, 3] = [pair.true_pose[0], pair.true_pose[1], pair.true_dz]
            centre = np.array([pair.src.x0 + pair.src.width_m / 2,
                               pair.src.y0 + pair.src.height_m / 2, np.nanmean(pair.src.z), 1.0])
            moved = true[:2, :2] @ src[:, :2].T + true[:2, 3:4]
            share = float(np.mean(np.linalg.norm(moved.T - dst[:, :2], axis=1) < 5.0))
            for name, (est, dt) in (("ours", solve_ours(src, dst, 5.0, 1.5)),
                                    ("open3d_ransac", solve_open3d(o3d, src, dst, trial, 5.0))):
                rot, yaw, _ = errors(est, true)
                shift = float(np.linalg.norm((est @ centre - true @ centre)[:3]))
                rows.append({"solver": name, "kind": kind, "trial": trial,
                             "correspondences": len(src), "inlier_share": share,
                             "rot_err_deg": rot, "yaw_err_deg": yaw, "shift_err_m": shift,
                             "success": bool(rot < ROT_OK_DEG and shift < TRANS_OK_M),
                             "time_s": dt})
    return rows


def feature_table(rows: list[dict], k: int) -> list[str]:
    lines = [
        "",
        "## Feature correspondences of submap pairs",
        "",
        (f"Submap pairs of `cslam_sim.testing.registration_pairs` (80×80 cells of 5 m, "
         f"50-70 % overlap, ±30° yaw); each source feature matched to its {k} nearest "
         "descriptors; both solvers with a 5 m bound, no refinement or verification. Error "
         "= displacement at the source submap centre; success < 5 m and < 2°."),
        "",
        ("| terrain | solver | pairs | mean correspondences | mean inlier share | success | "
         "median yaw err (°) | median shift err (m) | median time (s) |"),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for kind in dict.fromkeys(r["kind"] for r in rows):
        for solver in ("ours", "open3d_ransac"):
            sel = [r for r in rows if r["kind"] == kind and r["solver"] == solver]
            lines.append(
                f"| {kind} | {solver} | {len(sel)} | "
                f"{np.mean([r['correspondences'] for r in sel]):.0f} | "
                f"{np.mean([r['inlier_share'] for r in sel]):.0%} | "
                f"{np.mean([r['success'] for r in sel]):.0%} | "
                f"{np.median([r['yaw_err_deg'] for r in sel]):.3f} | "
                f"{np.median([r['shift_err_m'] for r in sel]):.2f} | "
                f"{np.median([r['time_s'] for r in sel]):.3f} |")
    return lines


def _fmt(v) -> str:
    return "–" if v is None else f"{v:.3f}"


def write(out_dir: Path, rows: list[dict], summary: list[dict], args, version: str,
          feature_rows: list[dict]) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    with open(out_dir / "peer.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (out_dir / "peer.json").write_text(json.dumps({"summary": summary, "open3d": version,
                                                   "correspondences": args.correspondences,
                                                   "trials": args.trials, "seed": args.seed},
                                                  indent=1))
    lines = [
        "# Registration peer comparison: TEASER-style solver vs Open3D RANSAC",
        "",
        (f"Produced by `python benchmarks/studies/registration_peer.py --out {args.out} "
         f"--correspondences {args.correspondences} --trials {args.trials} --seed {args.seed} "
         f"--feature-pairs {args.feature_pairs} --top-k {args.top_k}` (open3d {version})."),
        "",
        (f"{args.correspondences} putative correspondences per trial, {args.trials} trials per "
        f"inlier share; noise {NOISE_XY_M} m (x, y) and {NOISE_DEPTH_M} m (depth); both solvers "
        f"with a {BOUND_M} m inlier bound. Success = rotation error < {ROT_OK_DEG}° and "
        f"translation error < {TRANS_OK_M} m. Open3D: `registration_ransac_based_on_correspondence`, "
        "point-to-point, ransac_n 3, edge-length (0.9) and distance checkers, "
        "100 000 iterations / 0.999 confidence; it estimates a full 3-D rigid transform, so "
        "its rotation error is the full 3-D angle (tilt included); the yaw column is the "
        "heading error alone. Ours estimates yaw, x, y and a depth offset (rotation error = "
        "yaw error)."),
        "",
        ("| inlier share | solver | success | median rot err (°) | median yaw err (°) | "
         "median trans err (m) | mean rot err, successes (°) | mean trans err, successes (m) | "
         "median time (s) |"),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summary:
        lines.append(
            f"| {s['inlier_share']:.0%} | {s['solver']} | {s['success_rate']:.0%} | "
            f"{_fmt(s['median_rot_err_deg'])} | {_fmt(s['median_yaw_err_deg'])} | "
            f"{_fmt(s['median_trans_err_m'])} | "
            f"{_fmt(s['mean_rot_err_ok_deg'])} | {_fmt(s['mean_trans_err_ok_m'])} | "
            f"{_fmt(s['median_time_s'])} |")
    if feature_rows:
        lines += feature_table(feature_rows, args.top_k)
        with open(out_dir / "peer_features.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(feature_rows[0]))
            w.writeheader()
            w.writerows(feature_rows)
    (out_dir / "peer.md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default="results/registration")
    p.add_argument("--correspondences", type=int, default=300)
    p.add_argument("--trials", type=int, default=30)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--feature-pairs", type=int, default=20,
                   help="submap pairs per terrain for the feature-correspondence table (0: skip)")
    p.add_argument("--top-k", type=int, default=3, help="descriptor neighbours per feature")
    args = p.parse_args(argv)
    o3d = load_open3d()
    if o3d is None:
        return 0
    rows = run(o3d, args.correspondences, args.trials, args.seed)
    summary = summarise(rows)
    feature_rows = run_features(o3d, args.feature_pairs, args.top_k, args.seed) \
        if args.feature_pairs else []
    write(Path(args.out), rows, summary, args, o3d.__version__, feature_rows)
    for s in summary:
        print(f"{s['inlier_share']:>5.0%} {s['solver']:>14}: success {s['success_rate']:.0%}, "
              f"median rot {s['median_rot_err_deg']:.3f}°, trans {s['median_trans_err_m']:.3f} m, "
              f"{s['median_time_s']:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

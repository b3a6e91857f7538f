"""Front-end registration campaign: success and false-acceptance rates on submap pairs.

The same chain and pair generator as the registration tests (``cslam_sim.testing.registration_pairs``) (TSD features
with a 5×5 window and suppression radius 2, mutual-nearest-neighbour matching, the
TEASER-style solver with no initial guess, overlap-MSE verification with refinement) over
many pairs per terrain kind: same-place pairs (50-70 % overlap, ±30° yaw, ±100 m,
±3 m depth offset, 0.2 m depth noise, 80×80 cells of 5 m) and different-place pairs.

    python benchmarks/studies/registration_campaign.py --out results/registration

writes ``campaign.md`` (per-kind rates) and ``campaign.csv`` (one row per pair); with
``--top-k K`` (each source feature matched to its K nearest descriptors instead of mutual
nearest neighbours) ``campaign_topK.md`` / ``.csv``. Kinds: the test terrains plus the
bundled Monterey Canyon DEM.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

from cslam_sim.core.se2 import transform_points, wrap_angle
from cslam_sim.mapping.features import extract_features, knn_correspondences
from cslam_sim.slam.registration import register_correspondences
from cslam_sim.slam.verify import verify_alignment
from cslam_sim.world.terrain import build_terrain

MONTEREY = {"kind": "grid", "path": "builtin:monterey"}



def _errors(pairs, pair, pose: np.ndarray) -> tuple[float, float]:
    c = np.array([[pair.src.x0 + pair.src.width_m / 2, pair.src.y0 + pair.src.height_m / 2]])
    shift = float(np.linalg.norm(transform_points(pose, c) - transform_points(pair.true_pose, c)))
    return shift, float(np.degrees(abs(float(wrap_angle(pose[2] - pair.true_pose[2])))))


def register_top_k(src, dst, k: int):
    """The chain with each source feature matched to its k nearest descriptors (more
    inliers and many more outliers for the solver)."""
    fa, fb = extract_features(src), extract_features(dst)
    if len(fa) == 0 or len(fb) == 0:
        return False, np.zeros(3), 0.0
    ia, ib = knn_correspondences(fa, fb, k).T
    res = register_correspondences(np.column_stack([fa.xy[ia], fa.depth[ia]]),
                                   np.column_stack([fb.xy[ib], fb.depth[ib]]))
    if not res.success:
        return False, res.pose, res.dz
    v = verify_alignment(src, dst, res.pose, res.dz)
    return v.accepted, v.pose, v.dz


def run(pairs_per_kind: int, seed: int, top_k: int = 0) -> list[dict]:
    from cslam_sim.testing import registration_pairs as pm
    rows = []
    for kind in [*pm.TERRAINS, "monterey"]:
        terrain = (build_terrain(MONTEREY, np.random.default_rng(0)) if kind == "monterey"
                   else pm.terrain_of(kind))
        for same in (True, False):
            rng = np.random.default_rng([seed, int(same)])
            for k in range(pairs_per_kind):
                pair = pm.make_pair(terrain, rng, same_place=same)
                t0 = time.perf_counter()
                if top_k:
                    accepted, pose, dz = register_top_k(pair.src, pair.dst, top_k)
                else:
                    accepted, pose, dz = pm.register_grids(pair.src, pair.dst)
                dt = time.perf_counter() - t0
                shift, yaw = _errors(pm, pair, pose)
                rows.append({
                    "kind": kind, "same_place": same, "pair": k, "overlap": pair.overlap,
                    "relief_std_m": pm.relief_std(pair), "accepted": bool(accepted),
                    "correct": bool(accepted and pm.is_correct(pair, pose)),
                    "shift_err_m": shift if accepted else None,
                    "yaw_err_deg": yaw if accepted else None,
                    "dz_err_m": abs(dz - pair.true_dz) if accepted else None, "time_s": dt,
                })
    return rows


def write(out: Path, rows: list[dict], args, stem: str = "campaign") -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / f"{stem}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = [
        "# Front-end registration campaign (TEASER-style solver, no initial guess)",
        "",
        (f"Produced by `python benchmarks/studies/registration_campaign.py --out {args.out} "
         f"--pairs {args.pairs} --seed {args.seed} --top-k {args.top_k}`. Pair generator and "
         "chain: `cslam_sim.testing.registration_pairs`; matching: "
         + ("mutual nearest neighbours" if not args.top_k else f"each source feature to its "
            f"{args.top_k} nearest descriptors") + ". 'monterey' = the bundled Monterey "
         "Canyon DEM (8 m cells, resampled to 5 m). Correct = accepted, < 1 cell (5 m) at the submap "
         "centre and < 2°. 'rough' = both submaps' depth std > 5 m."),
        "",
        ("| kind | same-place pairs | rough pairs | correct / rough | accepted (all) | "
         "accepted but wrong | median shift err (m) | median yaw err (°) | different-place "
         "pairs accepted | median time per pair (s) |"),
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for kind in dict.fromkeys(r["kind"] for r in rows):
        same = [r for r in rows if r["kind"] == kind and r["same_place"]]
        diff = [r for r in rows if r["kind"] == kind and not r["same_place"]]
        rough = [r for r in same if r["relief_std_m"] > 5.0]
        acc = [r for r in same if r["accepted"]]
        wrong = [r for r in acc if not r["correct"]]
        rate = f"{sum(r['correct'] for r in rough)}/{len(rough)}" if rough else "–"
        med_s = f"{np.median([r['shift_err_m'] for r in acc]):.2f}" if acc else "–"
        med_y = f"{np.median([r['yaw_err_deg'] for r in acc]):.3f}" if acc else "–"
        lines.append(
            f"| {kind} | {len(same)} | {len(rough)} | {rate} | {len(acc)}/{len(same)} | "
            f"{len(wrong)} | {med_s} | {med_y} | {sum(r['accepted'] for r in diff)}/{len(diff)} | "
            f"{np.median([r['time_s'] for r in same + diff]):.3f} |")
    (out / f"{stem}.md").write_text("\n".join(lines) + "\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default="results/registration")
    p.add_argument("--pairs", type=int, default=60, help="pairs per kind and per case")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--top-k", type=int, default=0,
                   help="match each source feature to its k nearest descriptors (0 or 1: mutual NN)")
    args = p.parse_args(argv)
    rows = run(args.pairs, args.seed, args.top_k)
    stem = "campaign" if not args.top_k else f"campaign_top{args.top_k}"
    write(Path(args.out), rows, args, stem)
    print((Path(args.out) / f"{stem}.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())

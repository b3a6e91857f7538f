"""TTT front-end registration on codec-restored submaps of a real mission, with and without
the single-match oriented-hypothesis fallback (``server.frontend.hypotheses``).

1. Generate the submaps of a scenario's mission (default: ``scenarios/default.yaml``;
   vehicles, MBES and submapping only).
2. Pairs: ``--near`` random pairs whose true footprints overlap by more than 30 % of the
   smaller one (intra-vehicle pairs at least 2 submaps apart), ``--far`` random pairs whose
   footprints do not overlap at all.
3. Each submap is coded and restored with each codec (``raw`` = the grid itself), and the
   TTT front-end registers the later submap of each pair onto the earlier one exactly as the
   server does (smoothing, TSD features, 3-nearest-descriptor matches, TEASER-style solver,
   overlap-MSE verification, then optionally the fallback).
4. A registration is correct when it moves the source submap's centre to within 10 m of
   where the true relative pose puts it.

    python benchmarks/studies/registration_codec_pairs.py --out results/registration

writes ``codec_pairs.md``.
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec
from cslam_sim.core import se2
from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission
from cslam_sim.slam.config import FrontendConfig
from cslam_sim.slam.loop_closure import MapEntry, TttFrontend

ROOT = Path(__file__).resolve().parents[2]


def footprint(sub, truth) -> tuple[float, float, float, float]:
    p = truth[sub.product_key].points_true_world
    return float(p[:, 0].min()), float(p[:, 0].max()), float(p[:, 1].min()), float(p[:, 1].max())


def overlap(a, b, truth) -> float:
    xa0, xa1, ya0, ya1 = footprint(a, truth)
    xb0, xb1, yb0, yb1 = footprint(b, truth)
    ox = max(0.0, min(xa1, xb1) - max(xa0, xb0))
    oy = max(0.0, min(ya1, yb1) - max(ya0, yb0))
    return ox * oy / min((xa1 - xa0) * (ya1 - ya0), (xb1 - xb0) * (yb1 - yb0))


def true_relative(src, dst, truth) -> np.ndarray:
    """Pose taking ``src``'s DR-frame points to ``dst``'s DR frame (the registration's)."""
    cs = se2.compose(truth[src.product_key].anchor_true, se2.inverse(src.anchor_dr))
    cd = se2.compose(truth[dst.product_key].anchor_true, se2.inverse(dst.anchor_dr))
    return se2.compose(se2.inverse(cd), cs)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", type=Path, default=ROOT / "scenarios" / "default.yaml")
    ap.add_argument("--codecs", default="raw,png,ido,id,pca-f")
    ap.add_argument("--near", type=int, default=60)
    ap.add_argument("--far", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "registration")
    args = ap.parse_args()
    scenario = load_scenario(args.scenario, [])
    t0 = time.perf_counter()
    mission = Mission(scenario)
    mission.run()
    subs, truth = mission.submaps, mission.truth
    t_gen = time.perf_counter() - t0
    rng = np.random.default_rng(args.seed)
    ordered = list(itertools.combinations(subs, 2))
    near = [(a, b) for a, b in ordered
            if not (a.vehicle == b.vehicle and abs(a.index - b.index) < 2) and overlap(a, b, truth) > 0.3]
    far = [(a, b) for a, b in ordered if overlap(a, b, truth) == 0.0]
    near = [near[i] for i in rng.choice(len(near), min(args.near, len(near)), replace=False)]
    far = [far[i] for i in rng.choice(len(far), min(args.far, len(far)), replace=False)]
    rows = []
    for kind in args.codecs.split(","):
        codec = None if kind == "raw" else build_codec({"kind": kind})
        ctx = CodecContext()
        grids = {s.key: s.grid if codec is None else codec.decode(codec.encode(s.grid, ctx), ctx)
                 for s in subs}
        for fallback in (False, True):
            fe = TttFrontend(FrontendConfig(hypotheses=fallback))
            entries = {s.key: MapEntry(s.key, s.index, grids[s.key], s.anchor_dr, s.anchor_cov, 0.0)
                       for s in subs}
            good = wrong = 0
            t1 = time.perf_counter()
            for a, b in near:  # register the later submap (b) onto the earlier (a)
                att = fe.register(entries[b.key], entries[a.key], None)
                if not att.accepted:
                    continue
                c = np.array([[b.grid.x0 + b.grid.width_m / 2, b.grid.y0 + b.grid.height_m / 2]])
                err = np.linalg.norm(se2.transform_points(att.pose, c)
                                     - se2.transform_points(true_relative(b, a, truth), c))
                good += err < 10.0
                wrong += err >= 10.0
            t_near = time.perf_counter() - t1
            t1 = time.perf_counter()
            false_acc = sum(fe.register(entries[b.key], entries[a.key], None).accepted for a, b in far)
            t_far = time.perf_counter() - t1
            rows.append((kind, fallback, good, wrong, false_acc, 1000 * t_near / len(near),
                         1000 * t_far / len(far)))
            print(rows[-1], flush=True)
    lines = [
        "# TTT registration on codec-restored submaps, with and without the oriented-hypothesis fallback",
        "",
        f"Command: `python benchmarks/studies/registration_codec_pairs.py --codecs {args.codecs}"
        f" --near {args.near} --far {args.far} --seed {args.seed}`",
        "",
        f"Scenario `{args.scenario.name}`: {len(subs)} submaps ({t_gen:.0f} s to simulate);"
        f" {len(near)} pairs overlapping > 30 % (true footprints), {len(far)} pairs not overlapping."
        " Correct = the source centre within 10 m of its true place.",
        "",
        "| codec | fallback | correct (of near) | wrong accepted (near) | accepted (of far) | ms per near pair | ms per far pair |",
        "|---|---|---|---|---|---|---|",
    ]
    for kind, fb, good, wrong, fa, tn, tf in rows:
        lines.append(f"| {kind} | {'on' if fb else 'off'} | {good} / {len(near)} | {wrong} | {fa} / {len(far)}"
                     f" | {tn:.0f} | {tf:.0f} |")
    lines.append("")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "codec_pairs.md").write_text("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

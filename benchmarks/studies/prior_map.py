"""Localising against last week's map: a prior mission's submap store reused by today's.

    python benchmarks/studies/prior_map.py [--scenarios default monterey]

For each scenario: the **prior** mission (seed 1, ``ideal`` channel, DR noise level 0.01)
writes its store; **today's** mission (seed 2, the scenario's own 200 bps channel, its own
DR noise) runs once without and once with ``server.prior_map`` set to that store. Both
missions survey the same seabed (``terrain.seed: 1`` on synthetic terrain; a real grid is
the same seabed anyway). Reported: today's ATE with / without the prior map and DR's, the
loop closures against the prior map, and the prior's own anchor error (the stored anchor
estimates against the prior mission's true pose at each anchor time). Writes
results/store/prior_map.md.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def anchor_errors(store_path: Path, result) -> np.ndarray:  # noqa: ANN001
    """Horizontal error (m) of every stored anchor estimate vs the true pose at its time."""
    from cslam_sim.mapping.store import open_store

    store = open_store(store_path)
    try:
        errs = []
        for key, (pose, _cov, _v) in store.anchors().items():
            tr = result.trajectories[key[1]]
            k = int(np.argmin(np.abs(tr.t_s - store.get(key).t_anchor_s)))
            errs.append(float(np.hypot(*(pose[:2] - tr.true[k, :2]))))
        return np.asarray(errs)
    finally:
        store.close()


def study(name: str, tmp: Path) -> dict:
    from cslam_sim.experiments.run.mission import run_scenario
    from cslam_sim.scenario import load_scenario

    path = ROOT / "scenarios" / f"{name}.yaml"
    base = load_scenario(path)
    same_seabed = [] if base.terrain.kind == "grid" else ["terrain.seed=1"]
    noise = [f"vehicles.{k}.dr.noise_level=0.01" for k in range(len(base.vehicles))]
    prior_store = tmp / f"{name}_prior.sqlite"
    prior = run_scenario(load_scenario(path, same_seabed + noise + ["comms.channel.kind=ideal"], seed=1),
                         store_path=prior_store)
    errs = anchor_errors(prior_store, prior)
    alone = run_scenario(load_scenario(path, same_seabed, seed=2))
    with_prior = run_scenario(load_scenario(path, same_seabed + [f"server.prior_map={prior_store}"], seed=2))
    against = [r for r in with_prior.loop_closure_rows if r["accepted"] and "/" in str(r["vehicle_a"])]
    return {"name": name, "prior_ate": prior.metrics["ate_m"], "prior_anchor_mean": float(errs.mean()),
            "prior_anchor_max": float(errs.max()), "prior_submaps": len(errs),
            "alone_ate": alone.metrics["ate_m"], "dr_ate": alone.metrics["dr_ate_m"],
            "with_ate": with_prior.metrics["ate_m"], "against": len(against),
            "alone_lc": alone.metrics["loop_closures"]["intra"] + alone.metrics["loop_closures"]["inter"],
            "delivered": with_prior.metrics["packets"]["delivered"], "offered": with_prior.metrics["packets"]["offered"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", nargs="+", default=["default", "monterey"])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "store" / "prior_map.md")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rows = [study(n, Path(tmp)) for n in args.scenarios]
    lines = [
        "# Prior maps: today's mission localising against an earlier mission's store",
        "",
        f"Command: `python benchmarks/studies/prior_map.py --scenarios {' '.join(args.scenarios)}`",
        "",
        "Prior: seed 1, ideal channel, DR noise 0.01. Today: seed 2, the scenario's 200 bps channel and "
        "DR noise. Same seabed (`terrain.seed=1` on synthetic terrain).",
        "",
        "| scenario | prior ATE (m) | prior anchor error mean / max (m) | today DR ATE (m) | today ATE alone (m) "
        "| today ATE with prior (m) | with / alone | closures vs prior | delivered |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['name']} | {r['prior_ate']:.2f} | {r['prior_anchor_mean']:.2f} / {r['prior_anchor_max']:.2f} "
                     f"({r['prior_submaps']} submaps) | {r['dr_ate']:.2f} | {r['alone_ate']:.2f} | {r['with_ate']:.2f} "
                     f"| **{r['with_ate'] / r['alone_ate']:.2f}** | {r['against']} | {r['delivered']}/{r['offered']} |")
    lines += ["", "Target: ATE with the prior ≤ 0.5 × without.", ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

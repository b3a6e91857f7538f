"""Variants of the MSS registration and candidate rules, measured on the pool runs over
seeds 1-10 (and the basin where asked): does a change help SSF against sota, or both, on
seeds it was not chosen on? (docs/mss.md, "Three methods"; results/mss/variants.md).

Each variant sets module constants of ``cslam_sim.slam.mss_scan`` in the worker process
before the run (the shipped values are the ``shipped`` row); sota and ssf always share
them, so only scan formation differs between the two. Every run is recorded in
``results/mss/variants.json`` as it finishes; ``--report`` writes the page from it.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cslam_sim.testing.study_runs import MSS_SCENARIOS, load_runs, record_runs

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "mss" / "variants.md"
SCENARIOS = MSS_SCENARIOS
@dataclass(frozen=True)
class Variant:
    """What a variant changes: module constants of ``cslam_sim.slam.mss_scan``, scenario
    overrides (``a.b=value``, as ``--set`` takes them), and the change in words."""

    what: str
    constants: dict = field(default_factory=dict)
    overrides: tuple[str, ...] = ()


VARIANTS: dict[str, Variant] = {
    "shipped": Variant("the shipped rules"),
    "previous_rotation": Variant(
        "local candidates: all four scans of the previous rotation instead of the one a rotation earlier",
        {"LOCAL_SCANS": 4}),
    "reregister_8": Variant("SSF registers up to 8 re-rendered pairs again per block instead of 4",
                            {"REREGISTER_PER_BLOCK": 8}),
    "rotation_gate_1deg": Variant("rotation searched within 1° of the current estimate instead of 10°",
                                  {"ROTATION_GATE_RAD": float(np.deg2rad(1.0))}),
    "smear_cov": Variant(("0.006 m² added to each registration's translation variance: two scans' expected DR "
                          "smear at setting A, L·T/4 each (L = 6e-4 m²/s, T = 19.9 s)"),
                         {"EXTRA_XY_VAR_M2": 0.006}),
    "min_peak_0.15": Variant("a registration is accepted from a peak of 0.15 instead of 0.12", {"MIN_PEAK": 0.15}),
    "gnc_backend": Variant(("the batch GNC-TLS back-end (re-solved after every block) instead of iSAM2 with the Cauchy "
                            "kernel; a replaced factor is simply absent from the next solve"),
                           overrides=("server.backend.kind=gnc",)),
}
METHODS = ("dr", "sota", "ssf")


def run_one(job: tuple[str, str, int]) -> dict:
    """One run of ``scenario`` with ``variant``'s constants: each method's mean line error,
    wall RMS and CPU seconds per scan."""
    from cslam_sim.experiments.run.mission import run_scenario
    from cslam_sim.scenario import load_scenario
    from cslam_sim.slam import mss_scan

    variant, name, seed = job
    v = VARIANTS[variant]
    for key, value in v.constants.items():
        if not hasattr(mss_scan, key):
            raise AttributeError(f"cslam_sim.slam.mss_scan has no {key}")
        setattr(mss_scan, key, value)
    m = run_scenario(load_scenario(ROOT / SCENARIOS[name], v.overrides, seed=seed)).metrics
    return {"variant": variant, "name": name, "seed": seed,
            "error_m": {k: m["methods"][k]["mean_error_m"] for k in METHODS},
            "wall_rms_m": {k: m["methods"][k].get("wall_rms_m") for k in METHODS},
            "cpu_per_scan_s": {k: m["timing"]["methods"][k]["time_per_scan_cpu_s"] for k in METHODS}}


def _summary(rows: list[dict]) -> str:
    err = {k: float(np.mean([r["error_m"][k] for r in rows])) for k in METHODS}
    wins = sum(r["error_m"]["ssf"] < r["error_m"]["sota"] for r in rows)
    cpu = max(r["cpu_per_scan_s"]["ssf"] for r in rows)
    return (f"{err['dr']:.3f} | {err['sota']:.3f} | {err['ssf']:.3f} | {err['sota'] / err['dr']:.2f} | "
            f"{err['ssf'] / err['sota']:.2f} ({wins}/{len(rows)}) | {cpu:.2f}")


def report(runs: list[dict], command: str) -> str:
    lines = ["# MSS: variants of the registration and candidate rules, seeds 1–5 and 6–10", "",
             f"`{command}`; every run is kept in `variants.json`, `--report` writes this page.", "",
             ("Each variant changes one rule for sota and ssf alike (only scan formation differs "
             "between them). Errors are each seed's mean scan-line error (m), then the mean over the "
             "seeds; ssf/sota is the ratio of those means, with the seeds where ssf's error is below "
             "sota's; CPU = ssf's worst seed, process CPU seconds per scan. Seeds 1–5 are the seeds "
             "of results/mss/methods.md; 6–10 were not looked at before the shipped rules were fixed."), ""]
    for variant, v in VARIANTS.items():
        mine = [r for r in runs if r["variant"] == variant]
        if not mine:
            continue
        shown = ", ".join([f"`{k} = {x}`" for k, x in v.constants.items()] + [f"`{o}`" for o in v.overrides])
        lines += [f"## {variant}", "", f"{v.what}" + (f" ({shown})" if shown else "") + ".", "",
                  "| run | seeds | dr | sota | ssf | sota/dr | ssf/sota (ssf wins) | ssf CPU s per scan, worst |",
                  "|---|---|---|---|---|---|---|---|"]
        for name in SCENARIOS:
            for group in ((1, 2, 3, 4, 5), (6, 7, 8, 9, 10)):
                rows = sorted((r for r in mine if r["name"] == name and r["seed"] in group), key=lambda r: r["seed"])
                if rows:
                    seeds = ",".join(str(r["seed"]) for r in rows)
                    lines.append(f"| {name} | {seeds} | {_summary(rows)} |")
        lines += ["", "Per seed, ssf/sota: " + "; ".join(
            f"{name} " + " ".join(f"{r['seed']}:{r['error_m']['ssf'] / r['error_m']['sota']:.2f}"
                                  for r in sorted((r for r in mine if r["name"] == name), key=lambda r: r["seed"]))
            for name in SCENARIOS if any(r["name"] == name for r in mine)) + ".", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--only", nargs="+", choices=list(SCENARIOS), default=["circles", "S-curves", "rectangles"])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 11)))
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--report", action="store_true", help="only write the page from the recorded runs")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    raw = args.out.with_suffix(".json")
    runs = load_runs(raw)
    command = ("python benchmarks/studies/mss_variants.py --jobs 2` (the pool runs), then `python "
               "benchmarks/studies/mss_variants.py --jobs 2 --variants shipped previous_rotation --only basin "
               "--seeds 1 2 3")
    if not args.report:
        jobs = [(v, n, s) for v in args.variants for n in args.only for s in args.seeds]
        runs = record_runs(run_one, jobs, raw, args.jobs, show=lambda rec: " ".join(
            [str(rec[k]) for k in ("variant", "name", "seed")] + [f"{k} {rec['error_m'][k]:.4f}" for k in METHODS]))
    runs.sort(key=lambda r: (list(VARIANTS).index(r["variant"]), list(SCENARIOS).index(r["name"]), r["seed"]))
    args.out.write_text(report(runs, command))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

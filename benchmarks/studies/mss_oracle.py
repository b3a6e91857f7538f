"""What limits the MSS methods in the pool: the same runs with sota's scans formed from the
*true* line poses (an oracle of scan formation: the best any scan formation can give
with our registration, candidates and back-end), and with each vehicle's first scan drawn
in the frame of its first line (the start pose, known exactly) instead of its middle line
(docs/mss.md, "What limits the methods"; results/mss/oracle.md).

This is a diagnostic: the oracle reads the truth side table on the server, which no
method may do. The variants are applied in the worker process before its one run: the
oracle wraps ``Method._add_block`` of ``cslam_sim.slam.mss_scan`` for ``sota`` (its
``form_new`` then gets the lines' true poses), the first-scan variant wraps
``cslam_sim.mapping.ssf.reference_index``. ``dr`` and ``ssf`` run as shipped in the
oracle variants (their rows equal the shipped ones). Every run is recorded in
``results/mss/oracle.json`` as it finishes; ``--report`` writes the page from it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cslam_sim.testing.study_runs import MSS_SCENARIOS, load_runs, record_runs

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "mss" / "oracle.md"
SCENARIOS = MSS_SCENARIOS
POOL = ("circles", "S-curves", "rectangles")
VARIANTS = {
    "shipped": "the shipped methods",
    "oracle": "sota's scans formed once from the true line poses (the rest as shipped)",
    "oracle_first_scan": "the oracle, and every method's first scan drawn at its first line",
    "first_scan": "every method's first scan drawn at its first line (no oracle)",
}
METHODS = ("dr", "sota", "ssf")
KEYS = ("mean_error_m", "offset_m", "aligned_error_m")
RECORDED = (*KEYS, "wall_rms_m")


def _first_scan_at_start() -> None:
    from cslam_sim.mapping import ssf

    middle = ssf.reference_index

    def reference_index(lines: range, reference: str = "middle") -> int:
        return middle(lines, "first" if lines.start == 0 else reference)

    ssf.reference_index = reference_index


def _oracle() -> None:
    """sota's ``form_new`` gets every received line's true pose instead of its DR pose."""
    from cslam_sim.core import truth as truth_module
    from cslam_sim.mapping import ssf
    from cslam_sim.slam import mss_scan

    tables: list = []
    make_table = truth_module.TruthTable.__init__

    def init(self, *args, **kwargs) -> None:  # noqa: ANN001, ANN002, ANN003
        make_table(self, *args, **kwargs)
        tables.append(self)

    truth_module.TruthTable.__init__ = init
    true_lines: dict[str, list[np.ndarray]] = {}
    forming = {"vehicle": None}
    form_new = ssf.ScanFormation.form_new

    def oracle_form_new(self, poses: np.ndarray) -> list[int]:  # noqa: ANN001
        if forming["vehicle"] is not None:
            poses = np.vstack(true_lines[forming["vehicle"]])
            if len(poses) != self.n_lines:
                raise RuntimeError(f"oracle: {len(poses)} true poses for {self.n_lines} lines")
        return form_new(self, poses)

    add_block = mss_scan.Method._add_block

    def oracle_add_block(self, rx, vehicle: str, t_s: float) -> None:  # noqa: ANN001
        if self.name != "sota":
            return add_block(self, rx, vehicle, t_s)
        block = rx.content
        held = self.vehicles.get(vehicle)
        if held is None or all(idx != block.index for idx, _ in held.blocks):  # not a duplicate
            key = (vehicle, mss_scan.KIND, block.index)
            table = next(t for t in reversed(tables) if key in t)
            true_lines.setdefault(vehicle, []).append(np.asarray(table[key].extra["line_true"], dtype=float))
        forming["vehicle"] = vehicle
        try:
            return add_block(self, rx, vehicle, t_s)
        finally:
            forming["vehicle"] = None

    ssf.ScanFormation.form_new = oracle_form_new
    mss_scan.Method._add_block = oracle_add_block


def run_one(job: tuple[str, str, int]) -> dict:
    """One run of ``scenario`` under ``variant``: each method's mean line error, its offset
    and its error after the best rigid fit."""
    from cslam_sim.experiments.run.mission import run_scenario
    from cslam_sim.scenario import load_scenario

    variant, name, seed = job
    if variant.startswith("oracle"):
        _oracle()
    if variant.endswith("first_scan"):
        _first_scan_at_start()
    m = run_scenario(load_scenario(ROOT / SCENARIOS[name], seed=seed)).metrics["methods"]
    return {"variant": variant, "name": name, "seed": seed,
            **{key: {k: m[k].get(key) for k in METHODS} for key in RECORDED}}


def _mean(rows: list[dict], key: str, method: str) -> float:
    return float(np.mean([r[key][method] for r in rows]))


def report(runs: list[dict], command: str) -> str:
    lines = ["# MSS pool runs: the oracle of scan formation, and how much of each error is an offset", "",
             f"`{command}` (docs/mss.md, \"What limits the methods\"); every run is kept in `oracle.json`, "
             "`--report` writes this page.", "",
             ("Seeds 1–5 (the basin: 1–3), each seed's mean over its scan-lines, then the mean over seeds (m). "
              "*error*: the unaligned mean line error (Table 2's); *offset*: the length of the mean error vector; "
              "*shape*: the mean error left after the best rigid 2-D fit of the lines onto their true "
              "positions (docs/metrics.md, \"Offset and shape\"). In the oracle variants the sota column "
              "is the oracle: sota's graph, candidates and registration, its scans formed once from the "
              "true line poses (a diagnostic that reads the truth). *wall RMS*: `wall_rms_m`, each line's "
              "strongest return placed with the method's line pose against the nearest true wall face."), ""]
    for variant, what in VARIANTS.items():
        mine = [r for r in runs if r["variant"] == variant]
        if not mine:
            continue
        sota = "oracle" if variant.startswith("oracle") else "sota"
        lines += [f"## {variant}", "", what + ".", "",
                  f"| run | dr error | {sota} error / offset / shape | ssf error / offset / shape | "
                  f"ssf / {sota} (ssf wins) | shape: ssf / {sota} (ssf wins) | wall RMS {sota} / ssf |",
                  "|---|---|---|---|---|---|---|"]
        for name in SCENARIOS:
            rows = sorted((r for r in mine if r["name"] == name), key=lambda r: r["seed"])
            if not rows:
                continue
            cell = {k: " / ".join(f"{_mean(rows, key, k):.3f}" for key in KEYS) for k in ("sota", "ssf")}
            wins = sum(r["mean_error_m"]["ssf"] < r["mean_error_m"]["sota"] for r in rows)
            shape_wins = sum(r["aligned_error_m"]["ssf"] < r["aligned_error_m"]["sota"] for r in rows)
            lines.append(
                f"| {name} | {_mean(rows, 'mean_error_m', 'dr'):.3f} | {cell['sota']} | {cell['ssf']} | "
                f"{_mean(rows, 'mean_error_m', 'ssf') / _mean(rows, 'mean_error_m', 'sota'):.2f} "
                f"({wins}/{len(rows)}) | "
                f"{_mean(rows, 'aligned_error_m', 'ssf') / _mean(rows, 'aligned_error_m', 'sota'):.2f} "
                f"({shape_wins}/{len(rows)}) | "
                f"{_mean(rows, 'wall_rms_m', 'sota'):.3f} / {_mean(rows, 'wall_rms_m', 'ssf'):.3f} |")
        lines += ["", f"Per seed, {sota} and ssf error (offset): " + "; ".join(
            f"{name} " + ", ".join(
                f"{r['seed']}: {r['mean_error_m']['sota']:.3f} ({r['offset_m']['sota']:.3f}) and "
                f"{r['mean_error_m']['ssf']:.3f} ({r['offset_m']['ssf']:.3f})"
                for r in sorted((r for r in mine if r["name"] == name), key=lambda r: r["seed"]))
            for name in SCENARIOS if any(r["name"] == name for r in mine)) + ".", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=list(VARIANTS))
    parser.add_argument("--only", nargs="+", choices=list(SCENARIOS), default=list(POOL))
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--report", action="store_true", help="only write the page from the recorded runs")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    raw = args.out.with_suffix(".json")
    runs = load_runs(raw)
    if not args.report:
        jobs = [(v, n, s) for v in args.variants for n in args.only for s in args.seeds]
        runs = record_runs(run_one, jobs, raw, args.jobs, show=lambda rec: " ".join(
            [str(rec[k]) for k in ("variant", "name", "seed")]
            + [f"{k} {rec['mean_error_m'][k]:.4f}" for k in METHODS]))
    runs.sort(key=lambda r: (list(VARIANTS).index(r["variant"]), list(SCENARIOS).index(r["name"]), r["seed"]))
    args.out.write_text(report(runs, "python benchmarks/studies/mss_oracle.py --jobs 2` (the pool runs), then "
                                     "`python benchmarks/studies/mss_oracle.py --jobs 2 --only basin --seeds 1 2 3 "
                                     "--variants shipped oracle oracle_first_scan"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The three MSS methods (dr, sota, ssf) on the pool runs and the basin, seeds 1-5: the MSS
paper's Tables 2 and 3 in our simulator (docs/mss.md, "Three methods").

Each scenario (``scenarios/mss_pool_{circles,scurves,rectangles}.yaml``,
``scenarios/mss_basin.yaml``) runs once per seed with ``run_scenario``; the table gives
each seed's mean line error and its within-run standard deviation per method (Table 2's
form), the mean over seeds, the targets' ratios, the wall and CPU seconds per scan beside
the sonar's scan time (Table 3's form) and, where the scene has walls, the wall RMS.
Each run is recorded in ``results/mss/methods_<scenario>.json`` as it finishes (one
process per scenario can run at once); ``--report`` writes ``results/mss/methods.md`` from
them.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "mss" / "methods.md"
SCENARIOS = {  # name -> (scenario, Table 2's dr, sota, ssf means (m); None for the basin)
    "circles": ("scenarios/mss_pool_circles.yaml", (0.2899, 0.0300, 0.0304)),
    "S-curves": ("scenarios/mss_pool_scurves.yaml", (0.4030, 0.0404, 0.0357)),
    "rectangles": ("scenarios/mss_pool_rectangles.yaml", (0.3836, 0.1449, 0.0959)),
    "basin": ("scenarios/mss_basin.yaml", None),
}
METHODS = ("dr", "sota", "ssf")


def run_one(job: tuple[str, str, int]) -> dict:
    """One run's ``methods`` and ``timing.methods``."""
    from cslam_sim.experiments.run.mission import run_scenario
    from cslam_sim.scenario import load_scenario, read_yaml

    name, path, seed = job
    data = read_yaml(ROOT / path)
    data["seed"] = seed
    result = run_scenario(load_scenario(data))
    m = result.metrics
    return {"name": name, "seed": seed, "methods": m["methods"], "timing": m["timing"]["methods"],
            "wall_time_s": m["timing"]["wall_time_s"]}


def _fmt(x: float | None, digits: int = 3) -> str:
    return "—" if x is None else f"{x:.{digits}f}"


def table(runs: list[dict], seeds: list[int]) -> str:
    lines = []
    for name, (_, paper) in SCENARIOS.items():
        rows = sorted((r for r in runs if r["name"] == name), key=lambda r: r["seed"])
        if not rows:
            continue
        lines += [f"### {name}", "",
                  "| seed | dr mean ± sd (m) | sota mean ± sd (m) | ssf mean ± sd (m) | sota/dr | ssf/sota | "
                  "wall rms dr / sota / ssf (m) | s per scan dr / sota / ssf (CPU) | scan time (s) |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            mm, t = r["methods"], r["timing"]
            walls = " / ".join(_fmt(mm[k].get("wall_rms_m")) for k in METHODS)
            cpu = " / ".join(_fmt(t[k]["time_per_scan_cpu_s"], 2) for k in METHODS)
            lines.append(f"| {r['seed']} | " + " | ".join(
                f"{mm[k]['mean_error_m']:.3f} ± {mm[k]['error_std_m']:.3f}" for k in METHODS)
                + f" | {mm['sota']['mean_error_m'] / mm['dr']['mean_error_m']:.2f}"
                + f" | {mm['ssf']['mean_error_m'] / mm['sota']['mean_error_m']:.2f}"
                + f" | {walls} | {cpu} | {mm['scan_time_s']:.2f} |")
        mean = {k: float(np.mean([r["methods"][k]["mean_error_m"] for r in rows])) for k in METHODS}
        sd = {k: float(np.mean([r["methods"][k]["error_std_m"] for r in rows])) for k in METHODS}
        cpu = {k: float(np.mean([r["timing"][k]["time_per_scan_cpu_s"] for r in rows])) for k in METHODS}
        wall = {k: float(np.mean([r["timing"][k]["time_per_scan_wall_s"] for r in rows])) for k in METHODS}
        worst = max(r["timing"]["ssf"]["time_per_scan_cpu_s"] for r in rows)
        wins = sum(r["methods"]["ssf"]["mean_error_m"] < r["methods"]["sota"]["mean_error_m"] for r in rows)
        lines += ["", f"Mean over seeds {', '.join(str(r['seed']) for r in rows)}: "
                  + ", ".join(f"{k} {mean[k]:.3f} m (mean within-run sd {sd[k]:.3f})" for k in METHODS)
                  + f"; sota/dr {mean['sota'] / mean['dr']:.2f}, ssf/sota {mean['ssf'] / mean['sota']:.2f}; "
                  f"ssf below sota in {wins} of {len(rows)} seeds."]
        if paper is not None:
            lines.append(f"Table 2: dr {paper[0]:.2f}, sota {paper[1]:.2f}, ssf {paper[2]:.2f} m "
                         f"(sota/dr {paper[1] / paper[0]:.2f}, ssf/sota {paper[2] / paper[1]:.2f}).")
        walls = {k: [r["methods"][k].get("wall_rms_m") for r in rows] for k in METHODS}
        if all(v is not None for v in walls["ssf"]):
            ws = {k: float(np.mean(v)) for k, v in walls.items()}
            lines.append(f"Wall RMS (mean over seeds): dr {ws['dr']:.3f}, sota {ws['sota']:.3f}, "
                         f"ssf {ws['ssf']:.3f} m; ssf/sota {ws['ssf'] / ws['sota']:.2f}.")
        scan_time = rows[0]["methods"]["scan_time_s"]
        lines += [f"Seconds per scan (mean over seeds), CPU: dr {cpu['dr']:.2f}, sota {cpu['sota']:.2f}, "
                  f"ssf {cpu['ssf']:.2f}; wall: dr {wall['dr']:.2f}, sota {wall['sota']:.2f}, ssf {wall['ssf']:.2f}; "
                  f"the sonar's scan {scan_time:.2f} s; ssf's worst seed (CPU) {worst:.2f} s = "
                  f"{worst / scan_time:.2f} of the scan time.", ""]
    return "\n".join(lines)


def _slug(name: str) -> str:
    return name.lower().replace("-", "")


def write_report(out: Path, command: str) -> None:
    """``methods.md`` from every per-scenario record ``methods_<scenario>.json`` beside it."""
    runs: list[dict] = []
    for name in SCENARIOS:
        raw = out.parent / f"{out.stem}_{_slug(name)}.json"
        if raw.exists():
            runs += json.loads(raw.read_text())
    runs.sort(key=lambda r: (list(SCENARIOS).index(r["name"]), r["seed"]))
    text = f"""# MSS: the three methods on the pool runs and the basin (Tables 2 and 3)

`{command}` (docs/mss.md, "Three methods"); each run is recorded in
`{out.stem}_<scenario>.json` as it finishes, and `--report` writes this table from them.

Error = Euclidean distance of each scan-line's final pose to the truth; per seed its mean
and its standard deviation over the run's lines (Table 2's mean ± std), then the mean over
seeds. Seconds per scan = the method's processing (ingesting the lines, forming,
registering, optimising, re-rendering) over the run divided by the run's scans (lines / k),
in process CPU seconds (the machine is shared, so wall seconds, also in the JSON, are
inflated by other processes) beside the sonar's own time for one scan (Table 3's form).
Wall RMS: each line's strongest return above 0.3 placed with the method's final line pose,
its distance to the nearest true wall face, clipped at 1 m.

{table(runs, sorted({r["seed"] for r in runs}))}"""
    out.write_text(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--only", nargs="+", choices=list(SCENARIOS), default=list(SCENARIOS))
    parser.add_argument("--report", action="store_true", help="only write the table from the recorded runs")
    parser.add_argument("--out", type=Path, default=OUT, help="Markdown table to write")
    args = parser.parse_args(argv)
    command = ("python benchmarks/studies/mss_methods.py --only circles` (likewise `S-curves`, `rectangles`, "
               "`basin`, one process each; a seed alone with `--seeds N`), then "
               "`python benchmarks/studies/mss_methods.py --report")
    if not args.report:
        for name in args.only:
            raw = args.out.parent / f"{args.out.stem}_{_slug(name)}.json"
            runs: list[dict] = json.loads(raw.read_text()) if raw.exists() else []
            for seed in args.seeds:
                r = run_one((name, SCENARIOS[name][0], seed))
                runs = [x for x in runs if x["seed"] != seed] + [r]
                runs.sort(key=lambda x: x["seed"])
                raw.parent.mkdir(parents=True, exist_ok=True)
                raw.write_text(json.dumps(runs, indent=1) + "\n")
                print(name, seed, {k: round(r["methods"][k]["mean_error_m"], 3) for k in METHODS}, flush=True)
    write_report(args.out, command)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

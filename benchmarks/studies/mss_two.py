"""Two MSS vehicles in the basin, SSF on board and compact scans over the 200 bps modem
(``scenarios/mss_basin_two.yaml``; docs/mss.md, "Two vehicles"), seeds 1-5.

Each seed runs once with ``run_scenario`` and is recorded in
``results/mss/two_vehicles.json`` as it finishes (``--jobs 2`` runs two seeds at once);
``--report`` writes ``results/mss/two_vehicles.md`` from the record: per seed and vehicle
the mean error of DR, of the on-board estimate as sent and of the server's final
estimate at the reference lines of the scans the server received, the vehicles' own SSF
over all their lines, the registrations across vehicles (accepted, and within 0.3 m and
2° of the truth), the channel's airtime and the CPU seconds per scan.
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "mss_basin_two.yaml"
OUT = ROOT / "results" / "mss" / "two_vehicles.md"
VEHICLES = ("rov1", "rov2")


def run_one(seed: int) -> dict:
    """One seed's ``methods``, ``timing.methods`` and packet counts."""
    from cslam_sim.experiments.run.mission import run_scenario
    from cslam_sim.scenario import load_scenario, read_yaml

    data = read_yaml(SCENARIO)
    data["seed"] = seed
    m = run_scenario(load_scenario(data)).metrics
    packets = {k: m["packets"][k] for k in ("offered", "delivered", "lost", "frames_sent")}
    return {"seed": seed, "methods": m["methods"], "timing": m["timing"]["methods"], "packets": packets,
            "message_bytes_mean": m["packets"]["message_bytes_mean_by_product"].get("mss_onboard"),
            "wall_time_s": m["timing"]["wall_time_s"]}


def _e(r: dict, method: str, v: str) -> float:
    return r["methods"][method]["per_vehicle"][v]["mean_error_m"]


def summary(runs: list[dict]) -> str:
    """The targets' figures over ``runs``: per vehicle the mean over seeds of the server's
    and DR's mean errors and their ratio (each seed's ratio beside it), the registrations
    within 0.3 m and 2°, the airtime and the on-board CPU per scan."""
    lines = []
    for v in VEHICLES:
        dr = float(np.mean([_e(r, "dr", v) for r in runs]))
        est = float(np.mean([_e(r, "ssf", v) for r in runs]))
        per = ", ".join(f"{_e(r, 'ssf', v) / _e(r, 'dr', v):.2f}" for r in runs)
        lines.append(f"{v}: server {est:.3f} m against DR {dr:.3f} m, {est / dr:.2f}× (per seed {per})")
    ok = [r["methods"]["inter_vehicle"]["within_0.3m_2deg"] for r in runs]
    air = [r["methods"]["inter_vehicle"]["airtime_fraction"] for r in runs]
    scan = runs[0]["methods"]["scan_time_s"]
    cpu = max(r["timing"][f"onboard/{v}"]["time_per_scan_cpu_s"] for r in runs for v in VEHICLES)
    return (f"Seeds {', '.join(str(r['seed']) for r in runs)} (means over seeds; target ≤ 0.6× for both): "
            + "; ".join(lines) + f". Registrations across vehicles within 0.3 m and 2°: {', '.join(map(str, ok))} "
            f"(target ≥ 10). Airtime {min(air):.2f}–{max(air):.2f} of the channel (target ≤ 0.60). On-board CPU "
            f"per scan at most {cpu:.2f} s of the sonar's {scan:.2f} s ({cpu / scan:.2f}×).")


def table(runs: list[dict]) -> str:
    lines = [("| seed | vehicle | DR (m) | on board, sent (m) | server (m) | server / DR | own SSF, all lines (m) | "
             "DR, all lines (m) | on-board CPU s per scan |"),
             "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        for v in VEHICLES:
            ob = r["methods"]["onboard"]["per_vehicle"][v]
            lines.append(f"| {r['seed']} | {v} | {_e(r, 'dr', v):.3f} | {_e(r, 'onboard_sent', v):.3f} | "
                         f"{_e(r, 'ssf', v):.3f} | {_e(r, 'ssf', v) / _e(r, 'dr', v):.2f} | "
                         f"{ob['mean_error_m']:.3f} | {ob['dr_mean_error_m']:.3f} | "
                         f"{r['timing'][f'onboard/{v}']['time_per_scan_cpu_s']:.2f} |")
    lines += ["", ("| seed | scans offered / received | bytes per scan | airtime | tried | accepted | "
              "within 0.3 m and 2° | server CPU s per scan |"), "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        i = r["methods"]["inter_vehicle"]
        lines.append(f"| {r['seed']} | {i['scans_offered']} / {i['scans_received']} | {r['message_bytes_mean']:.0f} | "
                     f"{i['airtime_fraction']:.2f} | {i['tried']} | {i['accepted']} | {i['within_0.3m_2deg']} | "
                     f"{r['timing']['server']['time_per_scan_cpu_s']:.3f} |")
    targets = [r for r in runs if r["seed"] <= 5]  # the targets' seeds; any others are held out
    if targets:
        lines += ["", summary(targets)]
    if len(targets) < len(runs):
        lines += ["", summary(runs)]
    return "\n".join(lines)


def write_report(out: Path, command: str) -> None:
    raw = out.with_suffix(".json")
    runs = sorted(json.loads(raw.read_text()), key=lambda r: r["seed"])
    out.write_text(f"""# MSS: two vehicles in the basin, SSF on board, compact scans over 200 bps

`{command}` (docs/mss.md, "Two vehicles"); each seed is recorded in `{raw.name}` as it
finishes, and `--report` writes this page from it.

Errors are Euclidean distances to the truth (m). DR, on board as sent and server: at the
reference line of each compact scan the server received (the population the server
has poses for), means per vehicle. Own SSF, all lines: the vehicle's on-board SSF at the
end of the mission over every one of its scan-lines, beside DR over the same lines.
Airtime: every distinct frame's time on air (data and control) over the mission. CPU
seconds per scan: process CPU (the machine is shared; wall seconds are in the JSON).

{table(runs)}
""")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--jobs", type=int, default=1, help="seeds run at once (processes)")
    parser.add_argument("--report", action="store_true", help="only write the page from the record")
    parser.add_argument("--out", type=Path, default=OUT, help="Markdown page to write")
    args = parser.parse_args(argv)
    command = "python benchmarks/studies/mss_two.py --seeds 1 2 3 4 5 6 7 8 --jobs 2"
    raw = args.out.with_suffix(".json")
    if not args.report:
        runs = [r for r in (json.loads(raw.read_text()) if raw.exists() else []) if r["seed"] not in args.seeds]
        with ProcessPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
            for r in pool.map(run_one, args.seeds):
                runs.append(r)
                raw.parent.mkdir(parents=True, exist_ok=True)
                raw.write_text(json.dumps(sorted(runs, key=lambda x: x["seed"]), indent=1))
                print(f"seed {r['seed']}: " + ", ".join(
                    f"{v} server/DR {_e(r, 'ssf', v) / _e(r, 'dr', v):.2f}" for v in VEHICLES)
                    + f", within 0.3 m/2°: {r['methods']['inter_vehicle']['within_0.3m_2deg']}", flush=True)
    write_report(args.out, command)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

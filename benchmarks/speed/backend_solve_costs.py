"""Where the back-end's solve time goes on a fleet mission: every ``optimize()`` timed.

Runs the fleet scenario's hub and first ``--vehicles`` AUVs for ``--hours`` hours (the
missions of ``benchmarks/speed/scale.py``) in this process, one thread, once per variant,
and times each ``PoseGraph.optimize`` call in process CPU seconds. Each call is one of:
a scheduled full GNC (the first robust solve, growth, the final one), an escalation that
ran a full GNC, an escalation settled by the GNC over the local step's region
(``bounded.escalation: local``), or a cheap step. The run stops when the mission and the
server's final solve are over: nothing is scored. docs/backend.md ("Local escalations")
quotes these numbers.

    python benchmarks/speed/backend_solve_costs.py [--vehicles 10] [--hours 24]
        [--variants full local] [--report]

A variant is the value of ``server.backend.bounded.escalation``. Each run is recorded in
results/backend/solve_costs.json as it finishes (two variants can run side by side, one
process each: pass one variant to each); ``--report`` writes results/backend/solve_costs.md
from the records.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections import defaultdict
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import cslam_sim.slam.backend.graph as graph_module  # noqa: E402 - after the thread counts
from cslam_sim.scenario import load_scenario  # noqa: E402
from cslam_sim.sim.engine import Mission  # noqa: E402
from cslam_sim.sim.pipeline import attach_pipeline  # noqa: E402
from cslam_sim.testing.fleet_missions import scenario_for  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "results" / "backend" / "solve_costs.json"
PAGE = ROOT / "results" / "backend" / "solve_costs.md"
KINDS = ("scheduled full GNC", "escalation: full GNC", "escalation: region GNC", "cheap step")


def timed_mission(vehicles: int, hours: float, escalation: str) -> dict:
    """Run the mission with every ``optimize()`` call timed; the record of the run."""
    calls: list[tuple[str, float, int]] = []
    original = graph_module.PoseGraph.optimize

    def timed(self, final: bool = False):  # noqa: ANN001, ANN202 - PoseGraph.optimize's own
        esc, local, full = self.escalations, self.local_escalations, self.full_solves
        t0 = time.process_time()
        result = original(self, final=final)
        cpu = time.process_time() - t0
        if self.local_escalations > local:
            kind = KINDS[2]
        elif self.full_solves > full:
            kind = KINDS[1] if self.escalations > esc else KINDS[0]
        else:
            kind = KINDS[3]
        calls.append((kind, cpu, len(self._nodes)))
        return result

    scenario = load_scenario(scenario_for(vehicles, hours),
                             overrides=[f"server.backend.bounded.escalation={escalation}"])
    graph_module.PoseGraph.optimize = timed
    try:
        t0 = time.process_time()
        mission = Mission(scenario)
        pipeline = attach_pipeline(mission)
        mission.run(progress=True)
        pipeline.finalize()
        total = time.process_time() - t0
    finally:
        graph_module.PoseGraph.optimize = original
    per_kind: dict[str, list[float]] = defaultdict(list)
    for kind, cpu, _ in calls:
        per_kind[kind].append(cpu)
    return {
        "vehicles": vehicles, "hours": hours, "escalation": escalation,
        "mission_cpu_s": total, "final_nodes": calls[-1][2] if calls else 0,
        "kinds": {k: {"calls": len(per_kind[k]), "cpu_s": sum(per_kind[k]),
                      "max_s": max(per_kind[k], default=0.0)} for k in KINDS},
    }


def record(run: dict) -> None:
    runs = json.loads(RECORD.read_text()) if RECORD.exists() else []
    runs = [r for r in runs if (r["vehicles"], r["hours"], r["escalation"])
            != (run["vehicles"], run["hours"], run["escalation"])]
    RECORD.parent.mkdir(parents=True, exist_ok=True)
    RECORD.write_text(json.dumps(runs + [run], indent=1) + "\n")


def report() -> None:
    runs = json.loads(RECORD.read_text())
    lines = [
        "# Back-end solve costs on the fleet, call by call",
        "",
        "`python benchmarks/speed/backend_solve_costs.py --vehicles V --hours H --variants full`",
        "(and `local`, one process each), then `--report`. Each `PoseGraph.optimize` call is",
        "timed in process CPU seconds (one thread) and classified; the mission runs to its",
        "final solve and is not scored. Variant = `server.backend.bounded.escalation`; the",
        "rest is `scenarios/fleet.yaml` (bounded schedule, local step), seed 1.",
        "",
        "| mission | escalation | " + " | ".join(f"{k}: calls / CPU s (max)" for k in KINDS)
        + " | all solves CPU s | mission CPU s (no scoring) |",
        "|---|---|" + "---|" * (len(KINDS) + 2),
    ]
    for r in sorted(runs, key=lambda r: (r["vehicles"], r["hours"], r["escalation"])):
        cells = [f"{r['kinds'][k]['calls']} / {r['kinds'][k]['cpu_s']:.1f} ({r['kinds'][k]['max_s']:.2f})"
                 for k in KINDS]
        solves = sum(r["kinds"][k]["cpu_s"] for k in KINDS)
        lines.append(f"| {r['vehicles']} × {r['hours']:g} h | {r['escalation']} | " + " | ".join(cells)
                     + f" | {solves:.1f} | {r['mission_cpu_s']:.0f} |")
    lines += ["", "Two variants run side by side on the 2-core machine share it: compare the "
              "CPU seconds within a row, and across rows with that in mind.", ""]
    PAGE.write_text("\n".join(lines))
    print(f"wrote {PAGE}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vehicles", type=int, default=10)
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--variants", nargs="+", choices=("full", "local"), default=["full", "local"])
    ap.add_argument("--report", action="store_true", help="only write the page from the records")
    args = ap.parse_args()
    if not args.report:
        for escalation in args.variants:
            run = timed_mission(args.vehicles, args.hours, escalation)
            record(run)
            print(json.dumps(run), flush=True)
    report()


if __name__ == "__main__":
    main()

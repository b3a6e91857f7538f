"""The server back-end's solve schedules side by side: ``every`` (full GNC after every
accepted closure, the default) against ``bounded`` (docs/backend.md, "Solve schedule").

    python benchmarks/speed/backend_schedule.py [--seeds 1 2 3 4 5] [--fleet-seeds 1]
        [--circle-steps 100 200 400] [--set KEY=VALUE ...] [--keep DIR]
        [--out results/backend/bounded_schedule.md]

Cases: ``scenarios/default.yaml`` at each of ``--seeds`` and ``scenarios/fleet.yaml`` with
``duration_s=7200`` (its two-hour version) at each of ``--fleet-seeds``. Each case runs
``cslam-sim run ... --no-figures --quiet`` once with ``server.backend.schedule=every`` and
once with ``bounded`` (plus the ``--set`` overrides, e.g. ``server.backend.bounded.growth=0.1``),
back to back, each in its own process on one thread (OMP/OpenBLAS/MKL = 1). From each run's
``metrics.json``: ATE, consistency CBEE, accepted closures, true inliers, GNC-rejected,
optimisations, full GNC solves, escalations, ``timing.stages_s.server_backend`` (wall s)
and the child's CPU s. From the two ``loop_closures.csv``: the accepted closures both runs
found whose final decision (GNC weight ≥ 0.5) differs ("flipped"), and those only one run
accepted (its estimates steer the front-end's candidates, so the closure sets can differ).

Each case runs four times: ``every``, ``bounded`` (cheap step LM), and ``bounded`` with
``bounded.step=isam2`` and with ``bounded.step=local``.

Scaling: the circle mission (:func:`circle_mission`, no simulator: a pose graph fed the way
the server feeds it, with a closure rate that stays constant as the mission grows) at each
of ``--circle-steps``, once per variant of ``STEPS``, each in its own one-thread process:
CPU s of all its optimize() calls, full solves, ATE against its truth, false and true
closures rejected by the final solve.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
SCHEDULES = {"every": ["server.backend.schedule=every"],
             "bounded": ["server.backend.schedule=bounded"],
             "bounded isam2": ["server.backend.schedule=bounded", "server.backend.bounded.step=isam2"],
             "bounded local": ["server.backend.schedule=bounded", "server.backend.bounded.step=local"]}
"""The runs of each case: the schedule's overrides."""


def run(scenario: str, seed: int, sets: list[str], out: Path) -> float:
    """Run one mission in a child process; returns its CPU seconds."""
    env = {**os.environ, **ONE_THREAD, "PYTHONPATH": str(ROOT)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    args = [a for kv in sets for a in ("--set", kv)]
    subprocess.run([sys.executable, "-m", "cslam_sim", "run", str(ROOT / scenario), "--seed", str(seed),
                    "--out", str(out), "--overwrite", "--quiet", "--no-figures", *args],
                   env=env, check=True, cwd=tempfile.gettempdir())
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def decisions(folder: Path) -> dict[tuple, bool]:
    """Accepted closure (vehicle/submap pair) -> kept by the final solve (weight ≥ 0.5)."""
    out = {}
    with (folder / "loop_closures.csv").open() as f:
        for row in csv.DictReader(f):
            if row["accepted"].lower() != "true":
                continue
            key = (row["vehicle_a"], row["submap_a"], row["vehicle_b"], row["submap_b"])
            w = row["gnc_weight"]
            out[key] = w == "" or float(w) >= 0.5
    return out


def summary(folder: Path, cpu_s: float) -> dict:
    m = json.loads((folder / "metrics.json").read_text())
    lc = m["loop_closures"]
    return {"ate_m": m["ate_m"], "cbee_m": m["consistency_cbee_m"], "accepted": lc["intra"] + lc["inter"],
            "inliers": lc["inliers"], "rejected": lc["gnc_rejected"], "optimizations": lc["optimizations"],
            "full": lc.get("full_solves"), "escalations": lc.get("escalations"),
            "backend_s": m["timing"]["stages_s"]["server_backend"], "cpu_s": cpu_s}


def compare(every: Path, bounded: Path) -> dict:
    a, b = decisions(every), decisions(bounded)
    both = set(a) & set(b)
    return {"flipped": sorted(k for k in both if a[k] != b[k]), "only_every": len(set(a) - set(b)),
            "only_bounded": len(set(b) - set(a))}


LAP = 36
"""Nodes per lap of the circle mission (one every 10°)."""


def circle_mission(steps: int, cfg_kwargs: dict) -> dict:
    """Two vehicles fly laps of one 200 m circle (the second half a lap behind) with
    drifting odometry; from the second lap on every node closes a loop with the node a
    lap before it (same vehicle) and with the other vehicle's node at that place, one
    closure in 25 is false (30 m and 20° off). optimize() after every step, final solve at
    the end: the number of solves grows with the mission, as on a long survey. Returns CPU
    s of the optimize() calls, full solves, ATE, and the false / true closures rejected."""
    import numpy as np

    from cslam_sim.core import se2
    from cslam_sim.slam.backend import BackendConfig, PoseGraph

    rng = np.random.default_rng(11)
    pg = PoseGraph(BackendConfig(**cfg_kwargs))
    radius, dtheta = 200.0, 2 * np.pi / LAP
    odo_cov = np.diag([0.3**2, 0.3**2, 0.003**2])
    lc_cov = np.diag([0.5**2, 0.5**2, 0.005**2])
    step = np.array([2 * radius * np.sin(dtheta / 2), 0.0, dtheta])
    truth, dr = {}, {}
    for v, char, phase in (("a", "a", 0.0), ("b", "b", np.pi)):
        start = np.array([radius * np.cos(phase), radius * np.sin(phase), phase + np.pi / 2 + dtheta / 2])
        truth[(v, 0)] = dr[(v, 0)] = start
        pg.add_vehicle(v, char, start, np.eye(3) * 1e-6)
    false_ids, true_ids, cpu, n_closures = [], [], 0.0, 0
    for k in range(1, steps + 1):
        for v in ("a", "b"):
            truth[(v, k)] = se2.compose(truth[(v, k - 1)], step)
            delta = step + rng.multivariate_normal(np.zeros(3), odo_cov)
            dr[(v, k)] = se2.compose(dr[(v, k - 1)], delta)
            pg.add_node(v, k, dr[(v, k)])
            pg.add_odometry(v, k - 1, k, delta, odo_cov)
        added = 0
        if k >= LAP:
            for a, b in ((("a", k - LAP), ("a", k)), (("b", k - LAP), ("b", k)), (("b", k - LAP // 2), ("a", k))):
                z = se2.between(truth[a], truth[b]) + rng.multivariate_normal(np.zeros(3), lc_cov)
                wrong = n_closures % 25 == 12
                if wrong:
                    z = se2.compose(z, np.array([30.0, -10.0, 0.35]))
                lc = pg.add_loop_closure(*a, *b, z, lc_cov)
                (false_ids if wrong else true_ids).append(lc)
                n_closures += 1
                added += 1
        if added:
            c0 = time.process_time()
            pg.optimize()
            cpu += time.process_time() - c0
    c0 = time.process_time()
    pg.optimize(final=True)
    cpu += time.process_time() - c0
    est = pg.poses()
    ate = float(np.sqrt(np.mean([np.sum((est[n][:2] - truth[n][:2]) ** 2) for n in truth])))
    return {"nodes": len(truth), "closures": n_closures, "full": pg.full_solves, "cpu_s": cpu, "ate_m": ate,
            "false_rejected": int(sum(pg.lc_weight(i) < 0.5 for i in false_ids)), "false": len(false_ids),
            "true_rejected": int(sum(pg.lc_weight(i) < 0.5 for i in true_ids))}


STEPS = {"every": {"schedule": "every"}, "bounded lm": {"schedule": "bounded"},
         "bounded isam2": {"schedule": "bounded", "bounded": {"step": "isam2"}},
         "bounded isam2, no escalation": {"schedule": "bounded", "bounded": {"step": "isam2", "escalate": False}},
         "bounded local": {"schedule": "bounded", "bounded": {"step": "local"}}}


def synthetic_child(steps: int, variant: str) -> None:
    """Fly one circle mission in this process and print its numbers as JSON."""
    print(json.dumps(circle_mission(steps, STEPS[variant])))


def synthetic(steps: int, variant: str) -> dict:
    env = {**os.environ, **ONE_THREAD, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, __file__, "--synthetic-child", str(steps), variant], env=env,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def fmt(v: object, nd: int = 3) -> str:
    return f"{v:.{nd}f}" if isinstance(v, float) else str(v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, nargs="*", default=[1, 2, 3, 4, 5])
    ap.add_argument("--fleet-seeds", type=int, nargs="*", default=[1])
    ap.add_argument("--circle-steps", type=int, nargs="*", default=[100, 200, 400])
    ap.add_argument("--synthetic-child", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--set", action="append", default=[], dest="sets",
                    help="extra override for the bounded runs (repeatable)")
    ap.add_argument("--keep", type=Path, default=None, help="keep the run folders here")
    ap.add_argument("--out", type=Path, default=ROOT / "results/backend/bounded_schedule.md")
    args = ap.parse_args()
    if args.synthetic_child:
        synthetic_child(int(args.synthetic_child[0]), args.synthetic_child[1])
        return
    scaling = []
    for steps in args.circle_steps:
        scaling.append((steps, {variant: synthetic(steps, variant) for variant in STEPS}))
        print(f"circle mission {steps} steps: done", flush=True)
    cases = [("default", "scenarios/default.yaml", s, []) for s in args.seeds]
    cases += [("fleet 2 h", "scenarios/fleet.yaml", s, ["duration_s=7200"]) for s in args.fleet_seeds]
    work = args.keep or Path(tempfile.mkdtemp(prefix="backend_schedule_"))
    rows = []
    for name, scenario, seed, base in cases:
        res, folders = {}, {}
        for schedule, overrides in SCHEDULES.items():
            sets = [*base, *overrides, *(args.sets if schedule != "every" else [])]
            folder = work / f"{Path(scenario).stem}_s{seed}_{schedule.replace(' ', '_')}"
            t0 = time.perf_counter()
            cpu = run(scenario, seed, sets, folder)
            res[schedule], folders[schedule] = summary(folder, cpu), folder
            print(f"{name} seed {seed} {schedule}: {time.perf_counter() - t0:.0f} s wall", flush=True)
        rows.append((name, seed, res, {k: compare(folders["every"], folders[k]) for k in SCHEDULES if k != "every"}))
    lines = [
        "# Back-end solve schedule: every vs bounded",
        "",
        f"`python benchmarks/speed/backend_schedule.py --seeds {' '.join(map(str, args.seeds))} "
        f"--fleet-seeds {' '.join(map(str, args.fleet_seeds))} "
        f"--circle-steps {' '.join(map(str, args.circle_steps))}"
        + "".join(f" --set {kv}" for kv in args.sets) + "` (one thread per run, the schedules back to back).",
        "",
        "Per run: ATE and consistency CBEE (m), accepted closures / true inliers / rejected by the final "
        "GNC, optimisations / full GNC solves (escalations), back-end wall s "
        "(`timing.stages_s.server_backend`), the run's CPU s. *flipped*: accepted by both runs, "
        "final decision differs; *only e/b*: accepted by one run only.",
        "",
        "| case | seed | schedule | ATE | CBEE | acc / inl / rej | opt / full (esc) | back-end s | CPU s | flipped | only e / b |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, seed, res, cmps in rows:
        for schedule in SCHEDULES:
            r, cmp = res[schedule], cmps.get(schedule)
            extra = f"{len(cmp['flipped'])} | {cmp['only_every']} / {cmp['only_bounded']}" if cmp else " | "
            lines.append(f"| {name} | {seed} | {schedule} | {fmt(r['ate_m'])} | {fmt(r['cbee_m'])} | "
                         f"{r['accepted']} / {r['inliers']} / {r['rejected']} | {r['optimizations']} / "
                         f"{r['full']} ({r['escalations']}) | {fmt(r['backend_s'], 2)} | {fmt(r['cpu_s'], 1)} | "
                         f"{extra} |")
    if scaling:
        lines += ["", "Scaling on the circle mission (`circle_mission`: two vehicles, three closures per step "
                  "from the second lap on, one in 25 false; CPU s of all optimize() calls, one process each; "
                  "full GNC solves; ATE m; false closures rejected / false, true closures rejected):", "",
                  "| steps | nodes | closures | " + " | ".join(STEPS) + " |", "|---|---|---|" + "---|" * len(STEPS)]
        for steps, r in scaling:
            first = next(iter(r.values()))
            cells = [f"{v['cpu_s']:.2f} s, {v['full']} full, ATE {v['ate_m']:.3f}, "
                     f"{v['false_rejected']}/{v['false']} + {v['true_rejected']}" for v in r.values()]
            lines.append(f"| {steps} | {first['nodes']} | {first['closures']} | " + " | ".join(cells) + " |")
    lines += ["", "Flipped closures (vehicle_a, submap_a, vehicle_b, submap_b):", ""]
    lines += [f"- {name} seed {seed}, {k}: {', '.join(map(str, c['flipped'])) or 'none'}"
              for name, seed, _, cmps in rows for k, c in cmps.items()]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

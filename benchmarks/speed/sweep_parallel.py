"""Parallel efficiency, executor equivalence and the kill test of `cslam-sim sweep`,
on the 16-run sweep benchmarks/speed/parallel16.sweep.yaml. Writes results/sweeps/parallel.md.

    python benchmarks/speed/sweep_parallel.py [--work DIR] [--rounds N]

Each configuration runs from an empty output folder in a subprocess; wall time is the
subprocess's, CPU time is user + system of it and every process it waited for (workers
included), and "run CPU" is the sum of the runs' own process CPU from runs.jsonl.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd

from cslam_sim.experiments.sweep.runner import untimed_rows

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SWEEP = HERE / "parallel16.sweep.yaml"
OUT = ROOT / "results" / "sweeps" / "parallel.md"


def sweep_cmd(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "cslam_sim", "sweep", str(SWEEP), "--out", str(out), "--quiet", *extra]


def timed(cmd: list[str]) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "load_before": load}


def run_cpu(out: Path) -> float:
    return sum(json.loads(x)["cpu_s"] for x in (out / "runs.jsonl").read_text().splitlines())


def table(out: Path) -> pd.DataFrame:
    return untimed_rows(pd.read_csv(out / "runs.csv"))


def kill_test(work: Path) -> dict:
    out = work / "kill"
    shutil.rmtree(out, ignore_errors=True)
    proc = subprocess.Popen(sweep_cmd(out, "--workers", "2"), env={**os.environ, "PYTHONPATH": str(ROOT)})
    journal = out / "runs.jsonl"
    while proc.poll() is None and not (journal.exists() and journal.read_text().count("\n") >= 5):
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = journal.read_text().split("\n")[:-1]
    subprocess.run(sweep_cmd(out, "--workers", "2"), check=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    after = journal.read_text().splitlines()
    ids = [json.loads(x)["run_id"] for x in after]
    return {"returncode": proc.returncode, "kept": len(before), "after": len(after),
            "unique": len(set(ids)), "prefix_kept": after[: len(before)] == before,
            "rows_csv": len(pd.read_csv(out / "runs.csv"))}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--work", default="/tmp/parallel16")
    ap.add_argument("--rounds", type=int, default=2, help="rounds of 1 worker / 2 workers, interleaved")
    ap.add_argument("--report-only", action="store_true", help="rewrite parallel.md from WORK/measure.json")
    args = ap.parse_args()
    work = Path(args.work)
    if args.report_only:
        saved = json.loads((work / "measure.json").read_text())
        write_markdown(saved["results"], saved["kill"], work)
        return
    configs = [("1 worker", ["--workers", "1"]), ("2 workers", ["--workers", "2"])] * args.rounds
    configs.append(("LocalCluster, 2 workers", ["--workers", "2", "--scheduler", "local"]))
    res = []
    for k, (name, extra) in enumerate(configs):
        out = work / out_name(k, name)
        shutil.rmtree(out, ignore_errors=True)
        r = timed(sweep_cmd(out, *extra))
        r["name"], r["run_cpu_s"] = name, run_cpu(out)
        res.append(r)
        print(r, flush=True)
    kill = kill_test(work)
    print("kill", kill)
    (work / "measure.json").write_text(json.dumps({"results": res, "kill": kill}, indent=1))
    write_markdown(res, kill, work)


def out_name(k: int, name: str) -> str:
    return f"{k}_{name.replace(' ', '_').replace(',', '')}"


def in_flight(out: Path, wall_s: float) -> float:
    """Mean number of runs executing: the runs' own wall seconds over the sweep's."""
    return sum(json.loads(x)["wall_s"] for x in (out / "runs.jsonl").read_text().splitlines()) / wall_s


def write_markdown(res: list[dict], kill: dict, work: Path) -> None:
    tables = [table(work / out_name(k, r["name"])) for k, r in enumerate(res)]
    lines = ["# Sweep parallel efficiency, executor equivalence and kill test", "",
             ("Command: `python benchmarks/speed/sweep_parallel.py` (sweep "
             "`benchmarks/speed/parallel16.sweep.yaml`: 16 runs, 2 AUVs, 900 simulated s each; "
             "1 worker and 2 workers interleaved, then a LocalCluster)."), "",
             (f"Machine: {os.cpu_count()} cores **shared with other sessions** (1-minute load average before "
             "each configuration below, ideally ~0): wall times, and so their ratios, depend on how much "
             "of the two cores the sweep got; CPU times show the work done."), "",
             ("| # | executor | wall (s) | wall / preceding 1-worker wall | runs in flight "
             "| CPU, all processes (s) | cores obtained (CPU / wall) | run CPU, sum over runs (s) "
             "| load before | runs.csv = first 1-worker's (timing aside) |"),
             "|---|---|---|---|---|---|---|---|---|---|"]
    base = None
    for k, r in enumerate(res):
        if r["name"] == "1 worker":
            base = r["wall_s"]
        same = tables[0].equals(tables[k])
        flight = in_flight(work / out_name(k, r["name"]), r["wall_s"])
        lines.append(f"| {k + 1} | {r['name']} | {r['wall_s']:.1f} | {r['wall_s'] / base:.2f} | {flight:.2f} | "
                     f"{r['cpu_s']:.1f} | {r['cpu_s'] / r['wall_s']:.2f} | {r['run_cpu_s']:.1f} | "
                     f"{r['load_before']:.1f} | "
                     f"{'yes' if same else '**no**'} |")
    ratios, base = [], None
    for r in res:
        if r["name"] == "1 worker":
            base = r["wall_s"]
        elif r["name"] == "2 workers":
            ratios.append(r["wall_s"] / base)
    best = min(ratios)
    two = [r for r in res if r["name"] == "2 workers"]
    best_run = min(two, key=lambda r: r["wall_s"])
    cores = best_run["cpu_s"] / best_run["wall_s"]
    cpu_growth = best_run["run_cpu_s"] / min(r["run_cpu_s"] for r in res if r["name"] == "1 worker")
    lines += ["", "Target: 2 workers <= 0.55x the 1-worker wall time; identical runs.csv on every executor.",
              "", f"Verdict on this machine: 2-worker ratios {', '.join(f'{x:.2f}' for x in ratios)} "
              f"(met in {sum(x <= 0.55 for x in ratios)} of {len(ratios)} rounds); best {best:.2f}, target "
              + ("met in the best round." if best <= 0.55 else
                 f"**not met**: in that sweep the processes obtained {cores:.2f} of the 2 cores (column "
                 f"*cores obtained*; the load average shows what else ran) and the runs' own CPU was "
                 f"{cpu_growth:.2f}x the 1-worker sweep's (two runs at once share the machine's caches "
                 "and memory bandwidth); worker start-up and the last round's single run (16 runs of "
                 "unequal length on 2 workers) keep fewer than two runs in flight at the ends."), "",
              ("*Runs in flight* is the runs' own wall seconds summed over the sweep's wall: how busy the "
              "executor kept its workers (2.0 = both always running a run), independent of how much CPU "
              "the machine gave them. *Run CPU* is each run's process CPU (a Dask worker's includes its "
              "own service threads); *CPU, all processes* adds the sweep's process and worker start-up."), "",
              "## Kill test", "",
              "`--workers 2`, SIGKILL once runs.jsonl holds >= 5 records, then the same command again:", "",
              f"- exit status of the killed sweep: {kill['returncode']} (SIGKILL)",
              (f"- records kept from before the kill: {kill['kept']}; unchanged after the rerun: "
              f"{'yes' if kill['prefix_kept'] else '**no**'}"),
              (f"- records after the rerun: {kill['after']} ({kill['unique']} distinct run ids), "
              f"runs.csv rows: {kill['rows_csv']} (16 planned)"), ""]
    OUT.write_text("\n".join(lines))


if __name__ == "__main__":
    main()

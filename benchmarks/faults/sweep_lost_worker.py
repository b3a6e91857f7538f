"""A sweep that loses one of its two workers: SIGKILL a worker mid-sweep, on ``--workers 2``
(local worker processes) and on ``--scheduler local --workers 2`` (a Dask LocalCluster),
and check that every run is recorded exactly once with the rows of a clean sweep; measure
how long the recovery took. Writes results/sweeps/lost_worker.md.

    python benchmarks/faults/sweep_lost_worker.py [--rounds N] [--kill-after K] [--work DIR]

The sweep is benchmarks/speed/parallel16.sweep.yaml (16 runs of a few seconds). Each round
runs, per executor, a clean sweep and then a sweep whose worker is killed once the journal
holds K records, each from an empty folder in a subprocess of its own. The run the worker
held is known exactly: on local workers from the sweep's own notice on stderr ("its worker
process died ...; running it again"), on Dask from the sweep's scheduler, which this script
joins as a second client just before the kill (``Client.processing()``: the runs each
worker holds). A record's arrival in runs.jsonl is timed by polling the file every 20 ms;
a run's start is its arrival minus its own ``wall_s``.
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
import tempfile
import threading
import time
from pathlib import Path

import pandas as pd
import yaml

from cslam_sim.experiments.sweep.executors import WORKER_NAME
from cslam_sim.experiments.sweep.runner import untimed_rows
from cslam_sim.testing.processes import child_pids

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SWEEP = ROOT / "benchmarks" / "speed" / "parallel16.sweep.yaml"
OUT = ROOT / "results" / "sweeps" / "lost_worker.md"
EXECUTORS = {"processes": ["--workers", "2"], "local": ["--workers", "2", "--scheduler", "local"],
             "cluster": ["--scheduler"]}
"""Executor name -> the sweep command's options (``cluster``: followed by its address)."""
LABEL = {"processes": "`--workers 2`", "local": "`--scheduler local --workers 2`",
         "cluster": "`--scheduler tcp://...` (2 workers, no nanny)"}
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def sweep_cmd(out: Path, extra: list[str]) -> list[str]:
    return [sys.executable, "-m", "cslam_sim", "sweep", str(SWEEP), "--out", str(out), "--quiet", *extra]


def env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


class Watched:
    """A sweep subprocess whose journal records and stderr lines are timed as they land
    (seconds since the sweep started)."""

    def __init__(self, out: Path, extra: list[str]) -> None:
        self.out = out
        self.journal = out / "runs.jsonl"
        self.arrivals: dict[str, float] = {}
        self.stderr: list[tuple[float, str]] = []
        self.load_before = os.getloadavg()[0]
        self.t0 = time.perf_counter()
        self.proc = subprocess.Popen(sweep_cmd(out, extra), env=env(), stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, text=True)
        self._threads = [threading.Thread(target=self._read_stderr, daemon=True),
                         threading.Thread(target=self._poll, daemon=True)]
        for t in self._threads:
            t.start()

    def now(self) -> float:
        return time.perf_counter() - self.t0

    def _read_stderr(self) -> None:
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            self.stderr.append((self.now(), line.rstrip("\n")))

    def _poll(self) -> None:
        while True:
            running = self.proc.poll() is None
            self._read_journal()
            if not running:
                return
            time.sleep(0.02)

    def _read_journal(self) -> None:
        if not self.journal.exists():
            return
        t = self.now()
        for line in self.journal.read_text().split("\n")[:-1]:
            run_id = json.loads(line)["run_id"]
            self.arrivals.setdefault(run_id, t)

    def wait(self) -> float:
        self.proc.wait()
        for t in self._threads:
            t.join()
        return self.now()


def sweep_scheduler(pid: int):
    """A client of the Dask scheduler running in the sweep process ``pid``: of the ports it
    listens on (the scheduler's, its nannies', the dashboard's), the one its workers are
    connected to most."""
    from collections import Counter

    import psutil
    from dask.distributed import Client

    conns = psutil.Process(pid).net_connections(kind="tcp")
    listening = {c.laddr.port for c in conns if c.status == psutil.CONN_LISTEN}
    served = Counter(c.laddr.port for c in conns if c.status == psutil.CONN_ESTABLISHED and c.laddr.port in listening)
    if not served:
        raise RuntimeError(f"no Dask scheduler among the ports of pid {pid}: {sorted(listening)}")
    port = served.most_common(1)[0][0]
    return Client(f"tcp://127.0.0.1:{port}", timeout="30s")


class Cluster:
    """A running Dask cluster of this machine: ``dask scheduler`` and two single-threaded
    ``dask worker`` processes without a nanny, so a killed worker stays lost and the
    sweep finishes on the other."""

    def __init__(self, work: Path) -> None:
        from dask.distributed import Client

        info = work / "scheduler.json"
        info.unlink(missing_ok=True)
        e = {**env(), **ONE_THREAD}
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "env": e}
        self.procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--port", "0",
                                        "--no-dashboard", "--scheduler-file", str(info)], **quiet)]
        while not info.exists():
            time.sleep(0.1)
        time.sleep(0.2)  # the file is written whole
        self.address = json.loads(info.read_text())["address"]
        self.procs += [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", self.address,
                                         "--nthreads", "1", "--no-nanny", "--no-dashboard"], **quiet)
                       for _ in range(2)]
        with Client(self.address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=120)

    def close(self) -> None:
        for proc in reversed(self.procs):
            proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()


def executing(dask_worker) -> list[str]:
    """Run on a Dask worker (``Client.run``): the keys it is executing now (the others it
    holds are queued on it)."""
    return [str(ts.key) for ts in dask_worker.state.executing]


def kill_one_worker(sweep: Watched, executor: str, address: str | None = None) -> dict:
    """SIGKILL one worker of the running sweep; returns the kill time, its pid and (Dask)
    the runs it held: executing, and queued on it."""
    if executor == "processes":
        workers = [p for p in child_pids(sweep.proc.pid)
                   if Path(f"/proc/{p}/comm").read_text().strip() == WORKER_NAME]
        victim = workers[0]
        t = sweep.now()
        os.kill(victim, signal.SIGKILL)
        return {"pid": victim, "t_kill": t, "held": None, "queued": []}
    if address is None:
        client = sweep_scheduler(sweep.proc.pid)
    else:
        from dask.distributed import Client

        client = Client(address, timeout="10s")
    try:
        pids = client.run(os.getpid)
        held = {a: [str(k)[len("cslam-run-"):] for k in keys if str(k).startswith("cslam-run-")]
                for a, keys in client.processing().items()}
        addr = next(a for a in sorted(held) if held[a] and a in pids)
        running = [str(k)[len("cslam-run-"):] for k in client.run(executing, workers=[addr])[addr]]
        t = sweep.now()
        os.kill(pids[addr], signal.SIGKILL)
        return {"pid": pids[addr], "t_kill": t, "held": running,
                "queued": [k for k in held[addr] if k not in running]}
    finally:
        client.close()


def measure(work: Path, executor: str, kill_after: int, tag: str) -> dict:
    clean_out, killed_out = work / f"{tag}_{executor}_clean", work / f"{tag}_{executor}_killed"
    for d in (clean_out, killed_out):
        shutil.rmtree(d, ignore_errors=True)
    cpu0 = children_cpu()
    cluster = Cluster(work) if executor == "cluster" else None  # a fresh one per sweep
    try:
        extra = EXECUTORS[executor] + ([cluster.address] if cluster else [])
        clean = Watched(clean_out, extra)
        clean_wall = clean.wait()
        assert clean.proc.returncode == 0, clean.stderr
    finally:
        if cluster is not None:
            cluster.close()
    cpu1 = children_cpu()
    cluster = Cluster(work) if executor == "cluster" else None
    try:
        extra = EXECUTORS[executor] + ([cluster.address] if cluster else [])
        sweep = Watched(killed_out, extra)
        while sweep.proc.poll() is None and len(sweep.arrivals) < kill_after:
            time.sleep(0.02)
        kill = kill_one_worker(sweep, executor, cluster.address if cluster else None)
        killed_wall = sweep.wait()
    finally:
        if cluster is not None:
            cluster.close()
    cpu2 = children_cpu()

    lines = killed_out.joinpath("runs.jsonl").read_text().splitlines()
    records = [json.loads(x) for x in lines]
    by_id = {r["run_id"]: r for r in records}
    planned = [r["run_id"] for r in yaml.safe_load((killed_out / "plan.yaml").read_text())]
    notes = [(t, x) for t, x in sweep.stderr if "running it again" in x]
    lost = kill["held"] if kill["held"] is not None else [x.split()[1] for _, x in notes]
    redone = []
    for run_id in lost + kill["queued"]:
        rec = by_id.get(run_id)
        start = sweep.arrivals[run_id] - rec["wall_s"] if rec and rec.get("wall_s") is not None else None
        redone.append({"run_id": run_id, "status": rec["status"] if rec else "missing",
                       "queued": run_id in kill["queued"],
                       "start_after_kill_s": None if start is None else start - kill["t_kill"],
                       "recorded_after_kill_s": sweep.arrivals.get(run_id, float("nan")) - kill["t_kill"]})
    same = untimed_rows(pd.read_csv(clean_out / "runs.csv")).equals(untimed_rows(pd.read_csv(killed_out / "runs.csv")))
    return {
        "executor": executor, "clean_wall_s": clean_wall, "killed_wall_s": killed_wall,
        "clean_cpu_s": cpu1 - cpu0, "killed_cpu_s": cpu2 - cpu1,
        "load_before_clean": clean.load_before, "load_before_killed": sweep.load_before,
        "returncode": sweep.proc.returncode, "kill_after": kill_after,
        "recorded_at_kill": sum(t <= kill["t_kill"] for t in sweep.arrivals.values()),
        "t_kill_s": kill["t_kill"], "records": len(records), "distinct": len(by_id),
        "planned": len(planned), "all_planned_once": sorted(by_id) == sorted(planned) and len(records) == len(planned),
        "all_ok": all(r["status"] == "ok" for r in records), "rows_equal_clean": same,
        "lost": redone, "notes_after_kill_s": [t - kill["t_kill"] for t, _ in notes],
        "stderr": [x for _, x in sweep.stderr][-5:],
    }


def children_cpu() -> float:
    """User + system CPU seconds of every process this one has waited for (the sweeps and,
    through them, their workers; the cluster's processes)."""
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def fmt(x: float | None, spec: str = ".1f") -> str:
    return "n/a" if x is None else format(x, spec)


def write_markdown(results: list[dict], argv: str) -> None:
    lines = [
        "# A sweep that loses a worker", "",
        f"Command: `python benchmarks/faults/sweep_lost_worker.py{' ' + argv if argv else ''}`", "",
        ("Sweep `benchmarks/speed/parallel16.sweep.yaml` (16 runs: 2 AUVs, 900 simulated s, png and "
         "ido × 8 seeds). Per executor and round: a clean sweep, then the same sweep into an empty "
         "folder with one of its two workers SIGKILLed once `runs.jsonl` holds the given number of "
         "records. Local workers: the sweep replaces the dead worker and starts the run it held on "
         "the replacement first. LocalCluster: the nanny restarts the worker and the scheduler "
         "starts the run again on a free worker. A running cluster (`dask scheduler` and two "
        "`dask worker --nthreads 1 --no-nanny`, started fresh for each sweep): the killed worker "
        "stays lost and the other one finishes the sweep, so the rest of the sweep runs on one "
        "worker — a machine lost for good."), "",
        (f"Machine: {os.cpu_count()} cores **shared with other sessions** (1-minute load average "
         "before each sweep in the table): wall times, and so their differences, depend on how much "
         "of the cores the sweeps got."), "",
        ("| executor | round | clean wall (s) | killed wall (s) | recovery: killed − clean (s) "
         "| CPU, all processes: clean / killed (s) "
         "| kill at (s; records then) | lost run: start after the kill (s) | recorded after the kill (s) "
         "| records / distinct / planned | all ok | runs.csv = clean's (timing aside) | load before clean / killed |"),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for k, r in enumerate(results):
        running = [x for x in r["lost"] if not x.get("queued")]
        starts = ", ".join(fmt(x["start_after_kill_s"]) for x in running) or "n/a"
        recorded = ", ".join(fmt(x["recorded_after_kill_s"]) for x in running) or "n/a"
        lines.append(
            f"| {LABEL[r['executor']]} | {r['round']} | {r['clean_wall_s']:.1f} | {r['killed_wall_s']:.1f} | "
            f"{r['killed_wall_s'] - r['clean_wall_s']:+.1f} | "
            f"{fmt(r.get('clean_cpu_s'))} / {fmt(r.get('killed_cpu_s'))} | {r['t_kill_s']:.1f} ({r['recorded_at_kill']}) | "
            f"{starts} | {recorded} | {r['records']} / {r['distinct']} / {r['planned']} | "
            f"{'yes' if r['all_ok'] else '**no**'} | {'yes' if r['rows_equal_clean'] else '**no**'} | "
            f"{r['load_before_clean']:.1f} / {r['load_before_killed']:.1f} |")
    ok = all(r["all_planned_once"] and r["all_ok"] and r["rows_equal_clean"] and r["returncode"] == 0
             for r in results)
    lines += [
        "", ("Target: every run exactly once in `runs.jsonl` and `runs.csv`, rows equal to the clean "
             f"sweep's (timing aside). Verdict: {'met in every sweep' if ok else '**not met** (see the table)'}"
             f" ({len(results)} killed sweeps, exit status "
             f"{', '.join(sorted({str(r['returncode']) for r in results}))})."), "",
        ("*Recovery* is the killed sweep's wall time minus the clean sweep's, back to back. A kill "
         "costs the lost attempt's work (a run starts again from its beginning) and starting a "
         "worker again; on a shared machine that is within the noise of the load, and a negative "
         "value means the killed sweep got more of the cores than the clean one. The CPU of all "
         "processes (the sweep, its workers, the cluster) is given beside it, but a Dask worker's "
         "CPU also grows with the time it is alive (its service threads), so there it is no "
         "cleaner a measure. *Start after the kill* is when the lost run's redone attempt began "
         "(its record's arrival minus its own `wall_s`): local workers notice the death at once "
         "and the replacement, forked from the sweep's process, starts it first; on Dask it is the "
         "scheduler's choice which worker takes it and when (it may start other runs first)."), "",
    ]
    for r in results:
        lost = ", ".join(f"`{x['run_id']}`" for x in r["lost"] if not x.get("queued"))
        extra = "".join(f"; also queued on the killed worker: `{x['run_id']}` (started "
                        f"{fmt(x['start_after_kill_s'])} s after the kill, on whichever worker came free)"
                        for x in r["lost"] if x.get("queued"))
        if r["notes_after_kill_s"]:
            extra += f"; the sweep's notice came {', '.join(fmt(t, '.2f') for t in r['notes_after_kill_s'])} s after the kill"
        lines.append(f"- {LABEL[r['executor']]}, round {r['round']}: the run being executed "
                     f"{lost or 'none seen'}{extra}.")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", default=str(Path(tempfile.gettempdir()) / "sweep_lost_worker"),
                    help="scratch folder for the sweeps' outputs")
    ap.add_argument("--rounds", type=int, default=1, help="rounds of clean + killed sweeps per executor")
    ap.add_argument("--kill-after", type=int, default=6, help="records in runs.jsonl when the worker is killed")
    ap.add_argument("--executors", nargs="+", default=list(EXECUTORS), choices=list(EXECUTORS))
    ap.add_argument("--report-only", action="store_true", help="rewrite the page from WORK/measure.json")
    args = ap.parse_args()
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    shown = " ".join(a for a in sys.argv[1:] if not a.startswith("--work") and a != args.work and a != "--report-only")
    if args.report_only:
        saved = json.loads((work / "measure.json").read_text())
        write_markdown(saved["results"], saved["argv"])
        return
    results = []
    for rnd in range(1, args.rounds + 1):
        for executor in args.executors:
            r = measure(work, executor, args.kill_after, f"r{rnd}")
            r["round"] = rnd
            results.append(r)
            print(json.dumps({k: v for k, v in r.items() if k != "stderr"}), flush=True)
            (work / "measure.json").write_text(json.dumps({"results": results, "argv": shown}, indent=1))
    write_markdown(results, shown)


if __name__ == "__main__":
    main()

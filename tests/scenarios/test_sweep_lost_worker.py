"""A sweep that loses a worker loses no run and records none twice: a local worker process
killed mid-run is replaced and its run redone once, and on Dask the scheduler redoes it
(docs/sweeps.md, "Failures and interruptions")."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import threading
import time
from collections import Counter
from pathlib import Path
from typing import NamedTuple

import pandas as pd
import pytest

from cslam_sim.experiments.sweep.executors import WORKER_NAME, run_processes
from cslam_sim.experiments.sweep.plan import plan_sweep
from cslam_sim.experiments.sweep.runner import load_journal, run_sweep, untimed_rows
from cslam_sim.testing.processes import child_pids
from tests.scenarios.conftest import tiny_sweep
from tests.scenarios.test_sweep_execution import _comm, _env, _sweep_cmd


class _Spec(NamedTuple):
    run_id: str
    data: dict


def _attempt(data: dict) -> None:
    """Log that a worker started this run (one line per attempt)."""
    with open(data["log"], "a") as f:
        f.write(f"{data['run']}\n")


def dies(data: dict, cache_dir: str | None) -> dict:
    """A run task; runs with ``kill`` SIGKILL their own worker: the first time only
    (``mode: once``) or every time (``mode: always``)."""
    _attempt(data)
    marker = Path(data["log"]).with_name(f"killed-{data['run']}")
    if data["kill"] and (data["mode"] == "always" or not marker.exists()):
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return {"status": "ok", "metrics": {"run": data["run"]}, "cpu_s": 0.0, "wall_s": 0.0}


def _specs(tmp_path: Path, n: int, kill: set[int]) -> list[_Spec]:
    log = tmp_path / "attempts.log"
    return [_Spec(f"r{i}", {"run": f"r{i}", "kill": i in kill, "mode": "once", "log": str(log)})
            for i in range(n)]


def _attempts(tmp_path: Path) -> Counter:
    return Counter((tmp_path / "attempts.log").read_text().split())


def test_a_run_whose_worker_is_killed_is_redone_exactly_once(tmp_path):
    """Two workers, six runs: r1 kills its worker on its first attempt, r4 on every
    attempt. r1 is started twice (the second time on a replacement worker) and recorded
    once, as its outcome; r4 is tried 1 + ``retries`` times, then recorded once as failed
    (WorkerDied, naming the count); the others run once; each lost run is reported."""
    todo = _specs(tmp_path, 6, kill={1, 4})
    results: dict[str, list[dict]] = {}
    lost: list[tuple[str, str, int]] = []
    todo[4].data["mode"] = "always"
    run_processes(todo, lambda spec, out: results.setdefault(spec.run_id, []).append(out), workers=2,
                  task=dies, retries=1, on_lost=lambda spec, why, n: lost.append((spec.run_id, why, n)))
    assert {r: len(outs) for r, outs in results.items()} == {s.run_id: 1 for s in todo}  # each once
    assert all(results[r][0] == {"status": "ok", "metrics": {"run": r}, "cpu_s": 0.0, "wall_s": 0.0}
               for r in ("r0", "r1", "r2", "r3", "r5"))
    bad = results["r4"][0]
    assert bad["status"] == "failed" and bad.get("metrics") is None
    assert bad["error"].startswith("WorkerDied:") and "2 times" in bad["error"] and "SIGKILL" in bad["error"]
    assert _attempts(tmp_path) == Counter({"r0": 1, "r1": 2, "r2": 1, "r3": 1, "r4": 2, "r5": 1})
    assert sorted(lost) == [("r1", "killed by SIGKILL", 2), ("r4", "killed by SIGKILL", 2)]


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_text()
    except OSError:
        return ""


def _wait_for_records(journal: Path, n: int, proc: subprocess.Popen, timeout_s: float = 120) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_text().count("\n") >= n:
            return
        time.sleep(0.02)
    raise AssertionError("the sweep finished or stalled before the worker could be killed")


def _one_row_per_run_and_the_clean_rows(out: Path, clean: Path, sweep: Path) -> dict[str, dict]:
    lines = (out / "runs.jsonl").read_text().splitlines()
    ids = [json.loads(x)["run_id"] for x in lines]
    assert sorted(ids) == sorted(r.run_id for r in plan_sweep(sweep))  # every run, exactly once
    records = load_journal(out)
    assert all(r["status"] == "ok" for r in records.values())
    pd.testing.assert_frame_equal(untimed_rows(pd.read_csv(clean / "runs.csv")),
                                  untimed_rows(pd.read_csv(out / "runs.csv")))
    return records


def test_sigkill_of_a_local_worker_mid_sweep_loses_and_duplicates_no_run(tmp_path):
    """``cslam-sim sweep --workers 2``: SIGKILL one worker process while it runs a run. The
    sweep replaces it, redoes that run once, says so on stderr, exits 0, and its journal
    and runs.csv equal a clean sweep's (timing aside)."""
    sweep = tiny_sweep(tmp_path, list(range(1, 6)))
    run_sweep(sweep, tmp_path / "clean", progress=False)
    out = tmp_path / "out"
    proc = subprocess.Popen(_sweep_cmd(sweep, out, "--workers", "2"), env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _wait_for_records(out / "runs.jsonl", 1, proc)  # both workers are then on a run
    workers = [p for p in child_pids(proc.pid) if _comm(p) == WORKER_NAME]
    assert len(workers) == 2
    os.kill(workers[0], signal.SIGKILL)
    replacements: list[tuple[int, str]] = []
    deadline = time.monotonic() + 60
    while not replacements and time.monotonic() < deadline and proc.poll() is None:
        replacements = [(p, _cmdline(p)) for p in child_pids(proc.pid)
                        if p not in workers and _comm(p) == WORKER_NAME]
        time.sleep(0.02)
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, err
    notes = [x for x in err.splitlines() if "running it again" in x]
    assert len(notes) == 1 and "killed by SIGKILL" in notes[0] and "(attempt 2)" in notes[0], err
    records = _one_row_per_run_and_the_clean_rows(out, tmp_path / "clean", sweep)
    redone = notes[0].split()[1]
    assert redone in records and records[redone]["status"] == "ok"
    # the replacement was forked from the sweep's process (which had imported the
    # simulator), not spawned to import it again
    assert replacements and not [p for p in replacements if "spawn_main" in p[1]], replacements


def _dask_worker_processes(pid: int) -> list[int]:
    return [p for p in child_pids(pid) if "spawn_main" in _cmdline(p)]


@pytest.mark.slow
def test_sigkill_of_a_local_cluster_worker_loses_and_duplicates_no_run(tmp_path):
    """``--scheduler local --workers 2``: SIGKILL one of the LocalCluster's worker
    processes mid-sweep; Dask redoes its run (its nanny restarts the worker), the sweep
    exits 0, and every run is recorded once with the clean sweep's rows."""
    pytest.importorskip("distributed")
    sweep = tiny_sweep(tmp_path, list(range(1, 9)))
    run_sweep(sweep, tmp_path / "clean", progress=False)
    out = tmp_path / "out"
    proc = subprocess.Popen(_sweep_cmd(sweep, out, "--workers", "2", "--scheduler", "local"), env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _wait_for_records(out / "runs.jsonl", 2, proc)
    workers = _dask_worker_processes(proc.pid)
    assert len(workers) == 2
    os.kill(workers[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, err
    _one_row_per_run_and_the_clean_rows(out, tmp_path / "clean", sweep)


def test_a_worker_of_a_running_cluster_killed_mid_run_has_its_run_redone_once(tmp_path):
    """``--scheduler tcp://...``: SIGKILL the worker processing a given run (as the
    scheduler sees it): that run is recorded once, ok, and the journal and rows equal a
    clean sweep's. A recorded run's result is no longer held by any worker (so losing
    that worker would not make the scheduler compute the run again)."""
    pytest.importorskip("distributed")
    from dask.distributed import Client, LocalCluster

    sweep = tiny_sweep(tmp_path, list(range(1, 7)))
    run_sweep(sweep, tmp_path / "clean", progress=False)
    out = tmp_path / "out"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        failure: list[BaseException] = []

        def sweep_in_thread() -> None:
            try:
                run_sweep(sweep, out, scheduler=cluster.scheduler_address, workers=2, progress=False)
            except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
                failure.append(exc)

        thread = threading.Thread(target=sweep_in_thread)
        thread.start()
        deadline = time.monotonic() + 120
        victim = None
        while time.monotonic() < deadline and victim is None:
            for addr, keys in client.processing().items():
                runs = [k for k in keys if str(k).startswith("cslam-run-")]
                if runs:
                    victim = addr, str(runs[0])[len("cslam-run-"):]
                    break
            time.sleep(0.05)
        assert victim is not None, "no run was seen processing"
        addr, run_id = victim
        time.sleep(0.5)  # into the run (or the worker's import of the simulator, which is part of it)
        pid = client.run(os.getpid, workers=[addr])[addr]
        os.kill(pid, signal.SIGKILL)
        journal = out / "runs.jsonl"
        while thread.is_alive() and not (journal.exists() and journal.read_text().count("\n") >= 2):
            time.sleep(0.02)
        recorded = {f"cslam-run-{json.loads(x)['run_id']}" for x in journal.read_text().splitlines()}
        # the release travels to the scheduler asynchronously: wait for it (a fixed 0.3 s
        # was not always enough on a loaded machine) while the sweep still runs
        release_by = time.monotonic() + 10
        while True:
            held = {str(k) for keys in client.has_what().values() for k in keys}
            if not recorded & held or time.monotonic() > release_by or not thread.is_alive():
                break
            time.sleep(0.05)
        assert thread.is_alive(), "the sweep finished before its records could be checked"
        assert not recorded & held
        thread.join(180)
        assert not thread.is_alive() and not failure, failure
    records = _one_row_per_run_and_the_clean_rows(out, tmp_path / "clean", sweep)
    assert records[run_id]["status"] == "ok"

"""Running sweeps: the journal survives kills and truncation, failed runs are recorded
while the others finish, signals stop the workers, and every executor gives the same rows
(docs/sweeps.md)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

from cslam_sim.cli import main
from cslam_sim.experiments.sweep.executors import WORKER_NAME, early_workers
from cslam_sim.experiments.sweep.plan import plan_sweep
from cslam_sim.experiments.sweep.runner import execute, load_journal, run_sweep, untimed_rows
from cslam_sim.testing.processes import child_pids
from tests.scenarios.conftest import BROKEN, FAULT, OFF_MAP, TINY, tiny_sweep

ROOT = Path(__file__).resolve().parents[2]


def _comm(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return ""


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _sweep_cmd(sweep: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "cslam_sim", "sweep", str(sweep), "--out", str(out), "--quiet", *extra]


def _env() -> dict:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def test_failing_variant_is_recorded_and_the_others_complete(tmp_path, capsys, broken_missions):
    """A run that raises is recorded as failed (one-line error, traceback file) and the
    sweep goes on; the exit status is 1; a rerun skips it unless --retry-failed."""
    sweep = tiny_sweep(tmp_path, [1, 2], {"ok": [], "broken": [BROKEN]})
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 1
    assert "2 of 4 runs failed" in capsys.readouterr().err
    recs = load_journal(out)
    assert sorted(r["status"] for r in recs.values()) == ["failed", "failed", "ok", "ok"]
    bad = [r for r in recs.values() if r["status"] == "failed"]
    for r in bad:
        assert FAULT in r["error"] and "\n" not in r["error"]
        assert r["metrics"] is None
        assert "Traceback" in (out / r["traceback"]).read_text()
    df = pd.read_csv(out / "runs.csv")
    assert list(df.columns[:4]) == ["run_id", "variant", "seed", "status"]
    assert dict(zip(df["variant"], df["status"])) == {"ok": "ok", "broken": "failed"}
    assert df.loc[df["status"] == "ok", "ate_m"].notna().all()
    lines = (out / "runs.jsonl").read_text().splitlines()
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 1
    assert (out / "runs.jsonl").read_text().splitlines() == lines  # nothing rerun
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet", "--retry-failed"]) == 1
    assert len((out / "runs.jsonl").read_text().splitlines()) == 6  # the two failed ones again


def test_truncated_last_line_is_dropped_and_that_run_redone(tmp_path):
    """A kill mid-write leaves a cut last line: the resume drops it, redoes exactly that
    run, and the journal ends with one whole record per run."""
    sweep = tiny_sweep(tmp_path, [1, 2, 3])
    out = tmp_path / "out"
    run_sweep(sweep, out, progress=False)
    lines = (out / "runs.jsonl").read_text().splitlines()
    cut = lines[-1][: len(lines[-1]) // 2]
    (out / "runs.jsonl").write_text("\n".join(lines[:-1]) + "\n" + cut)
    redo = json.loads(lines[-1])["run_id"]
    run_sweep(sweep, out, progress=False)
    after = (out / "runs.jsonl").read_text().splitlines()
    assert after[:2] == lines[:2]
    assert [json.loads(x)["run_id"] for x in after] == [json.loads(x)["run_id"] for x in lines]
    assert json.loads(after[-1])["run_id"] == redo
    # the redone run gives the same metrics (timing aside)
    old, new = json.loads(lines[-1])["metrics"], json.loads(after[-1])["metrics"]
    old.pop("timing"), new.pop("timing")
    assert old == new
    assert len(pd.read_csv(out / "runs.csv")) == 3


def test_a_broken_line_inside_the_journal_is_an_error(tmp_path):
    """Garbage before the last line is not a kill artefact: the resume refuses it, naming
    the file and line."""
    out = tmp_path / "out"
    out.mkdir()
    (out / "runs.jsonl").write_text('{"run_id": "a"}\n{not json\n{"run_id": "b"}\n')
    with pytest.raises(Exception) as info:
        load_journal(out)
    assert "runs.jsonl:2" in str(info.value)


def test_resume_after_sigkill_keeps_every_finished_run(tmp_path):
    """SIGKILL a running sweep, rerun it: exactly one record per run, and the records
    written before the kill are untouched (no finished run recomputed)."""
    sweep = tiny_sweep(tmp_path, [1, 2, 3, 4, 5, 6])
    out = tmp_path / "out"
    proc = subprocess.Popen(_sweep_cmd(sweep, out, "--workers", "2"), env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    journal = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and journal.read_text().count("\n") >= 2:
            break
        time.sleep(0.05)
    workers = child_pids(proc.pid)
    proc.kill()
    proc.wait()
    before = journal.read_text()
    assert proc.returncode == -signal.SIGKILL, "the sweep finished before it could be killed"
    # the workers die with the sweep (parent-death signal)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(p) for p in workers):
        time.sleep(0.1)
    assert not any(_alive(p) for p in workers)
    kept = before.split("\n")[:-1]  # whole lines only: a cut last one is redone
    assert 2 <= len(kept) < 6
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 0
    after = journal.read_text().splitlines()
    assert after[: len(kept)] == kept
    ids = [json.loads(x)["run_id"] for x in after]
    assert len(ids) == 6 and sorted(ids) == sorted(r.run_id for r in plan_sweep(sweep))


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_the_workers_with_the_sweep(tmp_path, signum):
    """SIGTERM or SIGINT to a sweep on 2 workers: it exits 128 + signal and no process it
    started is left alive; what finished is kept."""
    sweep = tiny_sweep(tmp_path, list(range(1, 9)))
    out = tmp_path / "out"
    proc = subprocess.Popen(_sweep_cmd(sweep, out, "--workers", "2"), env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    workers: list[int] = []
    while time.monotonic() < deadline and proc.poll() is None:
        workers = [p for p in child_pids(proc.pid) if _comm(p) == WORKER_NAME]
        if len(workers) == 2 and (out / "plan.yaml").exists():
            break
        time.sleep(0.05)
    assert len(workers) == 2, "the workers never started"
    # forked from the sweep's process (which had imported the simulator), not spawned anew
    assert not [p for p in workers if "spawn_main" in Path(f"/proc/{p}/cmdline").read_text()]
    everything = child_pids(proc.pid)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signum
    assert "interrupted" in err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(_alive(p) for p in everything):
        time.sleep(0.1)
    assert not [p for p in everything if _alive(p)]
    assert (out / "runs.csv").exists()


def test_the_command_line_parser_loads_no_numerical_library():
    """Every ``cslam-sim`` call builds the whole parser; it must stay light, and the sweep
    command's process must still be single-threaded when it forks its workers."""
    code = ("import sys; from cslam_sim.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('numpy', 'scipy', 'cv2', 'gtsam') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_workers_started_ahead_are_used_first_and_the_rest_stopped(tmp_path):
    """Workers started before the sweep is planned run its runs (two of three taken, no
    other spawned), the same rows as in-process; the one left over is stopped on exit."""
    sweep = tiny_sweep(tmp_path, [1, 2])
    run_sweep(sweep, tmp_path / "inline", progress=False)
    with early_workers(3) as started:
        procs = [w.proc for w in started]
        assert all(p.is_alive() for p in procs)
        _, records = run_sweep(sweep, tmp_path / "ahead", workers=2, progress=False, started=started)
        assert [w.proc for w in started] == procs[2:]
        assert not procs[0].is_alive() and not procs[1].is_alive()
        assert procs[2].is_alive()
    assert not procs[2].is_alive()
    assert all(r["status"] == "ok" for r in records)
    pd.testing.assert_frame_equal(untimed_rows(pd.read_csv(tmp_path / "inline" / "runs.csv")),
                                  untimed_rows(pd.read_csv(tmp_path / "ahead" / "runs.csv")))


def test_one_worker_two_workers_and_a_local_cluster_give_the_same_rows(tmp_path):
    """The in-process path, two local workers and a Dask LocalCluster (2 single-threaded
    worker processes) produce identical runs.csv rows, timing columns aside."""
    pytest.importorskip("distributed")
    sweep = tiny_sweep(tmp_path, [1, 2], {"png": ["codec.kind=png"], "ido": ["codec.kind=ido"]})
    tables = {}
    for name, kwargs in {"inline": {}, "processes": {"workers": 2},
                         "dask": {"workers": 2, "scheduler": "local"}}.items():
        run_sweep(sweep, tmp_path / name, progress=False, **kwargs)
        tables[name] = untimed_rows(pd.read_csv(tmp_path / name / "runs.csv"))
    assert len(tables["inline"]) == 4 and (tables["inline"]["status"] == "ok").all()
    pd.testing.assert_frame_equal(tables["inline"], tables["processes"])
    pd.testing.assert_frame_equal(tables["inline"], tables["dask"])


def test_stale_records_are_not_reused_after_an_edit(tmp_path):
    """Editing the sweep (a different duration) plans new ids: the old records stay in the
    journal but none is reused, and runs.csv holds only the new plan's runs."""
    sweep = tiny_sweep(tmp_path, [1])
    out = tmp_path / "out"
    run_sweep(sweep, out, progress=False)
    edited = {**TINY, "duration_s": 250}
    sweep.write_text(yaml.safe_dump({"scenario": edited, "seeds": [1], "variants": {"png": ["codec.kind=png"]}}))
    runs, _ = run_sweep(sweep, out, progress=False)
    assert len(load_journal(out)) == 2
    df = pd.read_csv(out / "runs.csv")
    assert df["run_id"].tolist() == [runs[0].run_id]
    assert df["sim_time_s"].iloc[0] == pytest.approx(250)


def test_bad_scheduler_and_workers_are_config_errors(tmp_path, capsys):
    sweep = tiny_sweep(tmp_path, [1])
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "o"), "--scheduler", "nowhere"]) == 2
    assert "--scheduler" in capsys.readouterr().err
    with pytest.raises(Exception, match="must be >= 1"):
        execute(plan_sweep(sweep), tmp_path / "o", workers=0, progress=False)


def test_planning_refuses_a_run_that_could_not_start(tmp_path, capsys):
    """A variant whose plan leaves the terrain is refused when the sweep is planned, as
    ``run`` and ``validate`` refuse it: exit 2 naming the run and the field, nothing run."""
    sweep = tiny_sweep(tmp_path, [1, 2], {"ok": [], "off": [OFF_MAP]})
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: run (off, seed 1): vehicles.0")
    assert not (out / "runs.jsonl").exists()


def test_a_folder_with_only_runs_csv_resumes_from_it(tmp_path, broken_missions):
    """A reference result ships runs.csv without its journal: running a larger sweep into
    the folder keeps those rows (byte for byte) and runs only the new runs."""
    out = tmp_path / "out"
    small = tiny_sweep(tmp_path, [1, 2], {"ok": [], "broken": [BROKEN]})
    run_sweep(small, out, progress=False)
    before = (out / "runs.csv").read_text().splitlines()
    (out / "runs.jsonl").unlink()
    big = tiny_sweep(tmp_path, [1, 2, 3], {"ok": [], "broken": [BROKEN]})
    runs, records = run_sweep(big, out, progress=False)
    assert len(records) == 6
    fresh = [r for r in records if not r.get("from_table")]
    assert sorted((r["variant"], r["seed"]) for r in fresh) == [("broken", 3), ("ok", 3)]
    after = (out / "runs.csv").read_text().splitlines()
    assert after[0] == before[0]  # same columns
    assert set(before[1:]) <= set(after[1:])  # the old rows, unchanged
    failed = [r for r in records if r["status"] == "failed" and r.get("from_table")]
    assert len(failed) == 2 and all(r["metrics"] is None for r in failed)


def test_an_interrupt_turned_into_another_error_stops_the_sweep(tmp_path, monkeypatch):
    """A signal landing in a library's C code can come out as another exception: the run
    was stopped, not failed, so it is not recorded (a failed record would skip it on resume)."""
    from cslam_sim.experiments.run import mission
    from cslam_sim.experiments.sweep import executors

    def interrupted(*args, **kwargs):
        executors._RECEIVED.append(signal.SIGTERM)  # what the handler records before raising
        raise ValueError("a library's error raised from inside its C code")

    monkeypatch.setattr(mission, "run_scenario", interrupted)
    sweep = tiny_sweep(tmp_path, [1, 2])
    with pytest.raises(executors.SweepInterrupted):
        run_sweep(sweep, tmp_path / "out", progress=False)
    assert not (tmp_path / "out" / "runs.jsonl").exists()
    assert (tmp_path / "out" / "runs.csv").read_text().strip().count("\n") == 0  # the header only


def test_sigterm_before_the_first_run_names_no_missing_file(tmp_path):
    """SIGTERM while the first run is under way: exit 143, the message does not name a
    runs.jsonl that does not exist, and the header-only runs.csv left behind reports."""
    from cslam_sim.testing.edge_cases import tiny_scenario

    data = tiny_scenario()  # 1.6 km seabed: a 25-minute survey takes seconds to run
    data["duration_s"] = 1500
    sweep = tmp_path / "long.sweep.yaml"
    sweep.write_text(yaml.safe_dump({"scenario": data, "seeds": [1, 2]}))
    out = tmp_path / "out"
    proc = subprocess.Popen(_sweep_cmd(sweep, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, cwd=ROOT, env=_env())
    t0 = time.monotonic()
    while not (out / "plan.yaml").exists():
        assert proc.poll() is None and time.monotonic() - t0 < 120
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=120)[1]
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert err.strip().splitlines() == ["interrupted by SIGTERM: no run had finished; "
                                        "run the same command again to resume"]
    assert not (out / "runs.jsonl").exists()
    assert main(["report", str(out), "--no-figures"]) == 0
    assert "No run in `runs.csv` yet" in (out / "report.md").read_text()

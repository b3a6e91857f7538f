"""Monte Carlo sweeps: many runs of one scenario over seeds, named variants and a grid of
overrides (docs/sweeps.md), on local processes or a Dask cluster, resumable and robust.

The sweep file and its expansion live in :mod:`cslam_sim.experiments.sweep.plan`, the
executors in :mod:`cslam_sim.experiments.sweep.executors`; this module keeps the journal and the
tables:

- ``runs.jsonl``: one JSON object per finished run, appended (and fsynced) the moment it
  lands: ``run_id, variant, seed, grid, status, error`` (failed runs), ``metrics``, and the
  run's ``cpu_s`` / ``wall_s``. Re-running the command skips every run whose ``run_id`` is
  there (failed ones too, unless ``retry_failed``); a last line cut by a kill is dropped and
  that run redone. Records whose id is no longer planned (an edited sweep file) stay in the
  file but are not used.
- ``failed/<run_id>.txt``: the traceback of each failed run.
- ``runs.csv``: one row per planned run that finished: ``run_id, variant, seed, <grid
  axes>, status``, then every metric scalar under its dotted name.
- ``summary.csv`` / ``summary.md``: mean, std and count per variant × grid point.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from cslam_sim.errors import ConfigError, OutputError, write_failure
from cslam_sim.experiments.sweep.executors import (
    run_dask,
    run_inline,
    run_processes,
    stop_on_signals,
)
from cslam_sim.experiments.run.identity import environment
from cslam_sim.experiments.sweep.plan import RunSpec, axis_names, plan_sweep, write_plan
from cslam_sim.sim.engine import sensed_sections

if TYPE_CHECKING:
    import pandas as pd

__all__ = [
    "SUMMARY_METRICS",
    "RunSpec",
    "execute",
    "flatten",
    "load_journal",
    "plan_sweep",
    "records_from_table",
    "write_plan",
    "write_tables",
]

SUMMARY_METRICS = (
    "ate_m", "dr_ate_m", "consistency_error_m", "dr_consistency_error_m",
    "truepose_consistency_error_m", "consistency_cbee_m", "map_error_m", "map_coverage",
    "server_map.map_error_m", "server_map.consistency_error_m",
    "loop_closures.intra", "loop_closures.inter", "loop_closures.inliers",
    "loop_closures.inlier_rate", "loop_closures.gnc_rejected", "packets.delivered",
    "packets.offered", "packets.bytes_delivered", "timing.realtime_ratio", "timing.wall_time_s",
)
"""Metrics summarised in ``summary.csv`` / ``summary.md`` (those present in ``runs.csv``)."""


SCORE_CACHE_DIR = "score_cache"
"""Folder of the sweep's shared score cache, under its output folder."""


# -- one sweep per folder ---------------------------------------------------------------

LOCK_FILE = "sweep.lock"
"""Held (``flock``) by the sweep running into the folder; it holds that sweep's pid."""


@contextlib.contextmanager
def sweep_lock(out: Path) -> Iterator[None]:
    """Keep a second sweep out of ``out`` while this one runs: an exclusive ``flock`` on
    ``out/sweep.lock`` (released by the kernel if the sweep is killed), which holds the
    holder's pid. A second sweep gets ``ConfigError`` naming that pid (exit 2)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd = os.open(out / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise ConfigError(str(out), f"cannot write the sweep folder ({exc.strerror or exc})") from None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            raise ConfigError(str(out), f"another sweep (pid {holder}) is running into this folder; "
                                        "wait for it to finish or choose another --out") from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield
        finally:
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)
    finally:
        os.close(fd)


# -- the journal -----------------------------------------------------------------------

def load_journal(out: Path) -> dict[str, dict]:
    """Records of ``out/runs.jsonl`` by ``run_id`` (the last record of an id wins).

    A last line cut short by a kill is removed from the file (that run is then redone); an
    unreadable line elsewhere is an error naming it."""
    path = out / "runs.jsonl"
    if not path.exists():
        return {}
    raw = path.read_bytes()
    lines = raw.split(b"\n")
    # everything after the last newline is an unfinished write
    complete, tail = lines[:-1], lines[-1]
    records: dict[str, dict] = {}
    keep = len(raw) - len(tail)
    for k, line in enumerate(complete):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            rec["run_id"]
        except (ValueError, KeyError, TypeError):
            if k == len(complete) - 1 and not tail.strip():
                keep = sum(len(x) + 1 for x in complete[:k])  # drop the broken last line
                break
            raise ConfigError(f"{path}:{k + 1}", "not a run record; delete the line to redo that run") from None
        records[rec["run_id"]] = rec
    if keep != len(raw):
        with open(path, "r+b") as f:
            f.truncate(keep)
    return records


def records_from_table(path: Path) -> dict[str, dict]:
    """Run records rebuilt from a ``runs.csv`` (a reference result committed without its
    journal): each row's dotted metric names nested again, empty cells as None, and
    integers, floats and booleans as they were written. Lists, which ``runs.csv`` does
    not hold, are absent; ``cpu_s`` / ``wall_s`` are None."""
    import csv

    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            head = next(reader)
        except StopIteration:
            return {}
        if "run_id" not in head or "status" not in head:
            raise ConfigError(str(path), "not a sweep's runs.csv (no run_id / status column)")
        lead = head[: head.index("status") + 1]
        axes = lead[3:-1]
        records: dict[str, dict] = {}
        for row in reader:
            cells = dict(zip(head, row))
            metrics: dict[str, Any] = {}
            for key in head[len(lead):]:
                node = metrics
                *parents, leaf = key.split(".")
                for part in parents:
                    node = node.setdefault(part, {})
                node[leaf] = _cell_value(cells.get(key, ""))
            rec = {
                "run_id": cells["run_id"], "variant": cells["variant"], "seed": int(cells["seed"]),
                "grid": {a: _cell_value(cells[a]) for a in axes}, "status": cells["status"],
                "metrics": metrics, "cpu_s": None, "wall_s": None, "from_table": True,
            }
            if rec["status"] != "ok":
                rec.update(metrics=None, error=f"recorded as failed in {path.name}")
            records[cells["run_id"]] = rec
    return records


def _cell_value(text: str) -> Any:
    """A ``runs.csv`` cell as the value that was written (pandas' own spelling)."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    for parse in (int, float):
        try:
            return parse(text)
        except ValueError:
            pass
    return text


def _append(path: Path, *recs: dict) -> None:
    """Append records as a single write, then fsync: a kill leaves at most a cut last line."""
    data = "".join(json.dumps(rec, allow_nan=False) + "\n" for rec in recs).encode("utf-8")
    try:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            size = os.fstat(fd).st_size
            try:
                if os.write(fd, data) != len(data):
                    raise OSError(errno.ENOSPC, "short write")
                os.fsync(fd)
            except OSError:
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, size)  # no half record: the run is redone on resume
                raise
        finally:
            os.close(fd)
    except OSError as exc:
        reason = write_failure(exc)
        if reason is None:
            raise
        raise OutputError(str(path), f"cannot be written: {reason}; the runs recorded before are kept "
                                     "and the same command resumes") from exc


def sensing_order(spec: RunSpec) -> tuple[int, str]:
    """Execution order: by seed, then runs that sense the same (equal but for the sections
    sensing does not read), so that a worker replays the sensing it has just done
    (``Mission(reuse_sensing=True)``). The order changes no result, only the reuse."""
    return spec.seed, json.dumps(sensed_sections(spec.data), sort_keys=True, default=str)


def execute(runs: list[RunSpec], out: Path, workers: int = 1, scheduler: str | None = None,
            progress: bool = True, retry_failed: bool = False, score_cache: bool = True,
            started: list | None = None) -> list[dict]:
    """Run what ``runs.jsonl`` does not hold yet, recording each run as it lands.

    ``scheduler`` None runs in this process (``workers`` 1) or on local worker processes;
    ``local`` or an address runs on Dask. ``score_cache``: the runs share scores of equal
    inputs through ``out/score_cache/`` (the metrics are the same without it). ``started``:
    local workers already running (:func:`~cslam_sim.experiments.sweep.executors.early_workers`),
    used first. Returns the records of ``runs`` that finished, in plan order (all of them
    unless interrupted)."""
    if workers < 1:
        raise ConfigError("--workers", "must be >= 1")
    out.mkdir(parents=True, exist_ok=True)
    journal = out / "runs.jsonl"
    cache_dir = str((out / SCORE_CACHE_DIR).resolve()) if score_cache else None
    if not journal.exists() and (out / "runs.csv").exists():
        # a reference folder holds runs.csv only: its rows are finished runs, kept
        _append(journal, *records_from_table(out / "runs.csv").values())
    done = load_journal(out)
    todo = [r for r in runs if r.run_id not in done
            or (retry_failed and done[r.run_id].get("status") != "ok")]
    todo.sort(key=sensing_order)
    bar = None
    if progress:
        from cslam_sim.core.progress import progress_bar

        bar = progress_bar(len(runs), "sweep", unit="run", initial=len(runs) - len(todo))

    def record(spec: RunSpec, outcome: dict) -> None:
        rec: dict[str, Any] = {"run_id": spec.run_id, "variant": spec.variant, "seed": spec.seed,
                               "grid": dict(spec.grid), "status": outcome["status"]}
        if outcome["status"] != "ok":
            rec["error"] = outcome.get("error", "unknown error")
            tb = out / "failed" / f"{spec.run_id}.txt"
            tb.parent.mkdir(exist_ok=True)
            tb.write_text(outcome.get("traceback") or rec["error"] + "\n")
            rec["traceback"] = str(tb.relative_to(out))
        rec["metrics"] = outcome.get("metrics")
        rec["cpu_s"] = outcome.get("cpu_s")
        rec["wall_s"] = outcome.get("wall_s")
        _append(journal, rec)
        done[spec.run_id] = rec
        if bar is not None:
            bar.update(1)
            if rec["status"] != "ok":
                bar.write(f"run {spec.run_id} ({spec.variant}, seed {spec.seed}) failed: {rec['error']}")

    def lost(spec: RunSpec, why: str, attempt: int) -> None:
        line = (f"run {spec.run_id} ({spec.variant}, seed {spec.seed}): its worker process died "
                f"({why}); running it again (attempt {attempt})")
        if bar is not None:
            bar.write(line)
        else:
            print(line, file=sys.stderr, flush=True)

    try:
        with stop_on_signals():
            if not todo:
                pass
            elif scheduler:
                run_dask(todo, record, scheduler, workers, cache_dir)
            elif workers > 1 and len(todo) > 1:
                run_processes(todo, record, workers, cache_dir, started, group=sensing_order, on_lost=lost)
            else:
                run_inline(todo, record, cache_dir)
    finally:
        if bar is not None:
            bar.close()
    return [done[r.run_id] for r in runs if r.run_id in done]


# -- tables ----------------------------------------------------------------------------

def flatten(d: dict, prefix: str = "") -> dict:
    """Scalar leaves of a nested mapping under dotted names (lists are left out)."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        elif isinstance(v, (int, float, str, bool)) or v is None:
            out[key] = v
    return out


def runs_table(runs: list[RunSpec], records: Iterable[dict]) -> pd.DataFrame:
    """The ``runs.csv`` table of the planned runs that have a record, in plan order."""
    import pandas as pd

    by_id = {rec["run_id"]: rec for rec in records}
    axes = axis_names(runs)
    lead = ["run_id", "variant", "seed", *axes, "status"]
    rows = []
    for spec in runs:
        rec = by_id.get(spec.run_id)
        if rec is None:
            continue
        row: dict[str, Any] = {"run_id": spec.run_id, "variant": spec.variant, "seed": spec.seed}
        row.update(dict(spec.grid))
        row["status"] = rec.get("status", "ok")
        metrics = flatten(rec.get("metrics") or {})
        row.update({k: v for k, v in metrics.items() if k not in lead})
        rows.append(row)
    df = pd.DataFrame(rows)
    if df.empty:
        return pd.DataFrame(columns=lead)
    return df[lead + [c for c in df.columns if c not in lead]]


def untimed_rows(table: pd.DataFrame) -> pd.DataFrame:
    """A runs table's rows sorted by ``run_id``, without its ``timing.*`` columns: what
    sweeps of the same plan give alike on any executor, in any order (docs/sweeps.md)."""
    return table[[c for c in table.columns if not c.startswith("timing.")]].sort_values("run_id").reset_index(drop=True)


def write_tables(runs: list[RunSpec], records: Iterable[dict], out: Path) -> list[dict]:
    """Write runs.csv, summary.csv and summary.md; returns the summary rows."""
    import pandas as pd

    df = runs_table(runs, records)
    df.to_csv(out / "runs.csv", index=False)
    axes = axis_names(runs)
    group = ["variant", *axes]
    cols = [c for c in SUMMARY_METRICS if c in df.columns]
    if df.empty:
        (out / "summary.md").write_text("no finished runs\n")
        pd.DataFrame(columns=group).to_csv(out / "summary.csv", index=False)
        return []
    cells = df[group].drop_duplicates()
    rows = []
    for _, cell in cells.iterrows():
        mask = np.ones(len(df), bool)
        for g in group:
            mask &= (df[g] == cell[g]).to_numpy()
        sel = df[mask]
        ok = sel[sel["status"] == "ok"]
        row: dict[str, Any] = {g: cell[g] for g in group}
        row["runs_ok"] = len(ok)
        row["runs_failed"] = len(sel) - len(ok)
        for c in cols:
            vals = pd.to_numeric(ok[c], errors="coerce").dropna().to_numpy(float)
            row[f"{c}.mean"] = float(vals.mean()) if len(vals) else float("nan")
            row[f"{c}.std"] = float(vals.std(ddof=1)) if len(vals) > 1 else float("nan")
            row[f"{c}.count"] = len(vals)
        rows.append(row)
    summary = pd.DataFrame(rows)
    summary.to_csv(out / "summary.csv", index=False)
    head = group + ["runs ok", "failed"] + cols
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells_md = [str(r[g]) for g in group] + [str(r["runs_ok"]), str(r["runs_failed"])]
        for c in cols:
            m, s = r[f"{c}.mean"], r[f"{c}.std"]
            cells_md.append("n/a" if not np.isfinite(m) else (f"{m:.3g} ± {s:.2g}" if np.isfinite(s) else f"{m:.3g}"))
        lines.append("| " + " | ".join(cells_md) + " |")
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    return rows


def run_sweep(path: str | Path, out: str | Path, overrides: list[str] | tuple[str, ...] = (),
              workers: int = 1, scheduler: str | None = None, progress: bool = True,
              retry_failed: bool = False, score_cache: bool = True,
              started: list | None = None) -> tuple[list[RunSpec], list[dict]]:
    """Plan, execute and tabulate a sweep; returns the plan and the finished records.
    If interrupted, the tables of what finished are written before the interrupt goes on."""
    out = Path(out)
    with sweep_lock(out):
        return _run_locked(path, out, overrides, workers, scheduler, progress, retry_failed,
                           score_cache, started)


def _run_locked(path: str | Path, out: Path, overrides: list[str] | tuple[str, ...], workers: int,
                scheduler: str | None, progress: bool, retry_failed: bool, score_cache: bool,
                started: list | None) -> tuple[list[RunSpec], list[dict]]:
    runs = plan_sweep(path, overrides)
    records: list[dict] = []
    try:
        write_plan(runs, out)
        (out / "environment.json").write_text(json.dumps(environment(), indent=1) + "\n")
        records = execute(runs, out, workers=workers, scheduler=scheduler, progress=progress,
                          retry_failed=retry_failed, score_cache=score_cache, started=started)
    finally:
        if not records:
            done = load_journal(out) if (out / "runs.jsonl").exists() else {}
            records = [done[r.run_id] for r in runs if r.run_id in done]
        if out.is_dir():  # else the folder could not be made: that error goes on
            failing = sys.exc_info()[0] is not None
            try:
                write_tables(runs, records, out)
            except OSError:
                if not failing:
                    raise  # else the error already on its way (a full disk) names the first file
    return runs, records

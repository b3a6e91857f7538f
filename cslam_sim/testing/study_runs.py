"""What the MSS study scripts (``benchmarks/studies/mss_variants.py``,
``benchmarks/studies/mss_oracle.py``) share: the scenarios they run, and their runs, each in
a fresh worker process (a run may set module constants for itself), recorded in a JSON
file as it finishes so that an interrupted study keeps what it has."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

MSS_SCENARIOS = {
    "circles": "scenarios/mss_pool_circles.yaml",
    "S-curves": "scenarios/mss_pool_scurves.yaml",
    "rectangles": "scenarios/mss_pool_rectangles.yaml",
    "basin": "scenarios/mss_basin.yaml",
}
"""Study name -> scenario file (relative to the repository)."""
RUN_KEY = ("variant", "name", "seed")
"""The fields that name a run: a new record replaces an older one with the same."""


def load_runs(raw: Path) -> list[dict]:
    """The runs recorded in ``raw`` (none if it does not exist)."""
    return json.loads(raw.read_text()) if raw.exists() else []


def record_runs(run_one: Callable[[tuple], dict], jobs: Iterable[tuple], raw: Path, workers: int = 1,
                show: Callable[[dict], str] | None = None) -> list[dict]:
    """Run ``run_one(job)`` for every job, each in a new process of a pool of ``workers``,
    and rewrite ``raw`` after each with every run recorded so far (a record replaces the one
    of the same ``RUN_KEY``); ``show(record)`` is printed as each finishes. Returns the runs."""
    runs = load_runs(raw)
    with ProcessPoolExecutor(max_workers=workers, max_tasks_per_child=1) as pool:
        for rec in pool.map(run_one, list(jobs)):
            key = tuple(rec[k] for k in RUN_KEY)
            runs = [r for r in runs if tuple(r[k] for k in RUN_KEY) != key] + [rec]
            raw.write_text(json.dumps(runs, indent=1))
            if show is not None:
                print(show(rec), flush=True)
    return runs

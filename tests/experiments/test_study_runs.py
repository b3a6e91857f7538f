from __future__ import annotations

import json
import os

from cslam_sim.testing.study_runs import RUN_KEY, load_runs, record_runs


def _run(job: tuple[str, str, int]) -> dict:
    variant, name, seed = job
    return {"variant": variant, "name": name, "seed": seed, "value": seed * 10, "pid": os.getpid()}


def test_runs_are_recorded_as_they_finish_and_a_rerun_replaces_its_record(tmp_path) -> None:
    raw = tmp_path / "runs.json"
    assert load_runs(raw) == []
    raw.write_text(json.dumps([{"variant": "a", "name": "x", "seed": 1, "value": -1},
                               {"variant": "old", "name": "y", "seed": 9, "value": 0}]))
    shown = []
    runs = record_runs(_run, [("a", "x", 1), ("a", "x", 2), ("b", "x", 1)], raw, workers=2,
                       show=lambda r: shown.append(r["seed"]) or "")
    keys = sorted(tuple(r[k] for k in RUN_KEY) for r in runs)
    assert keys == [("a", "x", 1), ("a", "x", 2), ("b", "x", 1), ("old", "y", 9)]  # one record per run
    assert {tuple(r[k] for k in RUN_KEY): r["value"] for r in runs}[("a", "x", 1)] == 10  # replaced
    assert load_runs(raw) == runs and len(shown) == 3
    assert len({r["pid"] for r in runs if "pid" in r}) == 3  # each run in a fresh process

"""The sweep's score cache on real sweeps: shared clouds are scored once, the rows are the same with and without it, and the command-line flag turns it off."""

from __future__ import annotations

import pandas as pd
from cslam_sim.experiments.sweep.runner import SCORE_CACHE_DIR, run_sweep, untimed_rows
from tests.scenarios.conftest import tiny_sweep


def test_a_sweep_reuses_shared_scores_and_gives_the_same_rows(tmp_path):
    """Two codecs on one seed: the dead-reckoned and true-pose clouds are the same, so the
    second run reuses their scores; the rows equal a sweep without the cache."""
    sweep = tiny_sweep(tmp_path, [1], {"png": ["codec.kind=png"], "ido": ["codec.kind=ido"]})
    _, with_cache = run_sweep(sweep, tmp_path / "on", progress=False)
    _, without = run_sweep(sweep, tmp_path / "off", progress=False, score_cache=False)
    hits = sorted(r["metrics"]["timing"]["score_cache_hits"] for r in with_cache)
    assert hits[0] == 0 and hits[1] >= 2  # at least the DR and true-pose clouds
    assert "score_cache_hits" not in without[0]["metrics"]["timing"]
    assert not (tmp_path / "off" / SCORE_CACHE_DIR).exists()
    assert "numpy" in (tmp_path / "on" / "environment.json").read_text()
    on = untimed_rows(pd.read_csv(tmp_path / "on" / "runs.csv"))
    off = untimed_rows(pd.read_csv(tmp_path / "off" / "runs.csv"))
    pd.testing.assert_frame_equal(on, off)


def test_the_cli_flag_turns_the_cache_off(tmp_path):
    from cslam_sim.cli import main

    sweep = tiny_sweep(tmp_path, [1])
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "off"), "--quiet", "--no-score-cache"]) == 0
    assert not (tmp_path / "off" / SCORE_CACHE_DIR).exists()
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "on"), "--quiet"]) == 0
    assert any((tmp_path / "on" / SCORE_CACHE_DIR).glob("*.json"))

"""Sensing replayed from an earlier mission of the process (a sweep worker's runs of one
seed): the metrics are those of sensing afresh, the key tells apart what changes the
sensing, and the shared products cannot be written to."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.scenario import scenario_from_dict
from cslam_sim.sim import engine
from cslam_sim.sim.engine import Mission, sensing_key
from tests.scenarios.conftest import TINY


def _scenario(**changes):  # noqa: ANN003, ANN202 - top-level scenario keys
    data = {**TINY, "vehicles": [dict(v) for v in TINY["vehicles"]], **changes}
    return scenario_from_dict(data)


def _untimed(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k != "timing"}


def _same(a: object, b: object) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b or (a != a and b != b)  # NaN equals NaN here


@pytest.fixture(autouse=True)
def _empty_memo():
    engine.clear_sensing_memo()
    yield
    engine.clear_sensing_memo()


def test_the_key_follows_what_sensing_reads():
    base = sensing_key(_scenario())
    # what acts after sensing does not change it
    assert sensing_key(_scenario(codec={"kind": "png"}, name="other")) == base
    assert sensing_key(_scenario(comms={"channel": {"kind": "ideal"}, "map_loss": 0.5})) == base
    # the seed, the seabed, the vehicles and the submapping do
    assert sensing_key(_scenario(seed=2)) != base
    assert sensing_key(_scenario(terrain={**TINY["terrain"], "seed": 8})) != base
    assert sensing_key(_scenario(submaps={**TINY["submaps"], "pings": 90})) != base
    moved = dict(TINY["vehicles"][0], altitude_m=45)
    assert sensing_key(_scenario(vehicles=[moved])) != base


def test_the_key_follows_the_seabed_files(tmp_path):
    tif = tmp_path / "seabed.xyz"
    tif.write_text("0 0 -100\n")
    scenario = _scenario(terrain={"kind": "grid", "path": str(tmp_path / "*.xyz")})
    before = sensing_key(scenario)
    assert sensing_key(scenario) == before
    tif.write_text("0 0 -100\n10 0 -101\n")
    assert sensing_key(scenario) != before


def test_a_replayed_run_scores_exactly_as_a_fresh_one():
    """png senses, ido replays it (and at another loss); each equals its fresh run."""
    png = run_scenario(_scenario(codec={"kind": "png"}), reuse_sensing=True)
    assert png.metrics["timing"]["sensing_reused"] is False
    for changes in ({"codec": {"kind": "ido"}},
                    {"codec": {"kind": "ido"}, "comms": {"channel": {"kind": "ideal"}, "map_loss": 0.5}}):
        replayed = run_scenario(_scenario(**changes), reuse_sensing=True)
        assert replayed.metrics["timing"]["sensing_reused"] is True
        assert replayed.metrics["timing"]["stages_s"]["sensing"] == 0.0
        fresh = run_scenario(_scenario(**changes))
        assert fresh.metrics["timing"]["sensing_reused"] is False
        assert _same(_untimed(replayed.metrics), _untimed(fresh.metrics))
        assert fresh.trajectories.keys() == replayed.trajectories.keys()
        for name, traj in fresh.trajectories.items():
            for f in dataclasses.fields(traj):
                np.testing.assert_array_equal(getattr(replayed.trajectories[name], f.name), getattr(traj, f.name))


def test_another_seed_senses_afresh_and_the_memo_stays_small():
    for seed in (1, 2, 3):
        m = Mission(_scenario(seed=seed), reuse_sensing=True)
        assert not m.sensing_reused
        m.run()
    assert len(engine._SENSING_MEMO) == engine.SENSING_MEMO_SIZE
    assert Mission(_scenario(seed=3), reuse_sensing=True).sensing_reused
    assert not Mission(_scenario(seed=1), reuse_sensing=True).sensing_reused  # the oldest went
    assert not Mission(_scenario(seed=3)).sensing_reused  # only when asked


def test_shared_products_are_read_only_and_published_in_the_same_order():
    first = Mission(_scenario(), reuse_sensing=True)
    first.run()
    again = Mission(_scenario(), reuse_sensing=True)
    again.run()
    assert again.sensing_reused and len(again.submaps) == len(first.submaps) > 0
    assert [s.key for s in again.submaps] == [s.key for s in first.submaps]
    sm = again.submaps[0]
    with pytest.raises(ValueError, match="read-only"):
        sm.grid.z[0, 0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        sm.points_anchor[0, 0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        again.truth[sm.product_key].points_true_world[0, 0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        next(iter(again.tracks.values())).dr[0, 0] = 0.0
    # every measurement is logged as when sensed, with the sensing's own wall times
    for name, log in again.pings.items():
        assert log.t_s == first.pings[name].t_s and log.wall_s == first.pings[name].wall_s


def test_a_sweep_runs_the_runs_that_sense_alike_one_after_another(tmp_path):
    """Execution order: by seed, then by what is sensed; a two-noise, two-codec sweep on
    one worker senses twice per seed and replays the rest, with the plan's rows."""
    import json

    import pandas as pd
    import yaml

    from cslam_sim.experiments.sweep.plan import plan_sweep
    from cslam_sim.experiments.sweep.runner import run_sweep, sensing_order

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({
        "scenario": TINY, "seeds": [1, 2],
        "variants": {"png": ["codec.kind=png"], "ido": ["codec.kind=ido"]},
        "grid": {"vehicles.0.dr.noise_level": [0.01, 0.05]}}))
    runs = plan_sweep(path)
    order = sorted(runs, key=sensing_order)
    assert [(r.seed, r.data["vehicles"][0]["dr"]["noise_level"]) for r in order] == \
        [(1, 0.01), (1, 0.01), (1, 0.05), (1, 0.05), (2, 0.01), (2, 0.01), (2, 0.05), (2, 0.05)]
    _, records = run_sweep(path, tmp_path / "out", progress=False)
    journal = [json.loads(x) for x in (tmp_path / "out" / "runs.jsonl").read_text().splitlines()]
    assert [r["run_id"] for r in journal] == [r.run_id for r in order]
    assert [r["metrics"]["timing"]["sensing_reused"] for r in journal] == [False, True] * 4
    table = pd.read_csv(tmp_path / "out" / "runs.csv")
    assert list(table["run_id"]) == [r.run_id for r in runs]  # the tables keep the plan's order


def test_a_free_worker_keeps_to_its_group_then_takes_one_nobody_is_on():
    from collections import deque

    from cslam_sim.experiments.sweep.executors import next_task

    groups = ["a", "a", "b", "b", "c", "c"]
    q = deque(range(6))
    assert next_task(q, groups, None, set()) == 0            # first worker: the first run
    assert next_task(q, groups, None, {"a"}) == 2            # second: a group nobody is on
    assert next_task(q, groups, "a", {"b"}) == 1             # own group first
    assert next_task(q, groups, "a", {"b"}) == 4             # own group done: a free one
    assert next_task(q, groups, "b", {"c"}) == 3
    assert next_task(q, groups, "b", {"c"}) == 5             # nothing free: the queue's first
    assert not q


def test_two_workers_each_replay_their_own_seed(tmp_path):
    """2 seeds x 2 codecs on 2 workers: the workers start on different seeds, so whichever
    finishes first goes on with its own seed and replays it (in plain queue order both
    would start on seed 1 and neither could replay); the rows are those of one worker.
    Exactly two replays needs the workers to finish in step, so it is not asserted."""
    import json

    import pandas as pd
    import yaml

    from cslam_sim.experiments.sweep.runner import run_sweep, untimed_rows

    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump({"scenario": TINY, "seeds": [1, 2],
                                    "variants": {"png": ["codec.kind=png"], "ido": ["codec.kind=ido"]}}))
    run_sweep(path, tmp_path / "one", progress=False)
    run_sweep(path, tmp_path / "two", workers=2, progress=False)
    journal = [json.loads(x) for x in (tmp_path / "two" / "runs.jsonl").read_text().splitlines()]
    assert sum(r["metrics"]["timing"]["sensing_reused"] for r in journal) >= 1
    pd.testing.assert_frame_equal(untimed_rows(pd.read_csv(tmp_path / "one" / "runs.csv")),
                                  untimed_rows(pd.read_csv(tmp_path / "two" / "runs.csv")))

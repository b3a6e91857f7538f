"""The server's submap store, its bounded grid cache and prior maps from earlier missions."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.mapping.store import open_store
from cslam_sim.mapping.store.sqlite import side_files
from cslam_sim.scenario import load_scenario
from cslam_sim.sim.engine import Mission
from cslam_sim.sim.pipeline import attach_pipeline
from tests.conftest import SMALL


def _small(**server) -> dict:
    data = copy.deepcopy(SMALL)
    data.update(codec={"kind": "png"}, comms={"channel": {"kind": "ideal"}})
    data["server"] = {**data.get("server", {}), **server}
    return data


def _closures(result) -> list[tuple]:
    return [(r["vehicle_a"], r["submap_a"], r["vehicle_b"], r["submap_b"], r["accepted"], r["dx_m"], r["dy_m"])
            for r in result.loop_closure_rows]


@pytest.fixture(scope="module")
def unbounded(tmp_path_factory):
    path = tmp_path_factory.mktemp("store") / "map.sqlite"
    return run_scenario(load_scenario(_small()), store_path=path), path


def test_a_run_writes_its_store_as_one_file(unbounded):
    """Every submap the server holds is in map.sqlite with its final anchor; no WAL files."""
    result, path = unbounded
    assert path.exists() and not side_files(path)
    store = open_store(path)
    try:
        keys = store.keys()
        assert len(keys) == result.metrics["server_map"]["submaps"] == result.metrics["submaps"]
        own = [k for k in keys if store.get(k).payload is None]
        assert own and all(k[1] == "a" for k in own)  # the server vehicle's own, uncompressed
        anchors = store.anchors()
        assert all(v[2] >= 1 for v in anchors.values())  # updated at least at the end
        kinds = {c.kind for c in store.constraints()}
        assert "odometry" in kinds
        if result.metrics["loop_closures"]["intra"] + result.metrics["loop_closures"]["inter"]:
            assert "loop" in kinds
    finally:
        store.close()


def test_cache_of_five_grids_finds_the_same_closures(unbounded, tmp_path):
    """Evicted grids reload from the store and their features are recomputed: the same
    candidates, the same accepted closures, the same estimates."""
    full, _ = unbounded
    bounded = run_scenario(load_scenario(_small(cache_submaps=5)), store_path=tmp_path / "map.sqlite")
    assert _closures(bounded) == _closures(full)
    a, b = dict(full.metrics), dict(bounded.metrics)
    a.pop("timing"), b.pop("timing")
    assert a == b


def test_prior_map_lets_todays_vehicles_localise(tmp_path):
    """Mission 1 (low DR noise) leaves a store; mission 2 over the same seabed with more DR
    noise closes loops against it and ends far closer to the truth than without it."""
    prior = _small()
    prior.update(seed=1, name="prior")
    for v in prior["vehicles"]:
        v["dr"] = {"noise_level": 0.005}
    prior["terrain"] = {**prior["terrain"], "seed": 5}
    run_scenario(load_scenario(prior), store_path=tmp_path / "prior.sqlite")
    today = _small()
    today.update(seed=2, name="today", duration_s=900)
    today["terrain"] = {**today["terrain"], "seed": 5}
    for v in today["vehicles"]:
        v["dr"] = {"noise_level": 0.1}
    alone = run_scenario(load_scenario(today))
    with_prior = run_scenario(load_scenario({**today, "server": {"prior_map": str(tmp_path / "prior.sqlite")}}))
    rows = [r for r in with_prior.loop_closure_rows if r["accepted"] and r["vehicle_a"].startswith("prior/")]
    assert rows, "no loop closure against the prior map"
    assert with_prior.metrics["ate_m"] < 0.7 * alone.metrics["ate_m"]
    assert with_prior.metrics["ate_m"] < with_prior.metrics["dr_ate_m"]


def test_a_bad_prior_map_names_the_file(tmp_path):
    from cslam_sim.errors import ConfigError

    bad = tmp_path / "not_a_store.sqlite"
    bad.write_bytes(b"certainly not SQLite" * 10)
    with pytest.raises(ConfigError, match="not_a_store.sqlite"):
        run_scenario(load_scenario(_small(prior_map=str(bad))))


def test_a_prior_map_of_another_seabed_is_warned_about(tmp_path):
    from cslam_sim.mapping.store import META_TERRAIN, SqliteStore
    from cslam_sim.sim.agents import warn_if_other_seabed
    from cslam_sim.slam.prior_map import read_prior_maps

    path = tmp_path / "prior.sqlite"
    store = SqliteStore(path, mode="w")
    store.set_meta(META_TERRAIN, "a" * 64)
    store.close()
    seabeds = read_prior_maps([str(path)], "today/seed1").seabeds
    with pytest.warns(UserWarning, match="another seabed"):
        warn_if_other_seabed(seabeds, "b" * 64)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_if_other_seabed(seabeds, "a" * 64)  # the same seabed: silent


def test_validate_refuses_a_missing_prior_map(tmp_path, capsys):
    import yaml

    from cslam_sim.cli import main

    scenario = tmp_path / "s.yaml"
    scenario.write_text(yaml.safe_dump(_small(prior_map="maps/last_week.sqlite")))
    assert main(["validate", str(scenario)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(tmp_path / "maps" / "last_week.sqlite") in err[0]  # relative to the scenario file


def test_a_format_1_store_loads_as_a_prior_map():
    """The store a run of the bathymetry-only release wrote (tests/data/store_v1) is read
    as a prior map: its 16 submaps and 17 constraints in the server's graph, and loop
    closures against it on the same seabed."""
    import yaml

    fixture = Path(__file__).parents[1] / "data" / "store_v1"
    today = yaml.safe_load((fixture / "scenario.yaml").read_text())
    today.update(name="today", seed=2)
    for v in today["vehicles"]:
        v["dr"] = {"noise_level": 0.1}
    today["server"] = {**today["server"], "prior_map": str(fixture / "map.sqlite")}
    mission = Mission(load_scenario(today))
    pipeline = attach_pipeline(mission)
    server = pipeline.server
    assert len(server.prior_keys) == 16
    assert {k[:3] for k in server.prior_keys.values()} == {("v1fixture/seed1", "a", "bathy"), ("v1fixture/seed1", "b", "bathy")}
    mission.run()
    rows = [r for r in server.records if r.accepted and r.a in server.prior_keys]
    assert rows, "no loop closure against the format-1 prior map"

"""Sweep files: expansion into runs, validation errors, and run identity (docs/sweeps.md)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.identity import scenario_hash
from cslam_sim.experiments.sweep.plan import expand_path, plan_sweep, set_value, yaml_scalar
from cslam_sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[3]

BASE = {
    "name": "plan",
    "seed": 1,
    "duration_s": 600,
    "terrain": {"kind": "fractal", "extent_m": [1000, 1000], "seed": 5},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [200, 200], "leg_length_m": 500,
                               "spacing_m": 150, "legs": 2}, "dr": {"noise_level": 0.05}},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [300, 800], "heading_deg": -90,
                               "leg_length_m": 500, "spacing_m": 150, "legs": 2}, "dr": {"noise_level": 0.05}},
    ],
}


def write_sweep(tmp_path: Path, sweep: dict, base: dict | None = None) -> Path:
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base or BASE))
    path = tmp_path / "s.sweep.yaml"
    path.write_text(yaml.safe_dump({"scenario": "base.yaml", **sweep}, sort_keys=False))
    return path


def test_expansion_is_variants_by_grid_by_seeds_with_overrides_in_order(tmp_path):
    """3 variants x (2 x 2) grid points x 2 seeds = 24 runs, in that nesting; each run's
    scenario carries the common set, its variant, its grid values (a named axis setting
    every vehicle) and its seed."""
    path = write_sweep(tmp_path, {
        "seeds": {"start": 4, "count": 2},
        "set": ["comms.channel.kind=ideal", "codec.kind=png"],
        "variants": {"png": [], "ido": ["codec.kind=ido"], "sgp": ["codec.kind=sgp", "codec.inducing=50"]},
        "grid": {"comms.map_loss": [0.0, 0.4],
                 "dr_noise": {"set": ["vehicles.*.dr.noise_level"], "values": [0.01, 1.0e-5]}},
    })
    runs = plan_sweep(path)
    assert len(runs) == 24
    assert [r.variant for r in runs[:8]] == ["png"] * 8
    assert [r.seed for r in runs[:4]] == [4, 5, 4, 5]
    assert runs[0].grid == (("comms.map_loss", 0.0), ("dr_noise", 0.01))
    assert runs[2].grid == (("comms.map_loss", 0.0), ("dr_noise", 1.0e-5))
    last = runs[-1]
    assert (last.variant, last.seed) == ("sgp", 5)
    d = last.data
    assert d["codec"] == {"kind": "sgp", "inducing": 50}
    assert d["comms"]["map_loss"] == 0.4 and d["comms"]["channel"]["kind"] == "ideal"
    # a float PyYAML would read back as a string from json.dumps stays a float
    assert [v["dr"]["noise_level"] for v in d["vehicles"]] == [1.0e-5, 1.0e-5]
    assert d["seed"] == 5
    assert len({r.run_id for r in runs}) == 24


def test_run_id_is_the_resolved_scenario_hash(tmp_path):
    """A run's id is the hash run.json records for the same resolved scenario and seed."""
    path = write_sweep(tmp_path, {"seeds": [2], "variants": {"png": ["codec.kind=png"]}})
    (run,) = plan_sweep(path)
    same = load_scenario(tmp_path / "base.yaml", ["codec.kind=png"], seed=2)
    assert run.run_id == scenario_hash(same)


def test_run_id_is_stable_across_processes(tmp_path):
    """A fresh interpreter (new hash seed, new import order) plans the same ids."""
    path = write_sweep(tmp_path, {"seeds": [1, 2], "variants": {"a": ["codec.kind=png"], "b": []},
                                  "grid": {"comms.map_loss": [0.0, 0.5]}})
    here = [r.run_id for r in plan_sweep(path)]
    code = ("import sys; from cslam_sim.experiments.sweep.plan import plan_sweep; "
            "print(' '.join(r.run_id for r in plan_sweep(sys.argv[1])))")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(ROOT), "PYTHONHASHSEED": "12345", "PATH": "/usr/bin:/bin"})
    assert out.stdout.split() == here


def test_editing_the_sweep_changes_exactly_the_edited_runs(tmp_path):
    """Changing one variant's override changes that variant's ids only; renaming a variant
    changes none (the scenario is the same); a base-scenario edit changes them all."""
    sweep = {"seeds": [1, 2], "variants": {"ido": ["codec.kind=ido"], "png": ["codec.kind=png"]}}
    before = {(r.variant, r.seed): r.run_id for r in plan_sweep(write_sweep(tmp_path, sweep))}
    sweep["variants"]["png"] = ["codec.kind=png", "codec.step_m=0.05"]
    after = {(r.variant, r.seed): r.run_id for r in plan_sweep(write_sweep(tmp_path, sweep))}
    assert [k for k in before if before[k] != after[k]] == [("png", 1), ("png", 2)]
    renamed = {"seeds": [1, 2], "variants": {"IDO": ["codec.kind=ido"]}}
    ids = {r.seed: r.run_id for r in plan_sweep(write_sweep(tmp_path, renamed))}
    assert ids == {1: before[("ido", 1)], 2: before[("ido", 2)]}
    base = {**BASE, "duration_s": 601}
    edited = {(r.variant, r.seed): r.run_id for r in plan_sweep(write_sweep(tmp_path, sweep, base))}
    assert all(edited[k] != after[k] for k in after)


def test_cli_set_applies_last_and_can_collapse_runs(tmp_path):
    """--set wins over the sweep file; an override that makes two runs identical is refused."""
    path = write_sweep(tmp_path, {"seeds": [1], "variants": {"ido": ["codec.kind=ido"], "png": ["codec.kind=png"]},
                                  "grid": {"comms.map_loss": [0.0, 0.2]}})
    runs = plan_sweep(path, ["duration_s=300", "vehicles.*.altitude_m=40"])
    assert all(r.data["duration_s"] == 300 for r in runs)
    assert all(v["altitude_m"] == 40 for r in runs for v in r.data["vehicles"])
    with pytest.raises(ConfigError, match="same scenario"):
        plan_sweep(path, ["comms.map_loss=0.1"])


@pytest.mark.parametrize("sweep, where, message", [
    ({"seeds": [1], "variant": {}}, "variant", "unknown key"),
    ({"seeds": []}, "seeds", "non-empty"),
    ({"seeds": [1, 1]}, "seeds", "twice"),
    ({"seeds": {"start": 1}}, "seeds", "start"),
    ({"seeds": [-1]}, "seeds", ">= 0"),
    ({"variants": ["ido"]}, "variants", "must map"),
    ({"variants": {"x": "codec.kind=png"}}, "variants.x", "list of key.path=value"),
    ({"set": ["codec.kind"]}, "set", "key.path=value"),
    ({"grid": {"comms.map_loss": []}}, "grid.comms.map_loss", "non-empty"),
    ({"grid": {"comms.map_loss": [0.1, 0.1]}}, "grid.comms.map_loss", "twice"),
    ({"grid": {"seed": [1, 2]}}, "grid.seed", "runs.csv column"),
    ({"grid": {"x": {"set": "comms.map_loss", "values": [0.1]}}}, "grid.x.set", "list of key paths"),
    ({"grid": {"x": {"paths": ["a"], "values": [0.1]}}}, "grid.x", "long form"),
    ({"grid": {"comms.map_loss": [0.5, 1.5]}}, "run (base, comms.map_loss=1.5, seed 1): comms.map_loss", "<= 1"),
    ({"variants": {"bad": ["codec.kind=nope"]}}, "run (bad, seed 1): codec.kind", "unknown codec kind 'nope'"),
    ({"variants": {"bad": ["vehicles.*.speed_mps=0"]}}, "run (bad, seed 1): vehicles.0.speed_mps", "> 0"),
    ({"set": ["terrain.*.x=1"]}, "set: terrain.*", "non-empty list"),
    ({"variants": {"a": [], "b": ["codec.kind=ido"]}}, "run (b, seed 1)", "same scenario as run (a, seed 1)"),
])
def test_bad_sweep_files_name_the_field(tmp_path, sweep, where, message):
    """Each malformed sweep raises ConfigError whose location names the key (and the run)."""
    with pytest.raises(ConfigError) as info:
        plan_sweep(write_sweep(tmp_path, sweep))
    assert info.value.where == where
    assert message in info.value.message


def test_missing_scenario_and_inline_scenario(tmp_path):
    """A sweep without `scenario` or pointing at a missing file is refused; an inline
    mapping works like a file."""
    (tmp_path / "a.yaml").write_text(yaml.safe_dump({"seeds": [1]}))
    with pytest.raises(ConfigError, match="required field missing"):
        plan_sweep(tmp_path / "a.yaml")
    (tmp_path / "b.yaml").write_text(yaml.safe_dump({"scenario": "nowhere.yaml"}))
    with pytest.raises(ConfigError, match="file not found"):
        plan_sweep(tmp_path / "b.yaml")
    (tmp_path / "c.yaml").write_text(yaml.safe_dump({"scenario": BASE, "seeds": [3]}))
    (run,) = plan_sweep(tmp_path / "c.yaml")
    assert run.run_id == scenario_hash(load_scenario(BASE, seed=3))


def test_wildcards_and_yaml_values():
    """'*' expands over list items present; values survive the YAML round trip."""
    data = {"vehicles": [{"dr": {}}, {"dr": {}}, {"dr": {}}]}
    assert expand_path(data, "vehicles.*.dr.noise_level") == [f"vehicles.{k}.dr.noise_level" for k in range(3)]
    out = set_value(data, "vehicles.*.dr.noise_level", 1e-5)
    assert [v["dr"]["noise_level"] for v in out["vehicles"]] == [1e-5] * 3
    assert data["vehicles"][0]["dr"] == {}  # not mutated
    for v in (0.0, 1e-5, 0.4, 3, "ideal", True, None, [1000, 1000], "a: b"):
        assert yaml.safe_load(yaml_scalar(v)) == v


@pytest.mark.parametrize("name, runs", [("packet_loss", 300), ("dr_noise", 600), ("network", 150), ("smoke", 12)])
def test_shipped_studies_expand(name, runs):
    """The shipped studies validate and expand to their documented sizes, on one seabed."""
    plan = plan_sweep(ROOT / "scenarios" / "sweeps" / f"{name}.yaml")
    assert len(plan) == runs
    assert len({r.data["terrain"]["seed"] for r in plan}) == 1


def test_cli_dry_run_takes_set_like_run(tmp_path, capsys):
    """`cslam-sim sweep --dry-run --set ...` plans the same runs as plan_sweep with those
    overrides; a bad override exits 2 naming it."""
    from cslam_sim.cli import main

    path = write_sweep(tmp_path, {"seeds": [1, 2], "variants": {"png": ["codec.kind=png"]}})
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--dry-run", "--set", "duration_s=300",
                 "--set", "vehicles.*.altitude_m=45"]) == 0
    planned = yaml.safe_load((out / "plan.yaml").read_text())
    expected = plan_sweep(path, ["duration_s=300", "vehicles.*.altitude_m=45"])
    assert [p["run_id"] for p in planned] == [r.run_id for r in expected]
    assert [p["run_id"] for p in planned] != [r.run_id for r in plan_sweep(path)]
    assert main(["sweep", str(path), "--out", str(out), "--dry-run", "--set", "duration_s=-1"]) == 2
    assert "duration_s" in capsys.readouterr().err

"""Scenario validation: every bad input names its field."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cslam_sim.errors import ConfigError
from cslam_sim.scenario import apply_override, load_scenario

ROOT = Path(__file__).resolve().parents[1]


def small(**over) -> dict:
    base = {
        "name": "t",
        "duration_s": 600,
        "terrain": {"kind": "fractal", "extent_m": [1500, 1500]},
        "vehicles": [
            {"name": "a", "plan": {"kind": "lawnmower", "origin": [200, 200], "leg_length_m": 800,
                                   "spacing_m": 150, "legs": 3}},
            {"name": "b", "plan": {"kind": "waypoints", "points": [[300, 1200], [1200, 300]]}},
        ],
    }
    base.update(over)
    return base


def err_of(data: dict) -> str:
    with pytest.raises(ConfigError) as exc:
        load_scenario(data)
    return str(exc.value)


def test_valid_small_scenario_loads():
    sc = load_scenario(small())
    assert [v.name for v in sc.vehicles] == ["a", "b"]
    assert sc.codec.kind == "ido" and sc.server_vehicle == "a"


def test_negative_speed_names_the_field():
    data = small()
    data["vehicles"][1]["speed_mps"] = -1
    assert err_of(data) == "vehicles.1.speed_mps: must be > 0"


def test_unknown_key_top_level_and_nested():
    assert err_of(small(bogus=1)) == "bogus: unknown key"
    data = small()
    data["vehicles"][0]["plan"]["legz"] = 3
    assert err_of(data) == "vehicles.0.plan.legz: unknown key"


def test_wrong_type_and_unknown_kind():
    assert err_of(small(duration_s="long")).startswith("duration_s: ")
    msg = err_of(small(terrain={"kind": "moon"}))
    assert msg.startswith("terrain.kind: unknown terrain kind 'moon'; known: ")
    assert "fractal" in msg and "grid" in msg


def test_duplicate_vehicle_and_bad_server():
    data = small()
    data["vehicles"][1]["name"] = "a"
    assert err_of(data).startswith("vehicles.1.name: duplicate")
    assert err_of(small(server={"vehicle": "zz"})).startswith("server.vehicle:")


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        load_scenario(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nvehicles: [\n  - {name: a\n")
    with pytest.raises(ConfigError, match=r"bad.yaml:\d+: malformed YAML"):
        load_scenario(bad)


def test_overrides_set_leaves_and_replace_codec():
    data = apply_override(small(), "vehicles.0.dr.noise_level=0.01")
    assert data["vehicles"][0]["dr"]["noise_level"] == 0.01
    sc = load_scenario(small(codec={"kind": "ido", "orientations": 5}), ["codec.kind=png"])
    assert sc.codec.kind == "png"
    with pytest.raises(ConfigError, match="vehicles.7"):
        apply_override(small(), "vehicles.7.speed_mps=2")


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cslam_sim", *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)


def test_cli_validate_exit_2_one_line(tmp_path):
    """Bad input exits 2 with one line naming the field and no traceback."""
    data = small()
    data["vehicles"][0]["plan"]["origin"] = [1400, 200]  # the legs run east off the terrain
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(data))
    res = run_cli("validate", str(f))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr
    assert lines[0].startswith("error: vehicles.0.plan: leaves the terrain")
    res = run_cli("validate", str(f), "--set", "vehicles.0.speed_mps=0")
    assert res.returncode == 2 and "vehicles.0.speed_mps: must be > 0" in res.stderr


def test_cli_schema_is_json_schema():
    res = run_cli("schema")
    assert res.returncode == 0
    schema = json.loads(res.stdout)
    assert {"terrain", "vehicles", "codec", "comms", "server"} <= set(schema["properties"])


@pytest.mark.parametrize("name", ["default.yaml", "monterey.yaml"])
def test_shipped_scenarios_validate(name):
    sc = load_scenario(ROOT / "scenarios" / name)
    assert sc.name == Path(name).stem


@pytest.mark.parametrize("text, key, line, first", [
    ("name: a\nseed: 1\nname: b\n", "name", 3, 1),
    ("name: a\ncodec:\n  kind: png\n  step_m: 0.1\n  step_m: 0.2\n", "step_m", 5, 4),
    ("vehicles:\n  - name: x\n    speed_mps: 1\n    speed_mps: 2\n", "speed_mps", 4, 3),
])
def test_a_duplicate_yaml_key_is_refused_naming_it_and_its_lines(tmp_path, text, key, line, first):
    """PyYAML keeps the last of two equal keys silently; a scenario file refuses them."""
    from cslam_sim.scenario import read_yaml

    f = tmp_path / "dup.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError) as err:
        read_yaml(f)
    assert err.value.where == f"{f}:{line}"
    assert err.value.message.startswith(f"duplicate key {key!r} (first on line {first})")

"""Bad input: every case exits 2 with one line naming the field or file, no traceback,
and what ``validate`` accepts runs (docs/scenario.md#validation)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from cslam_sim.cli import main
from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.scenario import MAX_GRID_CELLS, grid_cell_estimates, load_scenario
from cslam_sim.sim.engine import Mission

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def scenario_file(tmp_path, small_scenario) -> Path:
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(small_scenario))
    return f


def cli(capsys, *args: str) -> tuple[int, str]:
    """Exit code and stderr of ``cslam-sim ARGS`` run in this process (an exception escaping
    ``main`` would fail the test: that is the traceback case)."""
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# -- scenario values: `validate` and `run` both refuse, naming the key -------------------

@pytest.mark.parametrize("command", ["validate", "run"])
def test_start_time_after_the_mission_end(capsys, scenario_file, tmp_path, command):
    extra = ["--out", tmp_path / "o"] if command == "run" else []
    code, err = cli(capsys, command, scenario_file, "--set", "vehicles.0.start_time_s=1e6", *extra)
    assert code == 2
    assert one_line(err).startswith("error: vehicles.0.start_time_s: 1000000 s is not before")
    assert not (tmp_path / "o").exists()


def test_resolution_beyond_the_submap_header(capsys, scenario_file):
    code, err = cli(capsys, "validate", scenario_file, "--set", "submaps.resolution_m=1000")
    assert code == 2 and one_line(err) == "error: submaps.resolution_m: must be <= 655.35"


def test_resolution_over_the_memory_bound(capsys, scenario_file):
    code, err = cli(capsys, "validate", scenario_file, "--set", "submaps.resolution_m=0.01")
    assert code == 2
    line = one_line(err)
    assert line.startswith("error: submaps.resolution_m: 0.01 m makes a submap grid about")
    assert f"memory bound of {MAX_GRID_CELLS} cells" in line


def test_memory_bound_estimates_cover_the_real_grids(small_scenario):
    """The estimates the bound is checked on are upper bounds of the grids a run builds."""
    small_scenario["duration_s"] = 700
    sc = load_scenario(small_scenario)
    sub_cells, map_cells = grid_cell_estimates(sc)
    mission = Mission(sc)
    mission.run()
    assert mission.submaps
    assert max(sm.grid.z.size for sm in mission.submaps) <= sub_cells
    pts = [mission.truth[sm.product_key].points_true_world for sm in mission.submaps]
    xs = [p[:, 0] for p in pts]
    ys = [p[:, 1] for p in pts]
    r = sc.submaps.resolution_m
    real = (math.ceil((max(map(max, xs)) - min(map(min, xs))) / r) + 1) * \
        (math.ceil((max(map(max, ys)) - min(map(min, ys))) / r) + 1)
    assert real <= map_cells


def test_resolution_not_whole_centimetres(capsys, scenario_file):
    code, err = cli(capsys, "validate", scenario_file, "--set", "submaps.resolution_m=0.013")
    assert code == 2 and one_line(err).startswith("error: submaps.resolution_m: must be a multiple of 0.01 m")


@pytest.mark.parametrize("value", ["inf", ".inf", "-.inf", ".nan"])
def test_non_finite_duration(capsys, scenario_file, value):
    code, err = cli(capsys, "validate", scenario_file, "--set", f"duration_s={value}")
    assert code == 2 and one_line(err).startswith("error: duration_s: must be a finite number")


def test_non_finite_number_anywhere_is_named(small_scenario):
    small_scenario["vehicles"][1]["speed_mps"] = float("inf")
    with pytest.raises(ConfigError, match=r"^vehicles\.1\.speed_mps: must be a finite number"):
        load_scenario(small_scenario)


# -- the scenario file itself -----------------------------------------------------------

def test_binary_file_as_scenario(capsys, tmp_path):
    f = tmp_path / "python.bin"
    f.write_bytes(Path(sys.executable).resolve().read_bytes()[:4096])
    code, err = cli(capsys, "validate", f)
    assert code == 2 and one_line(err) == f"error: {f}: is not a text (YAML) file"


def test_folder_as_scenario(capsys, tmp_path):
    code, err = cli(capsys, "run", tmp_path, "--out", tmp_path / "o")
    assert code == 2 and one_line(err) == f"error: {tmp_path}: is a folder, not a scenario file"


@pytest.mark.parametrize("text", ["", "\n", "# only a comment\n"])
def test_empty_scenario_file_is_refused(capsys, tmp_path, text):
    f = tmp_path / "empty.yaml"
    f.write_text(text)
    code, err = cli(capsys, "run", f, "--out", tmp_path / "o")
    assert code == 2 and one_line(err).startswith(f"error: {f}: is empty")
    assert not (tmp_path / "o").exists()


# -- the mission ends when the plans end ------------------------------------------------

def _one_short_plan(duration_s: float) -> dict:
    return {
        "name": "short", "seed": 2, "duration_s": duration_s,
        "terrain": {"kind": "fractal", "extent_m": [1200, 800]},
        "vehicles": [{"name": "a", "plan": {"kind": "waypoints", "points": [[200, 400], [800, 400]]}}],
        "submaps": {"pings": 150, "min_final_pings": 50},
        "server": {"frontend": {"kind": "none"}},
    }


def test_huge_duration_ends_with_the_plan():
    """duration_s 1e9 runs the same mission as a duration just past the plan's end:
    sim_time_s is the plan's end and the modem energy covers that time, not 1e9 s."""
    huge = run_scenario(load_scenario(_one_short_plan(1e9))).metrics
    plan_end = huge["sim_time_s"]
    assert 390 < plan_end < 420  # 600 m at 1.5 m/s
    snug = run_scenario(load_scenario(_one_short_plan(plan_end + 30))).metrics
    def strip(m: dict) -> str:
        return json.dumps({k: v for k, v in m.items() if k != "timing"}, sort_keys=True)

    assert strip(huge) == strip(snug)
    assert huge["packets"]["energy_j"] < 1e5
    cut = run_scenario(load_scenario(_one_short_plan(200))).metrics
    assert cut["sim_time_s"] == 200.0


def test_validate_reports_the_mission_end(capsys, tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(_one_short_plan(1e9)))
    assert main(["validate", str(f)]) == 0
    assert "(plans end)" in capsys.readouterr().out


# -- command-line arguments --------------------------------------------------------------

def test_run_out_empty(capsys, scenario_file):
    code, err = cli(capsys, "run", scenario_file, "--out", "")
    assert code == 2 and one_line(err).startswith("error: --out: empty path")


def test_sweep_out_at_an_existing_file(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    sweep = ROOT / "benchmarks" / "cslam" / "ideal.sweep.yaml"
    code, err = cli(capsys, "sweep", sweep, "--out", blocker, "--dry-run")
    assert code == 2 and one_line(err) == f"error: {blocker}: exists and is not a folder"
    assert blocker.read_text() == "x"


def test_codecs_zero_submaps(capsys, tmp_path):
    code, err = cli(capsys, "codecs", "--submaps", "0", "--out", tmp_path / "c")
    assert code == 2 and one_line(err) == "error: --submaps: must be >= 1"


def test_bad_input_as_a_user_sees_it(scenario_file):
    """The real command line: exit 2, one line on stderr, nothing on stdout."""
    res = subprocess.run([sys.executable, "-m", "cslam_sim", "validate", str(scenario_file),
                          "--set", "duration_s=inf"], capture_output=True, text=True, cwd=ROOT, timeout=120,
                         check=False)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr == "error: duration_s: must be a finite number\n"

"""Edge scenarios that ``cslam-sim validate`` and ``cslam-sim run`` must judge alike: each
builds its files in a folder and names the exit code both commands give and the line
they print (docs/scenario.md#validation). The tests and
``benchmarks/faults/field_cases.py`` read this one list.

Every scenario is the tiny mission of :func:`tiny_scenario` (one or two AUVs, 200 s over
a 1.6 km fractal seabed, no front-end, no figures: about two seconds to run), changed in
one place.
"""

from __future__ import annotations

import copy
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

TINY = {
    "name": "tiny", "seed": 3, "duration_s": 200,
    "terrain": {"kind": "fractal", "extent_m": [1600, 1600], "mean_depth_m": 120, "relief_m": 60},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [250, 300], "heading_deg": 0,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4},
         "altitude_m": 60, "dr": {"noise_level": 0.05}},
    ],
    "submaps": {"pings": 150, "resolution_m": 5, "min_final_pings": 100},
    "server": {"frontend": {"kind": "none"}},
    "outputs": {"figures": False},
}
"""One AUV, 200 s, no front-end, no figures: the smallest mission that writes every file."""


def tiny_scenario() -> dict:
    """A fresh copy of :data:`TINY`."""
    return copy.deepcopy(TINY)


def write_scenario(folder: Path, data: dict, name: str = "scenario.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def mission_store(data: dict, path: Path) -> Path:
    """Fly the mission of scenario ``data`` and write its server's submap store to ``path``
    (what a run leaves as ``map.sqlite``)."""
    from cslam_sim.mapping.store import SqliteStore
    from cslam_sim.scenario import scenario_from_dict
    from cslam_sim.sim.engine import Mission
    from cslam_sim.sim.pipeline import attach_pipeline

    path.parent.mkdir(parents=True, exist_ok=True)
    mission = Mission(scenario_from_dict(data))
    store = SqliteStore(path, mode="w")
    try:
        pipeline = attach_pipeline(mission, store=store)
        mission.run()
        pipeline.finalize()
    finally:
        store.close()
    return path


def make_prior_store(path: Path) -> Path:
    """A submap store of another mission (name ``earlier``) over a seabed of the tiny
    mission's extent but another draw: what ``server.prior_map`` takes, with the one-line
    warning that it was made over another seabed."""
    data = tiny_scenario()
    data["name"] = "earlier"
    data["terrain"]["seed"] = 3  # another seabed than the tiny mission's: a valid prior, warned about
    return mission_store(data, path)


def write_asc_grid(path: Path, extent_m: float = 1600.0, cell_m: float = 20.0) -> Path:
    """A smooth seabed as an ESRI ASCII grid (depth 100-140 m, positive down)."""
    n = int(extent_m / cell_m)
    y, x = np.mgrid[0:n, 0:n] * cell_m
    z = -(120.0 + 20.0 * np.sin(x / 300.0) * np.cos(y / 250.0))
    lines = [f"ncols {n}", f"nrows {n}", "xllcorner 0", "yllcorner 0", f"cellsize {cell_m}",
             "NODATA_value -9999"] + [" ".join(f"{v:.2f}" for v in row) for row in z[::-1]]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


@dataclass(frozen=True)
class EdgeCase:
    """One edge scenario: how to build it, the exit code of both ``validate`` and ``run``,
    and a piece of the one line they print (empty for a valid scenario)."""

    name: str
    build: Callable[[Path, Path], Path]
    """``build(folder, prior_store) -> scenario file`` (``prior_store``: a store of
    :func:`make_prior_store`, shared by the cases)."""
    exit_code: int
    message: str


def _with(change: Callable[[dict, Path, Path], None]) -> Callable[[Path, Path], Path]:
    def build(folder: Path, prior: Path) -> Path:
        data = tiny_scenario()
        change(data, folder, prior)
        return write_scenario(folder, data)
    return build


def _server_without_sensors(d: dict, folder: Path, prior: Path) -> None:
    d["vehicles"] = [{**d["vehicles"][0], "name": "ship", "sensors": []},
                     {**d["vehicles"][0], "name": "auv"}]
    d["server"]["vehicle"] = "ship"


def _prior(paths: Callable[[Path, Path], list[str] | str]) -> Callable[[dict, Path, Path], None]:
    def change(d: dict, folder: Path, prior: Path) -> None:
        d["server"]["prior_map"] = paths(folder, prior)
    return change


def _copy(folder: Path, prior: Path, name: str = "copy.sqlite") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copyfile(prior, folder / name))


def _damaged(folder: Path, prior: Path) -> str:
    p = _copy(folder, prior, "damaged.sqlite")
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    return str(p)


def _without_wal(folder: Path, prior: Path) -> str:
    """A store copied while its writer had everything in its write-ahead log."""
    from cslam_sim.mapping.store import SqliteStore

    folder.mkdir(parents=True, exist_ok=True)
    live = SqliteStore(folder / "live.sqlite", mode="w")
    try:
        live.set_meta("note", "written, not yet checkpointed")
        shutil.copyfile(folder / "live.sqlite", folder / "copied.sqlite")
    finally:
        live.close()
    return str(folder / "copied.sqlite")


def _own_mission(folder: Path, prior: Path) -> str:
    return str(mission_store(tiny_scenario(), folder / "today.sqlite"))


def _duplicate_key(folder: Path, prior: Path) -> Path:
    text = yaml.safe_dump(tiny_scenario(), sort_keys=False)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "scenario.yaml"
    path.write_text(text + "duration_s: 100\n")
    return path


def _literal_brackets(d: dict, folder: Path, prior: Path) -> None:
    grid = write_asc_grid(folder / "survey [2024]" / "seabed.asc")
    d["terrain"] = {"kind": "grid", "path": str(grid)}


def _glob_no_match(d: dict, folder: Path, prior: Path) -> None:
    d["terrain"] = {"kind": "grid", "path": str(folder / "nothing_here" / "*.asc")}


def _start_after_end(d: dict, folder: Path, prior: Path) -> None:
    d["vehicles"][0]["start_time_s"] = 1e6


def _plan_off_terrain(d: dict, folder: Path, prior: Path) -> None:
    d["vehicles"][0]["plan"]["origin"] = [5000, 5000]


EDGE_CASES: tuple[EdgeCase, ...] = (
    EdgeCase("a server vehicle with `sensors: []`", _with(_server_without_sensors), 0, ""),
    EdgeCase("a prior store (valid)", _with(_prior(lambda f, p: str(p))), 0, ""),
    EdgeCase("a prior store listed twice", _with(_prior(lambda f, p: [str(p), str(p)])), 2,
             "server.prior_map.1: "),
    EdgeCase("a prior store listed twice by another spelling",
             _with(_prior(lambda f, p: [str(p), str(p.parent / ".." / p.parent.name / p.name)])), 2,
             "is the same file as server.prior_map.0"),
    EdgeCase("a prior store and its byte copy", _with(_prior(lambda f, p: [str(p), str(_copy(f, p))])), 2,
             "the same store listed twice"),
    EdgeCase("a damaged (truncated) prior store", _with(_prior(_damaged)), 2, "damaged.sqlite: truncated"),
    EdgeCase("a missing prior store", _with(_prior(lambda f, p: str(f / "missing.sqlite"))), 2,
             "no such store file"),
    EdgeCase("a prior store copied without its write-ahead log", _with(_prior(_without_wal)), 2,
             "without its log"),
    EdgeCase("a prior store holding this very mission", _with(_prior(_own_mission)), 2,
             "holds this very mission"),
    EdgeCase("a duplicate key in the scenario YAML", _duplicate_key, 2, "duplicate key 'duration_s'"),
    EdgeCase("terrain.path in a folder named with `[ ]`", _with(_literal_brackets), 0, ""),
    EdgeCase("terrain.path a glob matching nothing", _with(_glob_no_match), 2, "matches no files"),
    EdgeCase("a vehicle starting after the mission's end", _with(_start_after_end), 2,
             "vehicles.0.start_time_s"),
    EdgeCase("a plan off the terrain", _with(_plan_off_terrain), 2, "vehicles.0"),
)
"""The edge scenarios, each judged alike by ``validate`` and ``run``."""


SMALL = {
    "name": "small", "seed": 3, "duration_s": 1500,
    "terrain": {"kind": "fractal", "extent_m": [1600, 1600], "mean_depth_m": 120, "relief_m": 60},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [250, 300], "leg_length_m": 1000,
                               "spacing_m": 180, "legs": 4}, "altitude_m": 60},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [350, 1350], "heading_deg": -90,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4}, "altitude_m": 60},
    ],
    "submaps": {"pings": 150, "resolution_m": 5, "min_final_pings": 100},
}
"""Two AUVs, 25 minutes: the scenario of the command-line bad-input cases."""


def bad_input_commands(folder: Path, sweep_file: Path) -> list[tuple[str, list[str]]]:
    """The command-line bad-input cases (each must exit 2 with one line): ``(name,
    arguments after cslam-sim)``, their files made in ``folder``."""
    import sys

    t = folder
    s = write_scenario(t, SMALL, "s.yaml")
    (t / "empty.yaml").write_text("")
    (t / "binary.yaml").write_bytes(Path(sys.executable).resolve().read_bytes()[:4096])
    (t / "afolder").mkdir(exist_ok=True)
    (t / "afile").write_text("x")
    done = t / "done"
    done.mkdir(exist_ok=True)
    (done / "run.json").write_text("{}")
    o = str(t / "o")
    cases = [
        ("`vehicles.0.start_time_s=1e6`", ["run", s, "--out", o, "--set", "vehicles.0.start_time_s=1e6"]),
        ("`submaps.resolution_m=1000`", ["run", s, "--out", o, "--set", "submaps.resolution_m=1000"]),
        ("`submaps.resolution_m=0.01`", ["run", s, "--out", o, "--set", "submaps.resolution_m=0.01"]),
        ("`duration_s=inf`", ["run", s, "--out", o, "--set", "duration_s=inf"]),
        ("`duration_s=.nan`", ["validate", s, "--set", "duration_s=.nan"]),
        ("a binary file as the scenario", ["run", t / "binary.yaml", "--out", o]),
        ("a folder as the scenario", ["run", t / "afolder", "--out", o]),
        ("an empty scenario file", ["run", t / "empty.yaml", "--out", o]),
        ("`run --out \"\"`", ["run", s, "--out", ""]),
        ("`run --out` an existing run", ["run", s, "--out", done]),
        ("`run --out` an existing file", ["run", s, "--out", t / "afile"]),
        ("`sweep --out` an existing file", ["sweep", sweep_file, "--out", t / "afile", "--dry-run"]),
        ("`codecs --submaps 0`", ["codecs", "--submaps", "0", "--out", t / "c"]),
    ]
    return [(name, [str(a) for a in args]) for name, args in cases]

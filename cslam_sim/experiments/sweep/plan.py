"""Sweep files: their keys, their expansion into runs and each run's identity.

A sweep file (docs/sweeps.md)::

    scenario: ../default.yaml           # relative to the sweep file, or an inline mapping
    seeds: {start: 1, count: 10}        # or a list [1, 2, 3]
    set: [terrain.seed=7, comms.channel.kind=ideal]   # overrides common to every run
    variants:                           # named override lists (default: one variant "base")
      ido: [codec.kind=ido]
      sgp: [codec.kind=sgp, codec.inducing=50]
    grid:                               # cartesian product of axes
      comms.map_loss: [0.0, 0.2, 0.4]   # short form: the axis sets this one leaf
      dr_noise:                         # long form: one named axis setting several leaves
        set: [vehicles.*.dr.noise_level]
        values: [0.01, 0.03, 0.05]

An override path may hold ``*`` for "every item of this list" (``vehicles.*.altitude_m=60``).
Overrides apply in the order: ``set``, the variant's list, the grid values, the command
line's ``--set`` (last wins), then the seed.

Each run's ``run_id`` is :func:`cslam_sim.experiments.run.identity.scenario_hash` of its fully
resolved, validated scenario (seed included), the same hash ``run.json`` records: editing a
sweep file changes the ids of exactly the runs whose scenario it changes, so a resumed
sweep redoes those and keeps the rest. Two runs of one plan with the same resolved scenario
are an error (they would be one run). Planning also runs what ``cslam-sim run`` checks
before its mission (``experiments.run.preflight``), so a run that could not start is an
error of the plan, not a failed run.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.identity import scenario_hash
from cslam_sim.experiments.run.preflight import check_prior_stores, mission_checks_key
from cslam_sim.scenario import Scenario, apply_override, read_yaml, resolve_paths, scenario_from_dict
from cslam_sim.sim.engine import Mission

SWEEP_KEYS = frozenset({"scenario", "seeds", "set", "variants", "grid"})
"""Keys a sweep file may hold."""

RESERVED_COLUMNS = frozenset({"run_id", "variant", "seed", "status", "error"})
"""Columns of ``runs.csv`` a grid axis may not be named after."""


@dataclass(frozen=True)
class GridAxis:
    """One axis of the grid: a column name, the leaf paths it sets and its values."""

    name: str
    paths: tuple[str, ...]
    values: tuple[Any, ...]


@dataclass(frozen=True)
class RunSpec:
    """One planned run: its identity, where it sits in the sweep, and its scenario data."""

    run_id: str
    variant: str
    seed: int
    grid: tuple[tuple[str, Any], ...]
    """``(axis name, value)`` pairs, in the grid's order."""
    data: dict
    """The scenario as plain data (terrain paths absolute); validates to the hashed one."""


# -- overrides -------------------------------------------------------------------------

def expand_path(data: dict, path: str) -> list[str]:
    """Concrete leaf paths of ``path``: each ``*`` becomes every index of the list there."""
    parts = [p for p in path.strip().split(".") if p]
    if "*" not in parts:
        return [".".join(parts)]
    out: list[str] = []

    def walk(cur: Any, done: list[str], rest: list[str]) -> None:
        if not rest:
            out.append(".".join(done))
            return
        head, tail = rest[0], rest[1:]
        if head == "*":
            if not isinstance(cur, list) or not cur:
                raise ConfigError(".".join([*done, "*"]), "'*' needs a non-empty list here")
            for k, item in enumerate(cur):
                walk(item, [*done, str(k)], tail)
            return
        if isinstance(cur, dict):
            nxt = cur.get(head)
        elif isinstance(cur, list) and head.isdigit() and int(head) < len(cur):
            nxt = cur[int(head)]
        else:
            nxt = None
        walk(nxt, [*done, head], tail)

    walk(data, [], parts)
    return out


def override(data: dict, assignment: str) -> dict:
    """``apply_override`` for one ``path=value`` assignment whose path may hold ``*``."""
    if "=" not in assignment:
        raise ConfigError(assignment, "an override must look like key.path=value")
    path, raw = assignment.split("=", 1)
    for concrete in expand_path(data, path):
        data = apply_override(data, f"{concrete}={raw}")
    return data


def yaml_scalar(value: Any) -> str:
    """``value`` as YAML text that reads back as the same value (``1e-05`` included, which
    PyYAML would read back as a string from ``json.dumps``)."""
    text = yaml.safe_dump(value, default_flow_style=True, allow_unicode=True)
    text = text.removesuffix("\n...\n")
    return text.strip()


def set_value(data: dict, path: str, value: Any) -> dict:
    """A copy of ``data`` with ``path`` (``*`` allowed) set to the plain value ``value``."""
    return override(data, f"{path}={yaml_scalar(value)}")


# -- the sweep file --------------------------------------------------------------------

def _seeds(value: Any) -> list[int]:
    if isinstance(value, dict):
        try:
            start, count = int(value["start"]), int(value["count"])
        except (KeyError, TypeError, ValueError):
            raise ConfigError("seeds", "give a list or {start: N, count: M}") from None
        if start < 0 or count < 1 or set(value) - {"start", "count"}:
            raise ConfigError("seeds", "{start: N, count: M} needs N >= 0, M >= 1 and no other key")
        return list(range(start, start + count))
    if (isinstance(value, list) and value
            and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in value)):
        if len(set(value)) != len(value):
            raise ConfigError("seeds", "a seed is listed twice")
        return list(value)
    raise ConfigError("seeds", "give a non-empty list of seeds >= 0 or {start: N, count: M}")


def _override_list(value: Any, where: str) -> list[str]:
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(v, str) and "=" in v for v in value):
        raise ConfigError(where, "must be a list of key.path=value overrides")
    return list(value)


def _axes(value: Any) -> list[GridAxis]:
    if value is None:
        return []
    if not isinstance(value, dict):
        raise ConfigError("grid", "must map axis names to value lists")
    axes = []
    for name, spec in value.items():
        name = str(name)
        where = f"grid.{name}"
        if name in RESERVED_COLUMNS:
            raise ConfigError(where, f"an axis may not be named {name!r} (a runs.csv column)")
        if isinstance(spec, list):
            paths, values = [name], spec
        elif isinstance(spec, dict):
            if set(spec) != {"set", "values"}:
                raise ConfigError(where, "the long form is {set: [key.path, ...], values: [...]}")
            paths, values = spec["set"], spec["values"]
            if (not isinstance(paths, list) or not paths
                    or not all(isinstance(p, str) and p and "=" not in p for p in paths)):
                raise ConfigError(f"{where}.set", "must be a non-empty list of key paths")
        else:
            raise ConfigError(where, "give a list of values or {set: [paths], values: [...]}")
        if not isinstance(values, list) or not values:
            raise ConfigError(where, "needs a non-empty list of values")
        if len({yaml_scalar(v) for v in values}) != len(values):
            raise ConfigError(where, "a value is listed twice")
        axes.append(GridAxis(name, tuple(paths), tuple(values)))
    return axes


def plan_sweep(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> list[RunSpec]:
    """Expand a sweep file into validated runs (variants × grid points × seeds, in that
    order). ``overrides`` are the command line's ``--set`` assignments, applied last."""
    path = Path(path)
    spec = read_yaml(path)
    unknown = set(spec) - SWEEP_KEYS
    if unknown:
        raise ConfigError(min(unknown), f"unknown key (a sweep file holds {', '.join(sorted(SWEEP_KEYS))})")
    if "scenario" not in spec:
        raise ConfigError("scenario", "required field missing")
    base = _base_scenario(spec["scenario"], path)
    seeds = _seeds(spec.get("seeds", [int(base.get("seed", 0) or 0)]))
    common = _override_list(spec.get("set"), "set")
    variants = spec.get("variants") or {"base": []}
    if not isinstance(variants, dict):
        raise ConfigError("variants", "must map names to override lists")
    axes = _axes(spec.get("grid"))
    cli = _override_list(list(overrides), "--set")

    runs: list[RunSpec] = []
    seen: dict[str, str] = {}
    checked: set[str] = set()
    for vname, vlist in variants.items():
        vname = str(vname)
        vovs = _override_list(vlist, f"variants.{vname}")
        for values in itertools.product(*[a.values for a in axes]):
            point = tuple((a.name, v) for a, v in zip(axes, values))
            data = base
            where = "set"
            try:
                for ov in common:
                    data = override(data, ov)
                where = f"variants.{vname}"
                for ov in vovs:
                    data = override(data, ov)
                for axis, v in zip(axes, values):
                    where = f"grid.{axis.name}"
                    for p in axis.paths:
                        data = set_value(data, p, v)
                where = "--set"
                for ov in cli:
                    data = override(data, ov)
            except ConfigError as exc:
                raise ConfigError(f"{where}: {exc.where}", exc.message) from None
            for seed in seeds:
                seeded = {**data, "seed": int(seed)}
                label = _label(vname, point, seed)
                try:
                    scenario = scenario_from_dict(seeded)
                    _check_before_mission(scenario, seeded, checked)
                except ConfigError as exc:
                    raise ConfigError(f"{label}: {exc.where}", exc.message) from None
                run_id = scenario_hash(scenario)
                if run_id in seen:
                    raise ConfigError(label, f"gives the same scenario as {seen[run_id]}: "
                                             "one of them is redundant (or an override erases a difference)")
                seen[run_id] = label
                runs.append(RunSpec(run_id, vname, int(seed), point, seeded))
    return runs


def _check_before_mission(scenario: Scenario, data: dict, checked: set[str]) -> None:
    """What ``cslam-sim run`` rejects before its mission (``preflight``), once per distinct
    input: the mission's checks once per seabed and fleet (``mission_checks_key``), the
    prior stores once per list of stores and mission."""
    prior = json.dumps(["prior", scenario.server.prior_map, scenario.name, scenario.seed])
    if scenario.server.prior_map and prior not in checked:
        check_prior_stores(scenario)
        checked.add(prior)
    key = mission_checks_key(data)
    if key not in checked:
        Mission(scenario)
        checked.add(key)


def _base_scenario(value: Any, sweep_path: Path) -> dict:
    """The scenario a sweep varies: a file (relative to the sweep file) or an inline mapping."""
    if isinstance(value, dict):
        return resolve_paths(value, sweep_path.parent)
    if not isinstance(value, str) or not value:
        raise ConfigError("scenario", "give a scenario file path or an inline scenario mapping")
    scen = Path(value)
    scen_path = scen if scen.is_absolute() else sweep_path.parent / scen
    return resolve_paths(read_yaml(scen_path), scen_path.parent)


def _label(variant: str, point: tuple[tuple[str, Any], ...], seed: int) -> str:
    grid = "".join(f", {k}={v}" for k, v in point)
    return f"run ({variant}{grid}, seed {seed})"


def axis_names(runs: list[RunSpec]) -> list[str]:
    """The grid's axis names, in order (the same for every run of a plan)."""
    return [k for k, _ in runs[0].grid] if runs else []


def write_plan(runs: list[RunSpec], out: Path) -> Path:
    """``plan.yaml``: every planned run's id, variant, seed and grid point."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "plan.yaml"
    path.write_text(yaml.safe_dump([{"run_id": r.run_id, "variant": r.variant, "seed": r.seed,
                                     "grid": dict(r.grid)} for r in runs], sort_keys=False))
    return path

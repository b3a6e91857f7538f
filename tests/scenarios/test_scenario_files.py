"""Scenario tests: every ``tests/scenarios/*.yaml`` is a scenario plus an ``expect:`` block
of metric bounds (docs/sweeps.md, "Scenario tests"). One parametrized test runs each file
(id = the file name); files with ``slow: true`` run only with ``-m slow``.

An expectation names a ``metrics.json`` path (dotted) and bounds it::

    expect:
      ate_m: {max_ratio_to: dr_ate_m, value: 0.6}    # ate_m <= 0.6 * dr_ate_m
      loop_closures.inter: {min: 3}
      loop_closures.inlier_rate: {min: 0.8, max: 1.0}
      packets.offered: {equals: 0}

Keys: ``min``, ``max``, ``equals``, ``max_ratio_to`` / ``min_ratio_to`` (with ``value``).
A path missing from the metrics fails the test, naming it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.scenario import resolve_paths, scenario_from_dict

HERE = Path(__file__).resolve().parent
BOUND_KEYS = {"min", "max", "equals", "max_ratio_to", "min_ratio_to", "value"}


def _cases() -> list[Any]:
    cases = []
    for path in sorted(HERE.glob("*.yaml")):
        data = yaml.safe_load(path.read_text()) or {}
        marks = [pytest.mark.slow] if data.get("slow") else []
        cases.append(pytest.param(path, marks=marks, id=path.stem))
    return cases


def metric(metrics: dict, path: str, where: str) -> float:
    """The number at dotted ``path`` of ``metrics``; fails the test if absent or null."""
    cur: Any = metrics
    for k, part in enumerate(path.split(".")):
        if not isinstance(cur, dict) or part not in cur:
            have = sorted(cur) if isinstance(cur, dict) else []
            done = ".".join(path.split(".")[:k]) or "metrics.json"
            pytest.fail(f"{where}: metric {path!r} is not in the run's metrics ({done} holds: {', '.join(have)})")
        cur = cur[part]
    if cur is None or isinstance(cur, bool) or not isinstance(cur, (int, float)):
        pytest.fail(f"{where}: metric {path!r} is {cur!r}, not a number")
    return float(cur)


def check(metrics: dict, expect: dict, name: str) -> list[str]:
    """The unmet expectations, one line each (an empty list when all hold)."""
    failures = []
    for path, bounds in expect.items():
        where = f"{name}: expect.{path}"
        if not isinstance(bounds, dict) or not bounds or set(bounds) - BOUND_KEYS:
            pytest.fail(f"{where}: give a mapping of {', '.join(sorted(BOUND_KEYS))}")
        ratio_keys = {"max_ratio_to", "min_ratio_to"} & set(bounds)
        if bool(ratio_keys) != ("value" in bounds):
            pytest.fail(f"{where}: max_ratio_to / min_ratio_to go with value (and only they)")
        x = metric(metrics, path, where)
        if "min" in bounds and not x >= bounds["min"]:
            failures.append(f"{path} = {x:.4g}, expected >= {bounds['min']}")
        if "max" in bounds and not x <= bounds["max"]:
            failures.append(f"{path} = {x:.4g}, expected <= {bounds['max']}")
        if "equals" in bounds and not math.isclose(x, bounds["equals"], rel_tol=1e-9, abs_tol=1e-12):
            failures.append(f"{path} = {x:.4g}, expected == {bounds['equals']}")
        for key in ratio_keys:
            ref = metric(metrics, bounds[key], where)
            limit = bounds["value"] * ref
            ok = x <= limit if key == "max_ratio_to" else x >= limit
            if not ok:
                op = "<=" if key == "max_ratio_to" else ">="
                failures.append(f"{path} = {x:.4g}, expected {op} {bounds['value']} x {bounds[key]} "
                                f"= {limit:.4g} (ratio {x / ref if ref else math.inf:.3g})")
    return failures


@pytest.mark.parametrize("path", _cases())
def test_scenario_meets_its_expectations(path: Path):
    """The scenario runs and every metric bound in its expect: block holds."""
    data = yaml.safe_load(path.read_text())
    expect = data.pop("expect", None)
    data.pop("slow", None)
    assert isinstance(expect, dict) and expect, f"{path.name}: needs a non-empty expect: block"
    scenario = scenario_from_dict(resolve_paths(data, path.parent))
    metrics = run_scenario(scenario).metrics
    failures = check(metrics, expect, path.name)
    assert not failures, f"{path.name}:\n  " + "\n  ".join(failures)


def test_expectations_are_checked_and_a_missing_metric_is_named():
    """The checker reports each unmet bound, and fails naming a metric path that does not
    exist (a scenario file cannot silently test nothing)."""
    metrics = {"ate_m": 3.0, "dr_ate_m": 10.0, "loop_closures": {"inter": 2, "inlier_rate": None}}
    assert check(metrics, {"ate_m": {"max_ratio_to": "dr_ate_m", "value": 0.5}, "loop_closures.inter": {"min": 2}},
                 "t") == []
    failures = check(metrics, {"ate_m": {"max_ratio_to": "dr_ate_m", "value": 0.2, "min": 4},
                               "loop_closures.inter": {"equals": 3}}, "t")
    assert len(failures) == 3 and "expected <= 0.2 x dr_ate_m = 2" in failures[1]
    with pytest.raises(pytest.fail.Exception, match="'server_map.map_error_m' is not in the run's metrics"):
        check(metrics, {"server_map.map_error_m": {"max": 2.0}}, "t")
    with pytest.raises(pytest.fail.Exception, match="is None, not a number"):
        check(metrics, {"loop_closures.inlier_rate": {"min": 0.8}}, "t")
    with pytest.raises(pytest.fail.Exception, match="go with value"):
        check(metrics, {"ate_m": {"max_ratio_to": "dr_ate_m"}}, "t")
    with pytest.raises(pytest.fail.Exception, match="give a mapping"):
        check(metrics, {"ate_m": {"below": 3}}, "t")

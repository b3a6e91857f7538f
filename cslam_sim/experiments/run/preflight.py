"""What ``cslam-sim run`` can reject before its mission starts, as one function that
``run``, ``validate`` and sweep planning all call (docs/scenario.md#validation).

The scenario's own keys are checked when it is read (``scenario_from_dict``); what needs
more than the file — the terrain built and every plan flown over it (``Mission``), the
prior stores opened and compared with each other and with this mission
(``check_prior_maps``) — is checked here. What can fail only later (a full disk, a
permission taken away) is an ``OutputError`` of the run itself.
"""

from __future__ import annotations

import json

from cslam_sim.scenario import Scenario
from cslam_sim.sim.agents import mission_id, terrain_sha256, warn_if_other_seabed
from cslam_sim.sim.engine import Mission, sensed_sections
from cslam_sim.slam.prior_map import check_prior_maps, prior_map_paths


def check_prior_stores(scenario: Scenario) -> dict[str, str | None]:
    """``check_prior_maps`` on the scenario's ``server.prior_map``: each store's seabed hash."""
    prior = scenario.server.prior_map
    return check_prior_maps(prior_map_paths(prior), mission_id(scenario.name, scenario.seed),
                            single=isinstance(prior, str))


def mission_checks_key(data: dict) -> str:
    """What the checks of ``Mission`` depend on, as text: the sections sensing reads, but
    not the seed or the name (a sweep's seeds fly the same plans over the same seabed
    extent, so planning builds one mission per distinct key)."""
    sections = {k: v for k, v in sensed_sections(data).items() if k not in ("seed", "name")}
    return json.dumps(sections, sort_keys=True, default=str)


def check_before_mission(scenario: Scenario, mission: Mission | None = None,
                         warn: bool = True) -> Mission:
    """Raise ``ConfigError`` (naming the field or file) for anything that would stop the
    mission of ``scenario`` before it starts; returns the built ``Mission``. ``warn``:
    warn, as the run does, about a prior map made over another seabed."""
    mission = mission if mission is not None else Mission(scenario)
    seabeds = check_prior_stores(scenario)
    if warn and seabeds:
        warn_if_other_seabed(seabeds, terrain_sha256(mission))
    return mission

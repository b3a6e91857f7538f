"""One config style for every plug-in family: kinds register with their parameter model,
aliases and alias presets resolve in the registry, ``--set X.kind=Y`` installs Y's defaults,
and a kind registered later (here by a test) is accepted and documented without touching
the scenario model (docs/architecture.md, "Adding a plug-in")."""

from __future__ import annotations

import subprocess
import sys
import typing
from pathlib import Path
from typing import Literal

import numpy as np
import pytest
from pydantic import BaseModel, ConfigDict, Field

from cslam_sim.codecs.base import CODECS
from cslam_sim.comms.base import CHANNELS, MACS
from cslam_sim.comms.config import TdmaConfig
from cslam_sim.core.plugins import validate_plugin
from cslam_sim.core.registry import Registry
from cslam_sim.commands.docgen import render_scenario_keys
from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.identity import scenario_hash
from cslam_sim.scenario import load_scenario, scenario_schema
from cslam_sim.slam.config import FRONTENDS
from cslam_sim.world.plans import PLANS, plan_waypoints
from cslam_sim.world.terrain import TERRAINS
from cslam_sim.world.terrain.config import SeamountConfig

ROOT = Path(__file__).resolve().parents[2]
DEFAULT = ROOT / "scenarios" / "default.yaml"


def _error(*overrides: str) -> ConfigError:
    with pytest.raises(ConfigError) as err:
        load_scenario(DEFAULT, overrides=overrides)
    return err.value


# -- a plan kind that only this test registers -----------------------------------------

class SquarePlan(BaseModel):
    """A square flown counter-clockwise from its south-west corner."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["test_square"] = "test_square"
    corner: tuple[float, float] = Field((500.0, 500.0), description="South-west corner [x, y] (m).")
    side_m: float = Field(400.0, gt=0, description="Side length (m).")


def square_waypoints(plan: SquarePlan) -> np.ndarray:
    x, y = plan.corner
    s = plan.side_m
    return np.array([[x, y], [x + s, y], [x + s, y + s], [x, y + s], [x, y]])


@pytest.fixture()
def square_plan():
    """Register ``test_square`` (alias preset ``test_unit_square``: side 100 m) for one test."""
    PLANS.register("test_square", config=SquarePlan, presets={"test_unit_square": {"side_m": 100.0}})(
        square_waypoints)
    yield
    PLANS.unregister("test_square")


def test_a_plan_kind_registered_later_is_accepted_and_documented(square_plan) -> None:
    sc = load_scenario(DEFAULT, overrides=["vehicles.0.plan={kind: test_square, side_m: 300}"])
    plan = sc.vehicles[0].plan
    assert isinstance(plan, SquarePlan) and plan.side_m == 300.0
    assert plan_waypoints(plan)[2].tolist() == [800.0, 800.0]
    assert sc.model_dump(mode="json")["vehicles"][0]["plan"] == {
        "kind": "test_square", "corner": [500.0, 500.0], "side_m": 300.0}
    # its alias preset fixes the side; the resolved plan holds the canonical kind
    unit = load_scenario(DEFAULT, overrides=["vehicles.0.plan.kind=test_unit_square"]).vehicles[0].plan
    assert (unit.kind, unit.side_m) == ("test_square", 100.0)
    err = _error("vehicles.0.plan={kind: test_unit_square, side_m: 5}")
    assert (err.where, err.message) == ("vehicles.0.plan.side_m", "kind `test_unit_square` means side_m 100.0")
    err = _error("vehicles.0.plan={kind: test_square, side_m: 0}")
    assert (err.where, err.message) == ("vehicles.0.plan.side_m", "must be > 0")
    # the docs generator and the JSON Schema list it with its keys and alias
    text = render_scenario_keys()
    section = text.split("### `vehicles[].plan (kind: test_square)`", 1)[1].split("### ", 1)[0]
    assert "| `side_m` | float | `400.0` | Side length (m). |" in section
    assert "`test_unit_square` = `test_square` with `side_m: 100.0`" in section
    schema = scenario_schema()
    plans = schema["$defs"]["VehicleSpec"]["properties"]["plan"]["oneOf"]
    assert "SquarePlan" in [p.get("title") or p["$ref"].rsplit("/", 1)[-1] for p in plans]


def test_unregistered_kind_is_gone(square_plan) -> None:
    PLANS.unregister("test_square")
    assert "test_unit_square" not in PLANS and "test_square" not in PLANS.aliases().values()
    err = _error("vehicles.0.plan.kind=test_square")
    assert err.where == "vehicles.0.plan.kind" and "unknown plan kind 'test_square'" in err.message
    PLANS.register("test_square", config=SquarePlan)(square_waypoints)  # for the fixture's teardown


# -- alias presets of the shipped codecs ------------------------------------------------

def test_codec_preset_conflict_names_the_parameter() -> None:
    err = _error("codec={kind: pca-s, third: 1}")
    assert (err.where, err.message) == ("codec.third", "kind `pca-s` means third 0")
    err = _error("codec={kind: id, orientations: all}")
    assert (err.where, err.message) == ("codec.orientations", "kind `id` means orientations 0")


def test_codec_presets_resolve() -> None:
    pca_s = load_scenario(DEFAULT, overrides=["codec.kind=pca-s"]).codec
    assert (pca_s.kind, pca_s.third) == ("pca", 0)
    ido = load_scenario(DEFAULT, overrides=["codec.kind=id"]).codec
    assert (ido.kind, ido.orientations, ido.label) == ("id", 0, "id")
    # `id` stays the resolved kind: sweeps' run ids of `codec.kind=id` arms do not change
    explicit = load_scenario(DEFAULT, overrides=["codec={kind: id, orientations: 0}"])
    assert scenario_hash(explicit) == scenario_hash(load_scenario(DEFAULT, overrides=["codec.kind=id"]))


def test_cli_exit_2_on_a_preset_conflict() -> None:
    res = subprocess.run([sys.executable, "-m", "cslam_sim", "validate", str(DEFAULT), "--set", "codec.kind=pca-f",
                          "--set", "codec.third=3"], check=False, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.strip() == "error: codec.third: kind `pca-f` means third all"


# -- --set X.kind=Y installs Y's defaults ------------------------------------------------

def test_set_kind_switches_to_that_kinds_defaults() -> None:
    base = load_scenario(DEFAULT)
    assert base.comms.mac.kind == "csma" and base.comms.mac.initial_backoff_max_s > 0
    assert base.terrain.relief_m == 80  # default.yaml's fractal
    sc = load_scenario(DEFAULT, overrides=["comms.mac.kind=tdma", "terrain.kind=seamount"])
    assert sc.comms.mac == TdmaConfig()
    assert sc.terrain == SeamountConfig()  # none of the fractal's keys is left behind
    ge = load_scenario(DEFAULT, overrides=["comms.channel.kind=ge"]).comms.channel
    assert ge.kind == "gilbert_elliott" and ge.base.kind == "protocol"
    assert load_scenario(DEFAULT, overrides=["server.frontend.kind=dr"]).server.frontend.kind == "none"


def test_a_section_without_kind_takes_the_default_kind() -> None:
    sc = load_scenario(DEFAULT, overrides=["comms.mac={backoff_min_s: 1}", "server.frontend={top_n: 2}",
                                           "comms.channel={p_detection: 0.5, sound_speed: 1480}"])
    assert (sc.comms.mac.kind, sc.comms.mac.backoff_min_s) == ("csma", 1.0)
    assert (sc.server.frontend.kind, sc.server.frontend.top_n) == ("ttt", 2)
    assert sc.comms.channel.kind == "protocol"
    assert (sc.comms.channel.sound_speed.kind, sc.comms.channel.sound_speed.speed_mps) == ("fixed", 1480.0)
    err = _error("terrain={relief_m: 3}")  # terrain has no default kind
    assert err.where == "terrain.kind" and err.message.startswith("missing; one of canyon, fractal, grid")


# -- errors ------------------------------------------------------------------------------

@pytest.mark.parametrize("override,where,names", [
    ("codec.kind=zip", "codec.kind", ["png", "ido", "pca-s", "pca-f", "id"]),
    ("comms.channel.kind=wet", "comms.channel.kind", ["protocol", "snr", "ge", "gilbert-elliott"]),
    ("comms.mac.kind=fdma", "comms.mac.kind", ["aloha", "csma", "tdma"]),
    ("server.frontend.kind=sift", "server.frontend.kind", ["ttt", "none", "dr"]),
    ("terrain.kind=moon", "terrain.kind", ["fractal", "grid", "mix"]),
    ("comms.channel.sound_speed.kind=slow", "comms.channel.sound_speed.kind", ["fixed", "mackenzie"]),
])
def test_unknown_kind_lists_the_known_kinds_and_aliases(override: str, where: str, names: list[str]) -> None:
    err = _error(override)
    assert err.where == where and err.message.startswith("unknown ")
    known = err.message.split("; known: ", 1)[1].split(", ")
    assert set(names) <= set(known)


@pytest.mark.parametrize("override,where,message", [
    ("comms.channel.p_detection=2", "comms.channel.p_detection", "must be <= 1"),
    ("comms.channel={kind: gilbert_elliott, base: {kind: snr}}", "comms.channel.base.kind",
     "channel kind 'snr' is not accepted here; one of link_matrix, protocol"),
    ("comms.channel={kind: gilbert_elliott, base: {kind: link_matrix, links: [{src: a}]}}",
     "comms.channel.base.links.0.dst", "required field missing"),
    ("comms.channel.sound_speed=999", "comms.channel.sound_speed.speed_mps", "must be > 1000"),
    ("terrain={kind: mix, components: [{kind: canyon, width_m: -3}]}", "terrain.components.0.width_m", "must be > 0"),
    ("terrain={kind: mix, components: [{kind: grid, path: x}]}", "terrain.components.0.kind",
     "terrain kind 'grid' is not accepted here; one of canyon, fractal, plane, reef, ripples, seamount, sine"),
    ("terrain={kind: seamount, height_m: 500}", "terrain",
     "height_m must be smaller than mean_depth_m (summit above the sea)"),
    ("comms.mac.backoff_max_s=0.1", "comms.mac", "backoff_max_s must be >= backoff_min_s"),
])
def test_errors_name_the_full_field_path(override: str, where: str, message: str) -> None:
    err = _error(override)
    assert (err.where, err.message) == (where, message)


# -- the registry itself -----------------------------------------------------------------

class _Knob(BaseModel):
    model_config = ConfigDict(extra="forbid")
    kind: Literal["knob"] = "knob"
    level: int = 1


def test_registry_presets_and_names_are_unique() -> None:
    reg: Registry = Registry("widget")
    reg.register("knob", "dial", config=_Knob, presets={"knob-max": {"level": 11}})(object)
    assert reg.canonical("dial") == reg.canonical("knob-max") == "knob"
    assert reg.preset("knob-max") == {"level": 11} and reg.preset("dial") == {} and reg.preset("knob") == {}
    assert reg.aliases() == {"dial": "knob", "knob-max": "knob"}
    assert validate_plugin(reg, "knob-max").level == 11  # type: ignore[attr-defined]
    assert validate_plugin(reg, {"level": 3}, default_kind="knob").level == 3  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="registered twice"):
        reg.register("lever", presets={"dial": {}})(object)
    assert "lever" not in reg  # nothing of a refused registration stays
    reg.unregister("knob")
    assert reg.aliases() == {} and "knob-max" not in reg
    with pytest.raises(KeyError):
        reg.preset("knob-max")


def test_every_shipped_kind_has_a_parameter_model() -> None:
    """Each kind's model is a pydantic model whose ``kind`` literal holds that kind (the
    front-ends share one model listing all of theirs)."""
    for registry in (CODECS, CHANNELS, MACS, PLANS, TERRAINS, FRONTENDS):
        for kind in registry.kinds():
            model = registry.config(kind)
            assert issubclass(model, BaseModel), (registry.family, kind)
            assert kind in typing.get_args(model.model_fields["kind"].annotation), (registry.family, kind)


def test_a_bare_kind_string_is_that_kinds_defaults() -> None:
    sc = load_scenario(DEFAULT, overrides=["codec=png", "comms.mac=tdma", "comms.modem.preset=janus",
                                           "comms.channel=snr"])
    assert sc.codec.kind == "png" and sc.comms.mac == TdmaConfig()
    # the modem preset still sets the snr channel's band when the channel is a bare kind
    assert sc.comms.channel.kind == "snr" and sc.comms.channel.frequency_khz == 11.52

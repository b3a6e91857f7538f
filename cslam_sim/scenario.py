"""Scenario model, YAML loading and ``--set`` overrides.

Every key, its default and its meaning: ``docs/scenario.md``.

A scenario is a validated pydantic model; every field has a description, so
``cslam-sim schema`` prints a JSON Schema users can put in their editor. Bad input —
unknown key, wrong type, out-of-range or non-finite value, malformed YAML, an empty,
binary or missing file, a vehicle starting after the mission's end, grids beyond the
memory bound — raises ``ConfigError`` whose one-line message names the field path, e.g.
``vehicles.1.speed_mps: must be > 0``. Whatever validates runs: the cross-field checks
below (``check_mission``) mirror what the mission would otherwise fail on.

Overrides ``a.b.c=value`` set any leaf (list items by index, ``vehicles.0.dr.noise_level``);
values are parsed as YAML scalars. Setting any plug-in's ``kind`` (``codec.kind=X``,
``terrain.kind=grid``, ``comms.mac.kind=tdma``, ``vehicles.0.sensors.0.kind=mbes``, ...)
replaces that whole section by X's defaults, so no key of the old kind is left behind
(docs/scenario.md, "Overrides").
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from cslam_sim.codecs.config import CodecConfig
from cslam_sim.comms import CommsConfig
from cslam_sim.core.plugins import describe_validation_error
from cslam_sim.errors import ConfigError
from cslam_sim.mapping.submaps import SubmapConfig
from cslam_sim.sensors.config import MbesConfig, SensorConfig, default_sensors
from cslam_sim.slam.config import ServerConfig
from cslam_sim.world.plans import plan_waypoints
from cslam_sim.world.terrain import TerrainConfig
from cslam_sim.world.vehicles import VehicleConfig

MAX_GRID_CELLS = 4096 * 4096
"""Memory bound: the largest grid (cells) a run may need — one submap grid, or the fused
map over the whole survey, at ``submaps.resolution_m``. Scoring holds about ten float64
arrays of the fused map's size (~80 bytes a cell: 1.3 GiB at the bound), and codecs refuse
to decode larger submap grids. Documented in docs/scenario.md#memory-bound."""


def _default_terrain() -> dict:
    return {"kind": "fractal"}


def _default_vehicles() -> list[dict]:
    return [{
        "name": "auv1",
        "plan": {"kind": "lawnmower", "origin": [500.0, 500.0], "leg_length_m": 2000.0,
                 "spacing_m": 200.0, "legs": 4},
    }]


class VehicleSpec(VehicleConfig):
    """One entry of ``vehicles[]``: the vehicle (plan, speed, depth keeping, DR) and the
    sensors it carries (``SENSORS`` kinds, each at its own rate)."""

    sensors: list[SensorConfig] = Field(  # type: ignore[valid-type]
        default_factory=default_sensors, description="Sensors carried (default: one MBES)."
    )


class OutputsConfig(BaseModel):
    """``outputs``: what ``cslam-sim run`` writes besides the contract files."""

    model_config = ConfigDict(extra="forbid")

    figures: bool = Field(True, description="Write PNG figures (trajectories, maps, errors).")
    map_format: str = Field("tif", pattern="^(tif)$", description="Fused DEM format: tif (GeoTIFF).")
    replay: bool = Field(True, description="Write replay.html, the self-contained page that replays the "
                                           "mission over time (docs/outputs.md#replayhtml).")


class Scenario(BaseModel):
    """A complete mission: seabed, vehicles, submapping, codec, network, server."""

    model_config = ConfigDict(extra="forbid", validate_default=True)

    name: str = Field("scenario", description="Scenario name (reported in metrics.json).")
    seed: int = Field(0, ge=0, description="Master seed; every random stream derives from it.")
    duration_s: float = Field(
        3600.0, gt=0, allow_inf_nan=False,
        description="Longest mission (simulated s): the mission ends when the last vehicle's plan "
                    "ends or at duration_s, whichever is first.")
    terrain: TerrainConfig = Field(default_factory=_default_terrain, description="Seabed.")  # type: ignore[assignment]
    vehicles: list[VehicleSpec] = Field(
        default_factory=_default_vehicles, min_length=1, description="The vehicles (AUVs)."  # type: ignore[arg-type]
    )
    submaps: SubmapConfig = Field(default_factory=SubmapConfig, description="Submap building.")
    codec: CodecConfig = Field(default_factory=lambda: {"kind": "ido"}, description="Map codec (docs/scenario.md#codec-kinds-and-labels).")  # type: ignore[assignment]
    comms: CommsConfig = Field(default_factory=CommsConfig, description="Acoustic network.")
    server: ServerConfig = Field(default_factory=ServerConfig, description="Server vehicle and SLAM pipeline.")
    outputs: OutputsConfig = Field(default_factory=OutputsConfig, description="Extra outputs.")

    @model_validator(mode="after")
    def _names(self) -> "Scenario":
        names = [v.name for v in self.vehicles]
        for k, n in enumerate(names):
            if names.index(n) != k:
                raise ValueError(f"vehicles.{k}.name: duplicate vehicle name {n!r}")
        if self.server.vehicle is not None and self.server.vehicle not in names:
            raise ValueError(f"server.vehicle: {self.server.vehicle!r} is not one of the vehicles {names}")
        self._check_products()
        check_mission(self)
        resolve_tdma(self)
        return self

    def _check_products(self) -> None:
        """Every product kind a sensor feeds is registered and declares its path; one
        sensor per product kind on a vehicle; the codec fits every kind that takes one."""
        from cslam_sim.codecs.base import CODECS
        from cslam_sim.mapping.products import PRODUCTS
        from cslam_sim.sensors.base import sensor_products

        codec_input = getattr(CODECS.get(self.codec.kind), "input_kind", "grid")
        for k, v in enumerate(self.vehicles):
            products: dict[str, int] = {}
            for j, sensor in enumerate(v.sensors):
                where = f"vehicles.{k}.sensors.{j}"
                for product in sensor_products(sensor):
                    if product not in PRODUCTS:
                        raise ValueError(f"{where}: sensor kind {sensor.kind!r} feeds product kind {product!r}, "
                                         f"which is not registered (known: {', '.join(PRODUCTS.kinds())})")
                    kind = PRODUCTS.get(product)
                    try:
                        kind.check()
                    except ValueError as exc:
                        raise ValueError(f"{where}: {exc}") from None
                    if product in products:
                        raise ValueError(f"{where}: a second sensor building {product!r} products "
                                         f"(sensor {products[product]} builds them already)")
                    products[product] = j
                    if kind.codec_inputs and codec_input not in kind.codec_inputs:
                        raise ValueError(f"codec.kind: {self.codec.kind!r} codes a {codec_input}, which {product!r} "
                                         f"products ({where}) cannot be sent as")

    @property
    def server_vehicle(self) -> str:
        return self.server.vehicle or self.vehicles[0].name


# -- cross-field checks ------------------------------------------------------------------

def _mbes(vc: VehicleSpec) -> MbesConfig:
    return next((s for s in vc.sensors if isinstance(s, MbesConfig)), MbesConfig())


def _half_swath_m(vc: VehicleSpec) -> float:
    """Largest horizontal reach of a sounding from the vehicle: max slant range times the
    sine of the half swath angle (holds over any seabed slope)."""
    m = _mbes(vc)
    return m.max_range_m * math.sin(math.radians(m.swath_deg / 2.0))


def grid_cell_estimates(sc: Scenario) -> tuple[int, int]:
    """Upper estimates ``(submap_cells, fused_map_cells)`` of the grids a run builds at
    ``submaps.resolution_m``, from the plans, speeds and sonar reach (DR drift aside)."""
    r = sc.submaps.resolution_m
    crit = sc.submaps.criteria
    max_pings = sc.submaps.pings if crit.kind == "count" else max(crit.max_pings, sc.submaps.pings)
    submap_cells, lo, hi = 0, [math.inf, math.inf], [-math.inf, -math.inf]
    for vc in sc.vehicles:
        wps = plan_waypoints(vc.plan)
        h = _half_swath_m(vc)
        length = max_pings * vc.speed_mps / _mbes(vc).ping_rate_hz
        w, ht = (float(wps[:, k].max() - wps[:, k].min()) for k in (0, 1))
        cells = math.ceil((min(length, w) + 2 * h) / r + 1) * math.ceil((min(length, ht) + 2 * h) / r + 1)
        submap_cells = max(submap_cells, cells)
        for k in (0, 1):
            lo[k] = min(lo[k], float(wps[:, k].min()) - h)
            hi[k] = max(hi[k], float(wps[:, k].max()) + h)
    map_cells = math.ceil((hi[0] - lo[0]) / r + 1) * math.ceil((hi[1] - lo[1]) / r + 1)
    return submap_cells, map_cells


def check_mission(sc: Scenario) -> None:
    """Cross-field checks (raise ``ValueError("field.path: message")``): every vehicle
    starts before the mission's end, and no grid exceeds ``MAX_GRID_CELLS``."""
    for k, vc in enumerate(sc.vehicles):
        if vc.start_time_s >= sc.duration_s:
            raise ValueError(f"vehicles.{k}.start_time_s: {vc.start_time_s:.15g} s is not before the "
                             f"mission's end (duration_s = {sc.duration_s:.15g} s)")
    submap_cells, map_cells = grid_cell_estimates(sc)
    r = sc.submaps.resolution_m
    for what, cells in (("a submap grid", submap_cells), ("the fused map", map_cells)):
        if cells > MAX_GRID_CELLS:
            raise ValueError(
                f"submaps.resolution_m: {r:g} m makes {what} about {cells:.3g} cells, over the "
                f"memory bound of {MAX_GRID_CELLS} cells (docs/scenario.md#memory-bound); "
                "use a coarser resolution")


# -- a TDMA schedule sized to the fleet ---------------------------------------------------

def _plan_box(vc: VehicleSpec) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box (lo, hi) of where a vehicle can be: its plan's waypoints grown by two
    turning radii (the guidance's look-ahead, docs/world.md)."""
    wps = plan_waypoints(vc.plan)
    grow = 2.0 * vc.speed_mps / math.radians(vc.turn_rate_deg_s)
    return wps.min(axis=0) - grow, wps.max(axis=0) + grow


def _box_distance_max_m(a: tuple[np.ndarray, np.ndarray], b: tuple[np.ndarray, np.ndarray]) -> float:
    """Largest distance between a point of box ``a`` and a point of box ``b``."""
    span = np.maximum(np.abs(a[1] - b[0]), np.abs(b[1] - a[0]))
    return float(np.hypot(*span))


def traffic(sc: Scenario) -> tuple[dict[str, str], list[tuple[str, str]]]:
    """Who transmits what over the scenario's network: ``({node: "data" | "control"},
    [(sender, receiver), ...])`` in vehicle order. A vehicle sends data when it has a
    product that crosses the channel and is a client (or every vehicle runs its own SLAM);
    a unicast's receiver under link ``arq`` sends control frames (acknowledgements) back."""
    from cslam_sim.mapping.products import PRODUCTS
    from cslam_sim.sensors.base import sensor_products

    names = [v.name for v in sc.vehicles]
    server = sc.server_vehicle
    each = sc.server.each_vehicle_slam
    broadcast = sc.server.broadcast or each
    sends: dict[str, str] = {}
    pairs: list[tuple[str, str]] = []
    for vc in sc.vehicles:
        has_messages = any(not PRODUCTS.get(p).onboard_only for s in vc.sensors for p in sensor_products(s))
        if has_messages and (vc.name != server or each):
            sends[vc.name] = "data"
            pairs += [(vc.name, n) for n in names if n != vc.name and (broadcast or n == server)]
    if sc.comms.link.mode == "arq" and not broadcast and pairs:
        sends.setdefault(server, "control")
        pairs += [(server, src) for src, _ in pairs]
    return {n: sends[n] for n in names if n in sends}, pairs


def resolve_tdma(sc: Scenario) -> None:
    """Fill a ``tdma`` MAC's ``auto`` values from the scenario (in place): ``slots: auto``
    becomes one slot per sending node (``traffic``), ``max_range_m: auto`` the largest
    distance between a sender and a receiver of its frames that the plans allow, plus
    ``range_margin_m``. An explicit slot list must give every sender a slot that holds its
    frames (``ValueError`` naming the field otherwise)."""
    from cslam_sim.comms.config import TdmaConfig, TdmaSlot

    mac = sc.comms.mac
    if not isinstance(mac, TdmaConfig):
        return
    sends, pairs = traffic(sc)
    update: dict[str, Any] = {}
    if mac.slots == "auto":
        update["slots"] = ([TdmaSlot(node=n, frames=f) for n, f in sends.items()]
                           or [TdmaSlot(node=v.name) for v in sc.vehicles])
    elif isinstance(mac.slots, list):
        names = [v.name for v in sc.vehicles]
        own = {s.node: s.frames for s in mac.slots}
        for k, slot in enumerate(mac.slots):
            if slot.node not in names:
                raise ValueError(f"comms.mac.slots.{k}.node: {slot.node!r} is not one of the vehicles {names}")
        for n, frames in sends.items():
            if n not in own or (frames == "data" and own[n] == "control"):
                raise ValueError(f"comms.mac.slots: {n!r} sends {frames} frames but has no slot for them")
    if mac.max_range_m == "auto":
        boxes = {v.name: _plan_box(v) for v in sc.vehicles}
        far = max((_box_distance_max_m(boxes[a], boxes[b]) for a, b in pairs), default=0.0)
        update["max_range_m"] = max(far + mac.range_margin_m, 1.0)  # > 0 even with no traffic
    if update:
        sc.comms.mac = mac.model_copy(update=update)


# -- errors ----------------------------------------------------------------------------

_describe = describe_validation_error


def _field_path(loc: Iterable[Any], data: Any) -> str:
    """Dotted path of an error location, dropping discriminated-union tags (which pydantic
    inserts into ``loc`` but users never wrote)."""
    parts: list[str] = []
    cur = data
    loc = list(loc)
    for k, elem in enumerate(loc):
        if isinstance(cur, dict) and elem in cur:
            parts.append(str(elem))
            cur = cur[elem]
        elif isinstance(cur, list) and isinstance(elem, int) and 0 <= elem < len(cur):
            parts.append(str(elem))
            cur = cur[elem]
        elif k == len(loc) - 1:
            parts.append(str(elem))  # a missing or unknown key
            cur = None
        # else: a union tag or function-validator name: skip it
    return ".".join(parts)


def config_error_from_validation(exc: ValidationError, data: Any) -> ConfigError:
    err = exc.errors(include_url=False)[0]
    msg = _describe(err)
    # model validators raise "field.path: message" themselves
    if ": " in msg and " " not in msg.split(": ", 1)[0]:
        where, msg = msg.split(": ", 1)
        prefix = _field_path(err.get("loc", ()), data)
        return ConfigError(".".join(p for p in (prefix, where) if p), msg)
    return ConfigError(_field_path(err.get("loc", ()), data), msg)


# -- loading ---------------------------------------------------------------------------

class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader, refusing a mapping that holds one key twice (PyYAML keeps the
    last silently, so a second ``codec:`` block would erase the first unseen)."""


def _unique_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    seen: dict[object, int] = {}
    for key_node, _value in node.value:
        key = loader.construct_object(key_node, deep=True)
        try:
            first = seen.get(key)
        except TypeError:  # an unhashable key: PyYAML's own error names it
            break
        if first is not None:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first on line {first + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def load_yaml_text(text: str) -> object:
    """``yaml.safe_load`` of ``text``, refusing duplicate keys (``yaml.YAMLError`` whose
    ``problem_mark`` is the second occurrence)."""
    return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass


def read_yaml(path: str | Path) -> dict:
    """The mapping of a scenario YAML file; ``ConfigError`` naming the file when it is
    missing, a folder, unreadable, not text, malformed, empty or not a mapping."""
    p = Path(path)
    if str(path).strip() == "":
        raise ConfigError("scenario", "empty path; give a scenario YAML file")
    if not p.exists():
        raise ConfigError(str(p), "file not found")
    if p.is_dir():
        raise ConfigError(str(p), "is a folder, not a scenario file")
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(str(p), "is not a text (YAML) file") from None
    except OSError as exc:
        raise ConfigError(str(p), f"cannot be read ({exc.strerror or exc})") from None
    if "\x00" in text:
        raise ConfigError(str(p), "is not a text (YAML) file")
    try:
        data = load_yaml_text(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{p}:{mark.line + 1}" if mark is not None else str(p)
        problem = str(getattr(exc, "problem", None) or exc)
        if problem.startswith("duplicate key"):
            raise ConfigError(where, f"{problem}: a key may appear once in a mapping") from None
        raise ConfigError(where, f"malformed YAML ({problem})") from None
    if data is None:
        raise ConfigError(str(p), "is empty; a scenario needs at least one key (see docs/scenario.md)")
    if not isinstance(data, dict):
        raise ConfigError(str(p), "a scenario must be a YAML mapping")
    return data


def check_finite(data: Any, path: str = "") -> None:
    """``ConfigError`` naming the first ``inf`` or ``nan`` number anywhere in ``data``."""
    if isinstance(data, float) and not math.isfinite(data):
        raise ConfigError(path or "scenario", "must be a finite number")
    if isinstance(data, dict):
        for k, v in data.items():
            check_finite(v, f"{path}.{k}" if path else str(k))
    elif isinstance(data, (list, tuple)):
        for k, v in enumerate(data):
            check_finite(v, f"{path}.{k}" if path else str(k))


def apply_override(data: dict, assignment: str) -> dict:
    """Return a copy of ``data`` with one ``a.b.c=value`` override applied."""
    if "=" not in assignment:
        raise ConfigError(assignment, "an override must look like key.path=value")
    path, raw = assignment.split("=", 1)
    keys = [k for k in path.strip().split(".") if k]
    if not keys:
        raise ConfigError(assignment, "empty key path")
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError:
        value = raw
    out = copy.deepcopy(data)
    if keys[-1] == "kind" and len(keys) > 1:
        # a plug-in switches kind: its section becomes the new kind's defaults
        keys, value = keys[:-1], {"kind": value}
    cur: Any = out
    for depth, k in enumerate(keys[:-1]):
        nxt_key: Any = int(k) if isinstance(cur, list) and k.isdigit() else k
        if isinstance(cur, list):
            if not isinstance(nxt_key, int) or not 0 <= nxt_key < len(cur):
                raise ConfigError(".".join(keys[: depth + 1]), f"no list item {k}")
            cur = cur[nxt_key]
        else:
            if k not in cur or cur[k] is None:
                if keys[depth + 1].isdigit():
                    raise ConfigError(".".join(keys[: depth + 1]),
                                      "this list is not written in the scenario; write it out to override its items")
                cur[k] = {}
            cur = cur[k]
        if not isinstance(cur, (dict, list)):
            raise ConfigError(".".join(keys[: depth + 1]), "is not a section")
    last = keys[-1]
    if isinstance(cur, list):
        if not last.isdigit() or int(last) >= len(cur):
            raise ConfigError(path, f"no list item {last}")
        cur[int(last)] = value
    else:
        cur[last] = value
    return out


def package_data_dir() -> Path:
    """Folder of the data shipped with the package (``package:`` paths start here)."""
    return Path(__file__).resolve().parent / "data"


def resolve_paths(data: dict, base_dir: Path) -> dict:
    """Make ``terrain.path`` and ``server.prior_map`` entries relative to the scenario
    file's folder; a ``package:`` prefix in ``terrain.path`` points into the package's
    shipped data (e.g. ``package:monterey/*.tif``)."""
    terrain = data.get("terrain")
    if isinstance(terrain, dict) and "path" in terrain:
        def fix(p: Any) -> Any:
            if isinstance(p, str) and p.startswith("package:"):
                return str(package_data_dir() / p[len("package:"):])
            if isinstance(p, str) and not Path(p).is_absolute():
                return str(base_dir / p)
            return p
        paths = terrain["path"]
        terrain = dict(terrain)
        terrain["path"] = [fix(p) for p in paths] if isinstance(paths, list) else fix(paths)
        data = {**data, "terrain": terrain}
    server = data.get("server")
    if isinstance(server, dict) and server.get("prior_map"):
        def rel(p: Any) -> Any:
            return str(base_dir / p) if isinstance(p, str) and not Path(p).is_absolute() else p
        prior = server["prior_map"]
        data = {**data, "server": {**server, "prior_map": [rel(p) for p in prior] if isinstance(prior, list)
                                   else rel(prior)}}
    return data


def scenario_from_dict(data: dict) -> Scenario:
    check_finite(data)
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise config_error_from_validation(exc, data) from None


def load_scenario(source: str | Path | dict, overrides: Iterable[str] = (), seed: int | None = None) -> Scenario:
    """Load and validate a scenario from a YAML file (or a dict), applying overrides."""
    if isinstance(source, dict):
        data = resolve_paths(copy.deepcopy(source), Path.cwd())
    else:
        path = Path(source)
        data = resolve_paths(read_yaml(path), path.parent)
    for ov in overrides:
        data = apply_override(data, ov)
    if seed is not None:
        data["seed"] = seed
    return scenario_from_dict(data)


def scenario_schema() -> dict:
    return Scenario.model_json_schema()

"""The product path end to end, with two product kinds registered only here.

A landmark-shaped kind (``test_marks``: no grid, no codec; its ingest adds landmark
nodes and vehicle–landmark factors) and a scan-line-shaped one (``test_lines``: every
line a scan-line node, chained by a precise odometer; its after-optimisation hook
re-renders what it holds from the current estimates). Each is built on the vehicle,
crosses the network as bytes, is decoded and ingested by the server, changes the
estimate, is stored under its own product key, is scored by its own registered scoring
and written into the run folder by its own writer. Every test registers the kinds and
removes them after, so nothing else ever sees them.

What a new product touches is exactly what this module defines: a sensor (parameter
model + factory), a product kind (builder, message, ingest, hook) and its scoring and
writer — nothing in the engine, the clients, the server, the run or its outputs.
"""

from __future__ import annotations

import copy
import csv
import json
import struct
from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
import pytest
from pydantic import Field

from cslam_sim.core import se2
from cslam_sim.core.plugins import PluginConfig
from cslam_sim.core.truth import ProductTruth
from cslam_sim.errors import ConfigError, DecodeError
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.experiments.run.outputs import save_run
from cslam_sim.experiments.run.products import PRODUCT_RUNS, ProductRun, ProductScore
from cslam_sim.mapping.products import PRODUCTS
from cslam_sim.mapping.products.base import BuildContext, ProductKind, Received
from cslam_sim.mapping.products.navheader import NavHeader, pack_nav, unpack_nav
from cslam_sim.mapping.store import StoredSubmap, open_store
from cslam_sim.scenario import load_scenario
from cslam_sim.sensors import SENSORS
from tests.conftest import SMALL

BEACONS = np.array([(x, y) for x in np.arange(50.0, 1600.0, 100.0) for y in np.arange(50.0, 1600.0, 100.0)])
"""The test world's point targets (a 100 m lattice): what the marker sensor sees."""
MARK_RANGE_M = 60.0
MARK_COV = np.diag([0.5**2, 0.5**2])
GATE_M = 35.0
"""Association gate of the landmark ingest (beacons are 100 m apart)."""


# -- a landmark-shaped product -----------------------------------------------------------
class MarkerConfig(PluginConfig):
    kind: Literal["test_marker"] = "test_marker"
    products: ClassVar[tuple[str, ...]] = ("test_marks",)
    ping_rate_hz: float = Field(1.0, gt=0)
    pings_per_product: int = Field(60, ge=2)


class Marker:
    """Range-limited point-target detector: body-frame positions of the beacons in range,
    with noise (no identities: those stay with the truth)."""

    def __init__(self, cfg: MarkerConfig, world, rng: np.random.Generator) -> None:  # noqa: ANN001
        self.cfg, self.rng = cfg, rng

    @property
    def rate_hz(self) -> float:
        return self.cfg.ping_rate_hz

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> np.ndarray:
        near = BEACONS[np.hypot(*(BEACONS - pose[:2]).T) < MARK_RANGE_M]
        body = se2.transform_points(se2.inverse(pose), near) if len(near) else np.zeros((0, 2))
        return body + 0.3 * self.rng.standard_normal(body.shape)


@dataclass
class Marks:
    vehicle: str
    index: int
    t_anchor_s: float
    anchor_dr: np.ndarray
    anchor_cov: np.ndarray
    points: np.ndarray
    """(n, 2) targets in the anchor frame."""
    product: ClassVar[str] = "test_marks"


class MarksBuilder:
    def __init__(self, ctx: BuildContext) -> None:
        self.ctx, self.count = ctx, 0
        self.rows: list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def add(self, t_s, dr_pose, true_pose, dr_cov, measurement, dt_s):  # noqa: ANN001, ANN201
        self.rows.append((t_s, np.array(dr_pose), np.array(true_pose), np.array(dr_cov), measurement))
        return self.finish() if len(self.rows) == self.ctx.sensor.pings_per_product else None

    def finish(self, final: bool = False):  # noqa: ANN201
        rows, self.rows = self.rows, []
        if not rows:
            return None
        t, dr, true, cov, _ = rows[len(rows) // 2]
        seen = [se2.transform_points(r[1], r[4]) for r in rows if len(r[4])]
        clusters: list[list[np.ndarray]] = []
        for p in np.vstack(seen) if seen else np.zeros((0, 2)):
            for c in clusters:
                if np.hypot(*(np.mean(c, axis=0) - p)) < 10.0:
                    c.append(p)
                    break
            else:
                clusters.append([p])
        world_dr = np.array([np.mean(c, axis=0) for c in clusters]).reshape(-1, 2)
        local = se2.transform_points(se2.inverse(dr), world_dr) if len(world_dr) else world_dr
        key = (self.ctx.vehicle, "test_marks", self.count)
        self.ctx.truth.record(key, ProductTruth(anchor_true=true))
        out = Marks(self.ctx.vehicle, self.count, float(t), dr, cov, local)
        self.count += 1
        return out


MARKS_WIRE_ID = 13


def encode_marks(p: Marks, ctx) -> bytes:  # noqa: ANN001 - a MessageContext
    assert ctx.codec is None, "a kind without codec inputs must not be handed the scenario's codec"
    body = struct.pack("<H", len(p.points)) + p.points.astype("<f4").tobytes()
    return pack_nav(MARKS_WIRE_ID, ctx.vehicle_index, p.index, p.t_anchor_s, p.anchor_dr, p.anchor_cov) + body


def decode_marks(message: bytes, ctx) -> Received:  # noqa: ANN001
    nav, payload = unpack_nav(message)
    if len(payload) < 2 or len(payload) != 2 + 8 * struct.unpack_from("<H", payload)[0]:
        raise DecodeError("test_marks payload has the wrong length")
    return Received(nav, payload, np.frombuffer(payload[2:], "<f4").reshape(-1, 2).astype(float))


def own_marks(p: Marks, vehicle_index: int) -> Received:
    return Received(NavHeader(MARKS_WIRE_ID, vehicle_index, p.index, p.t_anchor_s, p.anchor_dr, p.anchor_cov),
                    None, p.points)


def ingest_marks(rx: Received, vehicle: str, view) -> None:  # noqa: ANN001 - an IngestView
    nav = rx.nav
    node = view.add_anchor(vehicle, "test_marks", nav.index, nav)
    if node is None:
        return
    state = view.state("test_marks")
    ids = state.setdefault("ids", [])
    est = view.estimate(vehicle, "test_marks", nav.index)
    for p in rx.content:
        w = se2.transform_points(est, p[None, :])[0]
        near = [(float(np.hypot(*(view.landmark(i) - w))), i) for i in ids]
        best = min(near, default=(np.inf, -1))
        lm = best[1] if best[0] < GATE_M else view.add_landmark(w)
        if lm not in ids:
            ids.append(lm)
        view.add_landmark_observation(view.node(vehicle, node), lm, p, MARK_COV, known_inlier=True)
        state["observations"] = state.get("observations", 0) + 1
    view.optimize()
    pts = se2.transform_points(nav.anchor_dr, rx.content) if len(rx.content) else nav.anchor_dr[None, :2]
    view.put_product(StoredSubmap(
        mission=view.mission, vehicle=vehicle, idx=nav.index, product="test_marks", codec="test_marks",
        payload=rx.payload, grid=None, t_anchor_s=nav.t_anchor_s, anchor_dr=nav.anchor_dr,
        anchor_dr_cov=nav.anchor_cov, anchor=view.estimate(vehicle, "test_marks", nav.index),
        anchor_cov=nav.anchor_cov, content=rx.content.astype("<f4").tobytes(),
        footprint=(float(pts[:, 0].min()), float(pts[:, 0].max()), float(pts[:, 1].min()),
                   float(pts[:, 1].max()))))


def anchor_errors(si, product: str) -> tuple[list[dict], float, float]:  # noqa: ANN001 - a ScoringInput
    """Per product: its estimated and DR anchor against the truth table's."""
    server = si.pipeline.servers[si.scenario.server_vehicle]
    est = server.product_estimates()
    rows = []
    for p in si.mission.products_of(product):
        key = (p.vehicle, product, p.index)
        if key not in est:
            continue
        true = si.mission.truth[key].anchor_true
        rows.append({"vehicle": p.vehicle, "index": p.index, "est_error_m": float(np.hypot(*(est[key] - true)[:2])),
                     "dr_error_m": float(np.hypot(*(p.anchor_dr - true)[:2]))})
    return rows, float(np.mean([r["est_error_m"] for r in rows])), float(np.mean([r["dr_error_m"] for r in rows]))


def score_marks(si) -> ProductScore:  # noqa: ANN001
    rows, est, dr = anchor_errors(si, "test_marks")
    landmarks = len(si.pipeline.servers[si.scenario.server_vehicle].state("test_marks").get("ids", []))
    return ProductScore({"test_marks": {"products": len(rows), "landmarks": landmarks,
                                        "anchor_error_m": est, "dr_anchor_error_m": dr}}, {"rows": rows})


def write_rows(name: str):  # noqa: ANN201
    def write(result, data: dict, out, figures: bool) -> list:  # noqa: ANN001
        path = out / f"{name}.csv"
        with path.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(data["rows"][0]))
            w.writeheader()
            w.writerows(data["rows"])
        return [path]
    return write


# -- a scan-line-shaped product ----------------------------------------------------------
class LinerConfig(PluginConfig):
    kind: Literal["test_liner"] = "test_liner"
    products: ClassVar[tuple[str, ...]] = ("test_lines",)
    ping_rate_hz: float = Field(0.25, gt=0)
    lines_per_product: int = Field(10, ge=2)


class Liner:
    """Each line: the motion since the last one from a precise odometer (the sonar's own
    scan matching, say) and the depth under the vehicle."""

    def __init__(self, cfg: LinerConfig, world, rng: np.random.Generator) -> None:  # noqa: ANN001
        self.cfg, self.world, self.rng, self.last = cfg, world, rng, None

    @property
    def rate_hz(self) -> float:
        return self.cfg.ping_rate_hz

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> np.ndarray:
        delta = np.zeros(3) if self.last is None else se2.between(self.last, pose)
        self.last = np.array(pose)
        delta = delta + self.rng.normal(0.0, [0.02, 0.02, 1e-4])
        depth = float(self.world.depth(np.array([pose[0]]), np.array([pose[1]]))[0])
        return np.array([*delta, depth])


@dataclass
class Lines:
    vehicle: str
    index: int
    t_s: np.ndarray
    dr: np.ndarray
    """(L, 3) DR pose of each line."""
    odo: np.ndarray
    """(L, 3) odometer motion into each line from the one before (the first: from the
    vehicle's previous line)."""
    depth: np.ndarray
    cov: np.ndarray
    product: ClassVar[str] = "test_lines"


class LinesBuilder:
    def __init__(self, ctx: BuildContext) -> None:
        self.ctx, self.count, self.rows = ctx, 0, []

    def add(self, t_s, dr_pose, true_pose, dr_cov, measurement, dt_s):  # noqa: ANN001, ANN201
        self.rows.append((t_s, np.array(dr_pose), np.array(true_pose), np.array(dr_cov), measurement))
        return self.finish() if len(self.rows) == self.ctx.sensor.lines_per_product else None

    def finish(self, final: bool = False):  # noqa: ANN201
        rows, self.rows = self.rows, []
        if not rows:
            return None
        true = np.array([r[2] for r in rows])
        self.ctx.truth.record((self.ctx.vehicle, "test_lines", self.count),
                              ProductTruth(anchor_true=true[0], extra={"line_xy": true[:, :2]}))
        out = Lines(self.ctx.vehicle, self.count, np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                    np.array([r[4][:3] for r in rows]), np.array([r[4][3] for r in rows]), rows[0][3])
        self.count += 1
        return out


LINES_WIRE_ID = 14
_LINE = struct.Struct("<f3f3ff")


def _lines_nav(p: Lines, vehicle_index: int) -> NavHeader:
    return NavHeader(LINES_WIRE_ID, vehicle_index, p.index, float(p.t_s[0]), p.dr[0], p.cov)


def encode_lines(p: Lines, ctx) -> bytes:  # noqa: ANN001
    nav = _lines_nav(p, ctx.vehicle_index)
    body = b"".join(_LINE.pack(t, *d, *o, z) for t, d, o, z in zip(p.t_s, p.dr, p.odo, p.depth))
    return pack_nav(LINES_WIRE_ID, nav.vehicle_index, nav.index, nav.t_anchor_s, nav.anchor_dr,
                    nav.anchor_cov) + body


def decode_lines(message: bytes, ctx) -> Received:  # noqa: ANN001
    nav, payload = unpack_nav(message)
    if not payload or len(payload) % _LINE.size:
        raise DecodeError("test_lines payload is not whole lines")
    rows = np.array([_LINE.unpack_from(payload, k) for k in range(0, len(payload), _LINE.size)], dtype=float)
    return Received(nav, payload, {"t_s": rows[:, 0], "dr": rows[:, 1:4], "odo": rows[:, 4:7], "depth": rows[:, 7]})


def own_lines(p: Lines, vehicle_index: int) -> Received:
    return Received(_lines_nav(p, vehicle_index), None, {"t_s": p.t_s, "dr": p.dr, "odo": p.odo, "depth": p.depth})


LINE_LINK_COV = np.diag([2.0**2, 2.0**2, np.deg2rad(1.0) ** 2])
ODOMETER_COV = np.diag([0.03**2, 0.03**2, 2e-4**2])


def ingest_lines(rx: Received, vehicle: str, view) -> None:  # noqa: ANN001
    nav, c = rx.nav, rx.content
    node = view.add_anchor(vehicle, "test_lines", nav.index, nav)
    if node is None:
        return
    state = view.state("test_lines")
    anchor, est = view.node(vehicle, node), view.estimate(vehicle, "test_lines", nav.index)
    labels = []
    for k, dr in enumerate(c["dr"]):
        n = state["next_line"] = state.get("next_line", 0) + 1
        label = view.add_scanline(vehicle, n, se2.compose(est, se2.between(nav.anchor_dr, dr)))
        view.add_between(anchor, label, se2.between(nav.anchor_dr, dr), LINE_LINK_COV)
        last = state.get(("last", vehicle))  # the vehicle's previous scan, if it was received
        prev = labels[-1] if labels else (last[1] if last and last[0] == nav.index - 1 else None)
        if prev is not None:
            view.add_between(prev, label, c["odo"][k], ODOMETER_COV)
        labels.append(label)
    state[("last", vehicle)] = (nav.index, labels[-1])
    state.setdefault("held", {})[(vehicle, nav.index)] = (labels, c["depth"], c["dr"])
    view.optimize()
    view.put_product(StoredSubmap(
        mission=view.mission, vehicle=vehicle, idx=nav.index, product="test_lines", codec="test_lines",
        payload=rx.payload, grid=None, t_anchor_s=nav.t_anchor_s, anchor_dr=nav.anchor_dr,
        anchor_dr_cov=nav.anchor_cov, anchor=view.estimate(vehicle, "test_lines", nav.index),
        anchor_cov=nav.anchor_cov, content=np.column_stack([c["dr"], c["depth"]]).astype("<f4").tobytes(),
        footprint=(float(c["dr"][:, 0].min()), float(c["dr"][:, 0].max()), float(c["dr"][:, 1].min()),
                   float(c["dr"][:, 1].max()))))


def rerender_lines(view) -> None:  # noqa: ANN001
    """Every held scan re-rendered from the current scan-line estimates."""
    state = view.state("test_lines")
    state["renders"] = state.get("renders", 0) + 1
    state["rendered"] = {key: np.column_stack([[view.pose(lb)[:2] for lb in labels], depth])
                         for key, (labels, depth, _) in state.get("held", {}).items()}


def score_lines(si) -> ProductScore:  # noqa: ANN001
    state = si.pipeline.servers[si.scenario.server_vehicle].state("test_lines")
    rows = []
    for (vehicle, index), pts in sorted(state["rendered"].items()):
        truth = si.mission.truth[(vehicle, "test_lines", index)]
        dr = state["held"][(vehicle, index)][2]
        rows.append({"vehicle": vehicle, "index": index,
                     "rendered_error_m": float(np.mean(np.hypot(*(pts[:, :2] - truth.extra["line_xy"]).T))),
                     "dr_error_m": float(np.mean(np.hypot(*(dr[:, :2] - truth.extra["line_xy"]).T)))})
    return ProductScore({"test_lines": {"scans": len(rows), "renders": state["renders"],
                                        "rendered_error_m": float(np.mean([r["rendered_error_m"] for r in rows])),
                                        "dr_error_m": float(np.mean([r["dr_error_m"] for r in rows]))}},
                        {"rows": rows})


# -- registration ------------------------------------------------------------------------
TEST_KINDS = ((SENSORS, "test_marker"), (SENSORS, "test_liner"), (PRODUCTS, "test_marks"),
              (PRODUCTS, "test_lines"), (PRODUCT_RUNS, "test_marks"), (PRODUCT_RUNS, "test_lines"))


def register_test_kinds() -> None:
    """The two sensors, their product kinds and the kinds' scoring and writers."""
    SENSORS.register("test_marker", config=MarkerConfig)(Marker)
    SENSORS.register("test_liner", config=LinerConfig)(Liner)
    PRODUCTS.register("test_marks")(ProductKind(
        name="test_marks", builder=MarksBuilder, wire_id=MARKS_WIRE_ID, encode=encode_marks,
        decode=decode_marks, own=own_marks, ingest=ingest_marks, node_offset=100_000))
    PRODUCTS.register("test_lines")(ProductKind(
        name="test_lines", builder=LinesBuilder, wire_id=LINES_WIRE_ID, encode=encode_lines,
        decode=decode_lines, own=own_lines, ingest=ingest_lines, after_optimize=rerender_lines,
        node_offset=200_000))
    PRODUCT_RUNS.register("test_marks")(ProductRun("test_marks", score_marks, write_rows("test_marks")))
    PRODUCT_RUNS.register("test_lines")(ProductRun("test_lines", score_lines, write_rows("test_lines")))


def unregister_test_kinds() -> None:
    for registry, kind in (*TEST_KINDS, (PRODUCTS, "test_silent")):
        if kind in registry:
            registry.unregister(kind)


@pytest.fixture(autouse=True)
def _test_kinds():
    register_test_kinds()
    yield
    unregister_test_kinds()


def scenario(sensors: list[dict], **extra) -> dict:
    data = copy.deepcopy(SMALL)
    data.update(extra)
    for v in data["vehicles"]:
        v["sensors"] = copy.deepcopy(sensors)
    return data


def run_folder(data: dict, out) -> tuple:  # noqa: ANN001
    out.mkdir()
    result = run_scenario(load_scenario(data), store_path=out / "map.sqlite")
    save_run(result, out, figures=False)
    return result, json.loads((out / "metrics.json").read_text())


def packets_of(out, product: str) -> list[dict]:  # noqa: ANN001
    with (out / "packets.csv").open() as fh:
        return [r for r in csv.DictReader(fh) if r["product"] == product]


def assert_crossed_and_stored(result, metrics: dict, out, product: str) -> None:  # noqa: ANN001
    """Bytes on air from the client vehicle, decoded and ingested by the server, stored under
    the product's own key, written by its own writer and listed in run.json."""
    sent = packets_of(out, product)
    assert sent and {r["src"] for r in sent} == {"b"}, "no frame of the product crossed the channel"
    assert any(r["delivered"] == "true" for r in sent)
    assert metrics["packets"]["message_bytes_mean_by_product"][product] > 44
    assert metrics["packets"]["undecodable"] == 0
    with open_store(out / "map.sqlite") as store:
        keys = store.keys(product=product)
        assert {k[1] for k in keys} == {"a", "b"} and all(k[2] == product for k in keys)
        row = store.get(keys[-1])
        assert row.grid is None and row.content and row.product == product
        if row.vehicle == "b":
            assert row.payload is not None  # as received
    assert (out / f"{product}.csv").exists()
    assert f"{product}.csv" in json.loads((out / "run.json").read_text())["files"]


def test_a_landmark_product_crosses_the_channel_and_its_landmarks_fuse_the_fleet(tmp_path):
    out = tmp_path / "run"
    result, metrics = run_folder(scenario([{"kind": "test_marker"}]), out)
    m = metrics["test_marks"]
    assert m["products"] >= 20 and m["landmarks"] >= 10
    # landmarks seen by both vehicles tie their estimates to each other: better than DR
    assert m["anchor_error_m"] < 0.5 * m["dr_anchor_error_m"], m
    assert_crossed_and_stored(result, metrics, out, "test_marks")
    assert "submaps" not in metrics and "map_error_m" not in metrics  # no MBES, no bathy scoring


def test_a_scanline_product_is_rerendered_after_each_optimisation(tmp_path):
    out = tmp_path / "run"
    result, metrics = run_folder(scenario([{"kind": "test_liner"}], duration_s=900,
                                                 comms={"channel": {"kind": "ideal"}}), out)
    m = metrics["test_lines"]
    assert m["scans"] >= 10 and m["renders"] >= m["scans"]
    # the odometer's chain moved the lines; the re-rendered scans follow the new estimate
    assert m["rendered_error_m"] < 0.5 * m["dr_error_m"], m
    assert_crossed_and_stored(result, metrics, out, "test_lines")


def test_two_products_on_one_vehicle_keep_their_own_keys(tmp_path):
    from cslam_sim.sim.engine import Mission

    data = scenario([{"kind": "mbes"}, {"kind": "test_marker"}], duration_s=900)
    m = Mission(load_scenario(data))
    m.run()
    for kind in ("bathy", "test_marks"):
        made = m.products_of(kind)
        assert made and all((p.vehicle, kind, p.index) in m.truth for p in made)
    assert len(m.truth) == len(m.products)  # index 0 of both kinds: two rows, no collision
    out = tmp_path / "run"
    _, metrics = run_folder(data, out)
    with open_store(out / "map.sqlite") as store:
        by_kind = {kind: store.keys(product=kind) for kind in ("bathy", "test_marks")}
    assert by_kind["bathy"] and by_kind["test_marks"]
    assert {k[3] for k in by_kind["bathy"]} & {k[3] for k in by_kind["test_marks"]}  # same indices, both kept
    assert metrics["submaps"] == len(m.products_of("bathy")) and metrics["test_marks"]["products"] > 0


def test_a_product_kind_without_a_path_is_refused_at_validation():
    class SilentConfig(MarkerConfig):
        kind: Literal["test_silent_sensor"] = "test_silent_sensor"  # type: ignore[assignment]
        products: ClassVar[tuple[str, ...]] = ("test_silent",)

    PRODUCTS.register("test_silent")(ProductKind(name="test_silent", builder=MarksBuilder))
    SENSORS.register("test_silent_sensor", config=SilentConfig)(Marker)
    try:
        with pytest.raises(ConfigError, match=r"product kind 'test_silent' declares neither an ingest nor "
                                              r"onboard_only"):
            load_scenario(scenario([{"kind": "test_silent_sensor"}]))
    finally:
        SENSORS.unregister("test_silent_sensor")

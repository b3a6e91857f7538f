"""Sensors and products as plug-ins: a sensor registered only here runs a whole mission,
old scenarios without ``sensors`` run unchanged, dead reckoning keeps its own rate, and
truth stays out of the products."""

from __future__ import annotations

import copy
import types
from typing import ClassVar, Literal

import numpy as np
import pytest
from pydantic import Field

from cslam_sim.core.plugins import PluginConfig
from cslam_sim.core.submap import Submap
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.mapping.products import PRODUCTS
from cslam_sim.mapping.products.base import ProductKind
from cslam_sim.scenario import load_scenario
from cslam_sim.sensors import SENSORS
from cslam_sim.sim.engine import Mission
from cslam_sim.world.dr import DrConfig, dead_reckon
from tests.conftest import SMALL


# -- a sensor kind that exists only in this test module: a nadir single-beam echosounder
class SbesConfig(PluginConfig):
    kind: Literal["test_sbes"] = "test_sbes"
    product: ClassVar[str] = "bathy"
    ping_rate_hz: float = Field(2.0, gt=0)
    beams: int = Field(9, ge=1, description="a narrow fan of beams around nadir")


class Sbes:
    product = "bathy"

    def __init__(self, cfg: SbesConfig, world, rng: np.random.Generator) -> None:  # noqa: ANN001
        self.cfg, self.world, self.rng = cfg, world, rng
        self.offsets = np.linspace(-10.0, 10.0, cfg.beams)

    @property
    def rate_hz(self) -> float:
        return self.cfg.ping_rate_hz

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> np.ndarray:
        port = np.array([-np.sin(pose[2]), np.cos(pose[2])])
        xy = pose[:2] + self.offsets[:, None] * port
        depth = self.world.depth(xy[:, 0], xy[:, 1]) + 0.05 * self.rng.standard_normal(len(xy))
        return np.column_stack([np.zeros(len(xy)), self.offsets, depth])


@pytest.fixture(autouse=True)
def _test_sensor_kinds():
    """Register the test-only kinds for each test and remove them after (so nothing else,
    e.g. the docs check, ever sees them)."""
    SENSORS.register("test_sbes", config=SbesConfig)(Sbes)
    yield
    for registry, kind in ((SENSORS, "test_sbes"), (SENSORS, "test_profiler"), (PRODUCTS, "test_profile")):
        if kind in registry:
            registry.unregister(kind)


def _with_sensors(sensors: list[dict] | None, **extra) -> dict:
    data = copy.deepcopy(SMALL)
    data["duration_s"] = 600
    data["comms"] = {"channel": {"kind": "ideal"}}
    for v in data["vehicles"]:
        if sensors is not None:
            v["sensors"] = copy.deepcopy(sensors)
        v.update(extra)
    return data


def test_a_sensor_registered_in_a_test_runs_a_mission():
    """The new kind validates, pings at its own rate (2 Hz against 1 Hz DR) and its pings
    become submaps that cross the network and are fused by the server."""
    sc = load_scenario(_with_sensors([{"kind": "test_sbes", "beams": 5}]))
    assert sc.vehicles[0].sensors[0].beams == 5
    m = Mission(sc)
    m.run()
    assert m.submaps, "the test sensor's pings built no submap"
    sm = m.submaps[0]
    assert np.allclose(np.diff(sm.ping_times_s), 0.5)  # its own 2 Hz rate
    assert len(m.tracks["a"].t_s) == 601  # DR still steps at 1 Hz: one row per second
    result = run_scenario(sc)
    assert result.metrics["server_map"]["submaps"] == result.metrics["submaps"]


def test_unknown_sensor_kind_names_the_field():
    from cslam_sim.errors import ConfigError

    with pytest.raises(ConfigError, match=r"vehicles\.0\.sensors\.0\.kind: unknown sensor kind 'sonar9'"):
        load_scenario(_with_sensors([{"kind": "sonar9"}]))


def test_scenario_without_sensors_runs_as_with_one_default_mbes():
    """Old scenarios (no ``sensors`` key) are the same mission as one explicit MBES."""
    a = run_scenario(load_scenario(_with_sensors(None))).metrics
    b = run_scenario(load_scenario(_with_sensors([{"kind": "mbes"}]))).metrics
    a.pop("timing"), b.pop("timing")
    assert a == b


def test_truth_lives_in_the_side_table_not_in_the_products():
    m = Mission(load_scenario(_with_sensors(None)))
    products: list = []
    m.product_events.subscribe(products.append)
    m.run()
    assert products and all(isinstance(p, Submap) for p in products)
    for sm in products:
        assert not hasattr(sm, "anchor_true") and "points_true_world" not in sm.meta
        truth = m.truth[sm.product_key]
        assert truth.points_true_world.shape == sm.points_anchor.shape
        # the true anchor differs from DR (the vehicle drifts) but is the pose of the same ping
        assert np.hypot(*(truth.anchor_true[:2] - sm.anchor_dr[:2])) < 50.0


def test_a_product_kind_registered_in_a_test_closes_by_its_own_rule():
    """A product kind is a builder with its own closing rule: here a depth profile that
    closes every 30 measurements and stays on board; the mission publishes it."""

    class Profile:
        def __init__(self, vehicle: str, truth) -> None:  # noqa: ANN001
            self.vehicle, self.truth, self.rows, self.count = vehicle, truth, [], 0

        def add(self, t_s, dr_pose, true_pose, dr_cov, measurement, dt_s):  # noqa: ANN001
            self.rows.append((t_s, float(np.mean(measurement[:, 2]))))
            return self.finish() if len(self.rows) == 30 else None

        def finish(self, final: bool = False):  # noqa: ANN201
            if not self.rows:
                return None
            out = types.SimpleNamespace(product="test_profile", vehicle=self.vehicle, index=self.count,
                                        rows=self.rows)
            self.count, self.rows = self.count + 1, []
            return out

    class ProfilerConfig(SbesConfig):
        kind: Literal["test_profiler"] = "test_profiler"  # type: ignore[assignment]
        product: ClassVar[str] = "test_profile"

    class Profiler(Sbes):
        product = "test_profile"

    PRODUCTS.register("test_profile")(ProductKind(
        name="test_profile", builder=lambda ctx: Profile(ctx.vehicle, ctx.truth), onboard_only=True))
    SENSORS.register("test_profiler", config=ProfilerConfig)(Profiler)
    sc = load_scenario(_with_sensors([{"kind": "mbes"}, {"kind": "test_profiler", "ping_rate_hz": 1.0}]))
    m = Mission(sc)
    seen: list = []
    m.product_events.subscribe(seen.append)
    m.run()
    profiles = [p for p in seen if p.product == "test_profile"]
    last = {p.vehicle: p.index for p in profiles}
    closed = [p for p in profiles if p.index < last[p.vehicle]]  # all but the final partial ones
    assert closed and all(len(p.rows) == 30 for p in closed)
    assert m.submaps  # the MBES beside it still builds its submaps
    # an on-board product never crosses the channel: every message sent is a submap
    result = run_scenario(sc)
    assert set(result.metrics["packets"]["message_bytes_mean_by_product"]) == {"bathy"}


@pytest.mark.parametrize("rate_hz", [0.5, 1.0, 4.0])
def test_dr_drift_per_unit_time_does_not_depend_on_the_rate(rate_hz):
    """Straight run of 600 s: the variance of the final DR position error over many draws
    matches Q·T whatever the DR step (eq. 22 with Q per second)."""
    duration_s, speed = 600.0, 1.5
    dt = 1.0 / rate_hz
    n = int(duration_s * rate_hz) + 1
    true = np.column_stack([np.arange(n) * speed * dt, np.zeros(n), np.zeros(n)])
    cfg = DrConfig(noise_level=0.05, rate_hz=rate_hz)
    rng = np.random.default_rng(7)
    ends = np.array([dead_reckon(true, dt, cfg, rng)[0][-1, :2] for _ in range(300)]) - true[-1, :2]
    var_x = float(np.var(ends[:, 0]))
    # along-track variance is Q_xx·T (heading noise is tiny along x); 300 draws: ±~20 %
    assert var_x == pytest.approx(0.05 * duration_s, rel=0.25)

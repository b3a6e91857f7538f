"""The mission engine: one SimPy process per vehicle sensor (docs/architecture.md).

``Mission`` owns the SimPy environment, the terrain, each vehicle's precomputed true and
dead-reckoned track (one step per ``1 / dr.rate_hz`` seconds) and its sensors (the
``SENSORS`` registry), each measuring at its own rate from the true pose; every sensor
feeds the product builder of its product kind (``PRODUCTS``), projected with the DR pose
at the measurement time. Closed products are published on ``Mission.product_events``;
later parts (clients, modems, the server) subscribe to it without touching the vehicle
code. ``Mission.position(name, t)`` gives any vehicle's true position at any time (the
channel needs ranges). Ground truth of every product goes to ``Mission.truth``.

Determinism: every component draws from ``RngStreams(seed).get(<component name>)``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import simpy

from cslam_sim.core.rng import RngStreams
from cslam_sim.core.submap import Submap
from cslam_sim.core.truth import TruthTable
from cslam_sim.mapping.products import PRODUCTS, ProductBuilder
from cslam_sim.scenario import Scenario
from cslam_sim.sensors import SENSORS, Sensor
from cslam_sim.world.terrain import Terrain, build_terrain
from cslam_sim.world.vehicles import VehicleTrack, build_track


class ProductEvents:
    """Publish/subscribe of closed products (called at the simulated closing time)."""

    def __init__(self) -> None:
        self._subscribers: list[Callable[[Any], None]] = []

    def subscribe(self, callback: Callable[[Any], None]) -> None:
        self._subscribers.append(callback)

    def publish(self, product: Any) -> None:
        for cb in self._subscribers:
            cb(product)


@dataclass
class PingLog:
    """Per-measurement record of one vehicle's sensors (for the real-time ratio)."""

    t_s: list[float] = field(default_factory=list)
    wall_s: list[float] = field(default_factory=list)
    """Wall-clock processing time of each measurement (sensing + product building)."""
    interval_s: list[float] = field(default_factory=list)
    """The sensor's measurement interval: the time the processing had."""


@dataclass
class SensorSlot:
    """One sensor of one vehicle with the product builder it feeds."""

    vehicle: str
    kind: str
    sensor: Sensor
    builder: ProductBuilder


def sensor_stream_name(vehicle: str, kind: str, nth: int) -> str:
    """Random stream of a vehicle's ``nth`` sensor of ``kind`` (the first keeps the plain
    name, so adding a second sensor never shifts the first one's draws)."""
    return f"vehicle/{vehicle}/{kind}" if nth == 0 else f"vehicle/{vehicle}/{kind}/{nth}"


class Mission:
    """A running mission: environment, terrain, vehicle tracks, sensors, submaps."""

    def __init__(self, scenario: Scenario, terrain: Terrain | None = None) -> None:
        self.scenario = scenario
        self.streams = RngStreams(scenario.seed)
        self.env = simpy.Environment()
        self.terrain = terrain if terrain is not None else build_terrain(
            scenario.terrain, self.streams.get("terrain"))
        self.product_events = ProductEvents()
        self.truth = TruthTable()
        """Ground truth of every closed product (scoring only)."""
        self.tracks: dict[str, VehicleTrack] = {}
        self.sensors: list[SensorSlot] = []
        self.submaps: list[Submap] = []
        """The closed bathymetric submaps of every vehicle, in closing order."""
        self.pings: dict[str, PingLog] = {}
        self.stage_wall_s: dict[str, float] = {"sensing": 0.0, "submapping": 0.0}
        for k, vc in enumerate(scenario.vehicles):
            track = build_track(k, vc, self.terrain.depth, self.terrain.contains, scenario.duration_s,
                                1.0 / vc.dr.rate_hz, self.streams.get(f"vehicle/{vc.name}/dr"))
            self.tracks[vc.name] = track
            self.pings[vc.name] = PingLog()
            seen: dict[str, int] = {}
            for cfg in vc.sensors:
                nth = seen.get(cfg.kind, 0)
                seen[cfg.kind] = nth + 1
                sensor = SENSORS.get(cfg.kind)(cfg, self.terrain,
                                               self.streams.get(sensor_stream_name(vc.name, cfg.kind, nth)))
                builder = PRODUCTS.get(sensor.product).builder(vc.name, scenario, vc, self.truth)
                self.sensors.append(SensorSlot(vc.name, cfg.kind, sensor, builder))
        self.product_events.subscribe(self._collect)
        for slot in self.sensors:
            self.env.process(self.survey(slot))

    # -- queries ---------------------------------------------------------------------
    def position(self, name: str, t_s: float) -> np.ndarray:
        """True ENU position (z up) of vehicle ``name`` at simulated time ``t_s``."""
        return self.tracks[name].position(t_s)

    @property
    def vehicle_names(self) -> list[str]:
        return list(self.tracks)

    def _collect(self, product: Any) -> None:
        if isinstance(product, Submap):
            self.submaps.append(product)

    # -- processes -------------------------------------------------------------------
    def survey(self, slot: SensorSlot):
        """Sensor process: at each measurement time sense from the true pose and add the
        measurement, with the DR pose of that time, to the product being built."""
        track = self.tracks[slot.vehicle]
        log = self.pings[slot.vehicle]
        dt = 1.0 / slot.sensor.rate_hz
        states = track.states_at(measurement_times(track, slot.sensor.rate_hz))
        for block in _blocks(states, MEASURE_BLOCK if hasattr(slot.sensor, "measure_many") else 1):
            # the true track is known in advance, so a block of measurements is sensed at
            # once (same values as one by one); each is used at its own time below
            w0 = time.perf_counter()
            if len(block) > 1:
                measurements = slot.sensor.measure_many(np.array([b[1] for b in block]),
                                                        np.array([b[4] for b in block]))
            else:
                measurements = [slot.sensor.measure(block[0][1], block[0][4])]
            block_s = time.perf_counter() - w0
            self.stage_wall_s["sensing"] += block_s
            sense_s = block_s / len(block)  # each measurement's share
            for (t, true, dr, cov, _), measurement in zip(block, measurements):
                if t > self.env.now:
                    yield self.env.timeout(t - self.env.now)
                w1 = time.perf_counter()
                log.t_s.append(float(t))
                product = slot.builder.add(t, dr, true, cov, measurement, dt)
                w2 = time.perf_counter()
                self.stage_wall_s["submapping"] += w2 - w1
                log.wall_s.append(sense_s + w2 - w1)
                log.interval_s.append(dt)
                if product is not None:
                    self.product_events.publish(product)
        product = slot.builder.finish(final=True)
        if product is not None:
            self.product_events.publish(product)

    @property
    def end_time_s(self) -> float:
        """The mission's real end: the last vehicle's plan end or ``duration_s``, whichever
        is first. A vehicle whose track stops a full DR step before ``duration_s`` has
        finished its plan; one still under way at ``duration_s`` ends there."""
        duration = float(self.scenario.duration_s)
        ends = []
        for vc in self.scenario.vehicles:
            track = self.tracks[vc.name]
            dt = 1.0 / vc.dr.rate_hz
            last = float(track.t_s[-1])
            ends.append(last if last + dt <= duration + 1e-9 else duration)
        return min(max(ends, default=duration), duration)

    def run(self, progress: bool = False) -> None:
        """Run to ``end_time_s`` (the plans' end, at most ``duration_s``). Messages still
        queued or in flight then are not delivered (the mission is over); the network
        counts them as lost."""
        end = self.end_time_s
        until = end + 1e-6
        if progress:
            import sys

            from tqdm import tqdm

            bar = tqdm(total=int(until), unit="sim s", desc="mission", leave=False)

            def monitor():
                step = max(until / 200.0, 1.0)
                while self.env.now + step < until:
                    yield self.env.timeout(step)
                    bar.update(int(self.env.now) - bar.n)

            self.env.process(monitor())
            self.env.run(until=until)
            bar.update(int(until) - bar.n)
            bar.close()
            print(f"mission over at t = {end:.0f} s; final optimisation and scoring ...",
                  file=sys.stderr, flush=True)
        else:
            self.env.run(until=until)


MEASURE_BLOCK = 32
"""Measurements a sensor with ``measure_many`` senses at once (its rays cast together)."""


def _blocks(items, size: int):  # noqa: ANN001, ANN202 - any iterable, a generator of lists
    """Consecutive lists of ``size`` items (the last one shorter)."""
    block: list = []
    for item in items:
        block.append(item)
        if len(block) == size:
            yield block
            block = []
    if block:
        yield block


def measurement_times(track: VehicleTrack, rate_hz: float) -> np.ndarray:
    """A sensor's measurement times over a track: every ``1 / rate_hz`` s from the track's
    start to its end (the track's own steps when the rates agree)."""
    t = track.t_s
    if len(t) < 2 or abs((t[1] - t[0]) * rate_hz - 1.0) < 1e-9:
        return t
    n = int(np.floor((t[-1] - t[0]) * rate_hz + 1e-9)) + 1
    return t[0] + np.arange(n) / rate_hz


def generate_submaps(scenario: Scenario, terrain: Terrain | None = None) -> list[Submap]:
    """The submaps of a scenario's mission — vehicles, MBES and submapping only, no
    network or server (the codec benchmark uses this)."""
    mission = Mission(scenario, terrain)
    mission.run()
    return list(mission.submaps)

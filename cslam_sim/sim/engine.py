"""The mission engine: one SimPy process per vehicle sensor (docs/architecture.md).

``Mission`` owns the SimPy environment, the terrain, each vehicle's precomputed true and
dead-reckoned track (one step per ``1 / dr.rate_hz`` seconds) and its sensors (the
``SENSORS`` registry), each measuring at its own rate from the true pose; every sensor
feeds one builder per product kind it declares (``PRODUCTS``), projected with the DR pose
at the measurement time. Closed products are published on ``Mission.product_events``;
later parts (clients, modems, the server) subscribe to it without touching the vehicle
code. ``Mission.position(name, t)`` gives any vehicle's true position at any time (the
channel needs ranges). Ground truth of every product goes to ``Mission.truth``.

Determinism: every component draws from ``RngStreams(seed).get(<component name>)``.

Sensing does not depend on anything that happens after it (the sensors measure from the
precomputed true track, the builders see only their own measurements), so a sensor's
measurements may be sensed ahead of the simulated time they belong to: each sensor process
senses a block of them (``MEASURE_BLOCK``, the rays of a block cast at once) when the
simulated time reaches the block's first one, then logs each measurement and publishes the
products it closed at its own time, and forgets it (windowed sensing: the mission holds
one block per sensor, not the whole mission's measurements). Each sensor has its own
random stream and builders, so sensing sensor by sensor or interleaved in time gives the
same values, and the other processes see the same events in the same order.

Because sensing depends only on part of the scenario (:func:`sensing_key`), a process that
runs many missions (a sweep's worker: the codecs and losses of one seed share their
vehicles, seabed and sensors) can reuse it: ``Mission(scenario, reuse_sensing=True)``.
Such a mission senses every measurement of every sensor before the simulation starts
(:meth:`Mission.sense`, a :class:`Sensed` kept for the later missions) and its sensor
processes replay it: the same measurement times, the same products at the same times.

A mission that senses writes the soundings of its closed bathymetric submaps (and their
true-pose points) to one spill file (``cslam_sim.core.spill``) instead of keeping them in
memory; the submaps and truth rows hold handles, which keep the file alive, so a kept
``Sensed`` keeps its file as long as the memo keeps it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
from array import array
from collections import OrderedDict
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import simpy

from cslam_sim.core.product import Product, product_key
from cslam_sim.core.rng import RngStreams
from cslam_sim.core.spill import SpillFile
from cslam_sim.core.submap import Submap
from cslam_sim.core.truth import TruthTable
from cslam_sim.mapping.products import PRODUCTS, BuildContext, ProductBuilder
from cslam_sim.scenario import Scenario
from cslam_sim.sensors import SENSORS, Sensor
from cslam_sim.sensors.base import sensor_products
from cslam_sim.world.terrain import Terrain, build_terrain, resolve_paths
from cslam_sim.world.vehicles import VehicleTrack, build_track


class ProductEvents:
    """Publish/subscribe of closed products (called at the simulated closing time)."""

    def __init__(self) -> None:
        self._subscribers: list[Callable[[Product], None]] = []

    def subscribe(self, callback: Callable[[Product], None]) -> None:
        self._subscribers.append(callback)

    def publish(self, product: Product) -> None:
        for cb in self._subscribers:
            cb(product)


@dataclass
class PingLog:
    """Per-measurement record of one vehicle's sensors (for the real-time ratio), as
    float64 arrays (8 bytes a value; a list of floats takes 32: the fleet's 24-hour mission
    logs 864 k measurements)."""

    t_s: array = field(default_factory=lambda: array("d"))
    wall_s: array = field(default_factory=lambda: array("d"))
    """Wall-clock processing time of each measurement (sensing + product building)."""
    interval_s: array = field(default_factory=lambda: array("d"))
    """The sensor's measurement interval: the time the processing had."""


@dataclass
class SensorSlot:
    """One sensor of one vehicle with the builder of each product kind it feeds."""

    vehicle: str
    kind: str
    sensor: Sensor
    builders: tuple[ProductBuilder, ...]


def sensor_stream_name(vehicle: str, kind: str, nth: int) -> str:
    """Random stream of a vehicle's ``nth`` sensor of ``kind`` (the first keeps the plain
    name, so adding a second sensor never shifts the first one's draws)."""
    return f"vehicle/{vehicle}/{kind}" if nth == 0 else f"vehicle/{vehicle}/{kind}/{nth}"


@dataclass(frozen=True)
class Measured:
    """One measurement of a sensor as sensed: its time, the wall seconds its sensing and
    product building took, and the products it closed (one per builder at most)."""

    t_s: float
    wall_s: float
    products: tuple[Product, ...]


@dataclass(frozen=True)
class Sensed:
    """Everything a mission's sensing produced, ready to be replayed: the seabed, the
    tracks, each sensor's measurements in order (``slots``, as ``Mission.sensors``), the
    products its builders closed at the end (``finals``) and the builders' ground truth of
    every product they closed. Made only by :meth:`Mission.sense` (a mission with
    ``reuse_sensing``); windowed sensing keeps no such record."""

    terrain: Terrain
    tracks: dict[str, VehicleTrack]
    slots: tuple[tuple[Measured, ...], ...]
    finals: tuple[tuple[Product, ...], ...]
    truth: TruthTable


SENSING_SECTIONS_AFTER = ("name", "codec", "comms", "server", "outputs")
"""Scenario sections sensing does not read: every other one is part of :func:`sensing_key`
(so a section added later counts until it is listed here)."""

SENSING_MEMO_SIZE = 1
"""How many sensed missions a process keeps for ``reuse_sensing``: a sweep gives each worker
the runs that sense alike one after another, so one suffices (the default mission's
sensing holds about 100 MB of soundings, submaps and truth)."""

_SENSING_MEMO: OrderedDict[str, Sensed] = OrderedDict()


def sensed_sections(data: dict) -> dict:
    """The sections of scenario data sensing reads (all but ``SENSING_SECTIONS_AFTER``)."""
    return {k: v for k, v in data.items() if k not in SENSING_SECTIONS_AFTER}


def sensing_key(scenario: Scenario) -> str:
    """SHA-256 of what a mission's sensing depends on: the resolved scenario's
    :func:`sensed_sections` and the size and modification time of each seabed file it
    names (expanded as the seabed builder expands them, relative to the working folder)."""
    data = sensed_sections(scenario.model_dump(mode="json"))
    paths = data.get("terrain", {}).get("path")
    files = []
    for path in resolve_paths(paths) if paths else []:
        st = Path(path).stat()
        files.append([path, st.st_size, st.st_mtime_ns])
    return hashlib.sha256(json.dumps([data, files], sort_keys=True).encode()).hexdigest()


def clear_sensing_memo() -> None:
    """Forget every sensed mission this process keeps."""
    _SENSING_MEMO.clear()


def _read_only(obj: Any) -> None:
    """Mark the arrays of a product, track or truth row (and of the grids and dicts they
    hold) read-only: a reused mission's objects are shared with later missions, so an
    in-place write must fail loudly instead of changing another run's data. Spilled arrays
    (``cslam_sim.core.spill``) are left as they are: a handle refuses item assignment and
    every read gives a fresh array, so a write into one cannot reach another run either."""
    if isinstance(obj, np.ndarray):
        obj.setflags(write=False)
    elif isinstance(obj, dict):
        for v in obj.values():
            _read_only(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _read_only(v)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            _read_only(getattr(obj, f.name))


class Mission:
    """A running mission: environment, terrain, vehicle tracks, sensors, submaps.

    ``reuse_sensing``: take the sensing of an earlier mission of this process with the same
    :func:`sensing_key` if one is kept (and keep this one's for later missions). The
    products are then the same objects, with read-only arrays; everything downstream is
    the same as when sensing runs afresh. Not with an explicit ``terrain``. A mission with
    ``reuse_sensing`` senses its whole mission up front (:meth:`sense`) to keep it; without
    it, each sensor process senses block by block as simulated time goes (:meth:`survey`)."""

    def __init__(self, scenario: Scenario, terrain: Terrain | None = None,
                 reuse_sensing: bool = False) -> None:
        self.scenario = scenario
        self.streams = RngStreams(scenario.seed)
        self.env = simpy.Environment()
        self._memo_key = sensing_key(scenario) if reuse_sensing and terrain is None else None
        self.sensed: Sensed | None = _SENSING_MEMO.get(self._memo_key) if self._memo_key else None
        """The mission's whole sensing, when it is sensed up front (``reuse_sensing``: the
        reused one from the start, or this mission's own once ``run`` starts) or ``sense``
        was called before ``run``; ``None`` with windowed sensing, which keeps no record
        (``sensing_truth`` has the builders' truth either way)."""
        self.sensing_reused = self.sensed is not None
        """True when this mission replays an earlier mission's sensing."""
        if self.sensed is not None:
            _SENSING_MEMO.move_to_end(self._memo_key)
            self.terrain = self.sensed.terrain
        else:
            self.terrain = terrain if terrain is not None else build_terrain(
                scenario.terrain, self.streams.get("terrain"))
        self.product_events = ProductEvents()
        self.truth = TruthTable()
        """Ground truth of every closed product (scoring only)."""
        self.tracks: dict[str, VehicleTrack] = {}
        self.sensors: list[SensorSlot] = []
        self.products: list[Product] = []
        """Every vehicle's closed products of every kind, in publishing order."""
        self.pings: dict[str, PingLog] = {}
        self.stage_wall_s: dict[str, float] = {"sensing": 0.0, "submapping": 0.0}
        self._sensing_truth = TruthTable()  # the builders' truth of every product they close
        # where the builders spill the soundings of what they close (none when reused: the
        # reused products' handles keep their own mission's file)
        self._spill = SpillFile() if self.sensed is None else None
        self._windowed = False  # a sensor process has started sensing block by block
        for k, vc in enumerate(scenario.vehicles):
            if self.sensed is not None:
                track = self.sensed.tracks[vc.name]
            else:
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
                ctx = BuildContext(vc.name, cfg, scenario.submaps, vc.dr, self._sensing_truth, self._spill)
                builders = tuple(PRODUCTS.get(kind).builder(ctx) for kind in sensor_products(cfg))
                self.sensors.append(SensorSlot(vc.name, cfg.kind, sensor, builders))
        self.product_events.subscribe(self._collect)
        for k in range(len(self.sensors)):
            self.env.process(self.survey(k))

    # -- queries ---------------------------------------------------------------------
    def position(self, name: str, t_s: float) -> np.ndarray:
        """True ENU position (z up) of vehicle ``name`` at simulated time ``t_s``."""
        return self.tracks[name].position(t_s)

    @property
    def vehicle_names(self) -> list[str]:
        return list(self.tracks)

    def _collect(self, product: Product) -> None:
        self.products.append(product)

    def products_of(self, kind: str) -> list:
        """The closed products of one kind, in publishing order."""
        return [p for p in self.products if p.product == kind]

    @property
    def sensing_truth(self) -> TruthTable:
        """The builders' ground truth of everything they closed or recorded so far, the
        rows of products not yet published and of records that are no product (an
        on-board summary) included; scoring reads it after ``run``."""
        return self.sensed.truth if self.sensed is not None else self._sensing_truth

    @property
    def submaps(self) -> list[Submap]:
        """The closed bathymetric submaps of every vehicle, in closing order (the MBES's
        products: ``products_of("bathy")``)."""
        return self.products_of("bathy")

    # -- sensing ---------------------------------------------------------------------
    def sense(self) -> Sensed:
        """Every measurement of every sensor, with the products they close (done once: by
        ``run`` for a mission with ``reuse_sensing``, which may have it already, or when
        called before ``run``; the sensor processes then replay it)."""
        if self.sensed is not None:
            return self.sensed
        if self._windowed:
            raise RuntimeError("the sensor processes are already sensing block by block: "
                               "call sense() before run() to sense the whole mission up front")
        slots, finals = [], []
        for slot in self.sensors:
            slots.append(tuple(self._measure(slot)))
            finals.append(self._finish(slot))
        sensed = Sensed(terrain=self.terrain, tracks=dict(self.tracks), slots=tuple(slots),
                        finals=tuple(finals), truth=self._sensing_truth)
        if self._memo_key is not None:
            for part in (sensed.tracks, sensed.slots, sensed.finals, dict(sensed.truth.items())):
                _read_only(part)
            _SENSING_MEMO[self._memo_key] = sensed
            while len(_SENSING_MEMO) > SENSING_MEMO_SIZE:
                _SENSING_MEMO.popitem(last=False)
        self.sensed = sensed
        return sensed

    def _measure(self, slot: SensorSlot) -> Iterator[Measured]:
        """One sensor's measurements from the true pose at each measurement time, each
        added with the DR pose of that time to every product being built from it. Lazy:
        a block of measurements is sensed when its first one is asked for, and each is
        added to the builders when it is asked for."""
        track = self.tracks[slot.vehicle]
        dt = 1.0 / slot.sensor.rate_hz
        states = track.states_at(measurement_times(track, slot.sensor.rate_hz))
        many = hasattr(slot.sensor, "measure_many")
        size = getattr(slot.sensor, "measure_block", MEASURE_BLOCK) if many else 1
        for block in _blocks(states, size):
            # the true track is known in advance, so a block of measurements is sensed at
            # once (same values as one by one)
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
                w1 = time.perf_counter()
                closed = tuple(p for p in (b.add(t, dr, true, cov, measurement, dt) for b in slot.builders)
                               if p is not None)
                w2 = time.perf_counter()
                self.stage_wall_s["submapping"] += w2 - w1
                yield Measured(float(t), sense_s + w2 - w1, closed)

    @staticmethod
    def _finish(slot: SensorSlot) -> tuple[Product, ...]:
        """What a sensor's builders close at the mission's end, after its last measurement."""
        return tuple(p for p in (b.finish(final=True) for b in slot.builders) if p is not None)

    # -- processes -------------------------------------------------------------------
    def survey(self, k: int):
        """Sensor process of ``self.sensors[k]``: at each of its measurement times, log
        the measurement and publish the product it closed, if any. The measurements are
        sensed block by block as simulated time reaches them and dropped once replayed
        (windowed sensing), or replayed from ``sense`` when the mission senses up front
        (``reuse_sensing``, or ``sense`` called before ``run``)."""
        slot = self.sensors[k]
        log = self.pings[slot.vehicle]
        dt = 1.0 / slot.sensor.rate_hz
        if self.sensed is None and self._memo_key is None:
            self._windowed = True
            measured: Iterable[Measured] = self._measure(slot)
            finals: tuple[Product, ...] | None = None
        else:
            sensed = self.sense()
            measured, finals = sensed.slots[k], sensed.finals[k]
        for m in measured:
            if m.t_s > self.env.now:
                yield self.env.timeout(m.t_s - self.env.now)
            log.t_s.append(m.t_s)
            log.wall_s.append(m.wall_s)
            log.interval_s.append(dt)
            for product in m.products:
                self._publish(product)
        for product in self._finish(slot) if finals is None else finals:
            self._publish(product)

    def _publish(self, product: Product) -> None:
        # its truth (if its builder keeps one) enters the mission's table when it is
        # published, not when it closed (windowed sensing closes a product up to a block
        # of measurements ahead)
        key = product_key(product)
        truth = self.sensing_truth.get(key)
        if truth is not None:
            self.truth.record(key, truth)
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

            from cslam_sim.core.progress import progress_bar

            bar = progress_bar(int(until), "mission", unit="sim s", leave=False)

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
"""Measurements a sensor with ``measure_many`` senses at once (its rays cast together),
unless it names its own ``measure_block``."""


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

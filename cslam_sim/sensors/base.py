"""The sensor plug-in family: the ``Sensor`` protocol and the ``SENSORS`` registry.

A sensor is carried by a vehicle (``vehicles[].sensors[]``), measures at its own rate from
the vehicle's **true** pose against the world, and says which product kind its
measurements feed (``product``: ``bathy`` for the MBES; side-scan and MSS products later).
Measurements are in the vehicle frame; projecting them with the DR pose is the product's
job, which is what puts navigation error into maps.

Adding a sensor kind: a module with its parameter model (a ``PluginConfig`` whose ``kind``
is a ``Literal`` and whose class attribute ``product`` names the product kind) and a factory ``(cfg, world, rng) -> Sensor``, registered with
``@SENSORS.register("kind", config=Model)``; see docs/architecture.md for the recipe.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

import numpy as np

from cslam_sim.core.registry import Registry


class World(Protocol):
    """What a sensor may ask of the world: the true seabed depth under points."""

    def depth(self, x: np.ndarray, y: np.ndarray) -> np.ndarray: ...


class Sensor(Protocol):
    """One sensor instance on one vehicle (draws from its own random stream)."""

    cfg: Any
    product: str
    """Product kind its measurements feed (``mapping.products.PRODUCTS``)."""

    @property
    def rate_hz(self) -> float: ...

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> Any:
        """One measurement from the true ``pose`` [x, y, yaw] at ``vehicle_depth_m``."""
        ...

    # Optional: ``measure_many(poses (P, 3), vehicle_depths_m (P,)) -> list`` gives the P
    # measurements ``measure`` would give one after another (same values and random
    # draws); the engine then senses blocks of measurements at once (the MBES casts a
    # block's rays together).


SensorFactory = Callable[[Any, World, np.random.Generator], Sensor]

SENSORS: Registry[SensorFactory] = Registry("sensor")
"""Sensor kinds: ``SENSORS.get(kind)(cfg, world, rng) -> Sensor``; ``SENSORS.config(kind)``
is the kind's parameter model."""

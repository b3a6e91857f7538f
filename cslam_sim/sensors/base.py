"""The sensor plug-in family: the ``World`` and ``Sensor`` protocols and the ``SENSORS``
registry.

A sensor is carried by a vehicle (``vehicles[].sensors[]``), measures at its own rate from
the vehicle's **true** pose against the ``World``, and says which product kinds its
measurements feed (``products``: ``("bathy",)`` for the MBES; a side-scan feeds its
landmarks and, on board, its waterfalls). Measurements are in the vehicle frame and carry
what the sonar itself would record — ranges, angles, intensities — never which object was
hit: that stays with the truth side table. Projecting them with the DR pose is the
product's job, which is what puts navigation error into maps.

Adding a sensor kind: a module with its parameter model (a ``PluginConfig`` whose ``kind``
is a ``Literal`` and whose class attribute ``products`` names the product kinds it feeds)
and a factory ``(cfg, world, rng) -> Sensor``, registered with
``@SENSORS.register("kind", config=Model)``; see docs/architecture.md for the recipe.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np

from cslam_sim.core.registry import Registry

if TYPE_CHECKING:
    from cslam_sim.world.raycast import RayHits

M = TypeVar("M", covariant=True)
"""A sensor's measurement type."""

MbesPing = np.ndarray
"""One MBES ping: (K, 3) vehicle-frame points ``[x_fwd, y_port, depth]`` (m, depth
positive down, absolute) of the K beams that returned."""


@runtime_checkable
class World(Protocol):
    """What a sensor may ask of the true world (a ``Terrain`` is one)."""

    def depth(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """True depth under points: the seabed, or an object's or wall's top (m, down)."""
        ...

    def seabed_depth(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Depth of the bare seabed (no objects or walls)."""
        ...

    def cast_rays(self, origins: np.ndarray, directions: np.ndarray, max_range_m: float | np.ndarray,
                  *, step_m: float | None = None, refine_steps: int = 8) -> RayHits:
        """The shared ray query: first hit of each ray on the seabed, objects and walls,
        with incidence and backscatter (``cslam_sim.world.raycast``)."""
        ...

    @property
    def has_objects(self) -> bool:
        """Whether objects or walls stand on the seabed."""
        ...

    def object_range(self, origins_depth: np.ndarray, dirs_depth: np.ndarray, t_max: np.ndarray) -> np.ndarray:
        """Range along each ray (``[x, y, depth]`` axes) to the first object or wall (+inf)."""
        ...

    def backscatter(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Reflectivity 0..1 of the top surface at points (along a profile, say)."""
        ...


class Sensor(Protocol, Generic[M]):
    """One sensor instance on one vehicle (draws from its own random stream)."""

    cfg: Any
    """Its parameter model (whose class attribute ``products`` names what it feeds)."""

    @property
    def rate_hz(self) -> float: ...

    def measure(self, pose: np.ndarray, vehicle_depth_m: float) -> M:
        """One measurement from the true ``pose`` [x, y, yaw] at ``vehicle_depth_m``."""
        ...

    # Optional: ``measure_many(poses (P, 3), vehicle_depths_m (P,)) -> list[M]`` gives the P
    # measurements ``measure`` would give one after another (same values and random
    # draws); the engine then senses blocks of measurements at once (the MBES casts a
    # block's rays together), of the sensor's ``measure_block`` measurements if it has
    # that attribute (else the engine's ``MEASURE_BLOCK``).


def sensor_products(cfg: Any) -> tuple[str, ...]:
    """The product kinds a sensor's measurements feed, from its parameter model's class
    attribute ``products`` (or a single ``product``), unless the parameters choose among
    kinds themselves (a ``product_kinds()`` method)."""
    choose = getattr(cfg, "product_kinds", None)
    if callable(choose):
        return tuple(choose())
    kinds = getattr(type(cfg), "products", None)
    if kinds is None:
        kinds = (type(cfg).product,)
    return tuple(kinds)


SensorFactory = Callable[[Any, World, np.random.Generator], Sensor]

SENSORS: Registry[SensorFactory] = Registry("sensor")
"""Sensor kinds: ``SENSORS.get(kind)(cfg, world, rng) -> Sensor``; ``SENSORS.config(kind)``
is the kind's parameter model."""

"""Sensor parameter models (``vehicles[].sensors[]``), each registered with its kind in
``SENSORS`` (``cslam_sim.sensors.base``)."""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import Field

from cslam_sim.core.plugins import PluginConfig, plugin_field
from cslam_sim.sensors.base import SENSORS


class MbesConfig(PluginConfig):
    """Multibeam echosounder: a fan of beams across track, one ping per interval."""

    kind: Literal["mbes"] = "mbes"
    products: ClassVar[tuple[str, ...]] = ("bathy",)
    """The product kinds its pings build (``mapping.products.PRODUCTS``)."""
    ping_rate_hz: float = Field(1.0, gt=0, le=50, description="Ping rate (Hz).")
    beams: int = Field(256, ge=2, le=4096, description="Number of beams per ping.")
    swath_deg: float = Field(120.0, gt=0, lt=180, description="Full across-track swath angle (deg).")
    range_noise_frac: float = Field(
        0.002, ge=0, description="Range noise standard deviation as a fraction of the range."
    )
    max_range_m: float = Field(400.0, gt=0, description="Maximum slant range (m); farther returns are lost.")
    dropout_prob: float = Field(0.02, ge=0, le=1, description="Probability that a beam gives no return.")


SensorConfig = plugin_field(SENSORS)
"""One ``vehicles[].sensors[]`` entry: ``kind`` plus that sensor kind's parameters."""


def default_sensors() -> list[MbesConfig]:
    return [MbesConfig()]

"""Sensors as plug-ins (``SENSORS`` registry): the multibeam echosounder and the
mechanical scanning sonar; side-scan registers the same way. Importing this package
registers every built-in kind."""

from cslam_sim.sensors import mbes  # noqa: F401  (registers "mbes")
from cslam_sim.sensors import mss  # noqa: F401  (registers "mss")
from cslam_sim.sensors.base import SENSORS, Sensor

__all__ = ["SENSORS", "Sensor"]

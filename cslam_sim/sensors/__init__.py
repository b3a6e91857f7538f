"""Sensors as plug-ins (``SENSORS`` registry): the multibeam echosounder, the mechanical
scanning sonar and the side-scan sonar. Importing this package registers every built-in
kind."""

from cslam_sim.sensors import mbes  # noqa: F401  (registers "mbes")
from cslam_sim.sensors import mss  # noqa: F401  (registers "mss")
from cslam_sim.sensors import sidescan  # noqa: F401  (registers "sidescan")
from cslam_sim.sensors.base import SENSORS, Sensor

__all__ = ["SENSORS", "Sensor"]

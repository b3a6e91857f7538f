"""Each product kind's scoring and run-folder files (``PRODUCT_RUNS``). Importing this
package registers every built-in kind's (``bathy``; ``landmarks`` and ``waterfall``; ``mss_scan``; ``mss_onboard``)."""

from cslam_sim.experiments.run.products import bathy  # noqa: F401  (registers "bathy")
from cslam_sim.experiments.run.products import mss_onboard  # noqa: F401  (registers "mss_onboard")
from cslam_sim.experiments.run.products import mss_scan  # noqa: F401  (registers "mss_scan")
from cslam_sim.experiments.run.products import sidescan  # noqa: F401  (registers "landmarks", "waterfall")
from cslam_sim.experiments.run.products.base import (
    PRODUCT_RUNS,
    ProductRun,
    ProductScore,
    ScoringInput,
)

__all__ = ["PRODUCT_RUNS", "ProductRun", "ProductScore", "ScoringInput"]

"""SLAM stages of the server vehicle: loop closure, registration and the robust pose-graph
back-end (ID(O) paper section VII, TTT CSLAM: terrain gradient features, TEASER++-style
registration, GNC-TLS back-end).

Importing this package registers the built-in front-end kinds (``slam/loop_closure.py``)
and the ``mss_scan`` and ``mss_onboard`` product kinds, whose ingests register scans
(``slam/mss_scan.py``, ``slam/mss_onboard.py``).
"""

from cslam_sim.slam import (
    loop_closure,  # noqa: F401  (registers the front-end kinds)
    mss_onboard,  # noqa: F401  (registers the "mss_onboard" product kind)
    mss_scan,  # noqa: F401  (registers the "mss_scan" product kind)
)

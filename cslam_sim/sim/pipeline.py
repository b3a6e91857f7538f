"""The pipeline attached to a mission: clients, network and server, or none.

``attach_pipeline(mission)`` subscribes the pipeline to the mission's product events
before it runs; after the run the experiment code asks it for its estimates, its network
trace and its costs through the small ``Pipeline`` interface below (truth-scored reports
are built in ``experiments/`` from the server's records). ``DrOnlyPipeline`` is the
reference with no network and no server: the estimate is dead reckoning.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from cslam_sim.mapping.store import SubmapStore
from cslam_sim.sim.engine import Mission
from cslam_sim.slam.server import ClosureHook, Server

NO_PACKETS = {"offered": 0, "delivered": 0, "lost": 0, "bytes_delivered": 0, "latency_s": None,
              "frames_sent": 0, "frames_delivered": 0, "energy_j": 0.0, "undecodable": 0}


class Pipeline(Protocol):
    servers: dict[str, Server]
    """Fusing vehicle -> its server (empty without a pipeline)."""

    def finalize(self) -> None: ...
    def anchor_estimates(self) -> dict[tuple[str, int], np.ndarray]: ...
    def trajectory_estimates(self, owner: str | None = None) -> dict[str, np.ndarray]: ...
    def packet_rows(self) -> list[dict]: ...
    def packet_metrics(self) -> dict: ...
    def ping_extra_wall(self) -> dict[str, np.ndarray]: ...
    def stage_wall_s(self) -> dict[str, float]: ...


class DrOnlyPipeline:
    """No network, no server: the estimate is DR (``_est`` columns stay empty)."""

    def __init__(self, mission: Mission) -> None:
        self.mission = mission
        self.servers: dict[str, Server] = {}

    def finalize(self) -> None:
        return None

    def anchor_estimates(self) -> dict[tuple[str, int], np.ndarray]:
        return {}

    def trajectory_estimates(self, owner: str | None = None) -> dict[str, np.ndarray]:
        return {}

    def packet_rows(self) -> list[dict]:
        return []

    def packet_metrics(self) -> dict:
        return dict(NO_PACKETS)

    def ping_extra_wall(self) -> dict[str, np.ndarray]:
        return {}

    def stage_wall_s(self) -> dict[str, float]:
        return {}


def attach_pipeline(mission: Mission, dr_only: bool = False,
                    closure_hook_for: Callable[[str], ClosureHook | None] | None = None,
                    store: SubmapStore | None = None) -> Pipeline:
    """The pipeline the scenario asks for, subscribed to the mission's events
    (``dr_only``: the reference without network and server; ``store``: where the server
    keeps its submaps, in memory by default)."""
    if dr_only:
        return DrOnlyPipeline(mission)
    from cslam_sim.sim.agents import CslamPipeline

    return CslamPipeline(mission, closure_hook_for, store)

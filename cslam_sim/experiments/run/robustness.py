"""False loop closures injected before the back-end: the robustness experiment hook.

With ``server.false_loop_closures = p`` every accepted loop closure draws, from the
server's own stream ``server/<owner>/false_loop_closures``, whether it is corrupted
(probability ``p``); a corrupted one either gets a random relative pose (``replace``:
uniform offset within ±``false_offset_m`` on x and y, any yaw) or is dropped (``drop``: the
oracle a robust back-end can at best reach). The draws are the same per accepted closure
in both modes, so the two pick the same closures while their graphs agree.

This is an experiment on the server, not part of it: the server only offers the hook
(``Server(closure_hook=...)``).
"""

from __future__ import annotations

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.rng import RngStreams
from cslam_sim.slam.config import ServerConfig
from cslam_sim.slam.loop_closure import Attempt


class FalseClosures:
    """The ``closure_hook`` of one server: corrupts a share of its accepted closures."""

    def __init__(self, cfg: ServerConfig, rng: np.random.Generator) -> None:
        self.cfg = cfg
        self.rng = rng
        self.injected = 0
        """How many accepted closures were corrupted (replaced or dropped)."""

    def __call__(self, attempt: Attempt, z: np.ndarray) -> np.ndarray:
        rng = self.rng
        u, off, yaw = rng.random(), rng.uniform(-1.0, 1.0, 2) * self.cfg.false_offset_m, rng.uniform(-np.pi, np.pi)
        if u >= self.cfg.false_loop_closures:
            return z
        self.injected += 1
        if self.cfg.false_mode == "drop":
            attempt.accepted = False
            attempt.reason = "dropped (robustness oracle)"
            return z
        return np.array([z[0] + off[0], z[1] + off[1], float(se2.wrap_angle(yaw))])


def false_closure_hook(cfg: ServerConfig, streams: RngStreams, owner: str) -> FalseClosures | None:
    """The hook for the server run by ``owner`` (``None`` when nothing is injected)."""
    if cfg.false_loop_closures <= 0:
        return None
    return FalseClosures(cfg, streams.get(f"server/{owner}/false_loop_closures"))

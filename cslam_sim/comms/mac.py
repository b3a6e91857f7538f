"""Medium access: ``csma`` (default), ``aloha``, ``tdma`` (docs/comms.md#modem-and-mac).

- ``aloha``: transmit as soon as the head-of-queue frame is ready (the modem is serial, so
  a node never transmits two frames at once; receptions in progress are not protected).
- ``csma``: carrier sense as in UnetStack's CSMA: if any detected frame is arriving at the
  node, wait until it ends plus a uniform random backoff in [backoff_min_s, backoff_max_s]
  and sense again; after ``max_attempts`` busy senses transmit anyway.
- ``tdma``: one slot per node in the order of the node list; slot = longest frame time
  (data or control) + guard, guard >= max propagation delay (max_range_m / c by default),
  so frames of different slots never overlap at any receiver within that range. A node
  starts at most one frame per slot, at the slot start.
Random backoffs draw from ``comms/mac/<node>``.
"""

from __future__ import annotations

import math
from collections.abc import Generator
from typing import TYPE_CHECKING, Any

from cslam_sim.comms.base import MACS, RngFactory
from cslam_sim.comms.config import AlohaConfig, CsmaConfig, ModemConfig, TdmaConfig
from cslam_sim.comms.modem import frame_airtime_s

if TYPE_CHECKING:
    from cslam_sim.comms.modem import Modem


def _longest_frame_s(modem_cfg: ModemConfig) -> float:
    """Airtime of the largest data or control frame (s)."""
    return max(
        frame_airtime_s(modem_cfg.max_frame_bytes - modem_cfg.header_bytes, modem_cfg),
        frame_airtime_s(modem_cfg.control.max_frame_bytes - modem_cfg.control.header_bytes, modem_cfg.control),
    )


@MACS.register("aloha", config=AlohaConfig)
class AlohaMac:
    kind = "aloha"

    def __init__(self, cfg: AlohaConfig, node: str, nodes: list[str], modem_cfg: ModemConfig,
                 sound_speed_mps: float, rng: RngFactory) -> None:
        self.cfg = cfg

    def access(self, modem: Modem) -> Generator[Any, Any, None]:
        return
        yield  # a generator that never waits

    def max_access_delay_s(self) -> float:
        return 0.0


@MACS.register("csma", config=CsmaConfig)
class CsmaMac:
    kind = "csma"

    def __init__(self, cfg: CsmaConfig, node: str, nodes: list[str], modem_cfg: ModemConfig,
                 sound_speed_mps: float, rng: RngFactory) -> None:
        self.cfg = cfg
        self._rng = rng(f"comms/mac/{node}")
        self.busy_senses = 0
        self._longest_frame_s = _longest_frame_s(modem_cfg)

    def access(self, modem: Modem) -> Generator[Any, Any, None]:
        env = modem.env
        head = modem.queue[0] if modem.queue else None
        if head is not None and head.kind == "data" and self.cfg.initial_backoff_max_s > 0:
            yield env.timeout(float(self._rng.uniform(0.0, self.cfg.initial_backoff_max_s)))
        for _ in range(self.cfg.max_attempts):
            busy_end = modem.medium.busy_until(modem.name)
            if busy_end <= env.now:
                return
            self.busy_senses += 1
            backoff = float(self._rng.uniform(self.cfg.backoff_min_s, self.cfg.backoff_max_s))
            yield env.timeout(busy_end - env.now + backoff)

    def max_access_delay_s(self) -> float:
        """One sensed frame to wait out plus the largest backoff (typical, not worst case)."""
        return self._longest_frame_s + self.cfg.backoff_max_s


@MACS.register("tdma", config=TdmaConfig)
class TdmaMac:
    kind = "tdma"

    def __init__(self, cfg: TdmaConfig, node: str, nodes: list[str], modem_cfg: ModemConfig,
                 sound_speed_mps: float, rng: RngFactory) -> None:
        self.cfg = cfg
        guard = cfg.guard_s
        if guard is None:
            guard = 0.0 if math.isinf(sound_speed_mps) else cfg.max_range_m / sound_speed_mps
        self.guard_s = guard
        self.slot_s = _longest_frame_s(modem_cfg) + guard
        self.n_slots = len(nodes)
        self.offset_s = nodes.index(node) * self.slot_s
        self.cycle_s = self.n_slots * self.slot_s
        self._last_slot = -1

    def next_slot(self, t_s: float) -> tuple[int, float]:
        """(index, start time) of the first own slot starting at or after t_s."""
        k = max(0, math.ceil((t_s - self.offset_s) / self.cycle_s - 1e-12))
        if k <= self._last_slot:
            k = self._last_slot + 1
        return k, self.offset_s + k * self.cycle_s

    def access(self, modem: Modem) -> Generator[Any, Any, None]:
        env = modem.env
        k, start = self.next_slot(env.now)
        if start > env.now:
            yield env.timeout(start - env.now)
        self._last_slot = k

    def max_access_delay_s(self) -> float:
        return self.cycle_s

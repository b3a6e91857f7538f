"""Medium access: ``csma`` (default), ``aloha``, ``tdma`` (docs/comms.md#modem-and-mac).

- ``aloha``: transmit as soon as the head-of-queue frame is ready (the modem is serial, so
  a node never transmits two frames at once; receptions in progress are not protected).
- ``csma``: carrier sense as in UnetStack's CSMA: if any detected frame is arriving at the
  node, wait until it ends plus a uniform random backoff in [backoff_min_s, backoff_max_s]
  and sense again; after ``max_attempts`` busy senses transmit anyway.
- ``tdma``: a fixed cycle of slots, each = the longest frame time its owner may send + guard,
  guard >= max propagation delay (max_range_m / c by default), so frames of different slots
  never overlap at any receiver within that range. ``slots: all`` gives every node a data
  slot (longest data or control frame) in node order; an explicit list (what ``slots: auto``
  resolves to from a scenario: ``cslam_sim.scenario``) gives slots only to the nodes that
  send, a control slot (longest control frame) to a node that only acknowledges. A node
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
from cslam_sim.errors import ConfigError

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


def _control_frame_s(modem_cfg: ModemConfig) -> float:
    """Airtime of the largest control frame (s)."""
    c = modem_cfg.control
    return frame_airtime_s(c.max_frame_bytes - c.header_bytes, c)


def tdma_guard_s(cfg: TdmaConfig, sound_speed_mps: float) -> float:
    """The guard time of every slot (s): ``guard_s``, else ``max_range_m`` / c."""
    if cfg.guard_s is not None:
        return cfg.guard_s
    if cfg.max_range_m == "auto":
        raise ConfigError("comms.mac.max_range_m", "auto is resolved from a scenario (load_scenario); "
                          "give a distance in metres or guard_s when building a network directly")
    return 0.0 if math.isinf(sound_speed_mps) else cfg.max_range_m / sound_speed_mps


def tdma_schedule(cfg: TdmaConfig, nodes: list[str], modem_cfg: ModemConfig,
                  sound_speed_mps: float) -> list[tuple[str, str, float, float]]:
    """The cycle as ``(node, frames, frame_s, guard_s)`` per slot, in order: ``frames`` is
    ``data`` or ``control``, ``frame_s`` the longest frame the slot holds (s)."""
    guard = tdma_guard_s(cfg, sound_speed_mps)
    if cfg.slots == "auto":
        raise ConfigError("comms.mac.slots", "auto is resolved from a scenario (load_scenario); give "
                          "all or a list of slots when building a network directly")
    slots = [(n, "data") for n in nodes] if cfg.slots == "all" else [(s.node, s.frames) for s in cfg.slots]
    longest, control = _longest_frame_s(modem_cfg), _control_frame_s(modem_cfg)
    out = []
    for k, (node, frames) in enumerate(slots):
        if node not in nodes:
            raise ConfigError(f"comms.mac.slots.{k}.node", f"{node!r} is not one of the nodes {nodes}")
        out.append((node, frames, longest if frames == "data" else control, guard))
    return out


@MACS.register("tdma", config=TdmaConfig)
class TdmaMac:
    kind = "tdma"

    def __init__(self, cfg: TdmaConfig, node: str, nodes: list[str], modem_cfg: ModemConfig,
                 sound_speed_mps: float, rng: RngFactory) -> None:
        self.cfg = cfg
        self.node = node
        self.guard_s = tdma_guard_s(cfg, sound_speed_mps)
        if cfg.slots == "all":
            # one data slot per node (kept in this form so that its times stay bit for bit)
            self.slot_s = _longest_frame_s(modem_cfg) + self.guard_s
            self.n_slots = len(nodes)
            self.offset_s: float | None = nodes.index(node) * self.slot_s
            self.cycle_s = self.n_slots * self.slot_s
            self.frames: str | None = "data"
        else:
            schedule = tdma_schedule(cfg, nodes, modem_cfg, sound_speed_mps)
            lengths = [frame_s + guard_s for _, _, frame_s, guard_s in schedule]
            self.n_slots = len(schedule)
            self.cycle_s = math.fsum(lengths)
            own = [k for k, (n, _, _, _) in enumerate(schedule) if n == node]
            self.offset_s = math.fsum(lengths[: own[0]]) if own else None
            self.slot_s = lengths[own[0]] if own else 0.0
            self.frames = schedule[own[0]][1] if own else None
        self._last_slot = -1

    def next_slot(self, t_s: float) -> tuple[int, float]:
        """(index, start time) of the first own slot starting at or after t_s."""
        assert self.offset_s is not None
        k = max(0, math.ceil((t_s - self.offset_s) / self.cycle_s - 1e-12))
        if k <= self._last_slot:
            k = self._last_slot + 1
        return k, self.offset_s + k * self.cycle_s

    def access(self, modem: Modem) -> Generator[Any, Any, None]:
        env = modem.env
        head = modem.queue[0].kind if modem.queue else None
        if self.offset_s is None or (self.frames == "control" and head == "data"):
            # a scenario's slot list is checked when it is loaded; this guards a hand-built network
            raise RuntimeError(f"comms.mac.slots: node {self.node!r} has a {head} frame to send but the "
                               "TDMA cycle gives it no slot for one")
        k, start = self.next_slot(env.now)
        if start > env.now:
            yield env.timeout(start - env.now)
        self._last_slot = k

    def max_access_delay_s(self) -> float:
        return self.cycle_s

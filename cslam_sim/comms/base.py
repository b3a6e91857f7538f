"""Plug-in interfaces of the acoustic network and their registries.

- ``ChannelModel`` (registry ``CHANNELS``, keyed by ``comms.channel.kind``): decides, when
  a frame leaves a transmitter, what each other node can make of it (its fate, whether it
  is sensed, whether it interferes, its received power); SINR-based models also resolve
  the reception at its end from the overlapping frames.
- ``MacProtocol`` (registry ``MACS``, keyed by ``comms.mac.kind``): a SimPy sub-process
  the modem runs before each transmission (carrier sense, slot wait, nothing).
- sound speed (registry ``SOUND_SPEEDS``, keyed by ``comms.channel.sound_speed.kind``): a
  function of its parameters giving the speed (m/s).

Each kind registers with its parameter model (``config=``, in ``config.py``), which the
scenario's ``comms:`` section validates through the registry.

See ``network.py`` for how the medium uses them.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Any, NamedTuple, Protocol

import numpy as np

from cslam_sim.core.registry import Registry

RngFactory = Callable[[str], np.random.Generator]


class Link(NamedTuple):
    """What a receiver can make of one frame, drawn when the frame leaves the transmitter."""

    fate: str
    """``ok``, ``loss`` (random channel loss) or ``out_of_range``."""
    sensed: bool
    """Detected by the receiver (carrier sense busy, receive energy)."""
    interferes: bool
    """Can corrupt other frames overlapping it at this receiver."""
    power: float
    """Received power (linear, SINR models only; 0 otherwise)."""


class ChannelModel(Protocol):
    kind: str
    sound_speed_mps: float
    uses_sinr: bool
    """True if receptions are resolved by ``resolve`` (SINR), False for collision flags."""

    def link(self, src: str, dst: str, range_m: float, t_s: float) -> Link:
        """Draw the fate of a frame from ``src`` heard at ``dst`` at ``range_m``."""
        ...

    def resolve(self, arrival: Any, wire: bytes) -> tuple[str, bytes]:
        """SINR models: (cause, bytes as received) at the end of ``arrival`` (a
        ``medium.Arrival``)."""
        ...


class MacProtocol(Protocol):
    kind: str

    def access(self, modem: Any) -> Generator[Any, Any, None]:
        """Yield SimPy events until ``modem`` (a ``modem.Modem``) may start its head-of-queue
        frame now."""
        ...

    def max_access_delay_s(self) -> float:
        """Upper bound of the channel-access wait (used for ARQ ACK timeouts)."""
        ...


class MediumPort(Protocol):
    """What a modem needs of the shared medium (``medium.Medium``): this interface lets
    the modem and the medium depend on ``base`` instead of on each other."""

    def transmit(self, src: str, frame: Any) -> None: ...

    def record_queue_drop(self, frame: Any) -> None: ...

    def busy_until(self, node: str) -> float: ...


CHANNELS: Registry[Callable[..., ChannelModel]] = Registry("channel")
MACS: Registry[Callable[..., MacProtocol]] = Registry("mac")
SOUND_SPEEDS: Registry[Callable[..., float]] = Registry("sound speed")

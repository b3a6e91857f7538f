"""Half-duplex acoustic modem: framing with CRC-32, a bounded transmit queue, one SimPy
process per modem that asks its MAC for the channel and transmits frame by frame.

Frame time = preamble + 8 (header + payload) / rate (docs/comms.md#modem-and-mac; UnetStack
HalfDuplexModem style with the paper's 200 bps). Data and control frames have their own
rate, preamble, header and maximum size. On air a frame is real bytes: a header of
``header_bytes`` (src id, dst id, type, flags, zero padding, then the CRC-32 of the rest of
the header and the payload, ``zlib.crc32``) followed by the payload. The receiver checks
the CRC and never passes a corrupted frame up. Half-duplex itself (no reception while
transmitting) is enforced by the medium, which knows every modem's transmit interval.
"""

from __future__ import annotations

import struct
import zlib
from collections import deque
from collections.abc import Callable, Generator
import simpy

from cslam_sim.comms.base import MacProtocol, MediumPort
from cslam_sim.comms.config import FrameTypeConfig, ModemConfig

BROADCAST_ID = 255
FRAME_TYPES = {"data": 0, "control": 1}
_PRE = struct.Struct(">BBBB")


def frame_airtime_s(payload_bytes: int, modem_cfg: FrameTypeConfig) -> float:
    """Time on air of a frame carrying ``payload_bytes`` after the modem header (s)."""
    return modem_cfg.preamble_s + 8.0 * (modem_cfg.header_bytes + payload_bytes) / modem_cfg.data_rate_bps


def build_frame(src_id: int, dst_id: int, kind: str, payload: bytes, header_bytes: int) -> bytes:
    """Header (ids, type, padding, CRC-32) + payload, as on air."""
    pre = _PRE.pack(src_id, dst_id, FRAME_TYPES[kind], 0) + bytes(header_bytes - 8)
    crc = zlib.crc32(payload, zlib.crc32(pre))
    return pre + crc.to_bytes(4, "big") + payload


def check_frame(wire: bytes, header_bytes: int) -> bytes | None:
    """The payload of ``wire`` if its CRC-32 matches, else None."""
    if len(wire) < header_bytes:
        return None
    pre, payload = wire[: header_bytes - 4], wire[header_bytes:]
    if zlib.crc32(payload, zlib.crc32(pre)) != int.from_bytes(wire[header_bytes - 4 : header_bytes], "big"):
        return None
    return payload


class OutFrame:
    """A frame waiting for (or on) the air."""

    __slots__ = ("airtime_s", "dst", "frame_idx", "kind", "msg_id", "on_done", "rank", "receivers", "src", "t_enq_s",
                 "wire")

    def __init__(
        self,
        src: str,
        dst: str | None,
        receivers: tuple[str, ...],
        msg_id: int,
        frame_idx: int,
        kind: str,
        wire: bytes,
        airtime_s: float,
        t_enq_s: float,
        on_done: Callable[[bool], None] | None = None,
        rank: int = 0,
    ) -> None:
        self.src = src
        self.dst = dst
        self.receivers = receivers
        self.msg_id = msg_id
        self.frame_idx = frame_idx
        self.kind = kind
        self.wire = wire
        self.airtime_s = airtime_s
        self.t_enq_s = t_enq_s
        self.on_done = on_done
        """Called with True once transmitted, False if dropped from the queue."""
        self.rank = rank
        """Its message's priority: queued ahead of data frames of a lower rank."""


class Modem:
    """One node's half-duplex modem and its transmit process."""

    def __init__(
        self,
        env: simpy.Environment,
        name: str,
        node_id: int,
        cfg: ModemConfig,
        medium: MediumPort,
        mac: MacProtocol,
    ) -> None:
        self.env = env
        self.name = name
        self.node_id = node_id
        self.cfg = cfg
        self.medium = medium
        self.mac = mac
        self.queue: deque[OutFrame] = deque()
        self._wake: simpy.Event | None = None
        self.tx_time_s = 0.0
        self.frames_sent = 0
        self.queue_delay_sum_s = 0.0
        self.queue_drops = 0
        self.process = env.process(self.transmit_loop())

    def frame_cfg(self, kind: str) -> FrameTypeConfig:
        return self.cfg.control if kind == "control" else self.cfg

    def enqueue(self, frame: OutFrame, priority: bool = False) -> bool:
        """Queue ``frame`` (control frames may jump the queue; a data frame of a higher
        ``rank`` goes ahead of the data of a lower one). False if it was dropped."""
        if len(self.queue) >= self.cfg.queue_limit_frames:
            if self.cfg.drop_policy == "drop_tail":
                self._drop(frame)
                return False
            self._drop(self.queue.popleft())
        if priority:
            self.queue.appendleft(frame)
        elif frame.rank > 0:  # behind control frames and data of its rank or higher
            at = next((i for i, f in enumerate(self.queue) if f.kind != "control" and f.rank < frame.rank),
                      len(self.queue))
            self.queue.insert(at, frame)
        else:
            self.queue.append(frame)
        if self._wake is not None and not self._wake.triggered:
            self._wake.succeed()
        return True

    def _drop(self, frame: OutFrame) -> None:
        self.queue_drops += 1
        self.medium.record_queue_drop(frame)
        if frame.on_done is not None:
            frame.on_done(False)

    def transmit_loop(self) -> Generator[simpy.Event, object, None]:
        """Wait for frames, get the channel from the MAC, transmit one frame at a time."""
        env = self.env
        while True:
            if not self.queue:
                self._wake = env.event()
                yield self._wake
                self._wake = None
                continue
            yield from self.mac.access(self)
            if not self.queue:
                continue
            frame = self.queue.popleft()
            self.queue_delay_sum_s += env.now - frame.t_enq_s
            self.tx_time_s += frame.airtime_s
            self.frames_sent += 1
            self.medium.transmit(self.name, frame)
            yield env.timeout(frame.airtime_s)
            if frame.on_done is not None:
                frame.on_done(True)

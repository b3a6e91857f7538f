"""The acoustic network the simulator talks to: ``Network.send`` / ``subscribe``.

Wires channel (``channel.py``, ``channel_snr.py``), medium (``medium.py``), one modem and
one MAC per node (``modem.py``, ``mac.py``) and the link layer (``link.py``) inside the
caller's SimPy environment; records ``packets.csv`` rows (``trace.py``) and the
``metrics.json`` ``packets`` summary (docs/outputs.md).

Messages: ``offered`` counts (message, intended receiver) pairs (one per unicast, one per
other node for a broadcast); ``delivered`` the pairs rebuilt whole at the receiver;
``lost = offered - delivered`` (messages still queued or in flight at the summary count
as lost and also appear as ``in_flight``). ``comms.map_loss`` drops droppable messages
before the link layer, one uniform per droppable message from ``comms/map_loss`` in
offer order, so the same submap sequence loses the same submaps whatever the codec.
The ``ideal`` channel bypasses modem and medium: one frame per message, delivered at the
sending time through a zero-delay SimPy event (in send order).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass

import simpy

# Import plug-in modules so that they register themselves.
from cslam_sim.comms import channel as _channel  # noqa: F401
from cslam_sim.comms import channel_snr as _channel_snr  # noqa: F401
from cslam_sim.comms import mac as _mac  # noqa: F401
from cslam_sim.comms.base import CHANNELS, MACS, MacProtocol, RngFactory
from cslam_sim.comms.config import CommsConfig
from cslam_sim.comms.energy import modem_energy_j, union_length_s
from cslam_sim.comms.link import (
    FLAG_ACK,
    FLAG_ACK_REQUEST,
    FLAG_ARQ,
    FLAG_ERASURE,
    LINK_HEADER_BYTES,
    MAX_FRAGMENTS,
    MAX_MESSAGE_BYTES,
    Reassembler,
    ack_bitmap,
    fragment,
    pack_header,
    parity_count,
    parse_bitmap,
    unpack_header,
)
from cslam_sim.comms.medium import Medium, PositionFn
from cslam_sim.comms.modem import BROADCAST_ID, Modem, OutFrame, build_frame, frame_airtime_s
from cslam_sim.comms.trace import PacketTrace
from cslam_sim.errors import ConfigError
from cslam_sim.io.tables import write_packets_csv


@dataclass(frozen=True)
class Delivery:
    """A whole message rebuilt at ``dst`` (the receiving node, also for broadcasts)."""

    msg_id: int
    src: str
    dst: str
    payload: bytes
    t_sent_s: float
    t_delivered_s: float
    broadcast: bool = False


@dataclass
class _Message:
    msg_id: int
    src: str
    dst: str | None
    payload: bytes
    kind: str
    t_sent_s: float
    receivers: tuple[str, ...]
    seq: int
    delivered_to: set[str]
    tag: tuple[str, int] | None = None
    """What the message carries, for ``packets.csv`` only: ``(product kind, index)``."""
    map_dropped: bool = False
    """Dropped by ``comms.map_loss`` before the link layer (a ``map_loss`` row per receiver)."""
    priority: int = 0
    """Messages of a higher priority leave the sender's queue first (``send``)."""
    overtaken: int = 0
    """Under ARQ, how many messages of a higher priority have gone ahead of it so far."""


class _ArqState:
    def __init__(self, env: simpy.Environment) -> None:
        self.acked: set[int] = set()
        self.event = env.event()
        self.acks_sent = 0


class Network:
    """Half-duplex acoustic modems over a shared channel, inside ``env``."""

    def __init__(self, env: simpy.Environment, cfg: CommsConfig, nodes: list[str],
                 position_fn: PositionFn, rng: RngFactory) -> None:
        if len(set(nodes)) != len(nodes) or not nodes:
            raise ConfigError("vehicles", "node names must be unique and non-empty")
        if len(nodes) >= BROADCAST_ID:
            raise ConfigError("vehicles", f"at most {BROADCAST_ID - 1} nodes, got {len(nodes)}")
        self.env, self.cfg, self.nodes = env, cfg, list(nodes)
        self.ids = {n: i for i, n in enumerate(nodes)}
        self.position_fn = position_fn
        self.trace = PacketTrace()
        self.channel = CHANNELS.get(cfg.channel.kind)(cfg.channel, self.nodes, rng)
        if hasattr(self.channel, "frame_rates_bps"):
            self.channel.frame_rates_bps = {"data": cfg.modem.data_rate_bps,
                                            "control": cfg.modem.control.data_rate_bps}
        self.ideal = cfg.channel.kind == "ideal"
        self._map_rng = rng("comms/map_loss")
        self.medium = Medium(env, self.channel, self.nodes, position_fn, self.trace,
                             self._header_bytes, self._on_frame)
        self.modems: dict[str, Modem] = {}
        self.macs: dict[str, MacProtocol] = {}
        if not self.ideal:
            for n in self.nodes:
                mac = MACS.get(cfg.mac.kind)(cfg.mac, n, self.nodes, cfg.modem, self.channel.sound_speed_mps, rng)
                self.macs[n] = mac
                self.modems[n] = Modem(env, n, self.ids[n], cfg.modem, self.medium, mac)
        self._chunk = {k: self._frame_cfg(k).max_frame_bytes - self._frame_cfg(k).header_bytes - LINK_HEADER_BYTES
                       for k in ("data", "control")}
        self._reasm = {n: {k: Reassembler(self._chunk[k], cfg.link.reassembly_timeout_s) for k in self._chunk}
                       for n in self.nodes}
        self._subs: dict[str, list[Callable[[Delivery], None]]] = {n: [] for n in self.nodes}
        self._messages: list[_Message] = []
        self._by_seq: dict[tuple[str, int], _Message] = {}
        self._next_seq = {n: 0 for n in self.nodes}
        self._arq_queues = {n: simpy.PriorityStore(env) for n in self.nodes}
        self._arq: dict[tuple[str, int], _ArqState] = {}
        self._arq_procs: dict[str, simpy.Process] = {}
        self.deliveries: list[Delivery] = []
        self.map_dropped = 0
        self.arq_retransmissions = 0
        self.arq_gave_up = 0
        self.send_errors = 0
        self._ideal_frames = 0

    # ------------------------------------------------------------------ helpers
    def _frame_cfg(self, kind: str):
        return self.cfg.modem.control if kind == "control" else self.cfg.modem

    def _header_bytes(self, kind: str) -> int:
        return self._frame_cfg(kind).header_bytes

    def _make_frame(self, msg: _Message, idx: int, n: int, flags: int, body: bytes, frame_idx: int,
                    kind: str | None = None, dst: str | None = None,
                    receivers: tuple[str, ...] | None = None, src: str | None = None,
                    rank: int = 0) -> OutFrame:
        kind = kind or msg.kind
        src = src or msg.src
        dst = msg.dst if dst is None and receivers is None else dst
        receivers = receivers if receivers is not None else msg.receivers
        fc = self._frame_cfg(kind)
        payload = pack_header(msg.seq, idx, n, flags, len(msg.payload)) + body
        wire = build_frame(self.ids[src], BROADCAST_ID if dst is None else self.ids[dst], kind, payload,
                           fc.header_bytes)
        return OutFrame(src, dst, receivers, msg.msg_id, frame_idx, kind, wire,
                        frame_airtime_s(len(payload), fc), self.env.now, rank=rank)

    # ------------------------------------------------------------------ API
    def subscribe(self, node: str, callback: Callable[[Delivery], None]) -> None:
        """Call ``callback(delivery)`` whenever a whole message is rebuilt at ``node``."""
        if node not in self._subs:
            raise KeyError(f"unknown node {node!r}")
        self._subs[node].append(callback)

    def send(self, src: str, dst: str | None, payload: bytes, kind: str = "data",
             droppable_map: bool = False, tag: tuple[str, int] | None = None, priority: int = 0) -> int:
        """Offer a message (``dst`` None = broadcast); returns its id. Never blocks.
        ``tag`` names what it carries — ``(product kind, index)`` — in ``packets.csv``;
        nothing on the channel reads it. ``priority``: the message goes ahead of the
        sender's queued data of a lower priority (its frames in the modem's queue; under
        ARQ, its turn among the messages waiting for the link), behind those of its own
        priority or higher; control frames still come first."""
        if src not in self.ids or (dst is not None and dst not in self.ids) or dst == src:
            raise ValueError(f"bad src/dst {src!r} -> {dst!r}")
        if kind not in ("data", "control"):
            raise ValueError(f"kind must be 'data' or 'control', got {kind!r}")
        self._check_size(len(payload), kind)
        receivers = tuple(n for n in self.nodes if n != src) if dst is None else (dst,)
        seq = self._next_seq[src]
        self._next_seq[src] = (seq + 1) & 0xFFFF
        msg = _Message(len(self._messages), src, dst, bytes(payload), kind, self.env.now, receivers, seq, set(),
                       tag, priority=int(priority))
        self._messages.append(msg)
        if droppable_map:
            u = float(self._map_rng.random())
            if u < self.cfg.map_loss:
                self.map_dropped += 1
                msg.map_dropped = True
                return msg.msg_id
        self._by_seq[(src, seq)] = msg
        for n in receivers:
            self._reasm[n][kind].forget(src, seq)
        if self.ideal:
            self._send_ideal(msg)
        elif self.cfg.link.mode == "arq" and dst is not None:
            # higher priority first, then the order offered
            self._arq_queues[src].put(simpy.PriorityItem((-msg.priority, msg.msg_id), msg))
            if src not in self._arq_procs:
                self._arq_procs[src] = self.env.process(self._arq_sender(src))
        else:
            self._send_frames(msg)
        return msg.msg_id

    def _check_size(self, nbytes: int, kind: str) -> None:
        """ValueError (before any state changes) if the link layer cannot carry the message."""
        k = max(1, math.ceil(nbytes / self._chunk[kind]))
        n = k + parity_count(k, self.cfg.link.extra) if self.cfg.link.mode == "erasure" else k
        if nbytes > MAX_MESSAGE_BYTES or (n > MAX_FRAGMENTS and not self.ideal):
            raise ValueError(f"message of {nbytes} bytes needs {n} fragments; the link layer carries at most "
                             f"{MAX_FRAGMENTS} fragments and {MAX_MESSAGE_BYTES} bytes")

    def _send_frames(self, msg: _Message) -> None:
        mode = "erasure" if self.cfg.link.mode == "erasure" else "none"
        frags, _k = fragment(msg.payload, self._chunk[msg.kind], mode, self.cfg.link.extra)
        flags = FLAG_ERASURE if mode == "erasure" else 0
        modem = self.modems[msg.src]
        for i, body in enumerate(frags):
            modem.enqueue(self._make_frame(msg, i, len(frags), flags, body, i, rank=msg.priority))

    def _send_ideal(self, msg: _Message) -> None:
        t = self.env.now
        nbytes = self._header_bytes(msg.kind) + LINK_HEADER_BYTES + len(msg.payload)
        self._ideal_frames += 1
        for n in msg.receivers:
            self.trace.add(t, t, msg.src, n, msg.msg_id, 0, msg.kind, nbytes,
                           self.medium.range_m(msg.src, n, t), "ok", msg.msg_id)
            ev = self.env.timeout(0.0, (msg, n))
            ev.callbacks.append(lambda e: self._deliver_message(e.value[0], e.value[1]))

    # ------------------------------------------------------------------ ARQ sender
    def _ack_timeout_s(self, src: str, dst: str) -> float:
        if self.cfg.link.ack_timeout_s is not None:
            return self.cfg.link.ack_timeout_s
        c = self.channel.sound_speed_mps
        rtt = 2.0 * self.medium.range_m(src, dst, self.env.now) / c * 1.25
        ack_air = frame_airtime_s(LINK_HEADER_BYTES + 32, self.cfg.modem.control)
        return rtt + ack_air + self.macs[dst].max_access_delay_s() + 2.0

    def _arq_sender(self, src: str):
        env, modem, link = self.env, self.modems[src], self.cfg.link
        while True:
            msg: _Message = (yield self._arq_queues[src].get()).item
            if link.max_overtakes is not None:
                msg = self._fair_turn(self._arq_queues[src], msg, link.max_overtakes)
            frags, _k = fragment(msg.payload, self._chunk[msg.kind], "arq", 0.0)
            n = len(frags)
            state = _ArqState(env)
            self._arq[(src, msg.seq)] = state
            for rnd in range(link.max_retries + 1):
                todo = [i for i in range(n) if i not in state.acked]
                if not todo:
                    break
                if rnd > 0:
                    self.arq_retransmissions += len(todo)
                state.event = env.event()
                sent = env.event()
                left = [len(todo)]

                def on_done(_ok: bool, left: list[int] = left, sent: simpy.Event = sent) -> None:
                    left[0] -= 1
                    if left[0] == 0:
                        sent.succeed()

                for j, i in enumerate(todo):
                    flags = FLAG_ARQ | (FLAG_ACK_REQUEST if j == len(todo) - 1 else 0)
                    fr = self._make_frame(msg, i, n, flags, frags[i], i, rank=msg.priority)
                    fr.on_done = on_done
                    modem.enqueue(fr)
                yield sent
                yield state.event | env.timeout(self._ack_timeout_s(src, msg.dst))  # type: ignore[arg-type]
            if len(state.acked) < n:
                self.arq_gave_up += 1
            del self._arq[(src, msg.seq)]

    @staticmethod
    def _fair_turn(queue: simpy.PriorityStore, msg: _Message, max_overtakes: int) -> _Message:
        """The message whose turn it is on an ARQ link, given ``msg``, the highest-priority
        one just taken from ``queue``: the oldest message it would pass (waiting, offered
        before it, of a lower priority) if that one has been passed ``max_overtakes`` times
        already (``msg`` goes back into the queue); otherwise ``msg``, and every message it
        passes counts one more overtake."""
        passed = [item.item for item in queue.items
                  if item.item.priority < msg.priority and item.item.msg_id < msg.msg_id]
        if not passed:
            return msg
        oldest = min(passed, key=lambda m: m.msg_id)
        if oldest.overtaken < max_overtakes:
            for m in passed:
                m.overtaken += 1
            return msg
        queue.items[:] = [it for it in queue.items if it.item is not oldest]
        queue.items.append(simpy.PriorityItem((-msg.priority, msg.msg_id), msg))
        heapq.heapify(queue.items)
        return oldest

    def _send_ack(self, node: str, msg: _Message, n: int, held: set[int]) -> None:
        st = self._arq.get((msg.src, msg.seq))
        idx = st.acks_sent if st is not None else 0
        if st is not None:
            st.acks_sent += 1
        fr = self._make_frame(msg, 0, n, FLAG_ACK, ack_bitmap(held, n), idx, kind="control",
                              dst=msg.src, receivers=(msg.src,), src=node)
        self.modems[node].enqueue(fr, priority=True)

    # ------------------------------------------------------------------ receive
    def _on_frame(self, node: str, frame: OutFrame, payload: bytes, t_s: float) -> None:
        src = self.nodes[frame.wire[0]]
        seq, idx, n, flags, length = unpack_header(payload)
        msg = self._by_seq.get((src, seq))
        if flags & FLAG_ACK:
            ack_msg = self._by_seq.get((node, seq))
            st = self._arq.get((node, seq))
            if ack_msg is not None and st is not None:
                st.acked |= parse_bitmap(payload[LINK_HEADER_BYTES:], n)
                if not st.event.triggered:
                    st.event.succeed()
            return
        if msg is None:
            return
        kind = "control" if frame.wire[2] == 1 else "data"
        whole, held = self._reasm[node][kind].add(src, seq, idx, n, flags, length,
                                                  payload[LINK_HEADER_BYTES:], t_s)
        if whole is not None:
            self._deliver_message(msg, node, whole)
        if flags & FLAG_ACK_REQUEST:
            self._send_ack(node, msg, n, held)

    def _deliver_message(self, msg: _Message, node: str, payload: bytes | None = None) -> None:
        if node in msg.delivered_to:
            return
        msg.delivered_to.add(node)
        d = Delivery(msg.msg_id, msg.src, node, msg.payload if payload is None else payload,
                     msg.t_sent_s, self.env.now, msg.dst is None)
        self.deliveries.append(d)
        for cb in self._subs[node]:
            cb(d)

    # ------------------------------------------------------------------ outputs
    def packet_rows(self) -> list[dict]:
        """``packets.csv`` rows (docs/outputs.md#packetscsv), deterministic order; a data
        frame names the product and index its message carries."""
        rows = self.trace.rows()
        for r in rows:
            tag = self._messages[r["msg_id"]].tag if r["kind"] == "data" else None
            r["product"], r["index"] = tag if tag is not None else (None, None)
        return self._with_message_rows(rows)

    def _with_message_rows(self, rows: list[dict]) -> list[dict]:
        """``rows`` plus one row per (message, receiver) that never reached the air, so the
        table accounts for every message offered: ``map_loss`` (dropped by
        ``comms.map_loss``, at its offer time) and ``pending`` (no frame with an outcome by now,
        the mission's end: still queued, or on its way). Their ``frame_idx`` is empty and ``bytes`` is the message's payload;
        the frame counts of the summary do not include them."""
        seen = {(r["msg_id"], r["dst"]) for r in rows if r["src"] == self._messages[r["msg_id"]].src}
        extra = []
        for msg in self._messages:
            for n in msg.receivers:
                if not msg.map_dropped and (msg.msg_id, n) in seen:
                    continue
                t = msg.t_sent_s if msg.map_dropped else float(self.env.now)
                product, index = msg.tag if msg.tag is not None else (None, None)
                extra.append({"t_tx_s": t, "t_rx_s": None, "src": msg.src, "dst": n, "msg_id": msg.msg_id,
                              "frame_idx": None, "kind": msg.kind, "bytes": len(msg.payload),
                              "range_m": self.medium.range_m(msg.src, n, t), "delivered": False,
                              "cause": "map_loss" if msg.map_dropped else "pending",
                              "product": product, "index": index})
        if not extra:
            return rows
        return sorted(rows + extra, key=lambda r: r["t_tx_s"])  # stable: frame rows keep their order

    def write_packets_csv(self, path: str) -> None:
        """Write ``packets.csv`` (:func:`cslam_sim.io.tables.write_packets_csv`)."""
        write_packets_csv(path, self.packet_rows())

    @property
    def frames_sent(self) -> int:
        return self._ideal_frames + sum(m.frames_sent for m in self.modems.values())

    @property
    def frame_events(self) -> int:
        """Transmissions plus receptions handled at intended receivers."""
        return self.frames_sent + self.medium.receptions

    def summary(self) -> dict:
        """The ``metrics.json`` ``packets`` object plus extras (:func:`build_summary`)."""
        return build_summary(self)


def _mean(values: list[float]) -> float | None:
    return sum(values) / len(values) if values else None


def build_summary(net: Network) -> dict:
    """The ``packets`` object of ``metrics.json`` (docs/outputs.md) from a finished network.

    Keys: ``offered, delivered, lost, bytes_delivered, latency_s, frames_sent,
    frames_delivered, energy_j``. Extras: per-cause frame counts, ``map_dropped``,
    ``queued_frames`` (still waiting at the summary), ``utilisation`` (share of time at least
    one modem is on air), ``tx_duty`` per node, ``queueing_delay_s`` (mean wait from enqueue
    to transmit start), ``energy_per_delivered_byte_j``, per-node energy split, ARQ counters.
    JSON-safe: undefined means ``null``."""
    t_end = float(net.env.now)
    offered = sum(len(m.receivers) for m in net._messages)
    delivered = len(net.deliveries)
    latencies = [d.t_delivered_s - d.t_sent_s for d in net.deliveries]
    bytes_delivered = sum(len(d.payload) for d in net.deliveries)
    counts = dict(net.trace.cause_counts)
    energy_nodes: dict[str, dict[str, float]] = {}
    sent = 0
    queue_delays = 0.0
    for n, modem in net.modems.items():
        rx_s = union_length_s(net.medium.rx_intervals[n], t_end)
        energy_nodes[n] = modem_energy_j(net.cfg.modem, modem.tx_time_s, rx_s, t_end)
        sent += modem.frames_sent
        queue_delays += modem.queue_delay_sum_s
    energy = sum(e["total_j"] for e in energy_nodes.values())
    util = union_length_s(net.medium.tx_intervals, t_end) / t_end if t_end > 0 and net.modems else None
    return {
        "offered": offered,
        "delivered": delivered,
        "lost": offered - delivered,
        "bytes_delivered": bytes_delivered,
        "latency_s": _mean(latencies),
        "frames_sent": net.frames_sent,
        "frames_delivered": counts["ok"],
        "energy_j": energy,
        # extras
        "messages": len(net._messages),
        "map_dropped": net.map_dropped,
        "queued_frames": sum(len(m.queue) for m in net.modems.values()),
        "latency_max_s": max(latencies) if latencies else None,
        "frame_causes": counts,
        "utilisation": util,
        "tx_duty": {n: (m.tx_time_s / t_end if t_end > 0 else None) for n, m in net.modems.items()},
        "queueing_delay_s": queue_delays / sent if sent else None,
        "queue_drops": sum(m.queue_drops for m in net.modems.values()),
        "energy_per_delivered_byte_j": energy / bytes_delivered if bytes_delivered else None,
        "energy_by_node": energy_nodes,
        "arq_retransmissions": net.arq_retransmissions,
        "arq_gave_up": net.arq_gave_up,
        "sim_time_s": t_end,
    }


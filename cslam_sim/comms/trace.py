"""The frames of ``packets.csv`` (docs/outputs.md#packetscsv): one row per frame per
intended receiver.

Columns ``t_tx_s, t_rx_s, src, dst, msg_id, frame_idx, kind, bytes, range_m, delivered,
cause`` (the network adds ``product, index`` from the message a frame belongs to);
``t_rx_s`` empty when not received; ``delivered`` is ``true``/``false``; causes ``ok, loss,
out_of_range, collision, half_duplex, crc, queue_drop`` (the network adds the message rows
``map_loss`` and ``pending``). Rows are kept as tuples while the
simulation runs and sorted at the end by (t_tx_s, transmission sequence, dst) so the order
does not depend on when each reception was resolved.
"""

from __future__ import annotations

from cslam_sim.io.tables import FRAME_CAUSES, PACKET_COLUMNS

COLUMNS = PACKET_COLUMNS[:PACKET_COLUMNS.index("cause") + 1]
"""The columns of a frame's row (``packets.csv`` without the message's product and index)."""
CAUSES = FRAME_CAUSES


class PacketTrace:
    """Collects frame outcomes; also counts them per cause."""

    def __init__(self) -> None:
        self._rows: list[tuple] = []
        self.cause_counts: dict[str, int] = {c: 0 for c in CAUSES}

    def add(
        self,
        t_tx_s: float,
        t_rx_s: float | None,
        src: str,
        dst: str,
        msg_id: int,
        frame_idx: int,
        kind: str,
        nbytes: int,
        range_m: float,
        cause: str,
        seq: int,
    ) -> None:
        self.cause_counts[cause] += 1
        self._rows.append((float(t_tx_s), seq, dst, None if t_rx_s is None else float(t_rx_s), src, msg_id, frame_idx, kind, nbytes, range_m, cause))

    def __len__(self) -> int:
        return len(self._rows)

    def rows(self) -> list[dict]:
        """Rows as dicts with exactly the contract columns, deterministic order."""
        out = []
        for t_tx, _seq, dst, t_rx, src, msg_id, idx, kind, nbytes, rng_m, cause in sorted(
            self._rows, key=lambda r: (r[0], r[1], r[2])
        ):
            out.append(
                {
                    "t_tx_s": t_tx,
                    "t_rx_s": t_rx,
                    "src": src,
                    "dst": dst,
                    "msg_id": msg_id,
                    "frame_idx": idx,
                    "kind": kind,
                    "bytes": nbytes,
                    "range_m": rng_m,
                    "delivered": cause == "ok",
                    "cause": cause,
                }
            )
        return out

"""CSV output tables of a run (columns in docs/outputs.md#csv-conventions): ``trajectories.csv``,
``loop_closures.csv``, ``packets.csv``, ``estimates.csv``, and the generic deterministic writer.

Cell formatting (``format_cell``), the same for every table:
booleans ``true``/``false``; ``None`` and NaN empty; floats with Python's shortest
round-trip ``repr`` (``inf`` as ``inf``); numpy scalars as their Python values;
anything else ``str()``. Lines end with ``\\n``; the same rows give the same bytes.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

TRAJECTORY_COLUMNS: tuple[str, ...] = (
    "vehicle", "t_s",
    "x_true_m", "y_true_m", "yaw_true_rad",
    "x_dr_m", "y_dr_m", "yaw_dr_rad",
    "x_est_m", "y_est_m", "yaw_est_rad",
)
LOOP_CLOSURE_COLUMNS: tuple[str, ...] = (
    "t_s", "vehicle_a", "submap_a", "vehicle_b", "submap_b", "kind", "score", "accepted",
    "dx_m", "dy_m", "dyaw_rad", "true_dx_m", "true_dy_m", "true_dyaw_rad", "true_inlier",
    "gnc_weight",
)
PACKET_COLUMNS: tuple[str, ...] = (
    "t_tx_s", "t_rx_s", "src", "dst", "msg_id", "frame_idx", "kind", "bytes", "range_m",
    "delivered", "cause", "product", "index",
)
PACKET_KINDS = ("data", "control")
FRAME_CAUSES = ("ok", "loss", "out_of_range", "collision", "half_duplex", "crc", "queue_drop")
"""What became of a frame offered to the modem (one ``packets.csv`` row per frame per receiver)."""
MESSAGE_CAUSES = ("map_loss", "pending")
"""Rows of a whole message none of whose frames has an outcome: dropped by ``comms.map_loss``
before the modem, or ``pending`` — still queued or on its way when the mission ended (one row
per message per receiver, ``frame_idx`` empty, ``bytes`` the message's payload)."""
PACKET_CAUSES = FRAME_CAUSES + MESSAGE_CAUSES
ESTIMATE_COLUMNS: tuple[str, ...] = ("t_s", "vehicle", "product", "index", "x_m", "y_m", "yaw_rad")
LOOP_CLOSURE_KINDS = ("intra", "inter")

Row = Mapping[str, Any] | Sequence[Any]


def format_cell(value: Any) -> str:
    """One CSV cell per the module rules."""
    if type(value) is float:  # the common case first (same text as the float branch below)
        return "" if value != value else repr(value)
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (np.integer,)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return ""
        return repr(v)
    return str(value)


def write_csv(path: str | Path, columns: Sequence[str], rows: Iterable[Row]) -> int:
    """Write a CSV with header ``columns``; returns the number of data rows.

    A row is a mapping (keys not among ``columns`` are an error, missing ones are
    empty) or a sequence of exactly ``len(columns)`` values in column order."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cols = list(columns)
    known = set(cols)
    n = 0
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(cols)
        for row in rows:
            writer.writerow(_row_cells(row, cols, known, path.name, n))
            n += 1
    return n


def _row_cells(row: Row, cols: list[str], known: set[str], name: str, n: int) -> list[str]:
    if isinstance(row, Mapping):
        extra = set(row) - known
        if extra:
            raise ValueError(f"{name}: row {n} has unknown columns {sorted(extra)}")
        return [format_cell(row.get(c)) for c in cols]
    values = list(row)
    if len(values) != len(cols):
        raise ValueError(f"{name}: row {n} has {len(values)} values, expected {len(cols)}")
    return [format_cell(v) for v in values]


def columns_to_rows(data: Mapping[str, Any], columns: Sequence[str]) -> list[dict[str, Any]]:
    """Turn a mapping of equal-length column arrays into row dicts (absent columns empty;
    a scalar, e.g. the vehicle name, is repeated)."""
    unknown = set(data) - set(columns)
    if unknown:
        raise ValueError(f"unknown columns {sorted(unknown)}")
    lengths = {len(v) for v in data.values() if _is_column(v)}
    if len(lengths) > 1:
        raise ValueError(f"columns have different lengths {sorted(lengths)}")
    n = lengths.pop() if lengths else 0
    # arrays become lists of Python scalars in one call (what ``.item()`` gives per cell)
    cols = {k: (v.tolist() if isinstance(v, np.ndarray) and v.ndim == 1
                else v if _is_column(v) else [v] * n) for k, v in data.items()}
    keys = list(cols)
    return [dict(zip(keys, map(_py, vals))) for vals in zip(*(cols[k] for k in keys))] if keys else []


def _is_column(v: Any) -> bool:
    return isinstance(v, (list, tuple, np.ndarray))


def _py(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


def trajectory_columns(
    vehicle: str,
    t_s: np.ndarray,
    true_poses: np.ndarray,
    dr_poses: np.ndarray,
    est_poses: np.ndarray | None = None,
) -> dict[str, Any]:
    """Column dict of one vehicle's ``trajectories.csv`` block from (P, 3) pose arrays
    ``[x, y, yaw]``; ``est_poses`` None (or NaN rows) leaves the est columns empty."""
    t = np.asarray(t_s, dtype=float)
    cols: dict[str, Any] = {"vehicle": vehicle, "t_s": t}
    for tag, poses in (("true", true_poses), ("dr", dr_poses), ("est", est_poses)):
        p = np.full((len(t), 3), np.nan) if poses is None else np.asarray(poses, dtype=float)
        if p.shape != (len(t), 3):
            raise ValueError(f"{tag} poses must be ({len(t)}, 3), got {p.shape}")
        cols[f"x_{tag}_m"], cols[f"y_{tag}_m"], cols[f"yaw_{tag}_rad"] = p[:, 0], p[:, 1], p[:, 2]
    return cols


def write_trajectories_csv(
    path: str | Path, data: Iterable[Row] | Mapping[str, Any] | Sequence[Mapping[str, Any]]
) -> int:
    """Write ``trajectories.csv``. ``data``: rows (dicts or sequences), one column dict
    (``trajectory_columns``), or a list of column dicts (one per vehicle, concatenated)."""
    if isinstance(data, Mapping):
        rows: Iterable[Row] = columns_to_rows(data, TRAJECTORY_COLUMNS)
    else:
        items = list(data)
        blocks = [it for it in items if isinstance(it, Mapping) and _is_block(it)]
        if items and len(blocks) == len(items):
            rows = [r for it in blocks for r in columns_to_rows(it, TRAJECTORY_COLUMNS)]
        else:
            rows = items
    return write_csv(path, TRAJECTORY_COLUMNS, rows)


def _is_block(item: Mapping[str, Any]) -> bool:
    return any(_is_column(v) for v in item.values())


def write_loop_closures_csv(path: str | Path, rows: Iterable[Row]) -> int:
    """Write ``loop_closures.csv`` (one row per candidate tried); validates ``kind``."""
    checked = [_check_enum(r, "kind", LOOP_CLOSURE_KINDS, i) for i, r in enumerate(rows)]
    return write_csv(path, LOOP_CLOSURE_COLUMNS, checked)


def write_packets_csv(path: str | Path, rows: Iterable[Row]) -> int:
    """Write ``packets.csv`` (one row per frame per intended receiver); validates
    ``kind`` and ``cause``."""
    checked = []
    for i, r in enumerate(rows):
        r = _check_enum(r, "kind", PACKET_KINDS, i)
        checked.append(_check_enum(r, "cause", PACKET_CAUSES, i))
    return write_csv(path, PACKET_COLUMNS, checked)


def write_estimates_csv(path: str | Path, rows: Iterable[Row]) -> int:
    """Write ``estimates.csv``: the server's anchor estimates after each optimisation (the
    anchors that moved, and each new one)."""
    return write_csv(path, ESTIMATE_COLUMNS, rows)


def _check_enum(row: Row, column: str, allowed: tuple[str, ...], n: int) -> Row:
    if isinstance(row, Mapping) and row.get(column) is not None:
        if row[column] not in allowed:
            raise ValueError(f"row {n}: {column}={row[column]!r} not one of {list(allowed)}")
    return row

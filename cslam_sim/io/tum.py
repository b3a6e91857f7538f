"""TUM trajectory files (docs/outputs.md#tum-files-tum: ``tum/<vehicle>_{truth,dr,est}.tum``).

One pose per line, ``timestamp x y z qx qy qz qw`` separated by spaces, as read by
``evo_ape tum ref.tum est.tum``. Our poses are planar: the quaternion is the rotation
by ``yaw`` about +z, ``(0, 0, sin(yaw/2), cos(yaw/2))``; ``z`` defaults to 0 so that
``evo_ape``'s translation RMSE equals ``ate_m`` (docs/outputs.md#metricsjson). Poses with a NaN
component (no estimate yet) are not written — TUM has no "missing" value.
Numbers are written with Python's shortest round-trip ``repr``, so files are lossless
and identical for identical inputs.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np


class TumTrajectory(NamedTuple):
    """A trajectory read from a TUM file (1-D arrays of equal length)."""

    t_s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    yaw: np.ndarray
    """Yaw (rad, CCW from +x, in [-pi, pi]) of the quaternion's rotation about z."""
    quat_xyzw: np.ndarray
    """(P, 4) quaternions as stored, ``qx qy qz qw``."""


def yaw_to_quaternion(yaw: np.ndarray) -> np.ndarray:
    """(P, 4) ``qx qy qz qw`` of rotations by ``yaw`` about +z."""
    half = 0.5 * np.asarray(yaw, dtype=float)
    zeros = np.zeros_like(half)
    return np.stack([zeros, zeros, np.sin(half), np.cos(half)], axis=-1)


def quaternion_to_yaw(quat_xyzw: np.ndarray) -> np.ndarray:
    """Yaw (rad) of quaternions ``qx qy qz qw`` (the z-rotation of their ZYX Euler angles)."""
    q = np.asarray(quat_xyzw, dtype=float)
    qx, qy, qz, qw = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def write_tum(
    path: str | Path,
    t_s: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    yaw: np.ndarray,
    z: np.ndarray | None = None,
) -> int:
    """Write a TUM file; returns the number of poses written (NaN poses are skipped)."""
    t = np.asarray(t_s, dtype=float).ravel()
    cols = [np.asarray(a, dtype=float).ravel() for a in (x, y)]
    z_arr = np.zeros_like(t) if z is None else np.asarray(z, dtype=float).ravel()
    yaw_arr = np.asarray(yaw, dtype=float).ravel()
    if not all(len(a) == len(t) for a in (*cols, z_arr, yaw_arr)):
        raise ValueError("write_tum: t_s, x, y, yaw (and z) must have the same length")
    quat = yaw_to_quaternion(yaw_arr)
    table = np.column_stack([t, cols[0], cols[1], z_arr, quat])
    table = table[np.isfinite(table).all(axis=1)]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [" ".join(map(repr, row)) for row in table.tolist()]  # Python floats: repr as float()
    path.write_text("".join(line + "\n" for line in lines))
    return len(lines)


def read_tum(path: str | Path) -> TumTrajectory:
    """Read a TUM file (``#`` comments and blank lines allowed; spaces or commas)."""
    path = Path(path)
    rows: list[list[float]] = []
    for lineno, raw in enumerate(path.read_text().splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.replace(",", " ").split()
        if len(fields) != 8:
            raise ValueError(
                f"{path}:{lineno}: TUM trajectory files must have 8 entries per row "
                f"(timestamp x y z qx qy qz qw), found {len(fields)}"
            )
        try:
            rows.append([float(f) for f in fields])
        except ValueError as err:
            raise ValueError(f"{path}:{lineno}: not a number in a TUM row ({err})") from None
    data = np.asarray(rows, dtype=float).reshape(-1, 8)
    quat = data[:, 4:8]
    return TumTrajectory(
        t_s=data[:, 0], x=data[:, 1], y=data[:, 2], z=data[:, 3],
        yaw=quaternion_to_yaw(quat), quat_xyzw=quat,
    )

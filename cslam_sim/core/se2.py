"""SE(2) pose algebra on plain arrays ``[x, y, yaw]`` (yaw in rad, CCW from +x).

``compose(a, b) = a ⊕ b``, ``between(a, b) = a ⊖⁻¹ b = a⁻¹ ⊕ b`` (the pose of ``b``
seen from ``a``), ``transform_points(pose, p)`` maps points from the pose's frame to the
world. All functions broadcast over leading axes.
"""

from __future__ import annotations

import math

import numpy as np

from cslam_sim.core import compiled


def wrap_angle(a: np.ndarray | float) -> np.ndarray:
    """Wrap angles to [-pi, pi). One float is wrapped in float arithmetic (the same
    operations and values as numpy's, without its per-call cost) and returned as
    ``np.float64``, as an array's element would be."""
    if type(a) is float or type(a) is np.float64:
        return np.float64((float(a) + math.pi) % (2.0 * math.pi) - math.pi)
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi


def rot2(yaw: float | np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]]) if np.ndim(yaw) == 0 else np.stack(
        [np.stack([c, -s], -1), np.stack([s, c], -1)], -2
    )


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a ⊕ b``: apply relative pose ``b`` in the frame of ``a``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = a[..., 0] + c * b[..., 0] - s * b[..., 1]
    y = a[..., 1] + s * b[..., 0] + c * b[..., 1]
    return np.stack([x, y, wrap_angle(a[..., 2] + b[..., 2])], axis=-1)


def inverse(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = -c * a[..., 0] - s * a[..., 1]
    y = s * a[..., 0] - c * a[..., 1]
    return np.stack([x, y, wrap_angle(-a[..., 2])], axis=-1)


def between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a⁻¹ ⊕ b``: pose of ``b`` relative to ``a``."""
    return compose(inverse(a), b)


def transform_points(pose: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Map (N, 2) or (N, 3) points from ``pose``'s frame to the parent frame.

    A third column (depth) passes through unchanged. Once numba is loaded
    (``cslam_sim.core.compiled``) a compiled loop does the same arithmetic point by point
    (the same numbers) from the points as given (e.g. float32 soundings)."""
    pose = np.asarray(pose, dtype=float)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    src = np.asarray(pts)
    if src.ndim == 2 and src.shape[1] in (2, 3) and src.dtype in _RIGID_DTYPES and compiled.wanted(len(src)):
        out = np.empty(src.shape)  # every point in the frame of the one pose: index 0
        _per_pose_kernel(pose[None, :2], np.array([c]), np.array([s]), np.zeros(len(src), dtype=np.uint8), src, out)
        return out
    pts = np.asarray(pts, dtype=float)
    out = pts.copy()
    out[:, 0] = pose[0] + c * pts[:, 0] - s * pts[:, 1]
    out[:, 1] = pose[1] + s * pts[:, 0] + c * pts[:, 1]
    return out


_RIGID_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))
"""Point dtypes the compiled rigid placement takes (others go through numpy)."""


def transform_per_pose(poses: np.ndarray, pts: np.ndarray, index: np.ndarray,
                       out: np.ndarray) -> np.ndarray:
    """Points ``pts`` (N, 3: x, y, z) from the frames of ``poses[index]`` (one pose per
    point, e.g. its ping's) to their parent frame, written into ``out`` (N, 3; any float
    dtype: the arithmetic is float64 and stored in it) and returned; z is copied. One
    cosine and sine per pose. Once numba is loaded (``cslam_sim.core.compiled``) a
    compiled loop does the same arithmetic point by point (the same numbers)."""
    if not len(pts):
        return out
    cos_k, sin_k = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    if compiled.wanted(len(pts)):
        _per_pose_kernel(np.ascontiguousarray(poses[:, :2], dtype=float), cos_k, sin_k, index,
                         pts, out)
        return out
    t = poses[index]
    c, s = cos_k[index], sin_k[index]
    out[:, 2] = pts[:, 2]
    out[:, 0] = t[:, 0] + c * pts[:, 0] - s * pts[:, 1]
    out[:, 1] = t[:, 1] + s * pts[:, 0] + c * pts[:, 1]
    return out


def _per_pose_loop(xy, cos_k, sin_k, index, pts, out):
    """:func:`transform_per_pose`'s (and :func:`transform_points`') numpy arithmetic point
    by point, in the same order; columns after x and y are copied."""
    for q in range(pts.shape[0]):
        k = index[q]
        c, s = cos_k[k], sin_k[k]
        px, py = np.float64(pts[q, 0]), np.float64(pts[q, 1])
        out[q, 0] = xy[k, 0] + c * px - s * py
        out[q, 1] = xy[k, 1] + s * px + c * py
        for col in range(2, pts.shape[1]):
            out[q, col] = pts[q, col]


_per_pose_kernel = compiled.Kernel(_per_pose_loop)


def adjoint(pose: np.ndarray) -> np.ndarray:
    """Adjoint of an SE(2) pose, for moving covariances between frames
    (tangent ordering ``[x, y, yaw]``)."""
    x, y, t = float(pose[0]), float(pose[1]), float(pose[2])
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, y], [s, c, -x], [0.0, 0.0, 1.0]])

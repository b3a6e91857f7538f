"""Trajectory error: absolute trajectory error (ATE) as a position RMSE without alignment
(``ate_m`` / ``dr_ate_m``; docs/metrics.md), and the pooled mean position error.

For each vehicle the error is the RMSE of the horizontal position difference between
its true and its estimated (or DR) ping poses, with **no** alignment — the initial pose
is known from GNSS at the surface, so there is no gauge freedom to remove. This is what
``evo_ape tum truth.tum est.tum`` reports as ``rmse`` (translation part, no ``-a``) on
the TUM files the run writes (z = 0 in both). Rows without an estimate (NaN) are left
out; the run's figure is the mean over vehicles of the per-vehicle RMSEs.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np


def position_rmse(true_xy: np.ndarray, est_xy: np.ndarray) -> float:
    """RMSE (m) of ``|true - est|`` over rows where both are finite; NaN if none.

    ``true_xy`` and ``est_xy`` are (P, 2) horizontal positions. (P, 3) pose arrays are
    refused on purpose: their third column is yaw, which must not enter a metre RMSE."""
    d = _finite_differences(true_xy, est_xy)
    if not len(d):
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def _finite_differences(true_xy: np.ndarray, est_xy: np.ndarray, name: str = "") -> np.ndarray:
    """``true - est`` (K, 2) over the rows where both are finite; the inputs must be equal
    (P, 2) horizontal positions (``name`` prefixes the error)."""
    t = np.asarray(true_xy, dtype=float)
    e = np.asarray(est_xy, dtype=float)
    if t.shape != e.shape or t.ndim != 2 or t.shape[1] != 2:
        raise ValueError(f"{name + ': ' if name else ''}true and estimated positions must be equal (P, 2) "
                         f"arrays (pass poses[:, :2]), got {t.shape} and {e.shape}")
    ok = np.isfinite(t).all(axis=1) & np.isfinite(e).all(axis=1)
    return t[ok] - e[ok]


def per_vehicle_rmse(per_vehicle: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> dict[str, float]:
    """``{vehicle: position_rmse(true, est)}`` in the mapping's order."""
    return {name: position_rmse(t, e) for name, (t, e) in per_vehicle.items()}


def ate_over_vehicles(per_vehicle: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> float:
    """Mean over vehicles of each vehicle's position RMSE (m). Vehicles with no estimated
    pose at all are left out; NaN when no vehicle has one."""
    values = [v for v in per_vehicle_rmse(per_vehicle).values() if np.isfinite(v)]
    return float(np.mean(values)) if values else float("nan")


def mean_position_error(per_vehicle: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> float:
    """Pooled mean Euclidean position error (m) over all vehicles' poses — the ID(O)
    paper's "mean trajectory error" (its Table VII): every pose of every vehicle weighs
    the same, unlike ``ate_over_vehicles`` (an RMSE per vehicle, then a mean over
    vehicles). Rows where either position is non-finite are left out; NaN if none.

    ``per_vehicle`` maps a vehicle to its ``(true_xy, est_xy)`` (P, 2) arrays."""
    errors = []
    for name, (true_xy, est_xy) in per_vehicle.items():
        errors.append(np.hypot(*_finite_differences(true_xy, est_xy, name).T))
    pooled = np.concatenate(errors) if errors else np.zeros(0)
    return float(pooled.mean()) if pooled.size else float("nan")


def position_pairs(trajs: Mapping) -> tuple[dict, dict]:
    """``(estimate pairs, DR pairs)``: per vehicle ``(true_xy, est_xy)`` and
    ``(true_xy, dr_xy)`` from ``{vehicle: trajectory with .true, .dr, .est}``; a vehicle
    without an estimate, or a pose without one, counts with its DR."""
    est_pairs, dr_pairs = {}, {}
    for name, tr in trajs.items():
        est = tr.est if tr.est is not None else tr.dr
        est_xy = np.where(np.isfinite(est[:, :2]), est[:, :2], tr.dr[:, :2])
        est_pairs[name] = (tr.true[:, :2], est_xy)
        dr_pairs[name] = (tr.true[:, :2], tr.dr[:, :2])
    return est_pairs, dr_pairs


def mean_errors_over_fleet(trajs: Mapping) -> dict[str, float]:
    """metrics.json keys ``mean_position_error_m`` (estimate; a vehicle without an
    estimate, or a pose without one, counts with its DR, as in ``ate_m``) and
    ``dr_mean_position_error_m`` from ``{vehicle: trajectory with .true, .dr, .est}``
    (P, 3) pose arrays."""
    est_pairs, dr_pairs = position_pairs(trajs)
    return {"mean_position_error_m": mean_position_error(est_pairs),
            "dr_mean_position_error_m": mean_position_error(dr_pairs)}


def rigid_decomposition(true_xy: np.ndarray, est_xy: np.ndarray) -> dict[str, float]:
    """How much of a trajectory's mean position error is one rigid motion of the whole
    trajectory and how much is its shape (docs/metrics.md, "Offset and shape"):

    - ``offset_m``: the length of the mean error vector ``mean(est − true)``;
    - ``aligned_error_m``: the mean Euclidean error left after the least-squares rotation
      and translation of ``est`` onto ``true`` (2-D Kabsch, no scale);
    - ``rotation_deg``: the estimate's rotation relative to the truth in that fit.

    The scored errors themselves stay unaligned (the start pose is known); these only
    tell an offset shared by every pose (e.g. inherited from the first scans) from errors
    in the trajectory's shape. Rows where either is non-finite are left out; NaNs for
    fewer than two rows."""
    _finite_differences(true_xy, est_xy)  # checks the shapes
    t, e = (np.asarray(a, dtype=float) for a in (true_xy, est_xy))
    ok = np.isfinite(t).all(axis=1) & np.isfinite(e).all(axis=1)
    t, e = t[ok], e[ok]
    if len(t) < 2:
        return {"offset_m": float("nan"), "aligned_error_m": float("nan"), "rotation_deg": float("nan")}
    tc, ec = t - t.mean(axis=0), e - e.mean(axis=0)
    # the estimate's rotation relative to the truth: the angle maximising sum (R(-a) ec_i) . tc_i
    angle = float(np.arctan2(np.sum(tc[:, 0] * ec[:, 1] - tc[:, 1] * ec[:, 0]), np.sum(ec * tc)))
    c, s = np.cos(angle), np.sin(angle)
    aligned = ec @ np.array([[c, -s], [s, c]])  # each row turned by -angle
    return {"offset_m": float(np.hypot(*(e - t).mean(axis=0))),
            "aligned_error_m": float(np.hypot(*(aligned - tc).T).mean()),
            "rotation_deg": float(np.degrees(angle))}

"""Vehicles: true kinematics along a plan, depth keeping, and dead reckoning
(ID(O) paper eq. 19/22).

A vehicle follows its plan's waypoints at constant speed with a turn-rate limit
(line-of-sight guidance with a look-ahead of two turning radii), one step per DR
interval. A holonomic plan (``gantry``: the MSS paper's pool gantry, section VI) is flown
instead at a constant heading along the straight segments, through sharp corners
(``simulate_holonomic_track``). It holds either a constant depth or a constant altitude over the true seabed
(low-pass filtered, as a real vehicle's depth controller would; objects on the seabed
count, as they would for an altimeter). Over a no-data hole of the seabed grid an
altitude-keeping vehicle has no altitude and holds the depth it had when it entered the
hole, then eases back to its altitude over the following 30 s. The whole true track is
computed up front — the sonar simulation does not feed back into motion — so the channel
can ask any vehicle's true position at any time (``VehicleTrack.position``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from cslam_sim.core import se2
from cslam_sim.errors import ConfigError
from cslam_sim.world.dr import DrConfig, dead_reckon
from cslam_sim.world.plans import PlanConfig, plan_waypoints
from cslam_sim.world.terrain import Terrain


class VehicleConfig(BaseModel):
    """One entry of ``vehicles[]``: what moves and how it dead-reckons (the scenario's
    ``VehicleSpec`` adds the sensors it carries)."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(description="Unique vehicle name (used in outputs).")
    plan: PlanConfig = Field(description="Survey plan (kind: lawnmower | waypoints | circle | gantry).")  # type: ignore[valid-type]
    speed_mps: float = Field(1.5, gt=0, description="Constant speed through water (m/s).")
    altitude_m: float | None = Field(
        None, gt=0, description="Constant altitude over the seabed (m). Exclusive with depth_m."
    )
    depth_m: float | None = Field(None, ge=0, description="Constant depth (m). Exclusive with altitude_m.")
    turn_rate_deg_s: float = Field(3.0, gt=0, description="Maximum turn rate (deg/s).")
    start_time_s: float = Field(0.0, ge=0, description="Mission time at which the vehicle starts (s).")
    dr: DrConfig = Field(default_factory=DrConfig, description="Dead-reckoning noise model.")

    @model_validator(mode="after")
    def _one_depth_mode(self) -> VehicleConfig:
        if self.altitude_m is not None and self.depth_m is not None:
            raise ValueError("give altitude_m or depth_m, not both")
        if self.altitude_m is None and self.depth_m is None:
            self.altitude_m = 60.0
        return self


@dataclass
class VehicleTrack:
    """Precomputed true and DR motion of one vehicle at its DR steps (``dr.rate_hz``)."""

    name: str
    t_s: np.ndarray
    true: np.ndarray
    """(T, 3) true poses."""
    depth_m: np.ndarray
    """(T,) vehicle depth below the surface (positive down), known exactly (pressure)."""
    dr: np.ndarray
    """(T, 3) dead-reckoned poses."""
    dr_cov: np.ndarray
    """(T, 3, 3) propagated DR covariances."""

    def position(self, t_s: float) -> np.ndarray:
        """True ENU position (x, y, z up) at any time, linear between steps, held at the
        ends: ``np.interp`` of each column, value for value, with one search for the three
        (the channel asks for positions at every frame it carries)."""
        t = float(t_s)
        if t != t:
            return np.full(3, np.nan)
        j = int(np.searchsorted(self.t_s, t, "right")) - 1  # t_s[j] <= t < t_s[j + 1]
        last = len(self.t_s) - 1
        if j < 0 or j >= last:
            k = 0 if j < 0 else last
            x, y = self.true[k, :2].tolist()
            return np.array([x, y, -float(self.depth_m[k])])
        t0, t1 = self.t_s[j:j + 2].tolist()
        (x0, y0, _), (x1, y1, _) = self.true[j:j + 2].tolist()
        d0, d1 = self.depth_m[j:j + 2].tolist()
        if t0 == t:
            return np.array([x0, y0, -d0])
        return np.array([_lerp(t, t0, t1, x0, x1), _lerp(t, t0, t1, y0, y1),
                         -_lerp(t, t0, t1, d0, d1)])

    def states_at(self, times: np.ndarray):  # noqa: ANN201 - a generator of tuples
        """``(t, true pose, DR pose, DR covariance, depth)`` at each of ``times``: the
        track's own rows when ``times`` are its steps, else interpolated between the two
        steps around each time (poses linearly, yaw along the shorter arc)."""
        if times is self.t_s:
            for k, t in enumerate(self.t_s):
                yield t, self.true[k], self.dr[k], self.dr_cov[k], self.depth_m[k]
            return
        t = np.asarray(times, dtype=float)
        n = len(self.t_s)
        k = np.clip(np.searchsorted(self.t_s, t, side="right") - 1, 0, n - 1)
        k1 = np.minimum(k + 1, n - 1)
        span = self.t_s[k1] - self.t_s[k]
        with np.errstate(divide="ignore", invalid="ignore"):
            f = np.where(k1 == k, 0.0, np.clip((t - self.t_s[k]) / np.where(k1 == k, 1.0, span), 0.0, 1.0))
        true = _lerp_poses(self.true[k], self.true[k1], f)
        dr = _lerp_poses(self.dr[k], self.dr[k1], f)
        cov = (1.0 - f)[:, None, None] * self.dr_cov[k] + f[:, None, None] * self.dr_cov[k1]
        depth = (1.0 - f) * self.depth_m[k] + f * self.depth_m[k1]
        for j in range(len(t)):
            yield float(t[j]), true[j], dr[j], cov[j], depth[j]


def _lerp(t: float, t0: float, t1: float, v0: float, v1: float) -> float:
    """``np.interp``'s arithmetic between two samples (``t0 < t < t1``), its fallback for
    a non-finite slope included."""
    slope = (v1 - v0) / (t1 - t0)
    v = slope * (t - t0) + v0
    if v != v:
        v = slope * (t - t1) + v1
        if v != v and v0 == v1:
            v = v0
    return v


def _lerp_poses(a: np.ndarray, b: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Rows of :func:`_lerp_pose` at once (the same arithmetic, element by element)."""
    d_yaw = se2.wrap_angle(b[:, 2] - a[:, 2])
    return np.column_stack([a[:, 0] + f * (b[:, 0] - a[:, 0]), a[:, 1] + f * (b[:, 1] - a[:, 1]),
                            se2.wrap_angle(a[:, 2] + f * d_yaw)])


def _lerp_pose(a: np.ndarray, b: np.ndarray, f: float) -> np.ndarray:
    """Pose a fraction ``f`` of the way from ``a`` to ``b`` (yaw along the shorter arc)."""
    d_yaw = float(se2.wrap_angle(b[2] - a[2]))
    return np.array([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]),
                     float(se2.wrap_angle(a[2] + f * d_yaw))])


def simulate_true_track(
    waypoints: np.ndarray, speed_mps: float, turn_rate_deg_s: float, dt_s: float, max_steps: int
) -> np.ndarray:
    """True poses at ``dt_s`` steps following ``waypoints``; stops at the last waypoint
    or after ``max_steps``."""
    wps = np.asarray(waypoints, dtype=float)
    step = speed_mps * dt_s
    max_turn = np.deg2rad(turn_rate_deg_s) * dt_s
    lookahead = max(2.0 * speed_mps / np.deg2rad(turn_rate_deg_s), 3.0 * step)
    pos = wps[0].copy()
    d0 = wps[1] - wps[0]
    yaw = float(np.arctan2(d0[1], d0[0]))
    poses = [(pos[0], pos[1], yaw)]
    seg = 0
    def segment(k: int) -> tuple[np.ndarray, np.ndarray, float]:
        ab = wps[k + 1] - wps[k]
        length = float(np.hypot(*ab))
        return wps[k], (ab / length if length > 0 else np.array([1.0, 0.0])), length

    for _ in range(max_steps - 1):
        a, unit, length = segment(seg)
        along = float(np.dot(pos - a, unit))
        while along >= length - 0.5 * step and seg + 2 < len(wps):
            seg += 1
            a, unit, length = segment(seg)
            along = float(np.dot(pos - a, unit))
        if along >= length - 0.5 * step:
            break  # last waypoint reached
        target = a + unit * min(max(along, 0.0) + lookahead, length)
        if along + lookahead > length and seg + 2 < len(wps):
            # aim along the next segment so the turn starts before the waypoint
            b2, unit2, length2 = segment(seg + 1)
            target = b2 + unit2 * min(along + lookahead - length, length2)
        desired = float(np.arctan2(target[1] - pos[1], target[0] - pos[0]))
        turn = float(se2.wrap_angle(desired - yaw))
        turn = float(np.clip(turn, -max_turn, max_turn))
        mid = yaw + 0.5 * turn
        pos = pos + step * np.array([np.cos(mid), np.sin(mid)])
        yaw = float(se2.wrap_angle(yaw + turn))
        poses.append((pos[0], pos[1], yaw))
    return np.array(poses)


def simulate_holonomic_track(
    waypoints: np.ndarray, speed_mps: float, heading_rad: float, dt_s: float, max_steps: int
) -> np.ndarray:
    """True poses at ``dt_s`` steps moving along the straight segments between
    ``waypoints`` at ``speed_mps`` with the constant ``heading_rad`` (a gantry: no turn,
    corners passed exactly); stops at the last step that does not pass the last waypoint,
    or after ``max_steps``."""
    wps = np.asarray(waypoints, dtype=float)
    seg = np.hypot(*np.diff(wps, axis=0).T)
    keep = np.concatenate([[True], seg > 0])  # repeated points add no segment
    wps, seg = wps[keep], seg[seg > 0]
    along = np.concatenate([[0.0], np.cumsum(seg)])
    steps = min(int(np.floor(along[-1] / (speed_mps * dt_s) + 1e-9)) + 1, max_steps)
    s = speed_mps * dt_s * np.arange(steps)
    x = np.interp(s, along, wps[:, 0])
    y = np.interp(s, along, wps[:, 1])
    return np.column_stack([x, y, np.full(steps, float(se2.wrap_angle(heading_rad)))])


def depth_profile(
    xy: np.ndarray,
    seabed_depth: Callable[[np.ndarray, np.ndarray], np.ndarray],
    cfg: VehicleConfig,
    dt_s: float,
) -> np.ndarray:
    """Vehicle depth along the track: constant, or constant altitude over the seabed,
    smoothed over ~30 s and never above the surface nor closer than 30 % of the altitude
    to the seabed. Over no-data holes the depth at the hole's entry is held (at the
    start of the track: the depth at the first point with data), then blended back to
    the altitude profile over ~30 s after the hole."""
    if cfg.depth_m is not None:
        return np.full(len(xy), float(cfg.depth_m))
    seabed = np.asarray(seabed_depth(xy[:, 0], xy[:, 1]), dtype=float)
    if np.isnan(seabed).all():
        raise ConfigError("terrain", "no seabed depth under the vehicle track")
    # the controller's look-ahead smoothing bridges holes (no-data) by interpolation in time
    idx = np.arange(len(seabed))
    ok = np.isfinite(seabed)
    seabed = np.interp(idx, idx[ok], seabed[ok])
    alt = float(cfg.altitude_m)  # type: ignore[arg-type]
    width = max(int(round(30.0 / dt_s)), 1)
    kernel = np.ones(width) / width
    padded = np.pad(seabed, (width // 2, width - 1 - width // 2), mode="edge")
    smooth = np.convolve(padded, kernel, mode="valid")
    depth = smooth - alt
    depth = np.minimum(depth, seabed - 0.3 * alt)
    if not ok.all():
        depth = _hold_over_holes(depth, ok, np.minimum(depth, seabed - 0.3 * alt), width)
    return np.maximum(depth, 0.0)


def _hold_over_holes(depth: np.ndarray, ok: np.ndarray, ceiling: np.ndarray, width: int
                     ) -> np.ndarray:
    """Hold ``depth`` constant over runs of ``~ok`` (the value at the run's entry) and
    blend linearly back to ``depth`` over ``width`` steps after each run, never deeper
    than ``ceiling`` (the closest allowed approach to the seabed)."""
    out = depth.copy()
    known = np.flatnonzero(ok)
    last = np.searchsorted(known, np.arange(len(depth)), side="right") - 1
    src = known[np.maximum(last, 0)]  # before the first known point: hold that one
    holes = ~ok
    out[holes] = depth[src[holes]]
    exits = np.flatnonzero(ok[1:] & holes[:-1]) + 1
    for e in exits.tolist():
        held = out[e - 1]
        end = min(e + width, len(depth))
        j = np.arange(1, end - e + 1) / width
        ramp = held + (depth[e:end] - held) * j
        stop = np.flatnonzero(holes[e:end])  # another hole starts: that one takes over
        n = int(stop[0]) if stop.size else end - e
        out[e:e + n] = np.minimum(ramp[:n], ceiling[e:e + n])
    return out


def build_track(
    index: int,
    cfg: VehicleConfig,
    seabed_depth: Callable[[np.ndarray, np.ndarray], np.ndarray],
    inside: Callable[[np.ndarray, np.ndarray], np.ndarray],
    duration_s: float,
    dt_s: float,
    rng: np.random.Generator,
) -> VehicleTrack:
    """True track, depth profile and DR for vehicle ``index`` of the scenario.

    ``inside(x, y)`` says where the vehicle may go. A terrain's own query (``contains`` or
    ``in_extent``) means its grid's extent, no-data holes included — over a hole the
    sonars get no returns and the vehicle holds its depth. Raises
    ``ConfigError("vehicles.<index>.plan", ...)`` when the plan leaves it."""
    owner = getattr(inside, "__self__", None)
    if isinstance(owner, Terrain):
        inside = owner.in_extent
    wps = plan_waypoints(cfg.plan)
    where = f"vehicles.{index}.plan"
    ok_wp = inside(wps[:, 0], wps[:, 1])
    if not np.all(ok_wp):
        k = int(np.flatnonzero(~ok_wp)[0])
        raise ConfigError(
            where, f"leaves the terrain: waypoint {k} at ({wps[k, 0]:.0f}, {wps[k, 1]:.0f}) m "
            "is outside the terrain's grid (no-data holes inside the grid are allowed)"
        )
    steps = int(np.floor(max(duration_s - cfg.start_time_s, 0.0) / dt_s)) + 1
    if getattr(cfg.plan, "holonomic", False):
        heading = np.deg2rad(float(cfg.plan.heading_deg))  # type: ignore[attr-defined]
        true = simulate_holonomic_track(wps, cfg.speed_mps, heading, dt_s, steps)
    else:
        true = simulate_true_track(wps, cfg.speed_mps, cfg.turn_rate_deg_s, dt_s, steps)
    ok = inside(true[:, 0], true[:, 1])
    if not np.all(ok):
        k = int(np.flatnonzero(~ok)[0])
        raise ConfigError(
            where,
            f"leaves the terrain's grid at t={cfg.start_time_s + k * dt_s:.0f} s, "
            f"({true[k, 0]:.0f}, {true[k, 1]:.0f}) m (turns overshoot; keep legs away from the edge)",
        )
    t = cfg.start_time_s + dt_s * np.arange(len(true))
    depth = depth_profile(true[:, :2], seabed_depth, cfg, dt_s)
    dr, cov = dead_reckon(true, dt_s, cfg.dr, rng)
    return VehicleTrack(name=cfg.name, t_s=t, true=true, depth_m=depth, dr=dr, dr_cov=cov)

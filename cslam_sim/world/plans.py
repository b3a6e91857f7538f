"""Survey plans: ``lawnmower``, ``waypoints``, ``circle`` and ``gantry``.

A plan is turned into a polyline of waypoints in the local ENU frame; the vehicle model
(``vehicles.py``) follows it at constant speed with a turn-rate limit, heading along the
track. A *holonomic* plan kind (``holonomic = True`` on its model: ``gantry``, the CNC
gantry of the MSS paper's pool experiments, section VI) is instead flown at a constant
heading through sharp corners. Each kind registers its waypoint function in ``PLANS``
together with its parameter model, and ``PlanConfig`` (``vehicles[].plan``) validates
through that registry.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cslam_sim.core.plugins import plugin_field
from cslam_sim.core.registry import Registry

PLANS: Registry = Registry("plan")


class _Plan(BaseModel):
    model_config = ConfigDict(extra="forbid")

    holonomic: ClassVar[bool] = False
    """False: the vehicle steers along the track with a turn-rate limit; True: it
    translates along the waypoints at the constant heading ``heading_deg`` of the plan,
    through sharp corners (``cslam_sim.world.vehicles.simulate_holonomic_track``)."""


class LawnmowerPlan(_Plan):
    kind: Literal["lawnmower"] = "lawnmower"
    origin: tuple[float, float] = Field(description="Start of the first leg, local ENU metres [x, y].")
    leg_length_m: float = Field(gt=0, description="Length of each survey leg (m).")
    spacing_m: float = Field(gt=0, description="Distance between adjacent legs (m).")
    legs: int = Field(ge=1, description="Number of legs.")
    heading_deg: float = Field(0.0, description="Direction of the first leg, degrees CCW from east.")
    turn: Literal["left", "right"] = Field(
        "left", description="Side to which the pattern steps over after each leg."
    )


class WaypointsPlan(_Plan):
    kind: Literal["waypoints"] = "waypoints"
    points: list[tuple[float, float]] = Field(
        min_length=2, description="Waypoints [[x, y], ...] in local ENU metres, visited in order."
    )
    loop: bool = Field(False, description="Return to the first waypoint at the end.")


class CirclePlan(_Plan):
    kind: Literal["circle"] = "circle"
    center: tuple[float, float] = Field(description="Circle centre, local ENU metres [x, y].")
    radius_m: float = Field(gt=0, description="Circle radius (m).")
    laps: float = Field(1.0, gt=0, description="Number of laps.")
    clockwise: bool = Field(False, description="Direction of travel.")
    start_angle_deg: float = Field(-90.0, description="Polar angle of the start point on the circle.")


class GantryPlan(_Plan):
    """Waypoints flown at a constant heading with sharp corners, like a CNC gantry."""

    kind: Literal["gantry"] = "gantry"
    holonomic: ClassVar[bool] = True
    points: list[tuple[float, float]] = Field(
        min_length=2, description="Waypoints [[x, y], ...] in local ENU metres, visited in order "
        "along straight lines (corners are not rounded)."
    )
    heading_deg: float = Field(
        0.0, description="Constant heading of the carriage (and its sensors), degrees CCW from east."
    )
    loop: bool = Field(False, description="Return to the first waypoint at the end of each lap.")
    laps: int = Field(1, ge=1, le=1000, description="Times the waypoints are flown in a row.")


PlanConfig = plugin_field(PLANS)
"""``vehicles[].plan``: ``kind`` plus that plan kind's parameters."""


@PLANS.register("lawnmower", config=LawnmowerPlan)
def lawnmower_waypoints(plan: LawnmowerPlan) -> np.ndarray:
    h = np.deg2rad(plan.heading_deg)
    along = np.array([np.cos(h), np.sin(h)])
    side = np.array([-np.sin(h), np.cos(h)]) * (1.0 if plan.turn == "left" else -1.0)
    o = np.asarray(plan.origin, dtype=float)
    pts = []
    for k in range(plan.legs):
        start = o + side * plan.spacing_m * k
        a, b = (start, start + along * plan.leg_length_m)
        if k % 2:
            a, b = b, a
        pts.extend([a, b])
    return np.array(pts)


@PLANS.register("waypoints", config=WaypointsPlan)
def waypoints_waypoints(plan: WaypointsPlan) -> np.ndarray:
    pts = np.asarray(plan.points, dtype=float)
    return np.vstack([pts, pts[:1]]) if plan.loop else pts


@PLANS.register("circle", config=CirclePlan)
def circle_waypoints(plan: CirclePlan) -> np.ndarray:
    n = max(int(np.ceil(72 * plan.laps)), 8)
    sign = -1.0 if plan.clockwise else 1.0
    ang = np.deg2rad(plan.start_angle_deg) + sign * np.linspace(0.0, 2 * np.pi * plan.laps, n + 1)
    c = np.asarray(plan.center, dtype=float)
    return c + plan.radius_m * np.c_[np.cos(ang), np.sin(ang)]


@PLANS.register("gantry", config=GantryPlan)
def gantry_waypoints(plan: GantryPlan) -> np.ndarray:
    pts = np.asarray(plan.points, dtype=float)
    lap = np.vstack([pts, pts[:1]]) if plan.loop else pts
    laps = [lap] + [lap[1:] if np.array_equal(lap[0], lap[-1]) else lap] * (plan.laps - 1)
    return np.vstack(laps)


def plan_waypoints(plan: BaseModel) -> np.ndarray:
    """(K, 2) waypoints of a plan."""
    return PLANS.get(plan.kind)(plan)  # type: ignore[attr-defined]

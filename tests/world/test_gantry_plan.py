"""The ``gantry`` plan kind: waypoints flown at a constant heading through sharp corners
(the MSS paper's pool gantry), DR at 20 Hz over it, and the other plan kinds unchanged."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.scenario import load_scenario
from cslam_sim.world.plans import GantryPlan, plan_waypoints
from cslam_sim.world.terrain import build_terrain
from cslam_sim.world.vehicles import VehicleConfig, build_track, simulate_holonomic_track

ROOT = Path(__file__).resolve().parents[2]
TANK = {"kind": "plane", "slope_deg": 0.0, "extent_m": [4.6, 2.6], "resolution_m": 0.05,
        "mean_depth_m": 1.5}
RECT = [[0.8, 0.6], [3.8, 0.6], [3.8, 2.0], [0.8, 2.0]]


def _track(plan: dict, rate_hz: float, duration_s: float = 300.0, noise: float = 6e-4,
           terrain_cfg: dict = TANK, seed: int = 7):
    terrain = build_terrain(terrain_cfg, np.random.default_rng(0))
    cfg = VehicleConfig(name="g", plan=plan, speed_mps=0.05, depth_m=0.75,
                        dr={"noise_level": noise, "rate_hz": rate_hz})
    return build_track(0, cfg, terrain.depth, terrain.contains, duration_s, 1.0 / rate_hz,
                       np.random.default_rng(seed))


def _distance_to_polyline(p: np.ndarray, wps: np.ndarray) -> np.ndarray:
    a, b = wps[:-1], wps[1:]
    ab = b - a
    t = np.clip(np.einsum("nkd,kd->nk", p[:, None, :] - a[None], ab) / np.einsum("kd,kd->k", ab, ab),
                0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)


def test_gantry_keeps_its_heading_through_the_corners_of_a_rectangle() -> None:
    """Every pose of a rectangle flown by the gantry has the plan's heading, lies on the
    rectangle's sides (no rounding) and passes through each corner; the speed is constant.
    The same rectangle as a ``waypoints`` plan turns its heading and cuts the corners."""
    plan = {"kind": "gantry", "points": RECT, "loop": True, "laps": 2, "heading_deg": 30.0}
    track = _track(plan, rate_hz=20.0)
    wps = plan_waypoints(GantryPlan(**{k: v for k, v in plan.items() if k != "kind"}))
    assert len(wps) == 9  # two closed laps: 4 + 1 + 4 points
    assert np.all(track.true[:, 2] == track.true[0, 2]) and np.isclose(track.true[0, 2], np.deg2rad(30.0))
    assert _distance_to_polyline(track.true[:, :2], wps).max() < 1e-9
    corner_gap = np.linalg.norm(track.true[:, None, :2] - np.asarray(RECT)[None], axis=2).min(axis=0)
    assert corner_gap.max() < 1e-9  # the corners' arc lengths are multiples of the 2.5 mm step
    step = np.linalg.norm(np.diff(track.true[:, :2], axis=0), axis=1)
    assert np.allclose(step, 0.05 / 20.0, atol=1e-12)
    # the plan ends at its last waypoint (2 laps x 8.8 m at 0.05 m/s = 352 s > 300 s: duration)
    assert len(track.t_s) == 300 * 20 + 1
    # steered (1 m turning radius at 3 deg/s): room to overshoot the corners
    shifted = (np.asarray(RECT) + 5.0).tolist()
    steered = _track({"kind": "waypoints", "points": shifted, "loop": True}, rate_hz=20.0,
                     terrain_cfg={**TANK, "extent_m": [14.0, 12.0]})
    assert np.ptp(steered.true[:, 2]) > 3.0  # heading follows the track
    gap = np.linalg.norm(steered.true[:, None, :2] - np.asarray(shifted)[1:3][None], axis=2)
    assert gap.min(axis=0).max() > 0.05  # corners cut


def test_holonomic_track_skips_repeated_points_and_stops_at_the_end() -> None:
    wps = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    poses = simulate_holonomic_track(wps, 0.5, -0.3, 0.1, 10_000)
    assert len(poses) == 41 and np.allclose(poses[-1, :2], [1.0, 1.0])
    assert np.allclose(poses[10, :2], [0.5, 0.0]) and np.all(poses[:, 2] == poses[0, 2])
    assert np.isclose(poses[0, 2], -0.3)
    assert len(simulate_holonomic_track(wps, 0.5, 0.0, 0.1, 7)) == 7


def test_dr_at_20_hz_over_a_gantry_run_drifts_as_at_1_hz() -> None:
    """DR steps at 20 Hz on a gantry track: the body increments are sideways at constant
    heading, the noise per second does not depend on the rate (Q·dt per step), so the
    mean position error over 300 s at L = 6e-4 is of the random walk's size (≈ 0.35 m,
    spread over seeds) at both rates, and the propagated covariance grows as L·t."""
    plan = {"kind": "gantry", "points": RECT, "loop": True, "laps": 3}
    errs = {}
    for rate in (1.0, 20.0):
        runs = [_track(plan, rate, seed=s) for s in range(8)]
        errs[rate] = np.mean([np.linalg.norm(t.dr[:, :2] - t.true[:, :2], axis=1).mean() for t in runs])
        cov = runs[0].dr_cov[-1]
        assert np.isclose(cov[0, 0] + cov[1, 1], 2 * 6e-4 * 300.0, rtol=0.05)
    assert 0.2 < errs[1.0] < 0.55 and 0.2 < errs[20.0] < 0.55
    track = _track(plan, 20.0)
    inc = se2.between(track.true[:-1], track.true[1:])
    assert np.all(inc[:, 2] == 0.0) and np.abs(inc[:, 1]).max() > 0.002  # sideways steps


def test_a_gantry_plan_validates_in_a_scenario() -> None:
    sc = load_scenario(ROOT / "scenarios" / "default.yaml", overrides=[
        "vehicles.0.plan={kind: gantry, points: [[500, 500], [900, 500], [900, 800]], heading_deg: 90}"])
    plan = sc.vehicles[0].plan
    assert isinstance(plan, GantryPlan) and plan.holonomic and plan.heading_deg == 90.0
    assert sc.model_dump(mode="json")["vehicles"][0]["plan"]["kind"] == "gantry"


# The tracks of the plan kinds that existed before the gantry, pinned: every 10th state
# (every 100th at 20 Hz) of t, true pose, depth, DR pose and DR covariance, and each
# array's sum of absolute values. They were written by code whose tracks hash (rounded to
# 1e-9) exactly as before the gantry kind was added, with numpy's and OpenBLAS's AVX2
# kernels (NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL" OPENBLAS_CORETYPE=Haswell, the
# machine the hashes were first taken on). Compared to 1e-9: the AVX-512 kernels differ
# in the last bits, which a hash of rounded values does not survive.
REFERENCE = Path(__file__).resolve().parents[1] / "data" / "tracks_before_gantry.npz"
EXISTING = [("lawnmower", 1.0), ("lawnmower", 20.0), ("waypoints", 1.0), ("circle", 1.0)]
OLD_PLANS = {
    "lawnmower": {"kind": "lawnmower", "origin": [300, 300], "leg_length_m": 900, "spacing_m": 150,
                  "legs": 3, "heading_deg": 20},
    "waypoints": {"kind": "waypoints", "points": [[200, 200], [900, 300], [700, 1100], [300, 900]],
                  "loop": True},
    "circle": {"kind": "circle", "center": [1000, 1000], "radius_m": 300, "laps": 1.5,
               "clockwise": True},
}
FIELDS = ("t_s", "true", "depth_m", "dr", "dr_cov")


def _old_kind_track(kind: str, rate_hz: float):
    terrain = build_terrain({"kind": "plane", "slope_deg": 0.0, "extent_m": [2000, 2000],
                             "resolution_m": 5.0, "mean_depth_m": 80.0}, np.random.default_rng(0))
    cfg = VehicleConfig(name="v", plan=OLD_PLANS[kind], altitude_m=20.0,
                        dr={"noise_level": 0.05, "rate_hz": rate_hz})
    return build_track(0, cfg, terrain.depth, terrain.contains, 1500.0, 1.0 / rate_hz,
                       np.random.default_rng(7))


def _pinned(kind: str, rate_hz: float) -> dict[str, np.ndarray]:
    tr = _old_kind_track(kind, rate_hz)
    every = 100 if rate_hz > 1 else 10
    out = {}
    for name in FIELDS:
        a = np.asarray(getattr(tr, name), dtype=float)
        out[f"{kind}_{rate_hz:g}hz_{name}"] = a[::every]
        out[f"{kind}_{rate_hz:g}hz_{name}_abs_sum"] = np.array([np.abs(a).sum(), a.size])
    return out


@pytest.mark.parametrize(("kind", "rate_hz"), EXISTING, ids=[f"{k}-{r:g}hz" for k, r in EXISTING])
def test_existing_plan_kinds_give_the_same_tracks(kind: str, rate_hz: float) -> None:
    ref = np.load(REFERENCE)
    for key, value in _pinned(kind, rate_hz).items():
        np.testing.assert_allclose(value, ref[key], rtol=1e-9, atol=1e-9, err_msg=key)

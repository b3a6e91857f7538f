"""MBES ray casting against analytic seabeds."""

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.sensors.config import MbesConfig
from cslam_sim.sensors.mbes import Mbes


def plane_depth(d0: float, gx: float, gy: float):
    def f(x, y):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        out = d0 + gx * x + gy * y
        inside = (np.abs(x) < 5000) & (np.abs(y) < 5000)
        return np.where(inside, out, np.nan)
    return f


@pytest.mark.parametrize("slope", [(0.0, 0.0), (0.05, 0.0), (0.0, 0.15), (0.1, -0.08)])
@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.1])
def test_noise_free_ranges_hit_the_plane(slope, yaw):
    """Every returned point lies on the analytic plane (flat and sloped) to < 1 mm."""
    depth = plane_depth(150.0, *slope)
    cfg = MbesConfig(range_noise_frac=0.0, dropout_prob=0.0)
    m = Mbes(cfg, depth, np.random.default_rng(0))
    pose = np.array([100.0, -50.0, yaw])
    pts = m.ping(pose, 80.0)
    assert len(pts) == cfg.beams
    c, s = np.cos(yaw), np.sin(yaw)
    xw = pose[0] + c * pts[:, 0] - s * pts[:, 1]
    yw = pose[1] + s * pts[:, 0] + c * pts[:, 1]
    assert np.abs(pts[:, 2] - depth(xw, yw)).max() < 1e-3


def test_flat_seabed_geometry():
    """On a flat seabed at altitude h the beam at angle α has slant range h / cos α."""
    cfg = MbesConfig(range_noise_frac=0.0, dropout_prob=0.0, beams=11, swath_deg=100)
    m = Mbes(cfg, plane_depth(100.0, 0, 0), np.random.default_rng(0))
    s = m.slant_ranges(np.array([0.0, 0.0, 0.3]), 40.0)
    assert s == pytest.approx(60.0 / np.cos(m.angles), rel=1e-6)


def test_range_noise_is_proportional_to_range():
    """With noise on, the relative range error has the configured standard deviation."""
    cfg = MbesConfig(range_noise_frac=0.01, dropout_prob=0.0, beams=512)
    m = Mbes(cfg, plane_depth(100.0, 0, 0), np.random.default_rng(3))
    exact = m.slant_ranges(np.array([0.0, 0.0, 0.0]), 40.0)
    rel = []
    for _ in range(20):
        pts = m.ping(np.array([0.0, 0.0, 0.0]), 40.0)
        s_meas = np.hypot(pts[:, 1], pts[:, 2] - 40.0)
        rel.append(s_meas / exact - 1.0)
    rel = np.concatenate(rel)
    assert rel.std() == pytest.approx(0.01, rel=0.1)
    assert abs(rel.mean()) < 0.002


def test_max_range_and_dropouts():
    cfg = MbesConfig(range_noise_frac=0.0, dropout_prob=0.25, beams=400, max_range_m=90.0)
    m = Mbes(cfg, plane_depth(100.0, 0, 0), np.random.default_rng(1))
    pts = m.ping(np.array([0.0, 0.0, 0.0]), 40.0)
    s = np.hypot(pts[:, 1], pts[:, 2] - 40.0)
    assert s.max() <= 90.0 + 1e-9
    within = np.sum(60.0 / np.cos(m.angles) <= 90.0)
    assert 0.6 * within < len(pts) < 0.9 * within


def test_steep_wall_occludes():
    """A raised plateau to port whose wall faces the vehicle: port beams stop on the wall
    (x ≈ 100 m) instead of passing through it to where a flat seabed would be (138 m)."""
    cols = np.arange(400)[None, :]
    g = Grid(z=np.where(cols < 220, 100.0, 50.0) * np.ones((400, 1)), x0=-1000.0, y0=-1000.0,
             resolution_m=5.0)  # depth 50 m for x >= 100 m
    m = Mbes(MbesConfig(range_noise_frac=0.0, dropout_prob=0.0), g.sample, np.random.default_rng(0))
    pts = m.ping(np.array([0.0, 0.0, -np.pi / 2]), 20.0)  # heading south: port is +x
    xw = pts[:, 1]
    assert xw.max() < 105.0
    on_wall = xw > 97.5
    assert on_wall.sum() > 5
    assert np.all(pts[on_wall, 2] < 100.0 - 1e-6)

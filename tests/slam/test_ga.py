"""GA CSLAM baseline: genetic-algorithm registration on the overlap MSE, its operators
(SBX, polynomial mutation) and the diversity-adaptive rates."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.core.se2 import transform_points, wrap_angle
from cslam_sim.errors import ConfigError
from cslam_sim.slam.ga import (
    GaConfig,
    _polynomial_mutation,
    _sbx,
    adaptive_rates,
    genome_to_pose,
    register_ga,
)
from cslam_sim.world.terrain import build_terrain

CELL_M = 5.0
TRUE_GENOME = np.array([12.0, -7.0, np.radians(2.0)])
BOX = np.array([[-30.0, 30.0], [-30.0, 30.0], [np.radians(-5.0), np.radians(5.0)]])


def _grid(terrain, frame, x0, y0, n, rng, dz=0.0) -> Grid:
    c = (np.arange(n) + 0.5) * CELL_M
    gx, gy = np.meshgrid(x0 + c, y0 + c)
    w = transform_points(frame, np.column_stack([gx.ravel(), gy.ravel()]))
    z = terrain.depth(w[:, 0], w[:, 1]).reshape(n, n)
    return Grid(z + rng.normal(0, 0.2, z.shape) - dz, x0, y0, CELL_M)


@pytest.fixture(scope="module")
def grids():
    """dst: a world crop; src: a 60×60 crop whose frame is off by TRUE_GENOME (shift and
    yaw about the source centre), depth offset 1 m."""
    terrain = build_terrain({"kind": "fractal", "extent_m": [1500, 1500], "seed": 8},
                            np.random.default_rng(0))
    rng = np.random.default_rng(1)
    dst = _grid(terrain, np.zeros(3), 500.0, 500.0, 70, rng)
    centre = np.array([560.0 + 150.0, 540.0 + 150.0])
    true_pose = genome_to_pose(TRUE_GENOME, centre)
    src = _grid(terrain, true_pose, 560.0, 540.0, 60, rng, dz=1.0)
    far = _grid(terrain, np.zeros(3), 1100.0, 1100.0, 60, rng)
    return src, dst, far, true_pose, centre


FAST = GaConfig(max_cells=600)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_ga_finds_known_shift_in_small_box(grids, seed: int) -> None:
    """Within a ±30 m, ±5° box the GA recovers the transform to under a cell and 0.5°,
    and the depth offset to 0.2 m."""
    src, dst, _, true_pose, centre = grids
    res = register_ga(src, dst, BOX, np.random.default_rng(seed), FAST)
    err = np.linalg.norm(transform_points(res.pose, centre[None])
                         - transform_points(true_pose, centre[None]))
    assert res.success, res.message
    assert err < CELL_M and abs(np.degrees(wrap_angle(res.pose[2] - true_pose[2]))) < 0.5
    assert abs(res.dz - 1.0) < 0.2 and res.cost < 1.0 and res.method == "ga"
    assert res.inliers.size > 0.2 * 600


def test_ga_is_seeded(grids) -> None:
    """The same generator seed gives the bit-identical result."""
    src, dst, *_ = grids
    a = register_ga(src, dst, BOX, np.random.default_rng(7), FAST)
    b = register_ga(src, dst, BOX, np.random.default_rng(7), FAST)
    assert np.array_equal(a.pose, b.pose) and a.dz == b.dz and a.cost == b.cost


def test_ga_refuses_a_different_place(grids) -> None:
    """A source from elsewhere never fits: the best MSE stays above the threshold."""
    _, dst, far, *_ = grids
    res = register_ga(far.with_z(far.z), dst, BOX, np.random.default_rng(0), FAST)
    assert not res.success and res.cost > 1.0


def test_sbx_and_mutation_respect_bounds_and_sbx_preserves_mean() -> None:
    """SBX children are symmetric about the parents' mean (unclipped); both operators keep
    genes inside the box."""
    rng = np.random.default_rng(0)
    lo, hi = np.array([-1e6, -1e6, -1e6]), np.array([1e6, 1e6, 1e6])
    p1, p2 = rng.normal(0, 5, (500, 3)), rng.normal(0, 5, (500, 3))
    c1, c2 = _sbx(p1, p2, lo, hi, 15.0, rng)
    assert np.allclose(c1 + c2, p1 + p2)
    lo, hi = BOX[:, 0], BOX[:, 1]
    x = lo + (hi - lo) * rng.random((500, 3))
    c1, c2 = _sbx(x, x[::-1], lo, hi, 2.0, rng)
    m = _polynomial_mutation(x, lo, hi, 1.0, 1.0, rng)
    for arr in (c1, c2, m):
        assert np.all(arr >= lo) and np.all(arr <= hi)
    assert np.mean(m != x) > 0.9


def test_rates_adapt_to_population_diversity() -> None:
    """A diverse population gets pc_max / pm_min; a collapsed one pc_min / pm_max."""
    cfg = GaConfig()
    rng = np.random.default_rng(0)
    lo, hi = BOX[:, 0], BOX[:, 1]
    diverse = lo + (hi - lo) * rng.random((100, 3))
    d0 = float(np.mean(diverse.std(axis=0) / (hi - lo)))
    pc, pm, ratio = adaptive_rates(diverse, lo, hi, d0, cfg)
    assert ratio == pytest.approx(1.0) and pc == pytest.approx(cfg.pc_max)
    collapsed = np.tile(diverse[:1], (100, 1))
    pc, pm, ratio = adaptive_rates(collapsed, lo, hi, d0, cfg)
    assert ratio == pytest.approx(0.0, abs=1e-9)
    assert pc == pytest.approx(cfg.pc_min) and pm == pytest.approx(cfg.pm_max)


def test_bad_search_box_is_rejected(grids) -> None:
    """A box that is not (3, 2) with lower <= upper raises ConfigError."""
    src, dst, *_ = grids
    with pytest.raises(ConfigError):
        register_ga(src, dst, np.zeros((2, 2)), np.random.default_rng(0))
    with pytest.raises(ConfigError):
        register_ga(src, dst, BOX[:, ::-1], np.random.default_rng(0))

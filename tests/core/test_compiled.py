"""The compiled loops (cslam_sim.core.compiled) against their numpy reference: bilinear
sampling of a grid and of a terrain give the same values bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core import compiled
from cslam_sim.core.grid import Grid
from cslam_sim.world.terrain import base

pytestmark = pytest.mark.skipif(not compiled.available(), reason="numba is not installed")


def _grid_and_points(dtype, n: int = 50_000):
    rng = np.random.default_rng(4)
    z = (1500.0 + rng.normal(0, 3, (60, 80))).astype(dtype)
    z[10:13, 20:24] = np.nan  # a hole: NaN next to it
    grid = Grid(z=z, x0=-10.0, y0=5.0, resolution_m=2.0)
    x0, x1, y0, y1 = grid.extent
    x = rng.uniform(x0 - 3, x1 + 3, n)
    y = rng.uniform(y0 - 3, y1 + 3, n)
    x[:100], y[100:200] = x0, y1  # on the edges (inside) and in the held half cell
    x[200:300] = x0 + 0.5 * grid.resolution_m
    return grid, x, y


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_grid_sample_compiled_equals_numpy(monkeypatch, dtype) -> None:
    grid, x, y = _grid_and_points(dtype)
    monkeypatch.setattr(compiled, "wanted", lambda n_points: False)
    ref = grid.sample(x, y)
    ref_2d = grid.sample(x.reshape(250, 200), y.reshape(250, 200))
    monkeypatch.setattr(compiled, "wanted", lambda n_points: True)
    got = grid.sample(x, y)
    np.testing.assert_array_equal(got, ref)
    np.testing.assert_array_equal(grid.sample(x.reshape(250, 200), y.reshape(250, 200)), ref_2d)
    assert got.dtype == ref.dtype == np.float64
    assert np.isnan(ref).any() and np.isfinite(ref).sum() > 40_000


def test_terrain_bilinear_compiled_equals_numpy(monkeypatch) -> None:
    grid, x, y = _grid_and_points(np.float32)
    zf = np.asarray(grid.z, dtype=float).ravel()
    monkeypatch.setattr(compiled, "wanted", lambda n_points: False)
    ref = base._sample_bilinear(grid, x, y, zf)
    monkeypatch.setattr(compiled, "wanted", lambda n_points: True)
    np.testing.assert_array_equal(base._sample_bilinear(grid, x, y, zf), ref)
    assert np.isnan(ref).any() and np.isfinite(ref).sum() > 40_000


def _rough_terrain_with_a_hole():
    from cslam_sim.world.terrain.base import Terrain

    rng = np.random.default_rng(7)
    z = 150.0 + np.cumsum(rng.normal(0, 0.6, (300, 300)), axis=0)  # steep ridges occlude
    z[100:130, 90:140] = np.nan  # rays land in it, pass over it, or end on its far edge
    return Terrain(grid=Grid(z=z, x0=0.0, y0=0.0, resolution_m=2.0), name="test")


def test_compiled_ray_march_equals_the_numpy_march_bit_for_bit(monkeypatch) -> None:
    """The multibeam's march as one compiled loop (``Terrain.bracket_straight_rays``) gives
    the numpy march's brackets, and so the same slant ranges, over ridges and a hole."""
    from cslam_sim.sensors.config import MbesConfig
    from cslam_sim.sensors.mbes import Mbes
    from cslam_sim.world import raycast
    from cslam_sim.world.terrain.base import Terrain

    terrain = _rough_terrain_with_a_hole()
    rng = np.random.default_rng(3)
    poses = np.column_stack([rng.uniform(60, 540, 120), rng.uniform(60, 540, 120),
                             rng.uniform(-np.pi, np.pi, 120)])
    poses[:20, :2] = rng.uniform(180, 280, (20, 2))  # over and around the hole
    depths = rng.uniform(60.0, 120.0, 120)
    mbes = Mbes(MbesConfig(), terrain, np.random.default_rng(0))
    numpy_bracket, compiled_bracket = raycast.march_bracket, Terrain.bracket_straight_rays
    seen: dict[str, list] = {"numpy": [], "compiled": []}

    def numpy_spy(gap, s_grid, refine_steps):  # noqa: ANN001, ANN202 - march_bracket's own
        seen["numpy"].append(numpy_bracket(gap, s_grid, refine_steps))
        return seen["numpy"][-1]

    def compiled_spy(self, rays, s_grid, refine_steps):  # noqa: ANN001, ANN202
        seen["compiled"].append(compiled_bracket(self, rays, s_grid, refine_steps))
        return seen["compiled"][-1]

    monkeypatch.setattr(raycast, "march_bracket", numpy_spy)
    monkeypatch.setattr(Terrain, "bracket_straight_rays", compiled_spy)
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: False)
    ref = mbes.slant_ranges_many(poses, depths)
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: True)
    got = mbes.slant_ranges_many(poses, depths)
    np.testing.assert_array_equal(got, ref)
    assert np.isnan(ref).mean() > 0.01 and np.isfinite(ref).mean() > 0.5
    (want,), (have,) = seen["numpy"], seen["compiled"][1:]  # the first: None, not wanted
    assert seen["compiled"][0] is None and len(have) == len(want) == 8
    crossed, has = want[1], want[2]
    assert 0.5 < crossed.mean() < 1.0 and (crossed & ~has).any() and has.any()
    for k, (h, w) in enumerate(zip(have, want)):
        assert h.dtype == w.dtype
        # the bracket and its gaps matter only for rays that cross (the rest end at +inf)
        np.testing.assert_array_equal(h[crossed] if k >= 4 else h, w[crossed] if k >= 4 else w)
    glo, ghi = want[6][crossed], want[7][crossed]
    assert (~np.isfinite(glo) | ~np.isfinite(ghi)).any()  # some brackets closed on the hole


def test_the_ray_march_is_not_compiled_on_a_grid_too_small_to_interpolate(monkeypatch) -> None:
    from cslam_sim.world.terrain.base import Terrain

    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: True)
    one_row = Terrain(grid=Grid(z=np.full((1, 50), 100.0), x0=0.0, y0=0.0, resolution_m=1.0),
                      name="test")
    rays = tuple(np.zeros(3) for _ in range(7))
    assert one_row.bracket_straight_rays(rays, np.ones((4, 3)), 5) is None


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_points_moved_pose_by_pose_compiled_equal_numpy(monkeypatch, dtype) -> None:
    """``se2.transform_per_pose`` (a submap's soundings to its anchor or the world, scoring's
    re-rendering): the compiled loop stores numpy's float64 arithmetic in the output's
    dtype, point for point, for points and output of either precision."""
    from cslam_sim.core import se2

    rng = np.random.default_rng(11)
    poses = np.column_stack([rng.uniform(-3e3, 3e3, 300), rng.uniform(-3e3, 3e3, 300),
                             rng.uniform(-np.pi, np.pi, 300)])
    pts = rng.normal(0, 40, (60_000, 3)).astype(dtype)
    index = np.sort(rng.integers(0, 300, 60_000)).astype(np.uint16)
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: False)
    ref = se2.transform_per_pose(poses, pts, index, np.empty(pts.shape, dtype=dtype))
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: True)
    got = se2.transform_per_pose(poses, pts, index, np.empty(pts.shape, dtype=dtype))
    assert got.dtype == ref.dtype == dtype
    np.testing.assert_array_equal(got, ref)
    np.testing.assert_array_equal(got[:, 2], pts[:, 2])
    one = se2.transform_points(poses[index[5]], pts[5:6].astype(float))[0]
    assert np.allclose(got[5], one, atol=1e-3 if dtype == np.float32 else 1e-9)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("columns", [2, 3])
def test_points_moved_by_one_pose_compiled_equal_numpy(monkeypatch, dtype, columns) -> None:
    """``se2.transform_points`` (a submap's soundings to the world at its anchor, as scoring
    places them): the compiled loop gives numpy's float64 numbers from float32 or float64
    points, the depth column copied, a NaN row staying NaN."""
    from cslam_sim.core import se2

    rng = np.random.default_rng(12)
    pts = rng.normal(0, 60, (50_000, columns)).astype(dtype)
    pts[7] = np.nan
    pose = np.array([1834.25, -2210.5, 2.61])
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: False)
    ref = se2.transform_points(pose, pts)
    monkeypatch.setattr(compiled, "wanted", lambda n_points, min_points=0: True)
    got = se2.transform_points(pose, pts)
    assert got.dtype == ref.dtype == np.float64 and got.shape == ref.shape == pts.shape
    np.testing.assert_array_equal(got, ref)
    assert np.isnan(got[7]).all() and np.isfinite(np.delete(got, 7, axis=0)).all()
    if columns == 3:
        np.testing.assert_array_equal(got[:, 2], pts[:, 2].astype(float))
    strided = pts[::2]  # a view, not contiguous
    np.testing.assert_array_equal(se2.transform_points(pose, strided), ref[::2])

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

"""IDW gridding."""

import numpy as np
import pytest

from cslam_sim.core import compiled
from cslam_sim.mapping.gridding import idw_grid, idw_rows


def test_idw_recovers_a_plane():
    """IDW of dense samples of a plane reproduces it at interior cell centres."""
    rng = np.random.default_rng(0)
    xy = rng.uniform(0, 300, (60000, 2))
    z = 50 + 0.1 * xy[:, 0] - 0.05 * xy[:, 1]
    g = idw_grid(np.c_[xy, z], 5.0)
    xs, ys = g.cell_centers()
    X, Y = np.meshgrid(xs, ys)
    err = np.abs(g.z - (50 + 0.1 * X - 0.05 * Y))
    # IDW is a local weighted mean: interior errors stay well below the depth change
    # across one cell (|∇z|·r = 0.56 m) and average out
    assert np.nanmax(err[2:-2, 2:-2]) < 0.25 * np.hypot(0.1, 0.05) * 5.0
    assert np.nanmean(err[2:-2, 2:-2]) < 0.03
    assert np.isfinite(g.z[2:-2, 2:-2]).all()


def test_idw_leaves_empty_cells_nan_and_snaps_origin():
    pts = np.array([[12.0, 7.0, 1.0], [13.0, 8.0, 3.0], [61.0, 44.0, 5.0]])
    g = idw_grid(pts, 5.0)
    assert g.x0 % 5.0 == 0 and g.y0 % 5.0 == 0
    assert np.isnan(g.z).sum() > 0.8 * g.z.size
    i, j = g.xy_to_ij(np.array([61.0]), np.array([44.0]))
    assert g.z[int(round(i[0])), int(round(j[0]))] == 5.0


@pytest.mark.skipif(not compiled.available(), reason="numba is not installed")
@pytest.mark.parametrize("radius", [0.49, 1.0, 1.5])
def test_compiled_idw_equals_the_numpy_pass_bit_for_bit(monkeypatch, radius: float) -> None:
    """The compiled loop adds each offset's terms in point order, as ``np.add.at`` does:
    the same grid bit for bit, for a band of rows too, with -0.0 depths and points on the
    rows' edges."""
    rng = np.random.default_rng(3)
    n = 30_000
    pts = np.c_[rng.uniform(-3, 203, n), rng.uniform(-3, 63, n), -40 + rng.normal(0, 1, n)]
    pts[:50, 2] = -0.0
    pts[50:100, 1] = 20.0  # on a row edge (2 m cells)
    monkeypatch.setattr(compiled, "wanted", lambda n_points: False)
    ref = idw_rows(pts, 0.0, 0.0, 2.0, (0, 30), 100, radius_cells=radius)
    ref_band = idw_rows(pts, 0.0, 0.0, 2.0, (10, 20), 100, radius_cells=radius)
    monkeypatch.setattr(compiled, "wanted", lambda n_points: True)
    np.testing.assert_array_equal(idw_rows(pts, 0.0, 0.0, 2.0, (0, 30), 100, radius_cells=radius), ref)
    np.testing.assert_array_equal(idw_rows(pts, 0.0, 0.0, 2.0, (10, 20), 100, radius_cells=radius), ref_band)
    np.testing.assert_array_equal(ref_band, ref[10:20])
    assert np.isnan(ref).any() == (radius < 0.5) and np.isfinite(ref).sum() > 1000

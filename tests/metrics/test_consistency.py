"""Roman & Singh consistency error (docs/metrics.md): zero for a consistent map, growing
with misregistration, only multi-submap bins counted, equal to a direct per-bin fit."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest

from cslam_sim.metrics import cbee_kernel
from cslam_sim.metrics import consistency as cons
from cslam_sim.metrics.consistency import consistency_bins, consistency_error


def _rough_depth(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Smooth but strongly sloped relief (wavelengths 35–60 m, well above the shifts)."""
    return (100.0 + 10.0 * np.sin(2 * np.pi * x / 60.0) * np.cos(2 * np.pi * y / 50.0)
            + 3.0 * np.sin(2 * np.pi * (x + y) / 35.0))


def _two_submaps(rng: np.random.Generator, n: int = 20000, size_m: float = 200.0):
    a = rng.uniform(0, size_m, (n, 2))
    b = rng.uniform(0, size_m, (n, 2))
    return a, b


def test_plane_sampled_by_two_submaps_has_zero_error() -> None:
    """Two submaps sampling the same tilted plane (deep, off-origin) give ≈ 0."""
    rng = np.random.default_rng(1)
    a, b = _two_submaps(rng, n=5000, size_m=100.0)
    xy = np.vstack([a, b]) + 12_345.0
    depth = 2500.0 + 0.3 * xy[:, 0] - 0.2 * xy[:, 1]
    ids = np.repeat([0, 1], len(a))
    err = consistency_error(np.column_stack([xy, depth]), ids, 5.0)
    assert err < 1e-6


def test_error_grows_strictly_with_injected_submap_offset() -> None:
    """Shifting one submap by 0, 1, 2, 4, 8 m over rough terrain raises the error each time."""
    rng = np.random.default_rng(2)
    a, b = _two_submaps(rng)
    pa = np.column_stack([a, _rough_depth(a[:, 0], a[:, 1]) + rng.normal(0, 0.02, len(a))])
    pb = np.column_stack([b, _rough_depth(b[:, 0], b[:, 1]) + rng.normal(0, 0.02, len(b))])
    ids = np.repeat([0, 1], len(a))
    errors = []
    for shift_m in (0.0, 1.0, 2.0, 4.0, 8.0):
        moved = pb.copy()
        moved[:, 0] += shift_m
        errors.append(consistency_error(np.vstack([pa, moved]), ids, 5.0))
    assert np.all(np.diff(errors) > 0), errors
    assert errors[0] < 0.2 and errors[-1] > 5 * errors[0]


def test_single_submap_bins_are_ignored() -> None:
    """A rough region seen by one submap only does not count; disjoint submaps → NaN."""
    rng = np.random.default_rng(3)
    xy = rng.uniform(0, 50, (4000, 2))
    rough = np.column_stack([xy, rng.normal(100, 5.0, len(xy))])  # very "thick" cloud
    ids = np.zeros(len(xy), dtype=int)
    assert np.isnan(consistency_error(rough, ids, 5.0))
    # add a second submap on a plane far away: still no shared bin
    far = np.column_stack([xy + 1000.0, np.full(len(xy), 80.0)])
    both = np.vstack([rough, far])
    ids2 = np.repeat([0, 1], len(xy))
    assert np.isnan(consistency_error(both, ids2, 5.0))
    # overlap with a plane-sampling submap only in the x < 10 m strip of the rough one
    strip = np.column_stack([rng.uniform(0, 10, (500, 2)), np.full(500, 100.0)])
    res = consistency_bins(np.vstack([rough, strip]), np.r_[ids, np.ones(500, int)], 5.0)
    assert set(res.bin_cols.tolist()) <= {0, 1} and set(res.bin_rows.tolist()) <= {0, 1}
    assert res.n_bins == 4


def _loop_reference(points: np.ndarray, ids: np.ndarray, r: float) -> dict:
    bins: dict = defaultdict(list)
    for p, s in zip(points, ids, strict=True):
        bins[(int(np.floor(p[1] / r)), int(np.floor(p[0] / r)))].append((p, s))
    out = {}
    for key, items in bins.items():
        pts = np.array([p for p, _ in items])
        if len({s for _, s in items}) < 2 or len(pts) < 3:
            continue
        centred = pts - pts.mean(axis=0)
        normal = np.linalg.svd(centred)[2][-1]
        out[key] = float(np.std(centred @ normal))
    return out


def test_matches_direct_per_bin_loop() -> None:
    """Vectorised result equals a plain loop: per bin, SVD plane fit, std of residuals."""
    rng = np.random.default_rng(4)
    n = 3000
    xy = rng.uniform(-37.0, 41.0, (n, 2))
    pts = np.column_stack([xy, 50 + 0.1 * xy[:, 0] + rng.normal(0, 0.5, n)])
    ids = rng.integers(0, 3, n)
    ids[rng.random(n) < 0.3] = 7  # non-contiguous ids
    r = 4.0
    expected = _loop_reference(pts, ids, r)
    res = consistency_bins(pts, ids, r)
    got = {}
    for e, i, j in zip(res.bin_errors_m, res.bin_rows, res.bin_cols, strict=True):
        got[(int(i + round(res.y0 / r)), int(j + round(res.x0 / r)))] = float(e)
    assert got.keys() == expected.keys()
    for key in expected:
        assert got[key] == pytest.approx(expected[key], rel=1e-7, abs=1e-7)  # sqrt(eps·λmax) floor
    assert res.error_m == pytest.approx(np.mean(list(expected.values())), rel=1e-9)


def test_map_is_snapped_and_nan_outside_kept_bins() -> None:
    """The per-bin map sits on multiples of the resolution and holds exactly the kept bins."""
    rng = np.random.default_rng(5)
    xy = rng.uniform(3.0, 58.0, (5000, 2))
    pts = np.column_stack([xy, rng.normal(10, 1, len(xy))])
    err, grid = consistency_error(pts, rng.integers(0, 2, len(xy)), 5.0, return_map=True)
    assert grid.x0 == 0.0 and grid.y0 == 0.0 and grid.resolution_m == 5.0
    vals = grid.z[np.isfinite(grid.z)]
    assert vals.size == grid.z.size  # every bin holds both submaps here
    assert err == pytest.approx(float(np.mean(vals)), rel=1e-6)


def test_string_ids_nonfinite_points_and_empty_input() -> None:
    """Submap ids may be strings; NaN points are dropped; empty input gives NaN."""
    rng = np.random.default_rng(6)
    xy = rng.uniform(0, 20, (2000, 2))
    pts = np.column_stack([xy, 0.5 * xy[:, 0]])
    ids = np.where(rng.random(2000) < 0.5, "auv1/3", "auv2/0")
    pts[::50, 2] = np.nan
    assert consistency_error(pts, ids, 5.0) < 1e-6
    assert np.isnan(consistency_error(np.zeros((0, 3)), np.zeros(0, int), 5.0))
    with pytest.raises(ValueError):
        consistency_error(pts[:, :2], ids, 5.0)


def test_sparse_cloud_over_huge_extent() -> None:
    """Two far-apart clusters (a lattice of ~10^10 cells) are handled without dense arrays."""
    rng = np.random.default_rng(7)
    c1 = rng.uniform(0, 10, (500, 2))
    c2 = rng.uniform(0, 10, (500, 2)) + 4.0e5
    xy = np.vstack([c1, c2])
    pts = np.column_stack([xy, rng.normal(0, 1, 1000)])
    res = consistency_bins(pts, rng.integers(0, 2, 1000), 1.0)
    assert res.n_bins > 0 and np.isfinite(res.error_m)
    assert res.shape[0] * res.shape[1] > 1e10


def test_map_spans_kept_bins_only() -> None:
    """The error map is cropped to the bins that qualified, still on the snapped lattice."""
    rng = np.random.default_rng(8)
    solo = np.column_stack([rng.uniform(0, 100, (2000, 2)), rng.normal(0, 1, 2000)])
    shared = np.column_stack([rng.uniform(50, 60, (400, 2)), rng.normal(0, 1, 400)])
    ids = np.r_[np.zeros(2000, int), np.ones(400, int)]
    err, grid = consistency_error(np.vstack([solo, shared]), ids, 5.0, return_map=True)
    assert (grid.x0, grid.y0, grid.shape) == (50.0, 50.0, (2, 2))
    assert np.isfinite(grid.z).all() and err == pytest.approx(float(grid.z.mean()), rel=1e-6)
    _, empty = consistency_error(solo, np.zeros(2000, int), 5.0, return_map=True)
    assert empty.shape == (1, 1) and np.isnan(empty.z).all()


@pytest.mark.skipif(not cbee_kernel.available(), reason="numba is not installed")
@pytest.mark.parametrize("chunk", [1 << 20, 997])
def test_compiled_moments_equal_the_numpy_pass_bit_for_bit(chunk: int) -> None:
    """The compiled per-bin sums add the same terms in the same order as ``np.bincount``,
    slice by slice: count, mixed flag and scatter matrices identical, at kilometre depths
    and with the points' chunks cut mid-bin."""
    rng = np.random.default_rng(11)
    n = 20_000
    pts = np.c_[rng.uniform(0, 60, n), rng.uniform(0, 40, n), 3000 + rng.normal(0, 0.3, n)]
    codes = np.where(pts[:, 0] < 30, 0, rng.integers(1, 4, n))  # the west half one submap's
    occupied, bins, _, _ = cons._bin_points(pts[:, 0], pts[:, 1], 2.0)
    xyz = [pts[:, k] for k in range(3)]
    slices = cons._chunks(n, chunk)
    ref = cons._bin_moments(xyz, codes, bins, len(occupied), slices, compiled=False)
    got = cons._bin_moments(xyz, codes, bins, len(occupied), slices, compiled=True)
    for a, b in zip(ref, got):
        np.testing.assert_array_equal(a, b)
    assert ref[1].any() and not ref[1].all()  # some bins mixed, some of one submap

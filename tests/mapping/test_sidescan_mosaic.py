"""Ground-range mosaics (cslam_sim.mapping.sidescan_io.build_mosaic): a box's highlight
lands where the box is, the flat-bed and bathymetry corrections place the seabed, and the
tiled GeoTIFF reads back."""

from __future__ import annotations

import numpy as np
import tifffile

from cslam_sim.mapping.sidescan_io import build_mosaic, ground_ranges, write_mosaic_geotiff
from cslam_sim.mapping.waterfall import waterfall_from_pings
from cslam_sim.sensors.sidescan import Sidescan, SidescanConfig
from cslam_sim.world.terrain import build_terrain


def _pass(slope_deg, objects=(), y=100.0):
    world = build_terrain({"kind": "plane", "slope_deg": slope_deg, "direction_deg": 90.0,
                           "extent_m": [200, 220], "resolution_m": 0.5, "mean_depth_m": 40.0,
                           "seabed_backscatter": 0.001, "objects": list(objects)},
                          np.random.default_rng(0))
    n = 200
    poses = np.stack([np.linspace(85, 115, n), np.full(n, y), np.zeros(n)], 1)
    depth = world.seabed_depth(poses[:, 0], poses[:, 1]) - 10.0
    pings = Sidescan(SidescanConfig(), world, np.random.default_rng(1)).measure_many(poses, depth)
    return world, waterfall_from_pings(pings, poses, np.arange(n) * 0.1), depth


def test_flat_bed_mosaic_puts_the_highlight_on_the_box(tmp_path):
    box = {"kind": "box", "position_m": [100.0, 140.0], "length_m": 4, "width_m": 4,
           "height_m": 0.5, "backscatter": 0.03}
    _, wf, _ = _pass(0.0, [box])
    m = build_mosaic([wf], resolution_m=0.25)
    assert m.grid.resolution_m == 0.25
    z = np.asarray(m.grid.z, dtype=float)
    xs, ys = m.grid.cell_centers()
    near = (np.abs(ys - 140.0) < 10)[:, None] & (np.abs(xs - 100.0) < 10)[None, :]
    i, j = np.unravel_index(np.nanargmax(np.where(near, z, -np.inf)), z.shape)
    # on the 4 m box (its brightest return: the face towards the track, y = 138)
    assert abs(xs[j] - 100.0) <= 2.0 and abs(ys[i] - 140.0) <= 2.25
    path = tmp_path / "mosaic.tif"
    write_mosaic_geotiff(path, m)
    with tifffile.TiffFile(path) as tif:
        page = tif.pages[0]
        assert page.is_tiled and page.shape == z.shape
        np.testing.assert_allclose(page.asarray()[::-1], z, rtol=1e-6, equal_nan=True)  # no data: NaN


def test_slant_corrections_place_the_seabed():
    """Flat: exact on a flat bed. On a 5 deg slope the flat-bed conversion misplaces the
    far seabed by most of a metre; the bathymetry correction with the true depth puts every bin's
    ground range where its slant range meets the seabed."""
    world, wf, depth = _pass(0.0)
    s = (np.arange(wf.bins) + 0.5) * wf.bin_m
    g = ground_ranges(wf, "flat")[0]
    ok = np.isfinite(g)
    np.testing.assert_allclose(np.hypot(g[ok], wf.altitude_m[0]), s[ok], atol=1e-9)
    world, wf, depth = _pass(5.0)
    for side, sign in (("port", 1.0), ("starboard", -1.0)):
        gb = ground_ranges(wf, "bathymetry", world.depth, depth, side)[0]
        gf = ground_ranges(wf, "flat", side=side)[0]
        ok = np.isfinite(gb) & (s > 20)
        d = world.depth(wf.poses[0, 0] + 0 * gb[ok], wf.poses[0, 1] + sign * gb[ok]) - depth[0]
        np.testing.assert_allclose(np.hypot(gb[ok], d), s[ok], atol=0.02)
        assert np.nanmax(np.abs(gf[ok] - gb[ok])) > 0.5

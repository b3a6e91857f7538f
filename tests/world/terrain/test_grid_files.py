"""Real-grid loading (``kind: grid``): file round trips, row order, no-data holes, value
sign, CRS handling, mosaicking of adjacent files and input errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import tifffile

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError
from cslam_sim.world.terrain import build_terrain
from cslam_sim.world.terrain.geodesy import EARTH_RADIUS_M, lonlat_to_mercator
from cslam_sim.io.netcdf import write_netcdf
from cslam_sim.io.pointcloud import write_xyz
from cslam_sim.io.raster import write_geotiff
from cslam_sim.io.sources import read_esri_ascii, write_esri_ascii
from cslam_sim.world.terrain.mosaic import nice_resolution

RNG = np.random.default_rng(0)


def _sample_grid(x0: float = 1000.0, y0: float = 5000.0, r: float = 5.0) -> Grid:
    """A 30 x 40 depth grid with an asymmetric ramp (north != south) and two NaN holes."""
    rows, cols = 30, 40
    i, j = np.mgrid[0:rows, 0:cols]
    z = 50.0 + 0.7 * i + 0.2 * j + np.sin(j / 3.0)
    z[5, 7] = np.nan
    z[20:23, 30:33] = np.nan
    return Grid(z=z, x0=x0, y0=y0, resolution_m=r)


def _load(path: str | list[str], **kw: object):
    return build_terrain({"kind": "grid", "path": path, **kw}, np.random.default_rng(0))


@pytest.mark.parametrize(
    "writer, suffix",
    [
        (write_esri_ascii, ".asc"),
        (write_xyz, ".xyz"),
        (write_netcdf, ".nc"),
        (write_geotiff, ".tif"),
    ],
    ids=["esri_ascii", "xyz", "netcdf3", "geotiff"],
)
def test_round_trip_preserves_values_orientation_and_holes(
    tmp_path: Path, writer, suffix: str
) -> None:
    """Written then loaded as depth at the native resolution: same cells, same row order
    (north stays north), NaN holes stay NaN, origin moves to the SW corner of the SW cell."""
    g = _sample_grid()
    path = str(tmp_path / f"grid{suffix}")
    writer(path, g)
    t = _load(path, values="depth", resolution_m=5.0)
    assert t.grid.shape == g.shape
    assert (t.grid.x0, t.grid.y0) == (0.0, 0.0)
    assert np.array_equal(np.isnan(t.grid.z), np.isnan(g.z))
    assert np.nanmax(np.abs(t.grid.z - g.z)) < 1e-4
    assert t.geo["origin_native"] == pytest.approx((1000.0, 5000.0))
    # depth() respects the holes: at and next to a NaN cell the answer is NaN
    assert np.isnan(t.depth(7.5 * 5.0, 5.5 * 5.0))
    assert np.isfinite(t.depth(2.0, 2.0))


def test_esri_ascii_nodata_value_becomes_nan(tmp_path: Path) -> None:
    """NODATA_value entries map to NaN; the first data row is the north row."""
    path = tmp_path / "tiny.asc"
    path.write_text(
        "ncols 3\nnrows 2\nxllcorner 10\nyllcorner 20\ncellsize 2\n"
        "NODATA_value -32768\n1 2 -32768\n4 5 6\n"
    )
    src = read_esri_ascii(str(path))
    assert src.z.tolist()[0] == [4.0, 5.0, 6.0]  # row 0 = south = last file row
    assert np.isnan(src.z[1, 2]) and src.z[1, :2].tolist() == [1.0, 2.0]
    assert src.xs.tolist() == [11.0, 13.0, 15.0] and src.ys.tolist() == [21.0, 23.0]


def test_xyz_detects_spacing_and_leaves_missing_points_nan(tmp_path: Path) -> None:
    """XYZ rows in any order on a 3 m lattice: spacing detected, absent points are NaN."""
    xs, ys = np.arange(6) * 3.0 + 100, np.arange(4) * 3.0 + 7
    pts = [(x, y, 10 + x / 10 + y) for x in xs for y in ys if not (x == 109 and y == 10)]
    order = RNG.permutation(len(pts))
    text = "easting,northing,depth\n" + "\n".join("{:g},{:g},{:g}".format(*pts[k]) for k in order)
    (tmp_path / "pts.csv").write_text(text)
    t = _load(str(tmp_path / "pts.csv"), values="depth")
    assert t.grid.resolution_m == 3.0 and t.grid.shape == (4, 6)
    assert np.isnan(t.grid.z[1, 3]) and np.isfinite(t.grid.z).sum() == 23
    assert t.grid.z[3, 5] == pytest.approx(10 + 115 / 10 + 16)


def test_xyz_off_lattice_is_rejected(tmp_path: Path) -> None:
    """Scattered points are not a grid: ConfigError naming terrain.path."""
    pts = RNG.uniform(0, 100, (50, 3))
    np.savetxt(tmp_path / "scatter.xyz", pts)
    with pytest.raises(ConfigError, match="regular lattice"):
        _load(str(tmp_path / "scatter.xyz"))


def test_elevation_values_become_positive_depth_and_land_is_dropped(tmp_path: Path) -> None:
    """values=auto on mostly negative data -> elevations: depth = -value; cells above the
    sea surface become NaN (land: nan) or negative depths (land: keep)."""
    z = -np.linspace(5.0, 80.0, 12 * 10).reshape(12, 10)
    z[0, 0] = 3.0  # a rock above water
    g = Grid(z=z, x0=0.0, y0=0.0, resolution_m=2.0)
    write_esri_ascii(str(tmp_path / "elev.asc"), g)
    t = _load(str(tmp_path / "elev.asc"))
    assert t.geo["values"] == "elevation"
    assert np.isnan(t.grid.z[0, 0]) and t.grid.z[11, 9] == pytest.approx(80.0)
    kept = _load(str(tmp_path / "elev.asc"), land="keep")
    assert kept.grid.z[0, 0] == pytest.approx(-3.0)
    as_depth = _load(str(tmp_path / "elev.asc"), values="depth", land="keep")
    assert as_depth.grid.z[11, 9] == pytest.approx(-80.0)


def _write_geotiff_3857(
    path: str,
    z_south_first: np.ndarray,
    west: float,
    south: float,
    sx: float,
    sy: float,
    south_up: bool,
) -> None:
    """A Mercator GeoTIFF either with ModelTransformation and positive y scale (row 0 =
    south, like the Monterey tiles) or with pixel-scale/tiepoint north-up rows."""
    keys = (1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, 3857)
    rows = z_south_first.shape[0]
    if south_up:
        geo = [(34264, "d", 16, (sx, 0, 0, west, 0, sy, 0, south, 0, 0, 0, 0, 0, 0, 0, 1), False)]
        data = z_south_first
    else:
        geo = [
            (33550, "d", 3, (sx, sy, 0.0), False),
            (33922, "d", 6, (0, 0, 0, west, south + rows * sy, 0), False),
        ]
        data = z_south_first[::-1]
    tifffile.imwrite(
        path,
        data.astype(np.float32),
        extratags=geo + [(34735, "H", len(keys), keys, False), (42113, "s", 0, "-9999", False)],
    )


def test_geotiff_row_order_from_georeferencing(tmp_path: Path) -> None:
    """The same seabed stored south-up (positive y scale) and north-up (tiepoint) loads to
    the same grid, with the deep end north in both."""
    z = -(20.0 + np.arange(20)[:, None] * 2.0 + np.zeros((1, 16)))  # deeper northwards
    z[3, 4] = -9999.0
    west, south = lonlat_to_mercator(-121.0, 36.0)
    _write_geotiff_3857(str(tmp_path / "a.tif"), z, float(west), float(south), 10.0, 12.0, True)
    _write_geotiff_3857(str(tmp_path / "b.tif"), z, float(west), float(south), 10.0, 12.0, False)
    a, b = _load(str(tmp_path / "a.tif")), _load(str(tmp_path / "b.tif"))
    assert np.array_equal(np.isnan(a.grid.z), np.isnan(b.grid.z))
    assert np.nanmax(np.abs(a.grid.z - b.grid.z)) < 1e-6
    assert np.nanmean(a.grid.z[-3:]) > np.nanmean(a.grid.z[:3]) + 25
    assert np.isnan(a.grid.z).sum() >= 1  # the -9999 GDAL_NODATA cell is a hole


def test_mercator_scaled_by_cos_latitude(tmp_path: Path) -> None:
    """EPSG:3857 cells of 10 x 12 Mercator metres at 60 deg N are 5 x 6 ground metres."""
    z = -50.0 - RNG.uniform(0, 1, (40, 30))
    west, south = lonlat_to_mercator(10.0, 60.0)
    _write_geotiff_3857(str(tmp_path / "m.tif"), z, float(west), float(south), 10.0, 12.0, True)
    t = _load(str(tmp_path / "m.tif"), resolution_m=1.0)
    _, x_max, _, y_max = t.extent
    assert x_max == pytest.approx(30 * 10 * 0.5, rel=0.01)
    assert y_max == pytest.approx(40 * 12 * 0.5, rel=0.01)
    assert t.geo["origin_lonlat"] == pytest.approx((10.0, 60.0), abs=1e-6)
    assert nice_resolution(5.0 * 0.9999) == 4.0 and nice_resolution(8.25) == 8.0


def test_lonlat_netcdf_projected_to_ground_metres(tmp_path: Path) -> None:
    """A lon/lat NetCDF grid: 0.01 deg cells become R*0.01deg north and R*cos(lat)*0.01deg
    east; the ``positive: down`` attribute marks depths."""
    from scipy.io import netcdf_file

    lon = 5.0 + np.arange(20) * 0.01
    lat = 45.0 + np.arange(15) * 0.01
    with netcdf_file(str(tmp_path / "ll.nc"), "w") as nc:
        nc.createDimension("lon", lon.size)
        nc.createDimension("lat", lat.size)
        nc.createVariable("lon", "d", ("lon",))[:] = lon
        nc.createVariable("lat", "d", ("lat",))[:] = lat
        v = nc.createVariable("elevation", "f", ("lat", "lon"))
        v[:] = 100.0 + np.arange(15)[:, None] + np.zeros((1, 20))
        v.positive = "down"
    t = _load(str(tmp_path / "ll.nc"), resolution_m=10.0)
    cell = np.radians(0.01) * EARTH_RADIUS_M
    lat_c = 45.0 + 0.07
    assert t.extent[3] == pytest.approx(15 * cell, abs=10.0)
    assert t.extent[1] == pytest.approx(20 * cell * np.cos(np.radians(lat_c)), abs=10.0)
    assert _load(str(tmp_path / "ll.nc")).grid.resolution_m == 600.0  # 787 m east cells
    assert t.geo["values"] == "depth" and t.geo["crs"] == "EPSG:4326"
    assert float(np.nanmean(t.grid.z[-1])) > float(np.nanmean(t.grid.z[0]))


def test_adjacent_overlapping_files_mosaic_without_seam(tmp_path: Path) -> None:
    """Two overlapping ESRI ASCII tiles cut from one smooth surface mosaic back to that
    surface (no step at the seam), by georeferencing, whatever the list order."""
    r = 4.0
    i, j = np.mgrid[0:50, 0:70]
    full = 60.0 + 0.3 * j + 5 * np.sin(i / 6.0)
    west = Grid(z=full[:, :40], x0=0.0, y0=0.0, resolution_m=r)
    east = Grid(z=full[:, 30:], x0=30 * r, y0=0.0, resolution_m=r)
    write_esri_ascii(str(tmp_path / "w.asc"), west)
    write_esri_ascii(str(tmp_path / "e.asc"), east)
    for order in (["e.asc", "w.asc"], ["w.asc", "e.asc"]):
        t = _load([str(tmp_path / n) for n in order], values="depth")
        assert t.grid.shape == full.shape
        assert np.max(np.abs(t.grid.z - full)) < 1e-5
    assert _load(str(tmp_path / "*.asc"), values="depth").grid.shape == full.shape


@pytest.mark.parametrize(
    "path, match",
    [
        ("does_not_exist.tif", "file not found"),
        ("nothing_here_*.tif", "matches no files"),
        ("builtin:atlantis", "unknown builtin"),
        ("garbage.tif", "cannot read GeoTIFF"),
        ("garbage.nc", "not a NetCDF"),
    ],
)
def test_missing_or_unreadable_files_raise_config_error(
    tmp_path: Path, path: str, match: str
) -> None:
    """Missing files, empty globs and unreadable files give ConfigError('terrain.path')."""
    (tmp_path / "garbage.tif").write_bytes(b"not a tiff at all")
    (tmp_path / "garbage.nc").write_bytes(b"nope")
    with pytest.raises(ConfigError, match=match) as err:
        build_terrain({"kind": "grid", "path": path}, np.random.default_rng(0), base_dir=tmp_path)
    assert err.value.where == "terrain.path"


def test_netcdf4_without_library_names_the_file(tmp_path: Path) -> None:
    """A NetCDF4/HDF5 file without netCDF4/h5py installed: a clear error naming the file."""
    pytest.importorskip("scipy")
    try:
        import h5py  # noqa: F401

        pytest.skip("h5py installed")
    except ImportError:
        pass
    try:
        import netCDF4  # noqa: F401

        pytest.skip("netCDF4 installed")
    except ImportError:
        pass
    path = tmp_path / "v4.nc"
    path.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    with pytest.raises(ConfigError, match="v4.nc.*netCDF4 or h5py"):
        _load(str(path))


def test_packed_netcdf_applies_scale_offset_and_fill(tmp_path: Path) -> None:
    """int16 NetCDF3 with scale_factor/add_offset/_FillValue: unpacked, fill -> NaN."""
    from scipy.io import netcdf_file

    raw = (np.arange(20).reshape(4, 5) * 10).astype(np.int16)
    raw[2, 3] = -32767
    with netcdf_file(str(tmp_path / "packed.nc"), "w") as nc:
        nc.createDimension("x", 5)
        nc.createDimension("y", 4)
        nc.createVariable("x", "d", ("x",))[:] = np.arange(5) * 10.0
        nc.createVariable("y", "d", ("y",))[:] = np.arange(4) * 10.0
        v = nc.createVariable("z", "h", ("y", "x"))
        v[:] = raw
        v.scale_factor, v.add_offset, v._FillValue = 0.5, -100.0, np.int16(-32767)
    t = _load(str(tmp_path / "packed.nc"), resolution_m=10.0)
    expected = 100.0 - 0.5 * raw.astype(float)  # depth = -(0.5 raw - 100)
    expected[2, 3] = np.nan
    assert t.geo["values"] == "elevation"
    assert np.array_equal(np.isnan(t.grid.z), np.isnan(expected))
    assert np.nanmax(np.abs(t.grid.z - expected)) < 1e-9


def test_gmt_native_netcdf_layout(tmp_path: Path) -> None:
    """Old GMT native grids (x_range/y_range/dimension, 1-D z, first row north,
    grid-registered nodes) load north-up with node spacing as the cell size."""
    from scipy.io import netcdf_file

    nx, ny = 6, 4
    z = np.arange(nx * ny, dtype=float).reshape(ny, nx)  # row 0 = north in the file
    with netcdf_file(str(tmp_path / "gmt.grd"), "w") as nc:
        nc.createDimension("side", 2)
        nc.createDimension("xysize", nx * ny)
        nc.createVariable("x_range", "d", ("side",))[:] = [100.0, 150.0]
        nc.createVariable("y_range", "d", ("side",))[:] = [0.0, 30.0]
        nc.createVariable("z_range", "d", ("side",))[:] = [z.min(), z.max()]
        nc.createVariable("spacing", "d", ("side",))[:] = [10.0, 10.0]
        nc.createVariable("dimension", "i", ("side",))[:] = [nx, ny]
        v = nc.createVariable("z", "f", ("xysize",))
        v[:] = z.ravel() + 10.0
        v.node_offset = np.int32(0)
    t = _load(str(tmp_path / "gmt.grd"), values="depth")
    assert t.grid.resolution_m == 10.0 and t.grid.shape == (ny, nx)
    assert np.allclose(t.grid.z, z[::-1] + 10.0)
    assert t.geo["origin_native"] == pytest.approx((95.0, -5.0))


def _write_geotiff_lonlat(
    path: str, z_north_first: np.ndarray, west: float, north: float, step_deg: float, point: bool
) -> None:
    """A geographic (GTModelType 2) north-up GeoTIFF; ``point`` = PixelIsPoint raster."""
    keys = (1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 2 if point else 1, 2048, 0, 1, 4326)
    tifffile.imwrite(
        path,
        z_north_first.astype(np.float32),
        extratags=[
            (33550, "d", 3, (step_deg, step_deg, 0.0), False),
            (33922, "d", 6, (0, 0, 0, west, north, 0), False),
            (34735, "H", len(keys), keys, False),
        ],
    )


def test_geographic_geotiff_pixel_is_area_vs_point(tmp_path: Path) -> None:
    """A lon/lat GeoTIFF is projected to ground metres; PixelIsPoint puts the tiepoint on
    the first cell centre, so its frame origin sits half a cell further west/north."""
    z = 30.0 + np.arange(12)[:, None] + np.zeros((1, 10))  # north row first in the file
    _write_geotiff_lonlat(str(tmp_path / "area.tif"), z, 8.0, 54.0, 0.001, point=False)
    _write_geotiff_lonlat(str(tmp_path / "point.tif"), z, 8.0, 54.0, 0.001, point=True)
    area = _load(str(tmp_path / "area.tif"), values="depth", resolution_m=5.0)
    point = _load(str(tmp_path / "point.tif"), values="depth", resolution_m=5.0)
    assert area.geo["crs"] == "EPSG:4326"
    assert area.geo["origin_lonlat"] == pytest.approx((8.0, 54.0 - 0.012), abs=1e-9)
    assert point.geo["origin_lonlat"] == pytest.approx((8.0 - 0.0005, 54.0 - 0.0115), abs=1e-9)
    height = np.radians(0.012) * EARTH_RADIUS_M
    assert area.extent[3] == pytest.approx(height, abs=5.0)
    assert area.grid.z[0].mean() > area.grid.z[-1].mean()  # file's last row (deepest) is south


def test_mixing_geographic_and_local_grids_is_rejected(tmp_path: Path) -> None:
    """A Mercator tile and a local-metre grid cannot share one frame: ConfigError."""
    z = -50.0 - np.zeros((10, 10))
    west, south = lonlat_to_mercator(-121.0, 36.0)
    _write_geotiff_3857(str(tmp_path / "m.tif"), z, float(west), float(south), 10.0, 12.0, True)
    write_esri_ascii(str(tmp_path / "l.asc"), Grid(z=-z, x0=0.0, y0=0.0, resolution_m=5.0))
    with pytest.raises(ConfigError, match="cannot mosaic"):
        _load([str(tmp_path / "m.tif"), str(tmp_path / "l.asc")])

"""map.tif GeoTIFF (docs/outputs.md): round trip, north-up rows in the file, georeferencing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import tifffile

from cslam_sim.core.grid import Grid
from cslam_sim.io.raster import geotiff_crs, read_geotiff, write_geotiff


def _northward_grid() -> Grid:
    rows, cols = 6, 4
    z = np.repeat(np.arange(rows, dtype=float)[:, None] * 10.0, cols, axis=1)  # grows north
    z += np.arange(cols)[None, :]
    z[2, 1] = np.nan
    return Grid(z=z, x0=250.0, y0=-40.0, resolution_m=5.0)


def test_round_trip_preserves_values_nan_and_georeferencing(tmp_path: Path) -> None:
    g = _northward_grid()
    write_geotiff(tmp_path / "map.tif", g)
    back = read_geotiff(tmp_path / "map.tif")
    assert back.shape == g.shape
    assert (back.x0, back.y0, back.resolution_m) == (g.x0, g.y0, g.resolution_m)
    assert np.array_equal(np.isnan(back.z), np.isnan(g.z))
    assert np.allclose(back.z[np.isfinite(back.z)], g.z[np.isfinite(g.z)])
    assert back.z.dtype == np.float32


def test_file_is_north_up_with_tags(tmp_path: Path) -> None:
    """Row 0 of the stored raster is the northern edge; tie point is the NW corner."""
    g = _northward_grid()
    write_geotiff(tmp_path / "map.tif", g)
    with tifffile.TiffFile(tmp_path / "map.tif") as tif:
        page = tif.pages[0]
        raw = page.asarray()
        tags = {t.code: t.value for t in page.tags.values()}
    assert raw.dtype == np.float32
    assert raw[0, 0] == pytest.approx(50.0) and raw[-1, 0] == pytest.approx(0.0)
    assert np.all(np.diff(raw[:, 0]) < 0)  # values decrease going down the file: north first
    assert tuple(tags[33550]) == (5.0, 5.0, 0.0)
    assert tuple(tags[33922]) == (0.0, 0.0, 0.0, 250.0, -40.0 + 6 * 5.0, 0.0)
    assert 34735 in tags and str(tags[42113]).lower() == "nan"


def test_epsg_with_origin_is_georeferenced_in_that_crs(tmp_path: Path) -> None:
    g = _northward_grid()
    info = {"epsg": 32610, "origin_xy": (600000.0, 4070000.0)}
    write_geotiff(tmp_path / "utm.tif", g, info)
    back = read_geotiff(tmp_path / "utm.tif")
    assert back.x0 == 600250.0 and back.y0 == 4069960.0
    assert geotiff_crs(tmp_path / "utm.tif")["epsg"] == 32610


def test_local_frame_when_crs_cannot_be_honoured(tmp_path: Path) -> None:
    """An EPSG without an origin is written in the local frame and named in the citation."""
    write_geotiff(tmp_path / "loc.tif", _northward_grid(), {"crs": "EPSG:3857"})
    crs = geotiff_crs(tmp_path / "loc.tif")
    assert crs["epsg"] is None and "EPSG:3857" in crs["citation"]
    assert read_geotiff(tmp_path / "loc.tif").x0 == 250.0


def test_reads_south_up_model_transformation(tmp_path: Path) -> None:
    """A ModelTransformation with positive y scale (row 0 = south) is not mirrored."""
    z = np.arange(12, dtype=np.float32).reshape(3, 4)  # row 0 south in the file
    m = (2.0, 0, 0, 100.0, 0, 2.0, 0, 10.0, 0, 0, 0, 0, 0, 0, 0, 1.0)
    tifffile.imwrite(tmp_path / "s.tif", z, extratags=[(34264, "d", 16, m, True)])
    g = read_geotiff(tmp_path / "s.tif")
    assert (g.x0, g.y0, g.resolution_m) == (100.0, 10.0, 2.0)
    assert np.array_equal(g.z, z)


def test_missing_georeferencing_is_an_error(tmp_path: Path) -> None:
    tifffile.imwrite(tmp_path / "plain.tif", np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError, match="georeferencing"):
        read_geotiff(tmp_path / "plain.tif")


def test_gdal_reads_georeferencing_nodata_and_crs(tmp_path: Path) -> None:
    """Cross-check with GDAL (via rasterio, optional): bounds, north-up transform, NaN
    nodata, a local metric CRS, and an EPSG CRS when one is given with its origin."""
    rasterio = pytest.importorskip("rasterio")
    g = _northward_grid()
    write_geotiff(tmp_path / "map.tif", g)
    with rasterio.open(tmp_path / "map.tif") as ds:
        assert tuple(ds.bounds) == (250.0, -40.0, 270.0, -10.0)
        assert ds.transform.e < 0  # north-up
        assert np.isnan(ds.nodata)
        assert ds.crs is not None and "LOCAL_CS" in ds.crs.to_wkt() and "metre" in ds.crs.to_wkt()
        band = ds.read(1)
    assert np.array_equal(np.isnan(band), np.isnan(np.flipud(g.z)))
    write_geotiff(tmp_path / "utm.tif", g, {"epsg": 32610, "origin_xy": (6e5, 4.07e6)})
    with rasterio.open(tmp_path / "utm.tif") as ds:
        assert ds.crs.to_epsg() == 32610
        assert ds.bounds.left == 600250.0 and ds.bounds.top == 4069990.0


def test_terrain_geo_dicts_are_honoured_or_kept_local(tmp_path: Path) -> None:
    """``Terrain.geo`` style: a metric CRS with ``origin_native`` is georeferenced in it;
    EPSG:3857 only with its ``scale`` (Mercator units per ground metre)."""
    g = _northward_grid()
    write_geotiff(tmp_path / "utm.tif", g, {"crs": "EPSG:32610", "origin_native": (5e5, 4e6)})
    assert geotiff_crs(tmp_path / "utm.tif")["epsg"] == 32610
    assert read_geotiff(tmp_path / "utm.tif").x0 == 500250.0
    merc = {"crs": "EPSG:3857", "origin_native": (-1.356e7, 4.4e6), "origin_lonlat": None}
    write_geotiff(tmp_path / "m_local.tif", g, merc)
    assert geotiff_crs(tmp_path / "m_local.tif")["epsg"] is None
    write_geotiff(tmp_path / "m.tif", g, {**merc, "scale": 1.25})
    back = read_geotiff(tmp_path / "m.tif")
    assert geotiff_crs(tmp_path / "m.tif")["epsg"] == 3857
    assert back.x0 == pytest.approx(-1.356e7 + 1.25 * 250.0)
    assert back.resolution_m == pytest.approx(1.25 * 5.0)


def test_every_raster_writer_follows_the_one_no_data_rule(tmp_path) -> None:
    """NaN cells: NaN declared on disk in the float formats (GeoTIFF ``GDAL_NODATA`` "nan",
    NetCDF ``_FillValue`` NaN), the declared -9999 in ESRI ASCII, left out of ``.xyz``; and
    each reads back as NaN in the same cells."""
    import tifffile
    from scipy.io import netcdf_file

    from cslam_sim.io.netcdf import read_netcdf, write_netcdf
    from cslam_sim.io.nodata import TEXT_NODATA
    from cslam_sim.io.pointcloud import write_xyz
    from cslam_sim.io.sources import read_esri_ascii, write_esri_ascii

    g = _northward_grid()
    z = g.z.astype(float).copy()
    z[1, 2] = np.nan
    g = g.with_z(z)
    holes = np.isnan(z)
    write_geotiff(tmp_path / "m.tif", g)
    with tifffile.TiffFile(tmp_path / "m.tif") as tif:
        assert str(tif.pages.first.tags[42113].value).strip("\x00") == "nan"
    assert np.array_equal(np.isnan(read_geotiff(tmp_path / "m.tif").z), holes)
    write_netcdf(tmp_path / "m.nc", g)
    with netcdf_file(tmp_path / "m.nc", "r", mmap=False) as nc:
        assert np.isnan(nc.variables["depth"]._FillValue)
    assert np.array_equal(np.isnan(read_netcdf(tmp_path / "m.nc")[0].z), holes)
    write_esri_ascii(str(tmp_path / "m.asc"), g)
    assert f"NODATA_value {TEXT_NODATA:g}" in (tmp_path / "m.asc").read_text()
    assert np.isnan(read_esri_ascii(str(tmp_path / "m.asc")).z).sum() == holes.sum()
    write_xyz(tmp_path / "m.xyz", g)
    assert len((tmp_path / "m.xyz").read_text().splitlines()) == (~holes).sum()

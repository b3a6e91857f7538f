"""The bundled Monterey Canyon DEM (four EPSG:3857 GeoTIFF tiles, row 0 = south,
overlapping by ~11 cells) and matplotlib's topobathy sample: north up, ground-metre
extent with the cos(latitude) factor, seamless mosaic, positive-down depths."""

from __future__ import annotations

import glob
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import tifffile

from cslam_sim.world.terrain import Terrain, build_terrain
from cslam_sim.world.terrain.geodesy import LocalTangentPlane, mercator_to_lonlat

DATA = Path(str(resources.files("cslam_sim") / "data" / "monterey"))
NAME = re.compile(r"R_(-?[\d.]+)_(-?[\d.]+)_(-?[\d.]+)_(-?[\d.]+)\.epsg3857\.tif$")


@pytest.fixture(scope="module")
def monterey() -> Terrain:
    return build_terrain({"kind": "grid", "path": "builtin:monterey"}, np.random.default_rng(0))


def _raw_tiles() -> dict[tuple[float, float, float, float], tuple[np.ndarray, list[float]]]:
    """{(lon0, lon1, lat0, lat1) from the file name: (raw array, ModelTransformation)}."""
    tiles = {}
    for path in sorted(glob.glob(str(DATA / "*.tif"))):
        bounds = tuple(float(v) for v in NAME.search(path).groups())
        with tifffile.TiffFile(path) as tif:
            arr = tif.pages[0].asarray().astype(float)
            transform = list(tif.pages[0].tags[34264].value)
        tiles[bounds] = (arr, transform)
    return tiles


def _bounds(lat0: float, lon0: float = -121.815) -> tuple[float, float, float, float]:
    return (lon0, round(lon0 + 0.01, 3), lat0, round(lat0 + 0.01, 3))


def test_raw_tiles_have_south_first_rows() -> None:
    """Raw data: the positive y scale means row 0 is south. The northern tile's first 11
    rows repeat the southern tile's last 11 rows exactly (their shared overlap); the
    flipped reading (row 0 = north) does not match."""
    tiles = _raw_tiles()
    assert len(tiles) == 4
    south, t_south = tiles[_bounds(36.790)]
    north, _ = tiles[_bounds(36.800)]
    assert t_south[5] > 0  # y scale
    assert np.array_equal(north[:11], south[-11:])
    # flipped reading: north's southern rows would be its last file rows, south's northern
    # rows its first ones
    assert np.mean(np.abs(north[-11:] - south[:11])) > 5.0


def test_mosaic_is_north_up_against_raw_tiles(monterey: Terrain) -> None:
    """Each raw tile cell, placed by its own georeferencing (Mercator -> lon/lat -> local
    frame from ``geo``), matches the mosaic's depth there; the north tiles land north."""
    geo = monterey.geo
    ltp = LocalTangentPlane(*geo["origin_lonlat"], geo["lat_ref_deg"])
    centres_y = {}
    for bounds, (arr, m) in _raw_tiles().items():
        rows, cols = arr.shape
        mx = m[3] + m[0] * (np.arange(cols) + 0.5)
        my = m[7] + m[5] * (np.arange(rows) + 0.5)
        lon, _ = mercator_to_lonlat(mx, np.zeros_like(mx))
        _, lat = mercator_to_lonlat(np.zeros_like(my), my)
        x, y = ltp.to_local(*np.meshgrid(lon, lat))
        sampled = monterey.depth(x, y)
        ok = np.isfinite(sampled)
        assert ok.mean() > 0.95
        assert np.median(np.abs(sampled[ok] + arr[ok])) < 0.5  # depth = -elevation
        assert np.median(np.abs(sampled[ok] + arr[::-1][ok])) > 5.0  # mirrored is wrong
        centres_y[bounds] = float(np.mean(y))
    for lon0 in (-121.825, -121.815):
        assert centres_y[_bounds(36.800, lon0)] > centres_y[_bounds(36.790, lon0)] + 1000


def test_extent_in_ground_metres_with_cos_latitude(monterey: Terrain) -> None:
    """About 1.9 km x 2.3 km on the ground: 227 x 227 distinct Mercator cells of
    10.31 x 12.87 m times cos(36.8 deg) ~ 0.80, not the raw Mercator 2.34 x 2.92 km."""
    x_min, x_max, y_min, y_max = monterey.extent
    assert (x_min, y_min) == (0.0, 0.0)
    cos_lat = np.cos(np.radians(36.8))
    assert x_max == pytest.approx(227 * 10.307 * cos_lat, abs=monterey.grid.resolution_m)
    assert y_max == pytest.approx(227 * 12.872 * cos_lat, abs=monterey.grid.resolution_m)
    assert monterey.grid.resolution_m == 8.0  # 8.25 m finest ground cell, rounded down
    lon0, lat0 = monterey.geo["origin_lonlat"]
    assert lon0 == pytest.approx(-121.825, abs=0.001) and lat0 == pytest.approx(36.790, abs=0.001)
    assert monterey.geo["crs"] == "EPSG:3857"


def test_package_glob_is_the_same_mosaic(monterey: Terrain) -> None:
    """``package:monterey/*.tif`` (list order irrelevant) names the same four tiles."""
    t = build_terrain(
        {
            "kind": "grid",
            "path": [
                "package:monterey/*36.800_36.810*.tif",
                "package:monterey/*36.790_36.800*.tif",
            ],
        },
        np.random.default_rng(0),
    )
    assert np.array_equal(t.grid.z, monterey.grid.z)


def test_origin_moves_frame_and_geo_consistently(monterey: Terrain) -> None:
    """With ``origin`` the grid shifts by -origin, ``geo.origin_lonlat`` moves to that
    point, and ``local_to_lonlat`` maps any local point to the same lon/lat as before."""
    from cslam_sim.world.terrain.geodesy import local_to_lonlat

    shifted = build_terrain(
        {"kind": "grid", "path": "builtin:monterey", "origin": [500.0, 600.0]},
        np.random.default_rng(0),
    )
    assert (shifted.grid.x0, shifted.grid.y0) == (-500.0, -600.0)
    assert np.array_equal(shifted.grid.z, monterey.grid.z)
    lon_a, lat_a = local_to_lonlat(monterey.geo, 500.0, 600.0)
    assert shifted.geo["origin_lonlat"] == pytest.approx((float(lon_a), float(lat_a)), abs=1e-9)
    lon_b, lat_b = local_to_lonlat(shifted.geo, 1200.0 - 500.0, 1500.0 - 600.0)
    lon_c, lat_c = local_to_lonlat(monterey.geo, 1200.0, 1500.0)
    assert (float(lon_b), float(lat_b)) == pytest.approx((float(lon_c), float(lat_c)), abs=1e-9)


def test_depths_positive_in_known_range(monterey: Terrain) -> None:
    """Elevations -13 ... -224 m become positive-down depths 13 ... 224 m, no holes."""
    z = monterey.grid.z
    assert np.isfinite(z).all()
    assert 12.0 < z.min() < 15.0 and 220.0 < z.max() < 225.0
    assert monterey.geo["values"] == "elevation"


def _step_ratio(z: np.ndarray, seam_rows: list[int], half_window: int = 15) -> float:
    """Largest ratio of the mean |row-to-row difference| across a seam row (between rows k
    and k + 1) to the median of that quantity over the rows around it."""
    d = np.abs(np.diff(z, axis=0)).mean(axis=1)
    ratios = [d[k] / np.median(d[max(0, k - half_window) : k + half_window + 1]) for k in seam_rows]
    return float(max(ratios))


def test_mosaic_has_no_steps_at_the_seams(monterey: Terrain) -> None:
    """Across every tile edge (N-S and E-W) the mosaic's neighbour differences are like
    interior ones; concatenating the raw arrays instead would show a large step."""
    z = monterey.grid.z
    geo = monterey.geo
    ltp = LocalTangentPlane(*geo["origin_lonlat"], geo["lat_ref_deg"])
    r = monterey.grid.resolution_m
    seams_y, seams_x = set(), set()
    for _, m in _raw_tiles().values():
        lon_w, lat_s = mercator_to_lonlat(m[3], m[7])
        lon_e, lat_n = mercator_to_lonlat(m[3] + 119 * m[0], m[7] + 119 * m[5])
        x_w, y_s = ltp.to_local(lon_w, lat_s)
        x_e, y_n = ltp.to_local(lon_e, lat_n)
        seams_y.update(
            int(v / r - 0.5) for v in (y_s, y_n) if 2 * r < v < monterey.extent[3] - 2 * r
        )
        seams_x.update(
            int(v / r - 0.5) for v in (x_w, x_e) if 2 * r < v < monterey.extent[1] - 2 * r
        )
    assert len(seams_y) == 2 and len(seams_x) == 2
    for k in range(-1, 2):  # the seam cell row and its neighbours
        assert _step_ratio(z, [v + k for v in sorted(seams_y)]) < 1.6
        assert _step_ratio(z.T, [v + k for v in sorted(seams_x)]) < 1.6
    tiles = _raw_tiles()
    concat = np.vstack([tiles[_bounds(36.790)][0], tiles[_bounds(36.800)][0]])
    assert _step_ratio(concat, [118]) > 3.0  # the test can see a concatenation seam
    shifted = z.copy()
    shifted[min(seams_y) + 1 :] += 3.0  # a 3 m step would be caught too
    assert _step_ratio(shifted, sorted(seams_y)) > 1.6


def test_mercator_geotiff_export_round_trips(monterey: Terrain, tmp_path: Path) -> None:
    """Writing the mosaic back as an EPSG:3857 GeoTIFF (from ``geo``) and reloading it
    gives the same frame, extent and depths (to resampling error)."""
    from cslam_sim.io.raster import write_geotiff

    write_geotiff(str(tmp_path / "map.tif"), monterey.grid, monterey.geo)
    again = build_terrain(
        {"kind": "grid", "path": str(tmp_path / "map.tif"), "resolution_m": 8.0},
        np.random.default_rng(0),
    )
    assert again.geo["crs"] == "EPSG:3857" and again.geo["values"] == "depth"
    assert again.extent == pytest.approx(monterey.extent, abs=1e-3)
    assert again.geo["origin_lonlat"] == pytest.approx(monterey.geo["origin_lonlat"], abs=1e-7)
    diff = np.abs(again.grid.z - monterey.grid.z)
    assert np.median(diff) < 0.01 and diff.max() < 0.5


def test_geo_affine_maps_local_metres_to_mercator(monterey: Terrain) -> None:
    """``geo.origin_native + geo.scale * local`` lands on the raw tiles' Mercator
    coordinates (what GeoTIFF writers use): the SW and NE corners within 0.5 m."""
    geo = monterey.geo
    ox, oy = geo["origin_native"]
    m_sw = _raw_tiles()[_bounds(36.790, -121.825)][1]
    m_ne = _raw_tiles()[_bounds(36.800, -121.815)][1]
    assert ox == pytest.approx(m_sw[3], abs=0.5) and oy == pytest.approx(m_sw[7], abs=0.5)
    east = m_ne[3] + 119 * m_ne[0]
    north = m_ne[7] + 119 * m_ne[5]
    # the grid spans whole 8 m cells, so compare the true data edge (width before trimming)
    lon_e, lat_n = mercator_to_lonlat(east, north)
    ltp = LocalTangentPlane(*geo["origin_lonlat"], geo["lat_ref_deg"])
    x_e, y_n = ltp.to_local(lon_e, lat_n)
    assert ox + geo["scale"] * float(x_e) == pytest.approx(east, abs=0.5)
    assert oy + geo["scale"] * float(y_n) == pytest.approx(north, abs=0.5)


def test_canyon_relief_gives_strong_slopes(monterey: Terrain) -> None:
    """Steep canyon walls: 95th percentile slope above 20 degrees."""
    assert np.nanpercentile(monterey.slope_deg(), 95) > 20.0


def _topobathy() -> dict[str, np.ndarray] | None:
    try:
        from matplotlib import cbook

        data = cbook.get_sample_data("topobathy.npz")
        if not hasattr(data, "files"):
            data = np.load(data)
        return {k: np.asarray(data[k], dtype=float) for k in ("topo", "longitude", "latitude")}
    except Exception:  # noqa: BLE001 - any failure means the sample is unavailable
        return None


def test_matplotlib_topobathy_as_lonlat_netcdf(tmp_path: Path) -> None:
    """matplotlib's topobathy sample (lon 234-238 E, lat 48-50 N, land and sea) written
    as a lon/lat NetCDF: ocean becomes positive depth, land NaN, rows stay north-up and the
    extent is ~4 deg x cos(49 deg) by ~2 deg of ground."""
    data = _topobathy()
    if data is None:
        pytest.skip("matplotlib topobathy sample not available")
    from scipy.io import netcdf_file

    path = tmp_path / "topobathy.nc"
    with netcdf_file(str(path), "w") as nc:
        nc.createDimension("lon", data["longitude"].size)
        nc.createDimension("lat", data["latitude"].size)
        nc.createVariable("lon", "d", ("lon",))[:] = data["longitude"]
        nc.createVariable("lat", "d", ("lat",))[:] = data["latitude"]
        nc.createVariable("topo", "f", ("lat", "lon"))[:] = data["topo"]
    t = build_terrain(
        {"kind": "grid", "path": str(path), "values": "elevation", "resolution_m": 2000.0},
        np.random.default_rng(0),
    )
    width_km, height_km = t.extent[1] / 1000, t.extent[3] / 1000
    assert width_km == pytest.approx(4.0 * 111.32 * np.cos(np.radians(49.0)), rel=0.03)
    assert height_km == pytest.approx(2.0 * 111.32, rel=0.03)
    z = t.grid.z
    assert np.nanmin(z) > 0 and np.isnan(z).any()
    # raw row 0 is the southern latitude; compare the raw and resampled sea masks by row
    raw_sea = (data["topo"] < 0).mean(axis=1)
    rows = np.linspace(0, z.shape[0] - 1, raw_sea.size).round().astype(int)
    got_sea = np.isfinite(z).mean(axis=1)[rows]
    assert np.corrcoef(raw_sea, got_sea)[0, 1] > 0.9

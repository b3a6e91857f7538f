"""Store integrity and export: a killed writer's store opens at its last commit, bad files
exit 2 with one line naming them, and every export format reads back to the stored
depths (docs/store.md)."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import tifffile
from scipy.io import netcdf_file

from cslam_sim.cli import main
from cslam_sim.core.grid import Grid
from cslam_sim.io.netcdf import read_netcdf
from cslam_sim.io.pointcloud import read_ply
from cslam_sim.mapping.store import SqliteStore, open_store, slope_deg, store_dem
from cslam_sim.mapping.store.sqlite import side_files
from cslam_sim.testing.stored_submaps import make_submap

ROOT = Path(__file__).resolve().parents[3]

WRITER = textwrap.dedent("""
    import sys
    import numpy as np
    from cslam_sim.testing.stored_submaps import make_submap
    from cslam_sim.mapping.store import SqliteStore
    store = SqliteStore(sys.argv[1], "w")
    rng = np.random.default_rng(0)
    k = 0
    while True:
        store.put(make_submap(rng, idx=k, x0=400.0 * k))
        k += 1
        print(k, flush=True)
""")


def export(args: list[str], capsys) -> tuple[int, str]:
    rc = main(["export", *args])
    return rc, capsys.readouterr().err


def test_killed_writer_store_opens_at_last_commit_and_exports(tmp_path, capsys):
    path = tmp_path / "map.sqlite"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(path)],
                            stdout=subprocess.PIPE, env=env, text=True)
    committed = 0
    assert proc.stdout is not None
    for line in proc.stdout:
        committed = int(line)
        if committed >= 25:
            break
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    # the writer went on while we read: its last complete report is still in the pipe
    for line in proc.stdout:
        if line.endswith("\n"):
            committed = int(line)
    assert side_files(path)  # killed mid-run: the write-ahead log is still there
    with open_store(path) as store:
        n = len(store)
        # every reported put committed; at most the one in flight after the last report
        assert committed <= n <= committed + 1
        assert store.keys() == [("m1", "auv0", "bathy", k) for k in range(n)]
        rng = np.random.default_rng(0)
        for k in range(n):
            want = make_submap(rng, idx=k, x0=400.0 * k)
            assert store.get(want.key).grid.z.tobytes() == want.grid.z.tobytes()
    assert side_files(path) == []
    rc, err = export([str(path), "--out", str(tmp_path / "map.tif")], capsys)
    assert rc == 0, err
    assert tifffile.imread(tmp_path / "map.tif").shape[1] >= 400 * 25 / 5 - 1
    with open_store(path, "a") as store:  # and a new writer carries on from there
        store.put(make_submap(np.random.default_rng(9), idx=n))
    assert len(open_store(path)) == n + 1 and side_files(path) == []


def _write_store(path: Path, **kw) -> None:
    with SqliteStore(path, "w") as s:
        s.put(make_submap(np.random.default_rng(1), **kw))


def _bad_files(tmp: Path) -> dict[str, Path]:
    good = tmp / "good.sqlite"
    _write_store(good)
    data = good.read_bytes()
    files = {}
    files["truncated"] = tmp / "truncated.sqlite"
    files["truncated"].write_bytes(data[: len(data) // 2])
    files["random"] = tmp / "random.sqlite"
    files["random"].write_bytes(np.random.default_rng(2).bytes(50_000))
    files["text"] = tmp / "notes.sqlite"
    files["text"].write_text("this is not a database\n" * 100)
    files["empty"] = tmp / "empty.sqlite"
    files["empty"].write_bytes(b"")
    files["header_only"] = tmp / "header_only.sqlite"
    files["header_only"].write_bytes(data[:60])
    files["corrupted"] = tmp / "corrupted.sqlite"  # every b-tree page after the first garbled
    garbled = bytearray(data)
    page = int.from_bytes(data[16:18], "big")
    rng = np.random.default_rng(3)
    for p in range(1, len(data) // page):
        garbled[p * page:p * page + 64] = rng.bytes(64)
    files["corrupted"].write_bytes(bytes(garbled))
    files["foreign"] = tmp / "foreign.sqlite"
    con = sqlite3.connect(files["foreign"])
    con.execute("CREATE TABLE things (a, b)")
    con.execute("INSERT INTO things VALUES (1, 2)")
    con.commit()
    con.close()
    files["no_version"] = tmp / "no_version.sqlite"
    con = sqlite3.connect(files["no_version"])
    con.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)")
    con.commit()
    con.close()
    files["newer"] = tmp / "newer.sqlite"
    _write_store(files["newer"])
    con = sqlite3.connect(files["newer"])
    con.execute("UPDATE meta SET value = '99' WHERE key = 'format_version'")
    con.commit()
    con.close()
    files["directory"] = tmp / "adir.sqlite"
    files["directory"].mkdir()
    files["missing"] = tmp / "missing.sqlite"
    return files


def test_bad_store_files_exit_2_naming_the_file(tmp_path, capsys):
    expect = {"truncated": "truncated", "random": "not an SQLite", "text": "not an SQLite",
              "empty": "not an SQLite", "header_only": "truncated", "corrupted": "corrupt",
              "foreign": "no meta table", "no_version": "no format_version",
              "newer": "format_version 99 is newer", "directory": "not a file",
              "missing": "no such store file"}
    for name, path in _bad_files(tmp_path).items():
        rc, err = export([str(path), "--out", str(tmp_path / "x.tif")], capsys)
        assert rc == 2, name
        lines = err.strip().splitlines()
        assert len(lines) == 1 and str(path) in lines[0], (name, err)
        assert expect[name] in lines[0], (name, err)
        assert "Traceback" not in err
    assert not (tmp_path / "x.tif").exists()


def test_bad_export_options_exit_2(tmp_path, capsys):
    store = tmp_path / "m.sqlite"
    _write_store(store)
    rc, err = export([str(store), "--out", str(tmp_path / "map.png")], capsys)
    assert rc == 2 and "map.png" in err and "unknown output format" in err
    rc, err = export([str(store), "--out", str(tmp_path / "map.tif"), "--mission", "nope"], capsys)
    assert rc == 2 and "--mission" in err and "m1" in err
    rc, err = export([str(store), "--out", str(tmp_path / "map.tif"), "--resolution", "0"], capsys)
    assert rc == 2 and "--resolution" in err
    empty = tmp_path / "empty_store.sqlite"
    SqliteStore(empty, "w").close()
    rc, err = export([str(empty), "--out", str(tmp_path / "map.tif")], capsys)
    assert rc == 2 and str(empty) in err and "nothing to export" in err


@pytest.fixture
def one_submap_store(tmp_path):
    """One float32 submap whose grid sits on the 5 m lattice; estimate = DR."""
    sm = make_submap(np.random.default_rng(4), shape=(30, 40), x0=1000.0, y0=-250.0, holes=0.1)
    path = tmp_path / "one.sqlite"
    with SqliteStore(path, "w") as s:
        s.put(sm)
    return path, sm


def _on_grid(grid: Grid, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    j = np.round((x - grid.x0) / grid.resolution_m - 0.5).astype(int)
    i = np.round((y - grid.y0) / grid.resolution_m - 0.5).astype(int)
    return i, j


def test_export_formats_read_back_to_the_stored_depths(one_submap_store, tmp_path, capsys):
    path, sm = one_submap_store
    g = sm.grid
    want_slope = slope_deg(Grid(z=g.z.astype(float), x0=g.x0, y0=g.y0, resolution_m=g.resolution_m)).z
    for ext in ("tif", "nc", "xyz", "ply"):
        rc, err = export([str(path), "--out", str(tmp_path / f"m.{ext}"), "--layer", "slope"], capsys)
        assert rc == 0, err
    # GeoTIFF: band 1 depth, band 2 slope, north-up rows
    bands = tifffile.imread(tmp_path / "m.tif")
    assert bands.shape == (2, *g.shape)
    np.testing.assert_array_equal(np.flipud(bands[0]), g.z)
    np.testing.assert_allclose(np.flipud(bands[1]), want_slope, rtol=1e-5, equal_nan=True)
    with tifffile.TiffFile(tmp_path / "m.tif") as tif:
        tie = tif.pages.first.tags[33922].value
    assert tie[3:5] == (g.x0, g.y0 + g.height_m)
    # NetCDF-CF
    dem, layers = read_netcdf(tmp_path / "m.nc")
    np.testing.assert_array_equal(dem.z, g.z)
    assert (dem.x0, dem.y0, dem.resolution_m) == (g.x0, g.y0, g.resolution_m)
    np.testing.assert_allclose(layers["slope"], want_slope, rtol=1e-5, equal_nan=True)
    with netcdf_file(tmp_path / "m.nc", "r", mmap=False) as nc:
        depth = nc.variables["depth"]
        assert depth.units == b"m" and depth.positive == b"down"
        assert nc.variables["x"].units == b"m" and nc.Conventions == b"CF-1.8"
        assert nc.variables["slope"].units == b"degree"
    # xyz: one line per covered cell
    xyz = np.loadtxt(tmp_path / "m.xyz")
    assert len(xyz) == int(g.valid.sum()) and xyz.shape[1] == 4
    i, j = _on_grid(g, xyz[:, 0], xyz[:, 1])
    np.testing.assert_array_equal(xyz[:, 2].astype(np.float32), g.z[i, j])
    np.testing.assert_allclose(xyz[:, 3], want_slope[i, j], atol=1e-4, equal_nan=True)
    # ply: z up, faces over covered 2 x 2 blocks
    verts, faces = read_ply(tmp_path / "m.ply")
    assert len(verts) == int(g.valid.sum())
    i, j = _on_grid(g, verts["x"], verts["y"])
    np.testing.assert_array_equal(-verts["z"], g.z[i, j])
    np.testing.assert_allclose(verts["slope_deg"], want_slope[i, j], rtol=1e-5, equal_nan=True)
    v = g.valid
    blocks = int((v[:-1, :-1] & v[:-1, 1:] & v[1:, :-1] & v[1:, 1:]).sum())
    assert faces.shape == (2 * blocks, 3) and faces.max() < len(verts)


def test_depth_only_export_has_one_layer(one_submap_store, tmp_path, capsys):
    path, sm = one_submap_store
    assert export([str(path), "--out", str(tmp_path / "d.tif")], capsys)[0] == 0
    assert tifffile.imread(tmp_path / "d.tif").shape == sm.grid.shape
    assert export([str(path), "--out", str(tmp_path / "d.xyz")], capsys)[0] == 0
    assert np.loadtxt(tmp_path / "d.xyz").shape[1] == 3
    run_dir = tmp_path / "run"  # a run directory stands for its map.sqlite
    run_dir.mkdir()
    path.rename(run_dir / "map.sqlite")
    assert export([str(run_dir), "--out", str(tmp_path / "r.tif")], capsys)[0] == 0
    np.testing.assert_array_equal(tifffile.imread(tmp_path / "r.tif"),
                                  tifffile.imread(tmp_path / "d.tif"))


def test_store_dem_places_grids_at_their_estimate_without_holes(tmp_path):
    """A tilted plane stored at DR, estimate rotated by 0.4 rad and shifted: the fused map
    is the plane moved rigidly, and the moved interior has no holes."""
    r = 5.0
    g = Grid(z=np.zeros((40, 40), dtype=np.float64), x0=0.0, y0=0.0, resolution_m=r)
    xs, ys = g.cell_centers()
    xx, yy = np.meshgrid(xs, ys)
    plane = lambda x, y: 100.0 + 0.05 * x - 0.02 * y
    sm = make_submap(np.random.default_rng(5), shape=(40, 40), holes=0.0)
    sm.grid = g.with_z(plane(xx, yy))
    sm.anchor_dr = np.array([100.0, 100.0, 0.0])
    sm.anchor = np.array([130.0, 80.0, 0.4])
    with SqliteStore(tmp_path / "m.sqlite", "w") as s:
        s.put(sm)
        dem = store_dem(s)
        slope = slope_deg(dem)
    from cslam_sim.core import se2
    from cslam_sim.mapping.store.base import correction

    back = se2.inverse(correction(sm.anchor_dr, sm.anchor))
    cx, cy = dem.cell_centers()
    qx, qy = np.meshgrid(cx, cy)
    src = se2.transform_points(back, np.column_stack([qx.ravel(), qy.ravel()]))
    inside = ((src[:, 0] > r) & (src[:, 0] < 200 - r) & (src[:, 1] > r)
              & (src[:, 1] < 200 - r)).reshape(dem.shape)
    assert inside.sum() > 1000
    assert np.isfinite(dem.z[inside]).all()
    want = plane(src[:, 0], src[:, 1]).reshape(dem.shape)
    # IDW of a plane errs by at most |gradient| x the search radius (0.71 cells)
    err = np.abs(dem.z[inside] - want[inside])
    bound = np.hypot(0.05, 0.02) * 0.71 * r
    assert err.max() <= bound and err.mean() < bound / 3
    # slope of a plane: arctan of its gradient's norm, whatever the rotation
    inner = inside & np.isfinite(slope.z)
    slope_err = np.abs(slope.z[inner] - np.degrees(np.arctan(np.hypot(0.05, 0.02))))
    # (measured: mean 0.23 deg, median 0.16 deg on this 3.1 deg plane; the IDW resampling
    # of a rotated lattice roughens the surface a little)
    assert np.median(slope_err) < 0.25 and slope_err.mean() < 0.35


def test_store_dem_mission_filter_and_products(tmp_path):
    rng = np.random.default_rng(6)
    a = make_submap(rng, mission="m1", shape=(10, 10), x0=0.0)
    b = make_submap(rng, mission="m2", shape=(10, 10), x0=500.0)
    c = make_submap(rng, mission="m1", idx=1, shape=(10, 10), x0=1000.0)
    c.product = "sidescan"
    with SqliteStore(tmp_path / "m.sqlite", "w") as s:
        for sm in (a, b, c):
            s.put(sm)
        only_m1 = store_dem(s, "m1")
        both = store_dem(s)
    assert only_m1.extent == a.grid.extent  # the side-scan product is not bathymetry
    assert both.extent[:2] == (0.0, 550.0)


def test_tif_export_uses_the_stored_crs(one_submap_store, tmp_path, capsys):
    """``meta.crs`` (the terrain's georeferencing as JSON) places the GeoTIFF in it."""
    import json

    from cslam_sim.io.raster import geotiff_crs

    path, sm = one_submap_store
    with open_store(path, "a") as s:
        s.set_meta("crs", json.dumps({"epsg": 32610, "origin_xy": [500000.0, 4000000.0]}))
    assert export([str(path), "--out", str(tmp_path / "utm.tif")], capsys)[0] == 0
    assert geotiff_crs(tmp_path / "utm.tif")["epsg"] == 32610
    with tifffile.TiffFile(tmp_path / "utm.tif") as tif:
        tie = tif.pages.first.tags[33922].value
    assert tie[3:5] == (500000.0 + sm.grid.x0, 4000000.0 + sm.grid.y0 + sm.grid.height_m)


def test_export_fuses_the_depth_grids_and_counts_the_rows_it_skipped(tmp_path, capsys):
    """A v2 store with products beside the submaps: a landmark row (no grid) and a mosaic
    (a grid, but of backscatter) are left out of the DEM, and the command says so."""
    import dataclasses

    rng = np.random.default_rng(11)
    sm = make_submap(rng, shape=(10, 10))
    marks = dataclasses.replace(make_submap(rng), product="landmarks", codec="landmarks", grid=None,
                                content=np.arange(6, dtype="<f4").tobytes(), footprint=(0.0, 40.0, 0.0, 40.0))
    mosaic = dataclasses.replace(make_submap(rng, shape=(10, 10), x0=3000.0), product="mosaic")
    path = tmp_path / "m.sqlite"
    with SqliteStore(path, "w") as s:
        for row in (sm, marks, mosaic):
            s.put(row)
        assert s.get(marks.key).content == marks.content and s.get(marks.key).grid is None
        assert store_dem(s).extent == sm.grid.extent  # the mosaic at x = 3000 m is not depth
    assert main(["export", str(path), "--out", str(tmp_path / "dem.xyz")]) == 0
    out = capsys.readouterr().out
    assert "2 rows of other products skipped" in out
    lines = (tmp_path / "dem.xyz").read_text().splitlines()
    assert len(lines) == int(np.isfinite(sm.grid.z).sum())

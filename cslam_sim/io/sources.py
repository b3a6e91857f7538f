"""Readers of gridded bathymetry files as they come (the terrain's inputs), and the ESRI
ASCII writer.

Formats: GeoTIFF (``tifffile``; georeferencing from ModelTransformationTag 34264 or
ModelPixelScale 33550 + ModelTiepoint 33922, CRS from the GeoKeys, no-data from
GDAL_NODATA 42113), NetCDF/GMT grids (classic NetCDF3 via ``scipy.io.netcdf_file``;
NetCDF4/HDF5 via ``netCDF4`` or ``h5py`` if importable; COARDS/CF ``x/y/lon/lat`` grids and
the old GMT native ``x_range/spacing/dimension/z`` layout), ESRI ASCII grids, XYZ text
on a regular lattice; single-resolution BAG files are read by ``bag`` (needs ``h5py``) and
``readers.read_any`` picks the reader of a file.

Every reader returns a ``SourceGrid``: the raw values (NaN = no data, whatever marker the
file declares) with the native coordinate of each column and row centre, normalised so
that both coordinate arrays increase (row 0 is the southern edge, whatever the file's row
order). Mosaicking and conversion to ground metres are the terrain's
(``cslam_sim.world.terrain.mosaic``). The writers of the package's own rasters are
``raster`` (GeoTIFF), ``netcdf`` (NetCDF-CF) and ``pointcloud`` (``.xyz``, ``.ply``); all
follow one no-data rule (the package docstring).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError
from cslam_sim.io.nodata import TEXT_NODATA

MERCATOR_CODES = {3857, 3785, 900913, 102100, 102113}
"""EPSG (and legacy) codes of Web Mercator."""


@dataclass(frozen=True)
class SourceGrid:
    """One file's raster: ``z[i, j]`` at native (xs[j], ys[i]), both increasing."""

    path: str
    z: np.ndarray
    xs: np.ndarray
    ys: np.ndarray
    crs: str
    """"local" (metres), "EPSG:3857", "EPSG:4326" or "EPSG:<code>" (projected metres)."""
    values_hint: str | None = None
    """"depth" or "elevation" when the file says so (NetCDF ``positive`` attribute)."""
    layers: Mapping[str, np.ndarray] = field(default_factory=dict)
    """Extra per-cell grids on the same cells as ``z`` (e.g. a BAG's ``uncertainty_m``)."""
    extra: Mapping[str, object] = field(default_factory=dict)
    """Format-specific metadata worth keeping in the terrain's ``geo`` (e.g. the CRS WKT)."""


def _normalised(
    path: str,
    z: np.ndarray,
    xs: np.ndarray,
    ys: np.ndarray,
    crs: str,
    nodata: float | None = None,
    values_hint: str | None = None,
    layers: Mapping[str, np.ndarray] | None = None,
    extra: Mapping[str, object] | None = None,
) -> SourceGrid:
    z = np.array(z, dtype=float)
    if nodata is not None and np.isfinite(nodata):
        z[np.isclose(z, nodata, rtol=0, atol=1e-6 * max(1.0, abs(nodata)))] = np.nan
    z[~np.isfinite(z)] = np.nan
    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    if z.ndim != 2 or z.shape != (ys.size, xs.size) or min(z.shape) < 2:
        raise ConfigError(path, f"need a 2-D grid of at least 2 x 2 cells, got shape {z.shape}")
    extra_layers = {k: np.array(v, dtype=float) for k, v in (layers or {}).items()}
    if any(v.shape != z.shape for v in extra_layers.values()):
        raise ConfigError(path, "a layer's shape differs from the grid's")
    if xs[-1] < xs[0]:
        xs, z = xs[::-1], z[:, ::-1]
        extra_layers = {k: v[:, ::-1] for k, v in extra_layers.items()}
    if ys[-1] < ys[0]:
        ys, z = ys[::-1], z[::-1, :]
        extra_layers = {k: v[::-1, :] for k, v in extra_layers.items()}
    if np.any(np.diff(xs) <= 0) or np.any(np.diff(ys) <= 0):
        raise ConfigError(path, "grid coordinates are not strictly monotonic")
    return SourceGrid(
        path,
        np.ascontiguousarray(z),
        xs.copy(),
        ys.copy(),
        crs,
        values_hint,
        {k: np.ascontiguousarray(v) for k, v in extra_layers.items()},
        dict(extra or {}),
    )


normalised_grid = _normalised
"""Public name of the normaliser for readers in other modules (``bag.py``)."""


# -- GeoTIFF -------------------------------------------------------------------------------
def _geotiff_crs(path: str, keys: dict[str, Any]) -> str:
    if not keys:
        return "local"
    model = int(keys.get("GTModelTypeGeoKey", 1))
    if model == 2:
        return "EPSG:4326"
    code = int(keys.get("ProjectedCSTypeGeoKey", 0) or 0)
    if code in MERCATOR_CODES:
        return "EPSG:3857"
    units = int(keys.get("ProjLinearUnitsGeoKey", 9001) or 9001)
    if units != 9001:
        raise ConfigError(path, f"projected linear units code {units} is not metres (9001)")
    return f"EPSG:{code}" if code and code != 32767 else "local"


def _geotiff_affine(path: str, tags: dict[int, Any]) -> tuple[float, float, float, float]:
    """(a, d, f, h) with x = a*col + d, y = f*row + h at pixel corners."""
    if 34264 in tags:
        m = [float(v) for v in tags[34264]]
        if abs(m[1]) > 1e-12 or abs(m[4]) > 1e-12:
            raise ConfigError(
                path, "rotated/sheared rasters (ModelTransformation) are not supported"
            )
        return m[0], m[3], m[5], m[7]
    if 33550 in tags and 33922 in tags:
        sx, sy = float(tags[33550][0]), float(tags[33550][1])
        i_t, j_t, _, x_t, y_t = (float(v) for v in tags[33922][:5])
        return sx, x_t - i_t * sx, -sy, y_t + j_t * sy
    raise ConfigError(
        path,
        "GeoTIFF without georeferencing (no ModelTransformation or "
        "ModelPixelScale + ModelTiepoint tags)",
    )


def read_geotiff_source(path: str) -> SourceGrid:
    """Read band 1 of a GeoTIFF; row order comes from the sign of its y scale."""
    import tifffile

    try:
        with tifffile.TiffFile(path) as tif:
            page = tif.pages[0]
            if not isinstance(page, tifffile.TiffPage):
                raise TypeError("first page is not a TIFF page")
            arr = np.asarray(page.asarray())
            tags = {tag.code: tag.value for tag in page.tags.values()}
            keys = dict(tif.geotiff_metadata or {}) if tif.is_geotiff else {}
    except Exception as err:  # noqa: BLE001 - any failure to parse means "unreadable"
        raise ConfigError(path, f"cannot read GeoTIFF: {err}") from None
    arr = np.squeeze(arr)
    if arr.ndim == 3:  # multi-band: take the first band, samples last or first
        arr = arr[..., 0] if arr.shape[-1] <= 4 else arr[0]
    a, d, f, h = _geotiff_affine(path, tags)
    point = int(keys.get("GTRasterTypeGeoKey", 1) or 1) == 2
    shift = 0.0 if point else 0.5
    xs = a * (np.arange(arr.shape[1]) + shift) + d
    ys = f * (np.arange(arr.shape[0]) + shift) + h
    nodata = None
    if 42113 in tags:
        try:
            nodata = float(str(tags[42113]).strip().strip("\x00"))
        except ValueError:
            nodata = None
    return _normalised(path, arr, xs, ys, _geotiff_crs(path, keys), nodata)


# -- NetCDF / GMT --------------------------------------------------------------------------
_X_NAMES = ("x", "lon", "longitude", "easting", "X", "nav_lon")
_Y_NAMES = ("y", "lat", "latitude", "northing", "Y", "nav_lat")
_Z_PREFERRED = ("z", "elevation", "depth", "height", "topo", "bathymetry", "Band1", "altitude")


def _text(value: Any) -> str:
    return value.decode("latin-1") if isinstance(value, bytes) else str(value)


def _open_netcdf(path: str) -> tuple[dict[str, Any], dict[str, dict[str, str]], dict[str, str]]:
    """(arrays, attributes per variable, global attributes) of a NetCDF file."""
    with open(path, "rb") as fh:
        magic = fh.read(4)
    if magic[:3] == b"CDF":
        from scipy.io import netcdf_file

        try:
            with netcdf_file(path, "r", mmap=False, maskandscale=True) as nc:
                arrays = {
                    k: np.ma.filled(np.ma.asarray(v[:], dtype=float), np.nan)
                    if v.data.dtype.kind in "fiu"
                    else v[:]
                    for k, v in nc.variables.items()
                }
                attrs = {
                    k: {a: _text(b) for a, b in v._attributes.items()}
                    for k, v in nc.variables.items()
                }
                dims = {k: tuple(v.dimensions) for k, v in nc.variables.items()}
                glob = {a: _text(b) for a, b in nc._attributes.items()}
        except Exception as err:  # noqa: BLE001 - any failure to parse means "unreadable"
            raise ConfigError(path, f"cannot read NetCDF3: {err}") from None
        for k in arrays:
            attrs[k]["__dims__"] = ",".join(dims[k])
        return arrays, attrs, glob
    if magic == b"\x89HDF":
        return _open_netcdf4(path)
    raise ConfigError(path, "not a NetCDF file (no CDF or HDF5 signature)")


def _open_netcdf4(path: str) -> tuple[dict[str, Any], dict[str, dict[str, str]], dict[str, str]]:
    try:
        import netCDF4  # type: ignore[import-not-found]
    except ImportError:
        netCDF4 = None
    if netCDF4 is not None:
        with netCDF4.Dataset(path) as nc:
            arrays, attrs = {}, {}
            for k, v in nc.variables.items():
                data = v[:]
                arrays[k] = (
                    np.ma.filled(np.ma.asarray(data, dtype=float), np.nan)
                    if np.asarray(data).dtype.kind in "fiu"
                    else data
                )
                attrs[k] = {a: _text(v.getncattr(a)) for a in v.ncattrs()}
                attrs[k]["__dims__"] = ",".join(v.dimensions)
            return arrays, attrs, {a: _text(nc.getncattr(a)) for a in nc.ncattrs()}
    try:
        import h5py  # type: ignore[import-not-found]
    except ImportError:
        raise ConfigError(
            path,
            "NetCDF4/HDF5 file: install netCDF4 or h5py, or convert it to "
            "classic NetCDF3 (nccopy -k classic IN OUT)",
        ) from None
    arrays, attrs = {}, {}
    with h5py.File(path, "r") as h5:
        for k, ds in h5.items():
            if isinstance(ds, h5py.Dataset):
                arrays[k], attrs[k] = _h5_variable(ds)
        glob = {n: _text(v) for n, v in h5.attrs.items()}
    return arrays, attrs, glob


def _h5_variable(ds: Any) -> tuple[Any, dict[str, str]]:
    """One HDF5 dataset of a NetCDF4 file: values (fill -> NaN, then scale/offset applied,
    as NetCDF does) and its attributes, with ``__dims__`` from the dimension scales."""
    raw = ds[()]
    a = {
        n: _text(v)
        for n, v in ds.attrs.items()
        if n not in ("DIMENSION_LIST", "REFERENCE_LIST") and not n.startswith("_Netcdf")
    }
    a["__dims__"] = ",".join(d[0].name.lstrip("/") if len(d) else "" for d in ds.dims)
    if ds.dtype.kind not in "fiu":
        return raw, a
    data = np.asarray(raw, dtype=float)
    for fill in ("_FillValue", "missing_value"):
        if fill in ds.attrs:
            data[data == float(np.ravel(ds.attrs[fill])[0])] = np.nan
    if "scale_factor" in ds.attrs:
        data = data * float(np.ravel(ds.attrs["scale_factor"])[0])
    if "add_offset" in ds.attrs:
        data = data + float(np.ravel(ds.attrs["add_offset"])[0])
    return data, a


def _netcdf_crs(
    path: str, xname: str, attrs: dict[str, dict[str, str]], glob: dict[str, str]
) -> str:
    units = attrs.get(xname, {}).get("units", "").lower()
    if xname.lower() in ("lon", "longitude", "nav_lon") or "degree" in units:
        return "EPSG:4326"
    blob = " ".join(" ".join(a.values()) for a in attrs.values()) + " ".join(glob.values())
    if "3857" in blob or "pseudo-mercator" in blob.lower() or "pseudo_mercator" in blob.lower():
        return "EPSG:3857"
    return "local"


def _values_hint(attrs: dict[str, str]) -> str | None:
    positive = attrs.get("positive", "").lower()
    return {"down": "depth", "up": "elevation"}.get(positive)


def _read_gmt_native(
    path: str, arrays: dict[str, Any], attrs: dict[str, dict[str, str]]
) -> SourceGrid:
    nx, ny = (int(v) for v in arrays["dimension"])
    (x_lo, x_hi), (y_lo, y_hi) = arrays["x_range"], arrays["y_range"]
    pixel = attrs["z"].get("node_offset", "0").strip() in ("1", "1.0")
    if pixel:
        dx, dy = (x_hi - x_lo) / nx, (y_hi - y_lo) / ny
        xs = x_lo + (np.arange(nx) + 0.5) * dx
        ys = y_hi - (np.arange(ny) + 0.5) * dy
    else:
        xs = np.linspace(x_lo, x_hi, nx)
        ys = np.linspace(y_hi, y_lo, ny)  # GMT native: first row is the north row
    z = np.asarray(arrays["z"], dtype=float).reshape(ny, nx)
    units = attrs.get("x_range", {}).get("units", "").lower()
    crs = "EPSG:4326" if "degree" in units else "local"
    return _normalised(path, z, xs, ys, crs, values_hint=_values_hint(attrs["z"]))


def read_netcdf_source(path: str) -> SourceGrid:
    """Read the 2-D bathymetry variable of a NetCDF (COARDS/CF or GMT) grid."""
    arrays, attrs, glob = _open_netcdf(path)
    if {"x_range", "y_range", "dimension", "z"} <= set(arrays):
        return _read_gmt_native(path, arrays, attrs)
    xname = next((n for n in _X_NAMES if n in arrays and np.ndim(arrays[n]) == 1), None)
    yname = next((n for n in _Y_NAMES if n in arrays and np.ndim(arrays[n]) == 1), None)
    if xname is None or yname is None:
        raise ConfigError(
            path, f"no 1-D x/lon and y/lat coordinate variables (has {sorted(arrays)})"
        )
    wanted = f"{yname},{xname}"
    candidates = [
        k for k in arrays if attrs[k].get("__dims__") == wanted and np.ndim(arrays[k]) == 2
    ]
    if not candidates:
        candidates = [
            k for k in arrays if np.shape(arrays[k]) == (len(arrays[yname]), len(arrays[xname]))
        ]
    if not candidates:
        raise ConfigError(path, f"no 2-D variable on ({yname}, {xname})")
    zname = next((n for n in _Z_PREFERRED if n in candidates), candidates[0])
    crs = _netcdf_crs(path, xname, attrs, glob)
    return _normalised(
        path,
        arrays[zname],
        arrays[xname],
        arrays[yname],
        crs,
        values_hint=_values_hint(attrs[zname]),
    )


# -- ESRI ASCII grid -----------------------------------------------------------------------
_ASC_KEYS = {
    "ncols",
    "nrows",
    "xllcorner",
    "yllcorner",
    "xllcenter",
    "yllcenter",
    "cellsize",
    "dx",
    "dy",
    "nodata_value",
}


def read_esri_ascii(path: str) -> SourceGrid:
    """Read an ESRI ASCII grid (header ncols/nrows/xll*/yll*/cellsize/NODATA_value; the
    first data row is the northern one)."""
    try:
        text = Path(path).read_text(encoding="latin-1")
    except OSError as err:
        raise ConfigError(path, f"cannot read: {err}") from None
    lines = text.splitlines()
    header: dict[str, float] = {}
    n = 0
    while n < len(lines):
        parts = lines[n].split()
        if len(parts) == 2 and parts[0].lower() in _ASC_KEYS:
            try:
                header[parts[0].lower()] = float(parts[1])
            except ValueError:
                raise ConfigError(path, f"line {n + 1}: bad header value {parts[1]!r}") from None
            n += 1
        else:
            break
    missing = [k for k in ("ncols", "nrows") if k not in header]
    if missing or not ({"cellsize"} <= set(header) or {"dx", "dy"} <= set(header)):
        raise ConfigError(
            path,
            "ESRI ASCII header needs ncols, nrows, x/yllcorner (or "
            f"x/yllcenter) and cellsize (missing {missing or ['cellsize']})",
        )
    ncols, nrows = int(header["ncols"]), int(header["nrows"])
    dx = header.get("dx", header.get("cellsize", 0.0))
    dy = header.get("dy", header.get("cellsize", 0.0))
    try:
        data = np.array(" ".join(lines[n:]).split(), dtype=float)
    except ValueError as err:
        raise ConfigError(path, f"non-numeric grid value: {err}") from None
    if data.size != ncols * nrows:
        raise ConfigError(
            path, f"expected {nrows} x {ncols} = {nrows * ncols} values, got {data.size}"
        )
    if "xllcenter" in header:
        xs = header["xllcenter"] + np.arange(ncols) * dx
    else:
        xs = header.get("xllcorner", 0.0) + (np.arange(ncols) + 0.5) * dx
    if "yllcenter" in header:
        y_south = header["yllcenter"]
    else:
        y_south = header.get("yllcorner", 0.0) + 0.5 * dy
    ys = y_south + (nrows - 1 - np.arange(nrows)) * dy  # file row 0 is the north row
    return _normalised(
        path, data.reshape(nrows, ncols), xs, ys, "local", header.get("nodata_value")
    )


def write_esri_ascii(path: str, grid: Grid, nodata: float = TEXT_NODATA, fmt: str = "%.6f") -> None:
    """Write a Grid as an ESRI ASCII grid (north row first; NaN -> ``nodata``, declared in
    the header: the format holds numbers only)."""
    z = np.where(np.isfinite(grid.z), grid.z, nodata)[::-1]
    rows, cols = grid.shape
    header = (
        f"ncols {cols}\nnrows {rows}\nxllcorner {grid.x0!r}\nyllcorner {grid.y0!r}\n"
        f"cellsize {grid.resolution_m!r}\nNODATA_value {nodata:g}\n"
    )
    with open(path, "w", encoding="ascii") as fh:
        fh.write(header)
        np.savetxt(fh, z, fmt=fmt)


# -- XYZ text ------------------------------------------------------------------------------
def _lattice_axis(path: str, v: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(axis centres, index of each value) for coordinates on a regular lattice."""
    uniq = np.unique(v)
    if uniq.size < 2:
        raise ConfigError(path, f"XYZ {name} takes a single value; need a 2-D lattice")
    diffs = np.diff(uniq)
    span = uniq[-1] - uniq[0]
    step = float(diffs[diffs > 1e-9 * max(span, 1.0)].min())
    idx_f = (v - uniq[0]) / step
    idx = np.rint(idx_f).astype(np.int64)
    if np.max(np.abs(idx_f - idx)) > 0.01:
        raise ConfigError(path, f"XYZ {name} values are not on a regular lattice (step {step:g})")
    n = int(idx.max()) + 1
    return uniq[0] + np.arange(n) * step, idx


def read_xyz_source(path: str) -> SourceGrid:
    """Read ``x y z`` text (whitespace/comma/semicolon separated, '#' comments, optional
    header line) on a regular lattice; lattice cells without a point become NaN."""
    try:
        text = Path(path).read_text(encoding="latin-1")
    except OSError as err:
        raise ConfigError(path, f"cannot read: {err}") from None
    rows = [
        ln
        for ln in (re.sub(r"[,;]", " ", ln.split("#")[0]).strip() for ln in text.splitlines())
        if ln
    ]
    start = 0
    while start < len(rows) and start < 5:  # skip up to 5 header lines
        try:
            [float(t) for t in rows[start].split()[:3]]
            break
        except ValueError:
            start += 1
    body = rows[start:]
    if not body or len(body[0].split()) < 3:
        raise ConfigError(path, "XYZ text needs at least 3 numeric columns x y z")
    ncol = len(body[0].split())
    try:
        data = np.array(" ".join(body).split(), dtype=float).reshape(-1, ncol)
    except ValueError:
        raise ConfigError(path, f"XYZ rows must all have {ncol} numeric columns") from None
    xs, jx = _lattice_axis(path, data[:, 0], "x")
    ys, iy = _lattice_axis(path, data[:, 1], "y")
    z = np.full((ys.size, xs.size), np.nan)
    z[iy, jx] = data[:, 2]
    return _normalised(path, z, xs, ys, "local")

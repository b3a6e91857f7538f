"""NetCDF-CF writer for fused DEMs (``map.nc``; ``cslam-sim export --out FILE.nc``).

NetCDF-3 (64-bit offset) through ``scipy.io.netcdf_file``, following the CF conventions
(1.8): coordinate variables ``x`` (east) and ``y`` (north) in metres of the local ENU
frame at the cell centres, ``y`` increasing northwards like ``Grid`` rows; ``depth(y,
x)`` float32, metres, ``positive = "down"``, no data as ``_FillValue`` = NaN (the one
no-data rule, ``cslam_sim.io.nodata``);
further layers (e.g. ``slope(y, x)`` in degrees) as variables of the same shape.
``read_netcdf`` reads such a file back into a ``Grid`` and its layers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.io import netcdf_file

from cslam_sim.core.grid import Grid

FILL_VALUE = np.float32(np.nan)
"""No-data marker: NaN, declared as ``_FillValue`` (``cslam_sim.io.nodata``)."""

LAYER_ATTRS: dict[str, dict[str, str]] = {
    "slope": {"long_name": "seabed slope", "units": "degree"},
}


def write_netcdf(path: str | Path, grid: Grid, layers: dict[str, np.ndarray] | None = None,
                 *, title: str = "cslam_sim fused bathymetry", comment: str = "") -> Path:
    """Write ``grid`` (depth positive down, NaN = no data) and ``layers`` (name -> array
    of the grid's shape) as a CF NetCDF file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rows, cols = grid.shape
    xs, ys = grid.cell_centers()
    with netcdf_file(path, "w", version=2) as nc:
        nc.Conventions = "CF-1.8"
        nc.title = title
        nc.source = "cslam_sim"
        nc.comment = comment or ("x, y: local ENU frame in metres (x east, y north, origin "
                                 "= the terrain's south-west corner), cell centres")
        nc.resolution_m = float(grid.resolution_m)
        nc.createDimension("x", cols)
        nc.createDimension("y", rows)
        for name, values, axis, long_name in (("x", xs, "X", "easting"), ("y", ys, "Y", "northing")):
            var = nc.createVariable(name, "f8", (name,))
            var[:] = values
            var.units = "m"
            var.axis = axis
            var.standard_name = f"projection_{name}_coordinate"
            var.long_name = f"{long_name} of the cell centre, local frame"
        depth = nc.createVariable("depth", "f4", ("y", "x"))
        depth._FillValue = FILL_VALUE
        depth[:, :] = _filled(grid.z)
        depth.units = "m"
        depth.positive = "down"
        depth.standard_name = "sea_floor_depth_below_sea_surface"
        depth.long_name = "seabed depth"
        for name, values in (layers or {}).items():
            if np.shape(values) != grid.shape:
                raise ValueError(f"layer {name!r} has shape {np.shape(values)}, not {grid.shape}")
            var = nc.createVariable(name, "f4", ("y", "x"))
            var._FillValue = FILL_VALUE
            var[:, :] = _filled(values)
            for key, value in LAYER_ATTRS.get(name, {"long_name": name}).items():
                setattr(var, key, value)
    return path


def _filled(values: np.ndarray) -> np.ndarray:
    out = np.asarray(values, dtype=np.float32).copy()
    out[~np.isfinite(out)] = FILL_VALUE
    return out


def read_netcdf(path: str | Path) -> tuple[Grid, dict[str, np.ndarray]]:
    """A file written by ``write_netcdf``: the depth ``Grid`` (float32, NaN = no data)
    and its other ``(y, x)`` layers."""
    with netcdf_file(Path(path), "r", mmap=False) as nc:
        xs = np.array(nc.variables["x"][:], dtype=float)
        ys = np.array(nc.variables["y"][:], dtype=float)
        layers = {}
        for name, var in nc.variables.items():
            if name in ("x", "y") or var.dimensions != ("y", "x"):
                continue
            data = np.array(var[:], dtype=np.float32)
            fill = getattr(var, "_FillValue", None)
            if fill is not None and np.isfinite(fill):  # files of other writers
                data[data == np.float32(fill)] = np.nan
            layers[name] = data
        r = float(nc.resolution_m) if hasattr(nc, "resolution_m") else float(xs[1] - xs[0])
    z = layers.pop("depth")
    return Grid(z=z, x0=float(xs[0] - r / 2), y0=float(ys[0] - r / 2), resolution_m=r), layers

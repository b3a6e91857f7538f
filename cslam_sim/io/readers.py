"""Reading any supported grid file: the reader chosen by extension, or by the file's
leading bytes (docs/terrain.md). The format readers live in ``sources`` (GeoTIFF, NetCDF /
GMT, ESRI ASCII, XYZ) and ``bag`` (BAG, with the ``[bag]`` extra)."""

from __future__ import annotations

from pathlib import Path

from cslam_sim.io.bag import read_bag
from cslam_sim.io.sources import (
    SourceGrid,
    read_esri_ascii,
    read_geotiff_source,
    read_netcdf_source,
    read_xyz_source,
)

READERS = {
    ".bag": read_bag,
    ".tif": read_geotiff_source,
    ".tiff": read_geotiff_source,
    ".gtiff": read_geotiff_source,
    ".nc": read_netcdf_source,
    ".grd": read_netcdf_source,
    ".cdf": read_netcdf_source,
    ".nc4": read_netcdf_source,
    ".asc": read_esri_ascii,
    ".xyz": read_xyz_source,
    ".txt": read_xyz_source,
    ".csv": read_xyz_source,
    ".dat": read_xyz_source,
}


def read_any(path: str) -> SourceGrid:
    """Read one grid file, chosen by extension (or by its leading bytes)."""
    reader = READERS.get(Path(path).suffix.lower())
    if reader is None:
        with open(path, "rb") as fh:
            head = fh.read(8)
        if head[:4] in (b"II*\x00", b"MM\x00*", b"II+\x00", b"MM\x00+"):
            reader = read_geotiff_source
        elif head[:3] == b"CDF" or head[:4] == b"\x89HDF":
            reader = read_netcdf_source
        elif head[:5].lower() == b"ncols":
            reader = read_esri_ascii
        else:
            reader = read_xyz_source
    return reader(path)

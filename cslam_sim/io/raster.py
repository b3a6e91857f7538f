"""GeoTIFF writer and reader for ``map.tif``, the fused DEM (docs/outputs.md#maptif).

Written with ``tifffile``: one float32 band (more with ``extra_bands``), depth positive
down (m), NaN = no data
(``GDAL_NODATA`` tag 42113 = ``"nan"``), deflate-compressed, and georeferenced by

- ``ModelPixelScaleTag`` (33550) ``(r, r, 0)``,
- ``ModelTiepointTag`` (33922) tying raster (0, 0) — the *north-west* corner of the
  first stored row — to model ``(x0, y0 + rows·r)``,
- ``GeoKeyDirectoryTag`` (34735) + ``GeoAsciiParamsTag`` (34737): ``PixelIsArea``,
  and either an EPSG projected CRS or a user-defined engineering CRS in metres (the
  simulator's local ENU frame, whose origin is the terrain's south-west corner).

GeoTIFF rows run north to south, while ``Grid`` rows run **north** with increasing
index (docs/outputs.md#frames-and-units), so rows are flipped on write and on read.

``crs_info`` (all keys optional; ``Terrain.geo`` may be passed as is):

- ``epsg`` (int) or ``crs`` (``"EPSG:32610"`` or ``"local"``): the projected CRS;
- ``origin_xy`` (or ``origin_native``, as ``Terrain.geo`` names it): model coordinates
  of local (0, 0) in that CRS, and ``scale``: model units per local metre (default 1, as
  for UTM; EPSG:3857 needs it given, 1/cos(lat), or the file stays in the local frame).
  Model = origin + scale·local.
- ``citation``: free text stored in the file.

An EPSG code without ``origin_xy`` cannot be georeferenced honestly; the file is then
written in the local engineering CRS and the source CRS is named in the citation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import tifffile

from cslam_sim.core.grid import Grid

TAG_PIXEL_SCALE = 33550
TAG_TIEPOINT = 33922
TAG_TRANSFORMATION = 34264
TAG_GEOKEYS = 34735
TAG_GEOASCII = 34737
TAG_GDAL_NODATA = 42113

KEY_MODEL_TYPE = 1024
KEY_RASTER_TYPE = 1025
KEY_CITATION = 1026
KEY_PROJECTED_CRS = 3072
KEY_PROJ_LINEAR_UNITS = 3076
MODEL_TYPE_PROJECTED = 1
RASTER_PIXEL_IS_AREA = 1
RASTER_PIXEL_IS_POINT = 2
USER_DEFINED = 32767
UNIT_METRE = 9001
PSEUDO_MERCATOR = 3857

LOCAL_CITATION = "cslam_sim local ENU frame (m): x east, y north, origin = terrain SW corner"


def _resolve_crs(
    crs_info: dict[str, Any] | None,
) -> tuple[int | None, tuple[float, float], float, str]:
    """(epsg or None, model origin of local (0, 0), model units per metre, citation)."""
    info = dict(crs_info or {})
    epsg = info.get("epsg")
    crs = info.get("crs")
    if epsg is None and isinstance(crs, str) and crs.upper().startswith("EPSG:"):
        epsg = int(crs.split(":", 1)[1])
    origin = info.get("origin_xy", info.get("origin_native"))
    scale = float(info.get("scale", 1.0))
    citation = str(info.get("citation") or "")
    if epsg == PSEUDO_MERCATOR and "scale" not in info:
        origin = None  # Mercator units are not metres: without the scale, stay local
    if epsg is not None and origin is not None:
        return int(epsg), (float(origin[0]), float(origin[1])), scale, citation or f"EPSG:{epsg}"
    parts = [citation or LOCAL_CITATION]
    if epsg is not None:
        parts.append(f"source CRS EPSG:{int(epsg)} (not georeferenced in it: origin or "
                     "scale unknown)")
    if info.get("origin_lonlat") is not None:
        lon, lat = info["origin_lonlat"]
        parts.append(f"origin lon/lat {float(lon)!r} {float(lat)!r}")
    return None, (0.0, 0.0), 1.0, "; ".join(parts)


def _geokeys(epsg: int | None, citation: str) -> tuple[list[int], str]:
    ascii_params = citation.replace("|", "/") + "|"
    keys = [
        (KEY_MODEL_TYPE, 0, 1, MODEL_TYPE_PROJECTED),
        (KEY_RASTER_TYPE, 0, 1, RASTER_PIXEL_IS_AREA),
        (KEY_CITATION, TAG_GEOASCII, len(ascii_params), 0),
        (KEY_PROJECTED_CRS, 0, 1, USER_DEFINED if epsg is None else epsg),
    ]
    if epsg is None:
        keys.append((KEY_PROJ_LINEAR_UNITS, 0, 1, UNIT_METRE))
    directory = [1, 1, 0, len(keys)]
    for key in keys:
        directory.extend(key)
    return directory, ascii_params


def write_geotiff(path: str | Path, grid: Grid, crs_info: dict[str, Any] | None = None,
                  extra_bands: tuple[np.ndarray, ...] = (), tile: tuple[int, int] | None = None) -> Path:
    """Write ``grid`` as a north-up float32 GeoTIFF (see the module docstring).

    ``extra_bands``: further layers of ``grid``'s shape (e.g. slope), stored after the
    depth as bands 2, 3, ... of the same image (planar, same georeferencing). ``tile``:
    ``(rows, cols)`` tiles (multiples of 16) instead of strips, for large mosaics."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    epsg, (ox, oy), scale, citation = _resolve_crs(crs_info)
    r_model = grid.resolution_m * scale
    west = ox + scale * grid.x0
    north = oy + scale * (grid.y0 + grid.height_m)
    directory, ascii_params = _geokeys(epsg, citation)
    extratags = [
        (TAG_PIXEL_SCALE, "d", 3, (r_model, r_model, 0.0), True),
        (TAG_TIEPOINT, "d", 6, (0.0, 0.0, 0.0, west, north, 0.0), True),
        (TAG_GEOKEYS, "H", len(directory), directory, True),
        (TAG_GEOASCII, "s", 0, ascii_params, True),
        (TAG_GDAL_NODATA, "s", 0, "nan", True),
    ]
    data = np.ascontiguousarray(np.flipud(np.asarray(grid.z, dtype=np.float32)))
    planar = None
    if extra_bands:
        if any(np.shape(b) != grid.shape for b in extra_bands):
            raise ValueError(f"extra bands must have the grid's shape {grid.shape}")
        data = np.ascontiguousarray(np.stack(
            [data] + [np.flipud(np.asarray(b, dtype=np.float32)) for b in extra_bands]))
        planar = "separate"
    tifffile.imwrite(
        path, data, photometric="minisblack", compression="zlib", metadata=None,
        software=None, extratags=extratags, planarconfig=planar, tile=tile,
    )
    return path


def read_geotiff(path: str | Path) -> Grid:
    """Read a single-band GeoTIFF into a ``Grid`` in its model coordinates (rows run
    north; NaN for no data). Accepts pixel-scale + tie-point or an axis-aligned
    ``ModelTransformationTag``, either row direction, PixelIsArea or PixelIsPoint.
    Cells must be square."""
    path = Path(path)
    with tifffile.TiffFile(path) as tif:
        page = tif.pages.first
        tags = {tag.code: tag.value for tag in page.tags.values()}
        data = page.asarray()
    if data.ndim != 2:
        raise ValueError(f"{path}: expected a single-band raster, got shape {data.shape}")
    sx, sy, west, edge_y = _georeference(tags, path)
    if _raster_type(tags) == RASTER_PIXEL_IS_POINT:  # tie point at the pixel centre
        west -= 0.5 * sx
        edge_y += 0.5 * sy
    if not np.isclose(abs(sx), abs(sy), rtol=1e-6):
        raise ValueError(f"{path}: cells are not square ({abs(sx)} x {abs(sy)})")
    z = data.astype(np.float64 if data.dtype == np.float64 else np.float32)
    nodata = tags.get(TAG_GDAL_NODATA)
    if nodata is not None and str(nodata).strip().lower() not in ("nan", ""):
        z = np.where(z == float(str(nodata).strip()), np.nan, z)
    rows = z.shape[0]
    if sy > 0:  # row 0 is the northern edge (the GeoTIFF norm)
        z = np.flipud(z)
        south = edge_y - rows * sy
    else:  # row 0 is the southern edge
        south = edge_y
    return Grid(z=np.ascontiguousarray(z), x0=float(west), y0=float(south),
                resolution_m=float(abs(sx)))


def _georeference(tags: dict[int, Any], path: Path) -> tuple[float, float, float, float]:
    """(x size, y size with + meaning north-up, x of column 0's west edge, y of row 0's
    outer edge) from the GeoTIFF tags."""
    if TAG_PIXEL_SCALE in tags and TAG_TIEPOINT in tags:
        sx, sy = float(tags[TAG_PIXEL_SCALE][0]), float(tags[TAG_PIXEL_SCALE][1])
        ti, tj, _, tx, ty, _ = (float(v) for v in tags[TAG_TIEPOINT][:6])
        return sx, sy, tx - ti * sx, ty + tj * sy
    if TAG_TRANSFORMATION in tags:
        m = [float(v) for v in tags[TAG_TRANSFORMATION]]
        if abs(m[1]) > 1e-12 or abs(m[4]) > 1e-12:
            raise ValueError(f"{path}: rotated ModelTransformation is not supported")
        return m[0], -m[5], m[3], m[7]
    raise ValueError(f"{path}: no GeoTIFF georeferencing (pixel scale/tie point or "
                     "ModelTransformation tag)")


def _raster_type(tags: dict[int, Any]) -> int:
    keys = tags.get(TAG_GEOKEYS)
    if not keys:
        return RASTER_PIXEL_IS_AREA
    keys = list(keys)
    for k in range(4, len(keys) - 3, 4):
        if keys[k] == KEY_RASTER_TYPE and keys[k + 1] == 0:
            return int(keys[k + 3])
    return RASTER_PIXEL_IS_AREA


def geotiff_crs(path: str | Path) -> dict[str, Any]:
    """The CRS a GeoTIFF declares: ``{"epsg": int | None, "citation": str | None}``."""
    with tifffile.TiffFile(Path(path)) as tif:
        tags = {tag.code: tag.value for tag in tif.pages.first.tags.values()}
    keys = list(tags.get(TAG_GEOKEYS) or [])
    ascii_params = str(tags.get(TAG_GEOASCII) or "")
    epsg: int | None = None
    citation: str | None = None
    for k in range(4, len(keys) - 3, 4):
        key, loc, count, value = keys[k : k + 4]
        if key == KEY_PROJECTED_CRS and loc == 0 and value not in (0, USER_DEFINED):
            epsg = int(value)
        if key == KEY_CITATION and loc == TAG_GEOASCII:
            citation = ascii_params[value : value + count].rstrip("|")
    return {"epsg": epsg, "citation": citation}

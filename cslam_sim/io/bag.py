"""Reader of single-resolution BAG files (Bathymetric Attributed Grid, the Open Navigation
Surface format hydrographic offices publish surveys in; docs/terrain.md, "BAG input").

A BAG is an HDF5 file with a group ``BAG_root`` holding ``elevation`` (float32, rows
running south to north, positive **up**: depth = -elevation), ``uncertainty`` (same grid,
metres), ``metadata`` (ISO 19115 XML as a byte array) and optional extras. No-data is
1.0e6 in both grids. The XML gives the grid's size and resolution
(``MD_Georectified/axisDimensionProperties``), its corner points
(``cornerPoints``: the south-west and north-east **cell centres**, so the grid's edge is
half a cell further out) and the horizontal CRS (``referenceSystemInfo``: a WKT string or
an EPSG code). It is parsed with the standard library's ``xml.etree``, matching element
names without their namespaces (BAG 1.x and 2.x use different GML namespace URIs).

The grid is placed by its south-west corner point and the XML resolution; a north-east
corner that disagrees with ``SW + (n - 1) * resolution`` by more than half a cell is
reported in the grid's metadata (``bag_corner_mismatch_m``) and with a warning, not
silently used to stretch the grid. Variable-resolution BAGs (``varres_*`` refinement
datasets) are refused: their refinement grids have no single cell size to read.

Needs ``h5py`` (the ``bag`` extra: ``pip install 'cslam_sim[bag]'``).
"""

from __future__ import annotations

import re
import warnings
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from cslam_sim.errors import ConfigError

from cslam_sim.io.sources import MERCATOR_CODES, SourceGrid, normalised_grid

BAG_NODATA = 1.0e6
"""No-data value of the BAG elevation and uncertainty grids."""

_VARRES = ("varres_metadata", "varres_refinements", "varres_tracking_list")
_GEOGRAPHIC_EPSG = {4326, 4269, 4258, 4617, 6318, 4283}
"""Geographic 2-D CRS codes (WGS 84, NAD83 and its realisations, ETRS89, GDA94):
read as lon/lat degrees (sub-metre datum differences are ignored)."""


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _find_all(root: ET.Element, name: str) -> list[ET.Element]:
    return [el for el in root.iter() if _local(el.tag) == name]


def _child(el: ET.Element, *names: str) -> ET.Element | None:
    """The first descendant reached by the chain of local names (any depth per step)."""
    cur: ET.Element | None = el
    for name in names:
        if cur is None:
            return None
        cur = next((d for d in cur.iter() if d is not cur and _local(d.tag) == name), None)
    return cur


def _text(el: ET.Element | None) -> str:
    return "" if el is None or el.text is None else el.text.strip()


def parse_metadata(path: str, xml_text: str) -> dict[str, Any]:
    """Grid size, resolution, corner points and CRS from a BAG's ISO 19115 XML.

    Returns ``rows``, ``cols``, ``res_x``, ``res_y`` (CRS units), ``sw`` and ``ne``
    (cell-centre coordinates), ``crs`` (``EPSG:<code>``, ``EPSG:4326``, ``EPSG:3857`` or
    ``local``), ``crs_wkt`` (the horizontal WKT, or None) and ``res_uom``."""
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as err:
        raise ConfigError(path, f"BAG metadata is not well-formed XML ({err})") from None
    geo = next(iter(_find_all(root, "MD_Georectified")), None)
    if geo is None:
        raise ConfigError(path, "BAG metadata has no MD_Georectified spatial representation")
    dims: dict[str, tuple[int, float, str]] = {}
    for dim in _find_all(geo, "MD_Dimension"):
        code = _child(dim, "dimensionName", "MD_DimensionNameTypeCode")
        name = (code.get("codeListValue") if code is not None else None) or _text(code)
        size_el = _child(dim, "dimensionSize", "Integer")
        res_el = _child(dim, "resolution", "Measure")
        try:
            size = int(_text(size_el))
            res = float(_text(res_el))
        except ValueError:
            raise ConfigError(path, f"BAG metadata: bad size/resolution of dimension {name!r}") from None
        uom = res_el.get("uom", "") if res_el is not None else ""
        dims[name.strip().lower()] = (size, res, uom)
    if "row" not in dims or "column" not in dims:
        raise ConfigError(path, "BAG metadata lacks the row and column dimensions")
    (rows, res_y, uom_y), (cols, res_x, uom_x) = dims["row"], dims["column"]
    if not (res_x > 0 and res_y > 0):
        raise ConfigError(path, f"BAG metadata: resolution must be positive (got {res_x}, {res_y})")
    sw, ne = _corner_points(path, geo)
    crs, wkt = _horizontal_crs(path, root)
    return {
        "rows": rows, "cols": cols, "res_x": res_x, "res_y": res_y, "res_uom": uom_x or uom_y,
        "sw": sw, "ne": ne, "crs": crs, "crs_wkt": wkt,
    }


def _corner_points(path: str, geo: ET.Element) -> tuple[tuple[float, float], tuple[float, float]]:
    corners = _child(geo, "cornerPoints")
    coords = _child(corners, "coordinates") if corners is not None else None
    numbers: list[float] = []
    if coords is not None:
        cs, ts = coords.get("cs", ","), coords.get("ts", " ")
        for pair in _text(coords).split(ts if ts.strip() else None):
            numbers.extend(float(v) for v in pair.split(cs) if v.strip())
    elif corners is not None:  # gml:pos / gml:posList variants
        for el in corners.iter():
            if _local(el.tag) in ("pos", "posList"):
                numbers.extend(float(v) for v in _text(el).split())
    if len(numbers) != 4:
        raise ConfigError(path, "BAG metadata: cornerPoints must hold two x,y points")
    return (numbers[0], numbers[1]), (numbers[2], numbers[3])


def _horizontal_crs(path: str, root: ET.Element) -> tuple[str, str | None]:
    """(crs label, horizontal WKT or None) from the reference system entries."""
    for ident in _find_all(root, "RS_Identifier"):
        code = _text(_child(ident, "code", "CharacterString"))
        space = _text(_child(ident, "codeSpace", "CharacterString")).upper()
        if not code or code.upper().startswith(("VERT_CS", "VERTCRS")):
            continue
        if space == "EPSG" or code.isdigit():
            try:
                return _epsg_label(path, int(code)), None
            except ValueError:
                raise ConfigError(path, f"BAG metadata: bad EPSG code {code!r}") from None
        return _wkt_label(path, code), code
    return "local", None


def _epsg_label(path: str, code: int) -> str:
    if code in MERCATOR_CODES:
        return "EPSG:3857"
    if code in _GEOGRAPHIC_EPSG:
        return "EPSG:4326"
    return f"EPSG:{code}"


def _wkt_param(wkt: str, name: str) -> float | None:
    m = re.search(rf'PARAMETER\["{name}",\s*([-+0-9.eE]+)\]', wkt, flags=re.IGNORECASE)
    return float(m.group(1)) if m else None


def _wkt_label(path: str, wkt: str) -> str:
    """EPSG label of a WKT 1 CRS: its top-level AUTHORITY, else a recognised UTM zone
    (WGS 84 or NAD83), else ``local`` (projected metres, no code)."""
    text = " ".join(wkt.split())
    head = text.split("[", 1)[0].strip().upper()
    top = re.search(r'AUTHORITY\["EPSG",\s*"?(\d+)"?\]\s*\]\s*$', text)
    if head in ("GEOGCS", "GEOGCRS"):
        return _epsg_label(path, int(top.group(1))) if top else "EPSG:4326"
    if head not in ("PROJCS", "PROJCRS"):
        raise ConfigError(path, f"BAG metadata: unsupported horizontal CRS {head or wkt[:40]!r}")
    unit = re.findall(r'UNIT\["([^"]+)",\s*([-+0-9.eE]+)', text)
    if unit and abs(float(unit[-1][1]) - 1.0) > 1e-9:
        raise ConfigError(path, f"BAG CRS linear unit {unit[-1][0]!r} is not metres")
    if top:
        return _epsg_label(path, int(top.group(1)))
    if "TRANSVERSE_MERCATOR" in text.upper():
        k0, fe = _wkt_param(text, "scale_factor"), _wkt_param(text, "false_easting")
        fn, cm = _wkt_param(text, "false_northing"), _wkt_param(text, "central_meridian")
        lat0 = _wkt_param(text, "latitude_of_origin") or 0.0
        if k0 == 0.9996 and fe == 500000.0 and lat0 == 0.0 and cm is not None and fn is not None:
            zone = (cm + 183.0) / 6.0
            if abs(zone - round(zone)) < 1e-9 and 1 <= round(zone) <= 60:
                z, south = round(zone), fn == 10_000_000.0
                datum_m = re.search(r'DATUM\["([^"]*)"', text)
                datum = re.sub(r"[^A-Z0-9]", "", datum_m.group(1).upper()) if datum_m else ""
                if datum in ("WGS84", "WGS1984", "WORLDGEODETICSYSTEM1984"):
                    return f"EPSG:{(32700 if south else 32600) + z}"
                if datum in ("NAD83", "NAD1983", "NORTHAMERICANDATUM1983") and not south:
                    return f"EPSG:{26900 + z}"
    return "local"


def read_bag(path: str) -> SourceGrid:
    """Read a single-resolution BAG: elevation (values hint ``elevation``) with NaN for
    no-data, and the uncertainty grid as the ``uncertainty_m`` layer."""
    try:
        import h5py  # type: ignore[import-not-found]
    except ImportError:
        raise ConfigError(
            path, "reading BAG files needs h5py (pip install 'cslam_sim[bag]')"
        ) from None
    try:
        with h5py.File(path, "r") as h5:
            if "BAG_root" not in h5:
                raise ConfigError(path, "not a BAG file (no BAG_root group)")
            root = h5["BAG_root"]
            varres = [n for n in _VARRES if n in root]
            if varres:
                raise ConfigError(
                    path,
                    "variable-resolution BAG (has " + ", ".join(varres) + "): only "
                    "single-resolution BAGs are supported; export the survey as a "
                    "single-resolution BAG or GeoTIFF first",
                )
            if "elevation" not in root or "metadata" not in root:
                raise ConfigError(path, "BAG_root lacks the elevation or metadata dataset")
            elevation = np.asarray(root["elevation"][()], dtype=float)
            uncertainty = (
                np.asarray(root["uncertainty"][()], dtype=float) if "uncertainty" in root else None
            )
            raw = root["metadata"][()]
            version = root.attrs.get("Bag Version", b"")
    except ConfigError:
        raise
    except Exception as err:  # noqa: BLE001 - any HDF5 failure means "unreadable"
        raise ConfigError(path, f"cannot read BAG (HDF5): {err}") from None
    xml_bytes = raw.tobytes() if isinstance(raw, np.ndarray) else bytes(raw)
    meta = parse_metadata(path, xml_bytes.rstrip(b"\x00").decode("utf-8", errors="replace"))
    if elevation.ndim != 2 or elevation.shape != (meta["rows"], meta["cols"]):
        raise ConfigError(
            path,
            f"elevation shape {elevation.shape} does not match the metadata's "
            f"{meta['rows']} rows x {meta['cols']} columns",
        )
    rows, cols = elevation.shape
    (x_sw, y_sw), (x_ne, y_ne) = meta["sw"], meta["ne"]
    xs = x_sw + np.arange(cols) * meta["res_x"]  # corner points are cell centres
    ys = y_sw + np.arange(rows) * meta["res_y"]  # row 0 is the southern row
    mismatch = float(np.hypot(xs[-1] - x_ne, ys[-1] - y_ne))
    extra: dict[str, Any] = {
        "format": "BAG",
        "bag_version": version.decode() if isinstance(version, bytes) else str(version),
        "crs_wkt": meta["crs_wkt"],
    }
    if mismatch > 0.5 * min(meta["res_x"], meta["res_y"]):
        extra["bag_corner_mismatch_m"] = mismatch
        warnings.warn(
            f"{path}: BAG north-east corner point ({x_ne}, {y_ne}) disagrees with the "
            f"south-west corner + {cols - 1} x {meta['res_x']} / {rows - 1} x {meta['res_y']} "
            f"by {mismatch:.1f} units; the grid is placed by the south-west corner and the "
            "resolution",
            stacklevel=3,
        )
    layers = {}
    if uncertainty is not None and uncertainty.shape == elevation.shape:
        layers["uncertainty_m"] = _nodata_to_nan(uncertainty)
    return normalised_grid(
        path,
        _nodata_to_nan(elevation),
        xs,
        ys,
        meta["crs"],
        values_hint="elevation",
        layers=layers,
        extra=extra,
    )


def _nodata_to_nan(z: np.ndarray) -> np.ndarray:
    out = np.array(z, dtype=float)
    out[~np.isfinite(out) | (np.abs(out - BAG_NODATA) <= 1e-6 * BAG_NODATA)] = np.nan
    return out

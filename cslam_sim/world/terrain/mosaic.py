"""``kind: grid`` — real bathymetry from files, mosaicked by georeferencing onto one
square-celled ground grid in the local ENU frame (docs/terrain.md, "Frame and conventions").

Steps: resolve ``path`` (file, list, glob, ``builtin:monterey``) -> read each file
(``cslam_sim.io.readers``) -> convert values to positive-down depth (``values``; no-data and, by
default, land to NaN) -> choose the frame: for EPSG:3857 / lon-lat sources the local
tangent plane of ``geodesy`` with (0, 0) at the SW corner of the union's SW cell and the
east scale at the mosaic-centre latitude; for metre grids a plain shift -> resample every
source bilinearly at the target cell centres (an exact inverse mapping, separable in rows
and columns) -> blend overlaps with weights that fall linearly to zero at each source's
edge, so overlapping tiles meet without steps. Never concatenates arrays.
"""

from __future__ import annotations

import dataclasses
import glob as globlib
from importlib import resources
from pathlib import Path

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError
from cslam_sim.io.readers import read_any
from cslam_sim.io.sources import SourceGrid

from .base import TERRAINS, Terrain, apply_origin
from .config import GridConfig
from .geodesy import EARTH_RADIUS_M, LocalTangentPlane, lonlat_to_mercator, mercator_to_lonlat

BUILTIN = {"monterey": "monterey/*.tif"}
"""``builtin:<name>`` paths: globs inside ``cslam_sim/data``."""

_NICE_STEPS = (1.0, 1.2, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0)
_GEOGRAPHIC = ("EPSG:3857", "EPSG:4326")


def _data_dir() -> Path:
    return Path(str(resources.files("cslam_sim") / "data"))


def resolve_paths(path: str | list[str], base_dir: Path | None = None) -> list[str]:
    """Expand ``path`` (file, list of files/globs, glob, ``builtin:NAME``, or
    ``package:GLOB`` inside ``cslam_sim/data``) to a sorted list of distinct files."""
    entries = [path] if isinstance(path, str) else list(path)
    if not entries:
        raise ConfigError("terrain.path", "empty list of files")
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    found: list[str] = []
    for entry in entries:
        if entry.startswith("builtin:"):
            name = entry.split(":", 1)[1]
            if name not in BUILTIN:
                raise ConfigError(
                    "terrain.path",
                    f"unknown builtin grid {name!r}; known: {', '.join(sorted(BUILTIN))}",
                )
            pattern = str(_data_dir() / BUILTIN[name])
        elif entry.startswith("package:"):
            pattern = str(_data_dir() / entry.split(":", 1)[1])
        else:
            p = Path(entry).expanduser()
            pattern = str(p if p.is_absolute() else base / p)
        if Path(pattern).is_file():  # a path naming a file is that file, "[" "]" or "*" in it or not
            found.append(pattern)
        elif globlib.has_magic(pattern):
            matches = sorted(globlib.glob(pattern))
            if not matches:
                raise ConfigError("terrain.path", f"glob {entry!r} matches no files (a literal "
                                  "'[', '*' or '?' in a file name is written '[[]', '[*]', '[?]'; "
                                  "docs/terrain.md)")
            found.extend(matches)
        elif Path(pattern).is_file():
            found.append(pattern)
        else:
            raise ConfigError("terrain.path", f"file not found: {pattern}")
    return sorted(set(found))  # canonical order: the mosaic does not depend on list order


def nice_resolution(cell_m: float) -> float:
    """The largest 1-1.2-1.5-2-2.5-3-4-5-6-8 x 10^k value not above ``cell_m``."""
    exponent = np.floor(np.log10(cell_m))
    mantissa = cell_m / 10**exponent
    step = max(s for s in _NICE_STEPS if s <= mantissa + 1e-9)
    return float(step * 10**exponent)


def _to_depth(sources: list[SourceGrid], cfg: GridConfig) -> tuple[list[SourceGrid], str]:
    """Values -> positive-down depth; extra no-data and land -> NaN. Returns the mode used."""
    mode: str = cfg.values
    if mode == "auto":
        hints = {s.values_hint for s in sources} - {None}
        if len(hints) == 1:
            mode = str(hints.pop())
        else:
            finite = np.concatenate([s.z[np.isfinite(s.z)] for s in sources])
            if finite.size == 0:
                raise ConfigError("terrain.path", "the grid files hold no valid values")
            mode = "elevation" if np.mean(finite < 0) > 0.5 else "depth"
    out = []
    for s in sources:
        z = s.z.copy()
        if cfg.nodata is not None:
            z[np.isclose(z, cfg.nodata)] = np.nan
        depth = -z if mode == "elevation" else z
        if cfg.land == "nan":
            depth[depth <= 0] = np.nan
        out.append(dataclasses.replace(s, z=depth))
    return out, mode


def _edges(v: np.ndarray) -> tuple[float, float]:
    """Outer cell edges of increasing centre coordinates."""
    return float(v[0] - 0.5 * (v[1] - v[0])), float(v[-1] + 0.5 * (v[-1] - v[-2]))


def _lonlat_axes(s: SourceGrid) -> tuple[np.ndarray, np.ndarray]:
    """Longitudes of the column centres and latitudes of the row centres (degrees)."""
    if s.crs == "EPSG:4326":
        return s.xs, s.ys
    lon, _ = mercator_to_lonlat(s.xs, np.zeros_like(s.xs))
    _, lat = mercator_to_lonlat(np.zeros_like(s.ys), s.ys)
    return lon, lat


class _Frame:
    """Maps local metres to each source's native coordinates (separable in x and y)."""

    def __init__(self, sources: list[SourceGrid]) -> None:
        self.geographic = sources[0].crs in _GEOGRAPHIC
        boxes = []
        for s in sources:
            u, v = _lonlat_axes(s) if self.geographic else (s.xs, s.ys)
            boxes.append((*_edges(u), *_edges(v)))
        b = np.array(boxes)
        self.west, self.east = float(b[:, 0].min()), float(b[:, 1].max())
        self.south, self.north = float(b[:, 2].min()), float(b[:, 3].max())
        if self.geographic:
            self.ltp = LocalTangentPlane(self.west, self.south, 0.5 * (self.south + self.north))
            self.width_m, self.height_m = (
                float(v) for v in self.ltp.to_local(self.east, self.north)
            )
        else:
            self.width_m, self.height_m = self.east - self.west, self.north - self.south

    def native_x(self, x_m: np.ndarray, crs: str) -> np.ndarray:
        if not self.geographic:
            return x_m + self.west
        lon, _ = self.ltp.to_lonlat(x_m, np.zeros_like(x_m))
        return lon if crs == "EPSG:4326" else lonlat_to_mercator(lon, np.zeros_like(lon))[0]

    def native_y(self, y_m: np.ndarray, crs: str) -> np.ndarray:
        if not self.geographic:
            return y_m + self.south
        _, lat = self.ltp.to_lonlat(np.zeros_like(y_m), y_m)
        return lat if crs == "EPSG:4326" else lonlat_to_mercator(np.zeros_like(lat), lat)[1]

    def ground_cell_m(self, s: SourceGrid) -> float:
        """The smaller ground size (m) of a source's cells (at its centre latitude)."""
        du, dv = float(np.min(np.diff(s.xs))), float(np.min(np.diff(s.ys)))
        if not self.geographic:
            return min(du, dv)
        lat_c = float(np.mean(_lonlat_axes(s)[1]))
        if s.crs == "EPSG:3857":
            scale = np.cos(np.radians(lat_c))
            return float(min(du, dv) * scale)
        return float(EARTH_RADIUS_M * np.radians(min(du * np.cos(np.radians(lat_c)), dv)))


def _fractional_index(coord: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fractional index of ``coord`` on increasing centres ``axis`` (clamped to the centres
    within half a cell of the edge) and the mask of coordinates covered by the source."""
    lo, hi = _edges(axis)
    covered = (coord >= lo) & (coord <= hi)
    idx = np.interp(coord, axis, np.arange(axis.size, dtype=float))
    return idx, covered


def _bilinear_valid(
    z: np.ndarray, i0: np.ndarray, j0: np.ndarray, ti: np.ndarray, tj: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear interpolation renormalised over the finite neighbours: (values, total
    weight of the finite neighbours). Exact at data cells; holes do not grow."""
    acc = np.zeros(np.broadcast(i0, j0, ti, tj).shape)
    wsum = np.zeros_like(acc)
    for di, wi in ((0, 1 - ti), (1, ti)):
        for dj, wj in ((0, 1 - tj), (1, tj)):
            v = z[i0 + di, j0 + dj]
            ok = np.isfinite(v)
            w = np.where(ok, wi * wj, 0.0)
            acc += np.where(ok, v, 0.0) * w
            wsum += w
    with np.errstate(invalid="ignore", divide="ignore"):
        return acc / wsum, wsum


def _resample(
    s: SourceGrid, frame: _Frame, xc: np.ndarray, yc: np.ndarray
) -> tuple[np.ndarray, np.ndarray, slice, slice]:
    """Bilinear values and blend weights of source ``s`` on the target sub-block it covers."""
    fj, cov_x = _fractional_index(frame.native_x(xc, s.crs), s.xs)
    fi, cov_y = _fractional_index(frame.native_y(yc, s.crs), s.ys)
    if not cov_x.any() or not cov_y.any():
        return np.empty((0, 0)), np.empty((0, 0)), slice(0, 0), slice(0, 0)
    cols = slice(int(np.argmax(cov_x)), int(cov_x.size - np.argmax(cov_x[::-1])))
    rows = slice(int(np.argmax(cov_y)), int(cov_y.size - np.argmax(cov_y[::-1])))
    fj, fi = fj[cols], fi[rows]
    ny, nx = s.z.shape
    j0 = np.minimum(fj.astype(np.intp), nx - 2)
    i0 = np.minimum(fi.astype(np.intp), ny - 2)
    tj = (fj - j0)[None, :]
    ti = (fi - i0)[:, None]
    values, data_weight = _bilinear_valid(s.z, i0[:, None], j0[None, :], ti, tj)
    values[data_weight < 0.5] = np.nan  # most of the interpolation weight must be on data
    # distance (cells) to the nearest source edge: 0 at the edge, growing inwards
    wx = np.minimum(fj + 0.5, nx - 0.5 - fj)[None, :]
    wy = np.minimum(fi + 0.5, ny - 0.5 - fi)[:, None]
    weights = np.minimum(wx, wy) + 1e-3
    return values, np.broadcast_to(weights, values.shape), rows, cols


def mosaic(sources: list[SourceGrid], resolution_m: float | None) -> tuple[Grid, _Frame, float]:
    """Resample depth sources onto one ground grid with (0, 0) at its SW corner."""
    kinds = {s.crs in _GEOGRAPHIC for s in sources}
    if len(kinds) > 1:
        raise ConfigError(
            "terrain.path",
            "cannot mosaic geographic/Mercator grids with "
            "local-metre grids: " + ", ".join(s.crs for s in sources),
        )
    projected = {s.crs for s in sources if s.crs not in _GEOGRAPHIC}
    if len(projected) > 1:
        raise ConfigError(
            "terrain.path", "cannot mosaic grids in different projected CRSs: " + ", ".join(sorted(projected))
        )
    frame = _Frame(sources)
    finest = min(frame.ground_cell_m(s) for s in sources)
    r = float(resolution_m) if resolution_m is not None else nice_resolution(finest)
    nx = max(2, int(np.floor(frame.width_m / r + 1e-6)))  # every centre inside the data
    ny = max(2, int(np.floor(frame.height_m / r + 1e-6)))
    if nx * ny > 64_000_000:
        raise ConfigError("terrain.resolution_m", f"{nx} x {ny} cells is too large (max 64e6)")
    xc = (np.arange(nx) + 0.5) * r
    yc = (np.arange(ny) + 0.5) * r
    acc = np.zeros((ny, nx))
    wsum = np.zeros((ny, nx))
    for s in sources:
        values, weights, rows, cols = _resample(s, frame, xc, yc)
        ok = np.isfinite(values)
        acc[rows, cols] += np.where(ok, values * weights, 0.0)
        wsum[rows, cols] += np.where(ok, weights, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        depth = np.where(wsum > 0, acc / wsum, np.nan)
    return Grid(z=depth, x0=0.0, y0=0.0, resolution_m=r), frame, finest


def build_grid(cfg: GridConfig, rng: np.random.Generator, base_dir: Path | None = None) -> Terrain:
    """Load, convert and mosaic the files of a ``kind: grid`` terrain (``rng`` unused)."""
    paths = resolve_paths(cfg.path, base_dir)
    sources = []
    for p in paths:
        try:
            s = read_any(p)
        except ConfigError as err:
            raise ConfigError("terrain.path", str(err)) from None
        except (OSError, ValueError) as err:
            raise ConfigError("terrain.path", f"{p}: unreadable ({err})") from None
        if cfg.crs != "auto":
            s = dataclasses.replace(s, crs=cfg.crs)
        sources.append(s)
    sources, mode = _to_depth(sources, cfg)
    grid, frame, finest = mosaic(sources, cfg.resolution_m)
    if not np.isfinite(grid.z).any():
        raise ConfigError("terrain.path", "no valid depth (all no-data or land)")
    x0, y0 = apply_origin(0.0, 0.0, cfg.origin)
    layers = _layers(sources, grid)
    grid = Grid(z=grid.z, x0=x0, y0=y0, resolution_m=grid.resolution_m)
    layers = {k: Grid(z=v.z, x0=x0, y0=y0, resolution_m=v.resolution_m) for k, v in layers.items()}
    geo = _geo(sources, frame, mode, finest, x0, y0)
    for s in sources:  # format metadata (BAG CRS WKT, version, ...), first file's wins
        for key, value in s.extra.items():
            geo.setdefault(key, value)
    return Terrain(grid=grid, name="grid", geo=geo, layers=layers)


def _layers(sources: list[SourceGrid], depth: Grid) -> dict[str, Grid]:
    """Extra layers every source holds, resampled exactly like the depth (same cells),
    NaN wherever the depth is NaN."""
    names = set.intersection(*(set(s.layers) for s in sources)) if sources else set()
    out = {}
    for name in sorted(names):
        layer, _, _ = mosaic([dataclasses.replace(s, z=s.layers[name]) for s in sources],
                             depth.resolution_m)
        z = np.where(np.isfinite(depth.z), layer.z, np.nan)
        out[name] = Grid(z=z, x0=depth.x0, y0=depth.y0, resolution_m=depth.resolution_m)
    return out


def _geo(
    sources: list[SourceGrid], frame: _Frame, mode: str, finest: float, x0: float, y0: float
) -> dict:
    geo: dict = {
        "crs": sources[0].crs,
        "sources": [s.path for s in sources],
        "values": mode,
        "source_cell_m": finest,
    }
    if frame.geographic:
        lon, lat = frame.ltp.to_lonlat(np.array(-x0), np.array(-y0))
        geo.update(
            origin_lonlat=(float(lon), float(lat)),
            lat_ref_deg=frame.ltp.lat_ref_deg,
            earth_radius_m=EARTH_RADIUS_M,
            projection="local tangent plane: "
            "x = R cos(lat_ref) (lon - lon0), y = R (lat - lat0), R = 6378137 m",
        )
        if sources[0].crs == "EPSG:3857":
            # affine approximation for writers: Mercator = origin_native + scale * local
            # (exact east; north within ~0.1 m over a few km)
            mx, my = lonlat_to_mercator(lon, lat)
            geo.update(
                origin_native=(float(mx), float(my)),
                scale=1.0 / float(np.cos(np.radians(frame.ltp.lat_ref_deg))),
            )
    else:
        geo.update(origin_lonlat=None, origin_native=(frame.west - x0, frame.south - y0))
    return geo


TERRAINS.register("grid", config=GridConfig)(build_grid)

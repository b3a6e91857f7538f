"""The ``Terrain`` type (ground-truth world) and the terrain plug-in registry.

A terrain is a true-depth ``Grid`` (positive down, local ENU metres, rows running north,
NaN holes allowed; docs/terrain.md) plus its kind name, georeferencing and the objects and
walls standing on it (a ``Scene``, ``cslam_sim.world.objects``). ``depth()`` is the
ground-truth query the sensors use and maps are scored against: the seabed
(``seabed_depth()``: vectorised bilinear, the rules of ``Grid.sample`` in a leaner
implementation, or bicubic, Keys cubic convolution, a = -0.5; NaN outside the grid and in
holes) with the objects' and walls' tops where they are shallower. The shared ray query
of the imaging sonars is ``cslam_sim.world.raycast.cast_rays(terrain, ...)``.

Each generator module registers a builder ``(cfg, rng, base_dir) -> Terrain`` in
``TERRAINS`` under its ``kind`` together with the kind's parameter model (``config.py``);
``parse_terrain_config`` validates a section through the registry and ``build_terrain``
dispatches on ``cfg.kind``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from cslam_sim.core import compiled
from cslam_sim.core.arrays import small_index
from cslam_sim.core.grid import Grid
from cslam_sim.core.plugins import plugin_error, validate_plugin
from cslam_sim.core.registry import Registry
from cslam_sim.errors import ConfigError

from ..object_fields import (backscatter_layer, expand_objects, generator_streams,
                             needs_generators)
from ..objects import Scene, build_scene

if TYPE_CHECKING:
    from ..raycast import RayHits

TerrainBuilder = Callable[[Any, np.random.Generator, Path | None], "Terrain"]
TERRAINS: Registry[TerrainBuilder] = Registry("terrain")
"""Terrain builders keyed by ``kind`` (``fractal``, ``ripples``, ``grid``, ...)."""


@dataclass(frozen=True, eq=False)  # identity equality: fields hold arrays
class Terrain:
    """Ground-truth world: the seabed, depth positive down on a local ENU grid, and what
    stands on it. Treat ``grid.z`` as read-only (depth queries cache views and a padded
    copy of it)."""

    grid: Grid
    """True depth, positive down; rows run north; NaN = no data."""
    name: str
    """The terrain kind (``fractal``, ``grid``, ...)."""
    geo: dict[str, Any] = field(default_factory=lambda: {"crs": "local", "origin_lonlat": None})
    """Georeferencing for outputs: ``crs`` ("local" or the source CRS), ``origin_lonlat``
    (lon, lat of local (0, 0) or None) and, for real grids, the projection parameters."""
    scene: Scene | None = None
    """Objects and walls on the seabed (``None``: a bare seabed)."""
    seabed_backscatter: float = 0.3
    """Seabed reflectivity 0..1 (Lambert-law factor) reported by ``cast_rays``."""
    layers: dict[str, Grid] = field(default_factory=dict)
    """Extra per-cell grids on the depth grid's cells (a BAG's ``uncertainty_m``, metres;
    ``backscatter``, the seabed's reflectivity where ``backscatter_patches`` lays sediment)."""

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x_min, x_max, y_min, y_max)`` of the grid's cell edges, metres."""
        return self.grid.extent

    def depth(
        self, x: np.ndarray, y: np.ndarray, method: Literal["bilinear", "bicubic"] = "bilinear"
    ) -> np.ndarray:
        """True depth (m, positive down) at points: the seabed, or the top of an object or
        wall where one is shallower; NaN outside the grid or in seabed holes."""
        out = self.seabed_depth(x, y, method)
        if self.scene is not None:
            x_arr, y_arr = np.broadcast_arrays(np.asarray(x, dtype=float),
                                               np.asarray(y, dtype=float))
            out = self.scene.apply_depth(x_arr.ravel(), y_arr.ravel(), out)
        return out

    def seabed_depth(
        self, x: np.ndarray, y: np.ndarray, method: Literal["bilinear", "bicubic"] = "bilinear"
    ) -> np.ndarray:
        """Depth of the seabed alone (m, positive down; no objects or walls); NaN outside
        the grid or in holes."""
        x_arr, y_arr = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x_arr.shape
        x_flat, y_flat = x_arr.ravel(), y_arr.ravel()
        if method == "bilinear":
            out = _sample_bilinear(self.grid, x_flat, y_flat, self._z_flat)
        elif method == "bicubic":
            out = _sample_bicubic(self.grid, x_flat, y_flat, self._padded_z, self._z_flat)
        else:
            raise ValueError(f"unknown interpolation method {method!r}")
        return out.reshape(shape)

    @cached_property
    def _z_flat(self) -> np.ndarray:
        """The depth grid as a flat float64 array (computed once; a view when possible)."""
        return np.ascontiguousarray(self.grid.z, dtype=float).ravel()

    @cached_property
    def _padded_z(self) -> np.ndarray:
        """The depth grid with one linearly extrapolated cell on every side (bicubic)."""
        z = np.asarray(self.grid.z, dtype=float)
        if min(z.shape) < 2:
            return z
        return np.pad(z, 1, mode="reflect", reflect_type="odd")

    # -- what the sonars ask (the ``World`` protocol of ``cslam_sim.sensors.base``) ------------
    def cast_rays(self, origins: np.ndarray, directions: np.ndarray, max_range_m: float | np.ndarray,
                  *, step_m: float | None = None, refine_steps: int = 8) -> RayHits:
        """First hits of rays on the seabed, objects and walls
        (:func:`cslam_sim.world.raycast.cast_rays`)."""
        from cslam_sim.world.raycast import cast_rays

        return cast_rays(self, origins, directions, max_range_m, step_m=step_m, refine_steps=refine_steps)

    @property
    def has_objects(self) -> bool:
        """Whether objects or walls stand on the seabed."""
        return self.scene is not None

    def bracket_straight_rays(self, rays: tuple[np.ndarray, ...], s_grid: np.ndarray,
                              refine_steps: int) -> tuple[np.ndarray, ...] | None:
        """The march and first bisection of ``cslam_sim.world.raycast.first_crossing`` on
        the bare (bilinear) seabed, as a compiled loop, for straight rays ``rays = (x, y,
        px, py, depth, sin, cos)`` (N, each) whose point at range ``s`` is ``(x + s·sin·px,
        y + s·sin·py)`` at depth ``depth + s·cos``: per ray the first sample below the
        seabed, whether there is one, whether a sample above it precedes it, the last such,
        the bisected bracket and the gap at its two ends — what the numpy march gives, bit
        for bit. ``None`` where there is no compiled loop to take (numba missing or not
        worth loading for so few samples, or a grid under 2 x 2 cells)."""
        rows, cols = self.grid.shape
        if rows < 2 or cols < 2 or not compiled.wanted(s_grid.size):
            return None
        n_rays = s_grid.shape[1]
        first, last_above = np.empty(n_rays, dtype=np.int64), np.empty(n_rays, dtype=np.int64)
        crossed, has = np.empty(n_rays, dtype=bool), np.empty(n_rays, dtype=bool)
        lo, hi, glo, ghi = (np.empty(n_rays) for _ in range(4))
        x_min, x_max, y_min, y_max = self.grid.extent
        _bracket_kernel(self._z_flat, rows, cols, float(self.grid.x0), float(self.grid.y0),
                        float(self.grid.resolution_m), x_min, x_max, y_min, y_max,
                        *(np.ascontiguousarray(a, dtype=float) for a in rays),
                        np.asarray(s_grid, dtype=float), int(refine_steps), first, crossed, has,
                        last_above, lo, hi, glo, ghi)
        return first, crossed, has, last_above, lo, hi, glo, ghi

    def object_range(self, origins_depth: np.ndarray, dirs_depth: np.ndarray, t_max: np.ndarray) -> np.ndarray:
        """Range along each ray to the first object or wall within ``t_max`` (+inf: none);
        rays as ``[x, y, depth]`` origins and unit directions (depth positive down). Only
        the range: which object was hit stays with the truth."""
        n = len(np.asarray(origins_depth).reshape(-1, 3))
        if self.scene is None:
            return np.full(n, np.inf)
        return self.scene.intersect(origins_depth, dirs_depth, t_max)[0]

    def backscatter(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Reflectivity 0..1 of the surface at the top at points: an object's or wall's
        where one stands, else the seabed's (:meth:`seabed_backscatter_at`)."""
        x_arr, y_arr = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        shape = x_arr.shape
        xf, yf = x_arr.ravel(), y_arr.ravel()
        out = self.seabed_backscatter_at(xf, yf)
        if self.scene is not None:
            top, back = self.scene.top_backscatter(xf, yf)
            on_object = top < self.seabed_depth(xf, yf)
            out = np.where(on_object, back, out)
        return out.reshape(shape)

    def seabed_backscatter_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Seabed reflectivity (linear 0..1) at points: the cell's value of the
        ``backscatter`` layer where there is one (nearest cell; its edge cells beyond the
        extent), else ``seabed_backscatter`` everywhere."""
        x_arr, y_arr = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        layer = self.layers.get("backscatter")
        if layer is None:
            return np.full(x_arr.shape, float(self.seabed_backscatter))
        rows, cols = layer.shape
        r = layer.resolution_m
        with np.errstate(invalid="ignore"):
            i = np.clip(np.floor((y_arr - layer.y0) / r), 0, rows - 1)
            j = np.clip(np.floor((x_arr - layer.x0) / r), 0, cols - 1)
        ok = np.isfinite(i) & np.isfinite(j)
        flat = np.where(ok, i, 0).astype(np.intp) * cols + np.where(ok, j, 0).astype(np.intp)
        out = np.asarray(layer.z, dtype=float).ravel().take(flat)
        return np.where(ok, out, np.nan)

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """True where a point is inside the extent and its (bilinear) depth is finite."""
        return np.isfinite(self.depth(x, y))

    def world_grid(self) -> Grid:
        """The true depth grid with the objects' and walls' tops sampled at the cell
        centres (``grid`` itself when there are none): for figures and raster truth.
        Objects narrower than a cell may fall between centres; ``depth()`` is exact."""
        if self.scene is None:
            return self.grid
        xs, ys = self.grid.cell_centers()
        xx, yy = np.meshgrid(xs, ys)
        tops = self.scene.top_depth(xx.ravel(), yy.ravel()).reshape(self.grid.shape)
        return self.grid.with_z(np.minimum(np.asarray(self.grid.z, dtype=float), tops))

    def in_extent(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """True where a point is inside the grid's extent, data or hole (plans must stay
        inside it; holes inside it only leave the sonars without returns)."""
        x_min, x_max, y_min, y_max = self.extent
        x_arr, y_arr = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return (x_arr >= x_min) & (x_arr <= x_max) & (y_arr >= y_min) & (y_arr <= y_max)

    def slope_deg(self) -> np.ndarray:
        """Per-cell seabed slope in degrees (central differences; NaN next to holes)."""
        z = np.asarray(self.grid.z, dtype=float)
        if min(z.shape) < 2:
            return np.zeros_like(z)
        gy, gx = np.gradient(z, self.grid.resolution_m)
        return np.degrees(np.arctan(np.hypot(gx, gy)))


def _cell_coords(
    grid: Grid, x: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fractional (row, col) clamped to the cell centres, and the inside-extent mask."""
    rows, cols = grid.shape
    x_min, x_max, y_min, y_max = grid.extent
    inside = (x >= x_min) & (x <= x_max) & (y >= y_min) & (y <= y_max)
    fi = (y - grid.y0) / grid.resolution_m - 0.5
    fj = (x - grid.x0) / grid.resolution_m - 0.5
    np.clip(fi, 0.0, rows - 1.0, out=fi)
    np.clip(fj, 0.0, cols - 1.0, out=fj)
    return fi, fj, inside


def _sample_bilinear(grid: Grid, x: np.ndarray, y: np.ndarray, zf: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of 1-D point arrays, same rules as ``Grid.sample`` (edge value
    held within half a cell of the border, NaN outside or next to a hole), written with
    flat-index gathers on ``zf`` (the grid raveled as float64) and in-place arithmetic
    (few temporaries: it is the hot path)."""
    rows, cols = grid.shape
    if rows < 2 or cols < 2:
        return np.asarray(grid.sample(x, y), dtype=float)
    r = grid.resolution_m
    x_min, x_max, y_min, y_max = grid.extent
    if compiled.wanted(len(x)):  # the same arithmetic point by point (cslam_sim.core.compiled)
        out = np.empty(len(x))
        _bilinear_kernel(zf, np.asarray(x, dtype=float), np.asarray(y, dtype=float), rows, cols,
                         float(grid.x0), float(grid.y0), float(r), x_min, x_max, y_min, y_max, out)
        return out
    outside = (x < x_min) | (x > x_max) | (y < y_min) | (y > y_max)
    fi = y - (grid.y0 + 0.5 * r)
    fi *= 1.0 / r
    np.clip(fi, 0.0, rows - 1.0, out=fi)
    fj = x - (grid.x0 + 0.5 * r)
    fj *= 1.0 / r
    np.clip(fj, 0.0, cols - 1.0, out=fj)
    i0 = np.minimum(small_index(fi), rows - 2)  # fi >= 0, so truncation is floor
    j0 = np.minimum(small_index(fj), cols - 2)
    fi -= i0
    fj -= j0
    idx = i0
    idx *= cols
    idx += j0
    south = zf.take(idx)
    idx += 1
    south_e = zf.take(idx)
    idx += cols
    north = zf.take(idx)  # north-east
    idx -= 1
    north_w = zf.take(idx)
    south_e -= south
    south_e *= fj
    south_e += south  # south row value
    north -= north_w
    north *= fj
    north += north_w  # north row value
    north -= south_e
    north *= fi
    north += south_e
    north[outside] = np.nan
    return north


def _bilinear_at(zf, xk, yk, rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max):
    """:func:`_sample_bilinear`'s numpy arithmetic at one point, in the same order
    (``ox``, ``oy``: the first cell centre; ``inv``: one over the resolution)."""
    if xk < x_min or xk > x_max or yk < y_min or yk > y_max or xk != xk or yk != yk:
        return np.nan
    fi = min(max((yk - oy) * inv, 0.0), rows - 1.0)
    fj = min(max((xk - ox) * inv, 0.0), cols - 1.0)
    i0 = min(np.int64(fi), rows - 2)  # fi >= 0, so truncation is floor
    j0 = min(np.int64(fj), cols - 2)
    fi -= i0
    fj -= j0
    idx = i0 * cols + j0
    south = zf[idx]
    south_e = (zf[idx + 1] - south) * fj + south
    north_w = zf[idx + cols]
    north = (zf[idx + cols + 1] - north_w) * fj + north_w
    return (north - south_e) * fi + south_e


def _bilinear_loop(zf, x, y, rows, cols, x0, y0, r, x_min, x_max, y_min, y_max, out):
    """:func:`_sample_bilinear` point by point."""
    oy, ox, inv = y0 + 0.5 * r, x0 + 0.5 * r, 1.0 / r
    for k in range(x.shape[0]):
        out[k] = _bilinear_at(zf, x[k], y[k], rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max)


_bilinear_kernel = compiled.Kernel(_bilinear_loop, calls=(_bilinear_at,))


def _ray_gap(zf, rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max, x, y, px, py, d, sa, ca, s):
    """Seabed depth minus ray depth at range ``s`` of a straight ray (the multibeam's
    ``gap``, the same operations in the same order): > 0 above the seabed, NaN over no data."""
    return (_bilinear_at(zf, x + s * sa * px, y + s * sa * py, rows, cols, ox, oy, inv,
                         x_min, x_max, y_min, y_max) - (d + s * ca))


def _bracket_loop(zf, rows, cols, x0, y0, r, x_min, x_max, y_min, y_max, ray_x, ray_y, ray_px,
                  ray_py, ray_d, ray_sin, ray_cos, s_grid, refine_steps, first, crossed, has,
                  last_above, lo, hi, glo, ghi):
    """The march and first bisection of ``raycast.first_crossing`` ray by ray (its
    ``_march``, ``_bisect`` and final pair of samples, the same values)."""
    oy, ox, inv = y0 + 0.5 * r, x0 + 0.5 * r, 1.0 / r
    n = s_grid.shape[0]
    for q in range(s_grid.shape[1]):
        x, y, px, py = ray_x[q], ray_y[q], ray_px[q], ray_py[q]
        d, sa, ca = ray_d[q], ray_sin[q], ray_cos[q]
        f, above = 0, -1
        hit = False
        for k in range(n):
            g = _ray_gap(zf, rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max,
                         x, y, px, py, d, sa, ca, s_grid[k, q])
            if g <= 0:
                f, hit = k, True
                break
            if g > 0:
                above = k
        ok = hit and above >= 0
        first[q], crossed[q], has[q] = f, hit, ok
        last_above[q] = above if ok else n - 1
        a = s_grid[above, q] if ok else 0.0
        b = s_grid[f, q]
        for _ in range(refine_steps):
            mid = 0.5 * (a + b)
            if _ray_gap(zf, rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max,
                        x, y, px, py, d, sa, ca, mid) > 0:
                a = mid
            else:
                b = mid
        lo[q], hi[q] = a, b
        glo[q] = _ray_gap(zf, rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max,
                          x, y, px, py, d, sa, ca, a)
        ghi[q] = _ray_gap(zf, rows, cols, ox, oy, inv, x_min, x_max, y_min, y_max,
                          x, y, px, py, d, sa, ca, b)


_bracket_kernel = compiled.Kernel(_bracket_loop, calls=(_bilinear_at, _ray_gap))


def _keys_weights(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Keys (a = -0.5, Catmull-Rom) cubic convolution weights for taps -1, 0, 1, 2."""
    t2 = t * t
    t3 = t2 * t
    w_m1 = -0.5 * t3 + t2 - 0.5 * t
    w_0 = 1.5 * t3 - 2.5 * t2 + 1.0
    w_1 = -1.5 * t3 + 2.0 * t2 + 0.5 * t
    w_2 = 0.5 * t3 - 0.5 * t2
    return w_m1, w_0, w_1, w_2


def _sample_bicubic(
    grid: Grid, x: np.ndarray, y: np.ndarray, padded: np.ndarray, z_flat: np.ndarray
) -> np.ndarray:
    """Bicubic (Keys) interpolation of 1-D point arrays on ``padded`` (the grid with one
    linearly extrapolated cell on each side, so planes are reproduced exactly up to the
    border). Where the 4x4 stencil touches a hole but the bilinear 2x2 one does not, the
    bilinear value is used."""
    rows, cols = grid.shape
    if rows < 2 or cols < 2:
        return _sample_bilinear(grid, x, y, z_flat)
    fi, fj, inside = _cell_coords(grid, x, y)
    i0 = np.minimum(fi.astype(np.intp), rows - 2)
    j0 = np.minimum(fj.astype(np.intp), cols - 2)
    wi = _keys_weights(fi - i0)
    wj = _keys_weights(fj - j0)
    pcols = cols + 2
    zf = padded.ravel()
    idx = i0 * pcols + j0  # padded index of tap (-1, -1); advanced in place below
    out = np.zeros(fi.shape, dtype=float)
    tap = np.empty_like(out)
    for w_a in wi:
        row_sum = wj[0] * zf.take(idx)
        for w_b in wj[1:]:
            idx += 1
            np.multiply(w_b, zf.take(idx), out=tap)
            row_sum += tap
        idx += pcols - 3
        row_sum *= w_a
        out += row_sum
    out[~inside] = np.nan
    # a finite result means all 16 taps, hence the 2 x 2 bilinear ones, are data; where
    # the stencil touched a hole, fall back to bilinear (NaN if the 2 x 2 cells are holes)
    touched = inside & ~np.isfinite(out)
    if touched.any():
        out[touched] = _sample_bilinear(grid, x[touched], y[touched], z_flat)
    return out


def parse_terrain_config(data: Mapping[str, Any] | Any, where: str = "terrain") -> Any:
    """Validate a ``terrain:`` mapping (or kind string) with its kind's registered model;
    ``ConfigError`` naming the field on bad input. A validated model passes through."""
    if not isinstance(data, (Mapping, str)):
        return data
    try:
        return validate_plugin(TERRAINS, dict(data) if isinstance(data, Mapping) else data)
    except ValueError as exc:
        raise plugin_error(where, exc) from None


def build_terrain(cfg: Any, rng: np.random.Generator, base_dir: Path | None = None) -> Terrain:
    """Build the terrain described by ``cfg`` (a ``TerrainConfig`` or a plain mapping).

    ``rng`` is the scenario's terrain stream; a synthetic ``cfg.seed`` overrides it.
    ``base_dir`` resolves relative ``path`` entries of ``kind: grid`` (default: CWD).
    """
    cfg = parse_terrain_config(cfg)
    try:
        builder = TERRAINS.get(cfg.kind)
    except KeyError as err:
        raise ConfigError("terrain.kind", str(err.args[0])) from None
    terrain = builder(cfg, rng, base_dir)
    backscatter = float(getattr(cfg, "seabed_backscatter", terrain.seabed_backscatter))
    layers = terrain.layers
    scene_cfg = cfg
    if needs_generators(cfg):  # seeded object fields and sediment patches (else no draws)
        streams = generator_streams(cfg, rng)
        objects = expand_objects(cfg.objects, terrain.extent, terrain.seabed_depth, streams)
        scene_cfg = cfg.model_copy(update={"objects": objects})
        if cfg.backscatter_patches is not None:
            layer = backscatter_layer(cfg.backscatter_patches, backscatter, terrain.grid,
                                      streams[-1])
            layers = {**layers, "backscatter": layer}
    scene = build_scene(scene_cfg, terrain.seabed_depth)
    if (scene is not None or backscatter != terrain.seabed_backscatter
            or layers is not terrain.layers):
        terrain = replace(terrain, scene=scene, seabed_backscatter=backscatter, layers=layers)
    return terrain


def apply_origin(x0: float, y0: float, origin: tuple[float, float] | None) -> tuple[float, float]:
    """Grid corner coordinates once the frame origin is moved to ``origin`` (from the SW
    corner); without ``origin`` the SW corner is (0, 0) plus the given offsets."""
    if origin is None:
        return x0, y0
    return x0 - float(origin[0]), y0 - float(origin[1])

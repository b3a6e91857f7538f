"""Seeded scene generators: random fields of objects and sediment-patch backscatter layers.

``terrain.objects`` may hold ``random_field`` entries (``RandomFieldConfig``) beside the
explicit boxes, boulders and cylinders; ``expand_objects`` turns each into ``count``
concrete ``BoxConfig`` / ``BoulderConfig`` entries, in list order, so the built scene (and
every index into it: ``RayHits.index``, ``SceneObject.index``) sees one flat list. An
entry draws, from its own generator:

1. the centres, one at a time, uniform over ``region_m`` (default: the terrain's extent
   less ``margin_m``), each kept only if it is at least ``min_separation_m`` from every
   centre kept before it (this entry's and every object listed earlier) and over seabed
   data (dart throwing; a ``ConfigError`` names the entry's ``count`` when the region
   cannot hold that many);
2. then, as arrays over the kept centres: the shape (uniform over ``shapes``), the length,
   the width (uniform in their ranges), the height, the heading (uniform in [0, 180) deg:
   both shapes are symmetric under a half turn) and the backscatter (log-uniform: uniform
   in dB).

``backscatter_patches`` (``BackscatterPatchesConfig``) draws ``count`` discs (centres
uniform over the extent, radii uniform, reflectivity log-uniform) and paints them, in
order, onto a per-cell layer of the seabed's reflectivity, blending in dB across a soft
edge ``edge_m`` wide. The layer is ``Terrain.layers["backscatter"]``.

Which generator: an entry's own ``seed`` if it gives one, else one child of the
scenario's terrain stream (``Generator.spawn``: the children depend on the stream's seed
only, not on how many draws the seabed took), one child per unseeded entry in list order
and the patches last. A terrain without these entries draws nothing more, so existing
scenarios build exactly as before. See docs/terrain.md ("Objects and walls") and
docs/sidescan.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError

from .terrain.scene_config import (
    BackscatterPatchesConfig,
    BoulderConfig,
    BoxConfig,
    RandomFieldConfig,
)

DepthFn = Callable[[np.ndarray, np.ndarray], np.ndarray]
TRIES_PER_OBJECT = 200
"""Candidate centres drawn per requested object before a field gives up."""


def needs_generators(cfg: Any) -> bool:
    """True when a terrain config holds a ``random_field`` entry or sediment patches."""
    objects: Sequence[Any] = getattr(cfg, "objects", None) or ()
    return (any(isinstance(o, RandomFieldConfig) for o in objects)
            or getattr(cfg, "backscatter_patches", None) is not None)


def generator_streams(cfg: Any, rng: np.random.Generator | None) -> list[np.random.Generator]:
    """One generator per ``random_field`` entry (list order), then one for the patches if
    there are any: each entry's own ``seed``, else a child spawned from ``rng``."""
    objects: Sequence[Any] = getattr(cfg, "objects", None) or ()
    wanted: list[tuple[str, int | None]] = [
        (f"terrain.objects.{k}.seed", o.seed) for k, o in enumerate(objects)
        if isinstance(o, RandomFieldConfig)]
    patches = getattr(cfg, "backscatter_patches", None)
    if patches is not None:
        wanted.append(("terrain.backscatter_patches.seed", patches.seed))
    unseeded = [w for w, seed in wanted if seed is None]
    if unseeded and rng is None:
        raise ConfigError(unseeded[0], "no random generator was given: set a seed")
    children = iter(rng.spawn(len(unseeded)) if unseeded and rng is not None else [])
    return [np.random.default_rng(seed) if seed is not None else next(children)
            for _, seed in wanted]


def expand_objects(objects: Sequence[Any], extent: tuple[float, float, float, float],
                   seabed_depth: DepthFn, streams: Sequence[np.random.Generator]) -> list[Any]:
    """``objects`` with every ``random_field`` entry replaced by the objects it draws
    (``streams``: one generator per field, in order; see the module docstring)."""
    out: list[Any] = []
    fields = iter(streams)
    for k, obj in enumerate(objects):
        if not isinstance(obj, RandomFieldConfig):
            out.append(obj)
            continue
        placed = np.array([o.position_m for o in out], dtype=float).reshape(-1, 2)
        out += draw_field(obj, placed, extent, seabed_depth, next(fields),
                          f"terrain.objects.{k}")
    return out


def draw_field(field: RandomFieldConfig, placed_xy: np.ndarray,
               extent: tuple[float, float, float, float], seabed_depth: DepthFn,
               rng: np.random.Generator, where: str = "terrain.objects") -> list[Any]:
    """The ``count`` boxes and boulders of one field, away from ``placed_xy`` (K, 2)."""
    if field.region_m is not None:
        x0, x1, y0, y1 = map(float, field.region_m)
    else:
        m = float(field.margin_m)
        x0, x1, y0, y1 = extent[0] + m, extent[1] - m, extent[2] + m, extent[3] - m
        if not (x0 < x1 and y0 < y1):
            raise ConfigError(f"{where}.margin_m", "leaves no room inside the terrain")
    sep2 = float(field.min_separation_m) ** 2
    kept = np.empty((field.count, 2))
    others = np.asarray(placed_xy, dtype=float).reshape(-1, 2)
    n = 0
    for _ in range(TRIES_PER_OBJECT * field.count):
        p = rng.uniform((x0, y0), (x1, y1))
        near = np.concatenate([others, kept[:n]])
        if near.size and float(np.min(np.sum((near - p) ** 2, axis=1))) < sep2:
            continue
        if not np.isfinite(seabed_depth(p[:1], p[1:])[0]):
            continue
        kept[n] = p
        n += 1
        if n == field.count:
            break
    if n < field.count:
        raise ConfigError(f"{where}.count", f"only {n} of {field.count} objects fit "
                          f"{field.min_separation_m:g} m apart in the region")
    shapes = rng.integers(0, len(field.shapes), size=n)
    length = rng.uniform(*field.length_m, size=n)
    width = rng.uniform(*(field.width_m or field.length_m), size=n)
    height = rng.uniform(*field.height_m, size=n)
    heading = rng.uniform(0.0, 180.0, size=n)
    lo, hi = np.log(field.backscatter[0]), np.log(field.backscatter[1])
    backscatter = np.minimum(np.exp(rng.uniform(lo, hi, size=n)), 1.0)
    models = {"box": BoxConfig, "boulder": BoulderConfig}
    return [models[field.shapes[int(shapes[i])]](
        position_m=(float(kept[i, 0]), float(kept[i, 1])), length_m=float(length[i]),
        width_m=float(width[i]), height_m=float(height[i]), heading_deg=float(heading[i]),
        backscatter=float(backscatter[i])) for i in range(n)]


def backscatter_layer(patches: BackscatterPatchesConfig, seabed_backscatter: float,
                      grid: Grid, rng: np.random.Generator) -> Grid:
    """Per-cell seabed reflectivity (linear 0..1) on ``grid``'s cells: ``seabed_backscatter``
    with the patches painted on (see the module docstring)."""
    n = int(patches.count)
    x_min, x_max, y_min, y_max = grid.extent
    centres = rng.uniform((x_min, y_min), (x_max, y_max), size=(n, 2))
    radii = rng.uniform(*patches.radius_m, size=n)
    lo, hi = np.log(patches.backscatter[0]), np.log(patches.backscatter[1])
    patch_db = 10.0 * np.log10(np.exp(rng.uniform(lo, hi, size=n)))
    base_db = 10.0 * np.log10(max(float(seabed_backscatter), 1e-12))
    db = np.full(grid.shape, base_db)
    xs, ys = grid.cell_centers()
    half_edge = 0.5 * float(patches.edge_m)
    for (cx, cy), rad, p_db in zip(centres, radii, patch_db):
        reach = rad + half_edge
        j0, j1 = np.searchsorted(xs, [cx - reach, cx + reach])
        i0, i1 = np.searchsorted(ys, [cy - reach, cy + reach])
        if j0 >= j1 or i0 >= i1:
            continue
        d = np.hypot(xs[None, j0:j1] - cx, ys[i0:i1, None] - cy)
        if half_edge > 0:
            w = np.clip((reach - d) / (2.0 * half_edge), 0.0, 1.0)
        else:
            w = (d <= rad).astype(float)
        window = db[i0:i1, j0:j1]
        db[i0:i1, j0:j1] = window + w * (p_db - window)
    return grid.with_z(np.minimum(10.0 ** (db / 10.0), 1.0))

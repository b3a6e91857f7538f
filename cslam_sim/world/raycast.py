"""The ray query every sonar shares: first hit of rays on the seabed, objects and walls.

``cast_rays(terrain, origins, directions, max_range_m) -> RayHits`` (also
``Terrain.cast_rays``). Rays are in the local ENU frame (z up, so a point at depth ``d``
has ``z = -d``); directions need not be unit length. For each ray it returns the range to
the first surface, the hit point, the outward surface normal, the incidence angle
(between the reversed ray and the normal: 0 = head-on), the backscatter strength of what
was hit, and what it was (``kind``: ``HIT_SEABED``, ``HIT_OBJECT``, ``HIT_WALL``, or
``HIT_NONE`` with NaN values) with its index in ``terrain.objects`` / ``terrain.walls``.
A side-scan fans rays in the vertical plane across track and turns incidence and
backscatter into intensity (objects cast shadows because the first hit wins); a mechanical
scanning sonar casts near-horizontal rays that meet walls; the MBES uses the same two
parts (``first_crossing`` on the seabed, ``Scene.intersect`` for objects).

Seabed: the gap ``seabed(x(t), y(t)) - depth(t)`` is sampled along each ray and the
first sign change refined by bisection and a last linear interpolation (``first_crossing``).
No-data cells (holes) are *transparent* to a ray that is still above the seabed where it
comes out of them, and *absorbing* when it is already below the seabed there (it landed
on the unknown seabed inside the hole): no return — as at sea, where a beam landing on
unsurveyed seabed gives the map nothing. The seabed normal comes from central differences of the seabed depth. Objects
and walls are intersected exactly (``cslam_sim.world.objects``). The sea surface absorbs
rays going up (no surface echo).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from .objects import HIT_NONE, HIT_OBJECT, HIT_SEABED, HIT_WALL

if TYPE_CHECKING:
    from cslam_sim.core.grid import Grid

    from .objects import Scene


class RaySurface(Protocol):
    """What the ray query reads of a world (a ``Terrain`` is one): its bare seabed, the
    grid it lives on, the seabed's reflectivity and the objects and walls standing on it."""

    grid: Grid
    seabed_backscatter: float
    scene: Scene | None

    def seabed_depth(self, x: np.ndarray, y: np.ndarray) -> np.ndarray: ...

__all__ = ["HIT_NONE", "HIT_OBJECT", "HIT_SEABED", "HIT_WALL", "RayHits", "cast_rays",
           "first_crossing"]

Cols = slice | np.ndarray
GapFn = Callable[[np.ndarray, Cols], np.ndarray]
"""``gap(s, cols)``: seabed depth minus ray depth at ranges ``s`` (m, len(cols)) of the rays
``cols`` (``slice(None)``: all); > 0 above the seabed, NaN over no data."""
ALL: Cols = slice(None)
MAX_MARCH_STEPS = 4096
"""Upper bound on seabed samples per ray (``step_m`` is coarsened beyond it)."""


@dataclass(frozen=True, eq=False)  # identity equality: fields hold arrays
class RayHits:
    """First hits of N rays (NaN / ``HIT_NONE`` / -1 where a ray hit nothing)."""

    range_m: np.ndarray
    """(N,) distance from the origin along the ray (m)."""
    point: np.ndarray
    """(N, 3) hit point, local ENU (z up: ``-depth``)."""
    normal: np.ndarray
    """(N, 3) unit outward normal of the surface hit, ENU (towards the water)."""
    incidence_rad: np.ndarray
    """(N,) angle between the reversed ray and the normal (0 = normal incidence)."""
    backscatter: np.ndarray
    """(N,) reflectivity 0..1 of the surface hit (``seabed_backscatter``, the cell's value of
    the ``backscatter`` layer where the terrain has one, or the object's)."""
    kind: np.ndarray
    """(N,) int8: ``HIT_SEABED`` 0, ``HIT_OBJECT`` 1, ``HIT_WALL`` 2, ``HIT_NONE`` -1."""
    index: np.ndarray
    """(N,) int64: the object's or wall's index in the terrain config; -1 otherwise."""

    @property
    def hit(self) -> np.ndarray:
        """(N,) True where the ray hit something within range."""
        return self.kind != HIT_NONE


def first_crossing(gap: GapFn, s_grid: np.ndarray, refine_steps: int,
                   groups: np.ndarray | None = None,
                   bracket: tuple[np.ndarray, ...] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """First range where ``gap`` (> 0 above the seabed) turns non-positive, per ray.

    ``s_grid`` (n, N): increasing sample ranges of each ray (column); ``gap(s, cols)``
    (``GapFn``) takes an (m, len(cols)) array of ranges of the rays ``cols``. The first
    sample with ``gap <= 0`` and the last one before it with ``gap > 0`` (or 0) bracket
    the crossing, refined by ``refine_steps`` bisections and a final linear
    interpolation. No data (NaN gap) is never "below", so the samples
    pass over holes. Where the bracket closes on no data, more bisections counting no
    data as "below" find the crossing before the hole if there is one; if the ray was
    still above the seabed when it reached the hole, bisections counting no data as
    "above" close on the crossing after it — or on the hole's far edge when the ray is
    already below the seabed there, and then there is nothing to interpolate: NaN, the
    ray landed in the hole. Returns the crossing range (N,; NaN: none, or lost in a hole)
    and the range at which the ray stops (N,: the crossing, or about where it was lost;
    +inf when it never reached the seabed). Without holes this is one march and one
    bisection. ``groups`` (N,) labels rays that belong together (one sonar ping each, when
    several pings are cast at once): the extra bisections after a hole are counted per
    group, so a batch of pings refines each ray exactly as a ping cast alone would.
    ``bracket``: the march's and first bisection's results (:func:`march_bracket`) computed
    elsewhere, e.g. by a compiled loop (``Terrain.bracket_straight_rays``); they must be
    the values :func:`march_bracket` gives."""
    cols = np.arange(s_grid.shape[1])
    if bracket is None:
        bracket = march_bracket(gap, s_grid, refine_steps)
    first, crossed, has, last_above, lo, hi, glo, ghi = bracket
    hi_first = s_grid[first, cols]
    redo_all = np.flatnonzero(crossed & ~(np.isfinite(glo) & np.isfinite(ghi)))
    # brackets that closed on a hole (only these rays are refined further), group by group
    batches = [redo_all] if groups is None or not redo_all.size else [
        redo_all[groups[redo_all] == g] for g in np.unique(groups[redo_all])]
    for redo in batches:
        if not redo.size:
            continue
        has_r = has[redo]
        span = first[redo] - np.where(has_r, last_above[redo], -1)
        extra = int(np.ceil(np.log2(max(int(span.max()), 1)))) + 2
        lo1, hi1 = _bisect(gap, lo[redo], hi[redo], extra, False, redo)
        g1 = gap(np.stack([lo1, hi1]), redo)
        past = ~(np.isfinite(g1[0]) & np.isfinite(g1[1]))  # no crossing before the hole
        if past.any():
            q = redo[past]
            lo2, hi2 = _bisect(gap, hi1[past], hi_first[q], refine_steps + extra, True, q)
            lo1[past], hi1[past] = lo2, hi2
            g1[:, past] = gap(np.stack([lo2, hi2]), q)
        lo[redo], hi[redo] = lo1, hi1
        glo[redo], ghi[redo] = g1[0], g1[1]
    denom = glo - ghi
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(np.abs(denom) > 1e-12, glo / denom, 0.5)
    s = lo + np.clip(t, 0.0, 1.0) * (hi - lo)
    s = np.where(crossed & np.isfinite(glo) & np.isfinite(ghi), s, np.nan)
    stop = np.where(crossed, np.where(np.isfinite(s), s, lo), np.inf)
    return s, stop


def march_bracket(gap: GapFn, s_grid: np.ndarray, refine_steps: int) -> tuple[np.ndarray, ...]:
    """The march and first bisection of :func:`first_crossing`: per ray the first sample
    index with ``gap <= 0`` (0 if none), whether there is one, whether a sample before it
    has ``gap > 0``, the last such index (``n - 1`` where there is none), the bracket
    ``[lo, hi]`` after ``refine_steps`` bisections and ``gap`` at its two ends."""
    cols = np.arange(s_grid.shape[1])
    first, crossed, has, last_above = _march(gap, s_grid)
    lo = np.where(has, s_grid[last_above, cols], 0.0)
    lo, hi = _bisect(gap, lo, s_grid[first, cols], refine_steps, False, ALL)
    g2 = gap(np.stack([lo, hi]), ALL)  # for the final linear interpolation
    return first, crossed, has, last_above, lo, hi, g2[0], g2[1]


MARCH_CHUNK = 4
"""Samples per ray evaluated at a time by the march (rays that crossed leave it)."""


def _march(gap: GapFn, s_grid: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The march of :func:`first_crossing`, ``MARCH_CHUNK`` samples at a time: only rays
    not yet below the seabed are sampled further, so the samples past a crossing (most of
    them, the march reaching well beyond a flat seabed's range) are never evaluated.
    Returns per ray: the first sample index with ``gap <= 0`` (0 if none), whether there
    is one, whether a sample before it has ``gap > 0``, and the last such index (``n - 1``
    where there is none) — what one pass over every sample gives, value for value."""
    n, n_rays = s_grid.shape
    first = np.zeros(n_rays, dtype=np.int64)
    crossed = np.zeros(n_rays, dtype=bool)
    last_above = np.full(n_rays, -1, dtype=np.int64)
    active = np.arange(n_rays)
    for start in range(0, n, MARCH_CHUNK):
        g = gap(s_grid[start:start + MARCH_CHUNK, active], active)
        m = g.shape[0]
        below = g <= 0
        hit = below.any(axis=0)
        f = np.argmax(below, axis=0)
        # samples above the seabed before this chunk's first below one (all, if none)
        above = (g > 0) & (np.arange(m)[:, None] < np.where(hit, f, m)[None, :])
        some = above.any(axis=0)
        last_above[active[some]] = start + (m - 1 - np.argmax(above[::-1], axis=0))[some]
        first[active[hit]] = start + f[hit]
        crossed[active[hit]] = True
        active = active[~hit]
        if not active.size:
            break
    has = crossed & (last_above >= 0)
    return first, crossed, has, np.where(has, last_above, n - 1)


def _bisect(gap: GapFn, lo: np.ndarray, hi: np.ndarray, steps: int, nan_is_above: bool,
            cols: Cols) -> tuple[np.ndarray, np.ndarray]:
    """``steps`` bisections of the brackets ``[lo, hi]`` (``gap > 0`` at ``lo``) of the
    rays ``cols``."""
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        gm = gap(mid[None, :], cols)[0]
        above = ~(gm <= 0) if nan_is_above else gm > 0
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    return lo, hi


def cast_rays(
    terrain: RaySurface,
    origins: np.ndarray,
    directions: np.ndarray,
    max_range_m: float | np.ndarray,
    *,
    step_m: float | None = None,
    refine_steps: int = 8,
) -> RayHits:
    """First hit of each ray on the seabed, the objects and the walls within range.

    ``origins`` (N, 3) and ``directions`` (N, 3) in local ENU metres (z up);
    ``max_range_m`` a scalar or (N,). The seabed is sampled every ``step_m`` along each
    ray (default: the terrain's cell size, so no seabed feature of a cell or more is
    stepped over) and refined to well under a millimetre by ``refine_steps`` bisections;
    objects and walls are exact."""
    o = np.asarray(origins, dtype=float).reshape(-1, 3)
    w = np.asarray(directions, dtype=float).reshape(-1, 3)
    n = len(o)
    if w.shape != o.shape:
        raise ValueError(f"directions {w.shape} do not match origins {o.shape}")
    norm = np.linalg.norm(w, axis=1)
    if n and not np.all(norm > 0):
        raise ValueError("ray directions must be non-zero")
    w = w / norm[:, None] if n else w
    t_max = np.broadcast_to(np.asarray(max_range_m, dtype=float), (n,)).copy()
    # depth coordinates (positive down)
    od, wd = -o[:, 2], -w[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        t_surface = np.where(wd < 0, od / -wd, np.inf)
    np.minimum(t_max, np.maximum(t_surface, 0.0), out=t_max)

    seabed = terrain.seabed_depth
    s_terrain = np.full(n, np.nan)
    stop = np.full(n, np.inf)
    if n and t_max.max() > 0:
        step = float(step_m) if step_m is not None else float(terrain.grid.resolution_m)
        if step <= 0:
            raise ValueError("step_m must be positive")
        n_steps = int(min(max(np.ceil(t_max.max() / step), 1), MAX_MARCH_STEPS))
        frac = np.arange(1, n_steps + 1) / n_steps
        s_grid = t_max[None, :] * frac[:, None]

        def gap(s: np.ndarray, cols: Cols) -> np.ndarray:
            xs = o[cols, 0] + s * w[cols, 0]
            ys = o[cols, 1] + s * w[cols, 1]
            return seabed(xs.ravel(), ys.ravel()).reshape(s.shape) - (od[cols] + s * wd[cols])

        s_terrain, stop = first_crossing(gap, s_grid, refine_steps)
        s_terrain = np.where(s_terrain <= t_max, s_terrain, np.nan)

    rng_m = s_terrain.copy()
    kind = np.where(np.isfinite(s_terrain), HIT_SEABED, HIT_NONE).astype(np.int8)
    index = np.full(n, -1, dtype=np.int64)
    backscatter = np.where(np.isfinite(s_terrain), terrain.seabed_backscatter, np.nan)
    normal = np.full((n, 3), np.nan)
    scene = terrain.scene
    if scene is not None and n:
        o_d = np.stack([o[:, 0], o[:, 1], od], axis=1)
        w_d = np.stack([w[:, 0], w[:, 1], wd], axis=1)
        t_obj, piece, nrm_d = scene.intersect(o_d, w_d, np.minimum(t_max, stop))
        take = np.isfinite(t_obj) & ~(t_obj >= s_terrain)  # nearer than the seabed (or none)
        rng_m[take] = t_obj[take]
        p = piece[take]
        kind[take] = scene.owner_kind[p]
        index[take] = scene.owner[p]
        backscatter[take] = scene.backscatter[p]
        normal[take] = np.stack([nrm_d[take, 0], nrm_d[take, 1], -nrm_d[take, 2]], axis=1)
    point = o + rng_m[:, None] * w
    on_seabed = kind == HIT_SEABED
    if on_seabed.any():
        normal[on_seabed] = _seabed_normal(terrain, point[on_seabed, 0], point[on_seabed, 1])
        if "backscatter" in terrain.layers:  # sediment patches: the cell's reflectivity
            backscatter[on_seabed] = terrain.seabed_backscatter_at(point[on_seabed, 0],
                                                                   point[on_seabed, 1])
    cos_inc = np.clip(-np.einsum("ij,ij->i", w, normal), -1.0, 1.0)
    return RayHits(range_m=rng_m, point=point, normal=normal, incidence_rad=np.arccos(cos_inc),
                   backscatter=backscatter, kind=kind, index=index)


def _seabed_normal(terrain: RaySurface, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Upward unit normal (ENU) of the seabed surface ``z = -depth(x, y)`` from central
    differences over half a cell; vertical where a neighbour is no-data."""
    h = 0.5 * float(terrain.grid.resolution_m)
    d = terrain.seabed_depth
    gx = (d(x + h, y) - d(x - h, y)) / (2.0 * h)
    gy = (d(x, y + h) - d(x, y - h)) / (2.0 * h)
    gx = np.where(np.isfinite(gx), gx, 0.0)
    gy = np.where(np.isfinite(gy), gy, 0.0)
    nrm = np.stack([gx, gy, np.ones_like(gx)], axis=1)
    return nrm / np.linalg.norm(nrm, axis=1, keepdims=True)

"""Objects and walls on the seabed: exact geometry for depth queries and ray casts.

Every object and wall segment is a *solid under a surface*: the set of points below its
top surface ``top(x, y)`` over its footprint, reaching down into the seabed. The world's
depth field is then ``min(seabed(x, y), top_k(x, y))`` and a ray enters the world at the
first of the seabed crossing and the solids' entry points. Each solid is the union of
one or two convex *pieces*, each an axis-aligned box in the object's own frame
``(u, v, d)`` (``u`` along the heading, ``v`` to its left, ``d`` depth, positive down)
intersected with an optional axis-aligned quadric ``(k_u·u)² + (k_v·v)² + (k_d·(d-d_c))² ≤ 1``
(a ``k`` of 0 leaves that axis unbounded: a cylinder):

- box, wall segment: the box ``|u| ≤ L/2, |v| ≤ W/2, d ≥ d_top``;
- standing cylinder: that box with the vertical cylinder ``(u² + v²)/r² ≤ 1``;
- boulder: the upper half-ellipsoid ``d_c - h ≤ d ≤ d_c`` (semi-axes L/2, W/2, h about
  the base point) and, below the base depth ``d_c``, the elliptic prism under its rim;
- lying cylinder: the upper half of the horizontal cylinder ``(v² + (d - d_a)²)/r² ≤ 1``,
  ``|u| ≤ L/2`` (axis depth ``d_a``), and the box ``|v| ≤ r`` below the axis.

A ray ``p(t) = o + t·w`` meets a convex piece over the intersection of its intervals per
constraint (slab or quadric roots); the entry is the largest entering bound, and the
constraint that gave it supplies the surface normal (a box face, or the quadric's
gradient). This is the standard slab method (Kay & Kajiya 1986) extended by one quadric.

Depth queries index the pieces by their bounding boxes against the points sorted by x,
so a query costs ``O(N log N)`` plus the points near each piece. Ray casts cull the
pieces against the rays' bounding box and then test every ray against every remaining
piece, vectorised. See docs/terrain.md ("Objects and walls").
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from cslam_sim.errors import ConfigError

DepthFn = Callable[[np.ndarray, np.ndarray], np.ndarray]

HIT_NONE, HIT_SEABED, HIT_OBJECT, HIT_WALL = -1, 0, 1, 2
"""Values of ``RayHits.kind``: no hit, the seabed, an object, a wall."""

# entering-face codes of a piece (which constraint set the entry bound)
_FACE_U_LO, _FACE_U_HI, _FACE_V_LO, _FACE_V_HI, _FACE_TOP, _FACE_BOTTOM, _FACE_QUAD = range(7)
_MAX_PAIRS = 2_000_000
"""Rays x pieces evaluated per chunk of a ray cast (bounds the temporaries' memory)."""


@dataclass(frozen=True)
class SceneObject:
    """One object as built (true values, for sensors' and landmarks' ground truth)."""

    index: int
    """Position in ``terrain.objects``."""
    kind: str
    """``box``, ``boulder`` or ``cylinder``."""
    x_m: float
    y_m: float
    heading_rad: float
    base_depth_m: float
    """Seabed depth at the footprint centre (the base the height is measured from)."""
    top_depth_m: float
    """Depth of the object's highest point."""
    radius_m: float
    """Radius of the circle around the footprint (for proximity tests)."""
    backscatter: float
    length_m: float = float("nan")
    """Footprint length along the heading (a standing cylinder's diameter)."""
    width_m: float = float("nan")
    """Footprint width across the heading."""


@dataclass(frozen=True, eq=False)  # identity equality: fields hold arrays
class Scene:
    """Objects and walls as convex pieces (arrays of length P, one entry per piece)."""

    cx: np.ndarray
    cy: np.ndarray
    cos_h: np.ndarray
    sin_h: np.ndarray
    hu: np.ndarray
    """Half size along the piece's u axis (m)."""
    hv: np.ndarray
    d_min: np.ndarray
    """Shallowest depth of the piece (its top)."""
    d_max: np.ndarray
    """Deepest depth of the piece (inf: reaches down into the seabed)."""
    ku: np.ndarray
    kv: np.ndarray
    kd: np.ndarray
    d_c: np.ndarray
    """Quadric centre depth (the quadric's axes pass through (0, 0, d_c) in the piece frame)."""
    owner_kind: np.ndarray
    """``HIT_OBJECT`` or ``HIT_WALL`` per piece."""
    owner: np.ndarray
    """Index of the piece's object in ``terrain.objects`` or wall in ``terrain.walls``."""
    backscatter: np.ndarray
    objects: tuple[SceneObject, ...]

    @property
    def size(self) -> int:
        """Number of pieces."""
        return int(self.cx.size)

    @cached_property
    def bbox(self) -> np.ndarray:
        """(P, 4) ``[x_min, x_max, y_min, y_max]`` of each piece's footprint."""
        ex = np.abs(self.cos_h) * self.hu + np.abs(self.sin_h) * self.hv
        ey = np.abs(self.sin_h) * self.hu + np.abs(self.cos_h) * self.hv
        return np.stack([self.cx - ex, self.cx + ex, self.cy - ey, self.cy + ey], axis=1)

    # -- depth field -------------------------------------------------------------------
    def top_depth(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Depth of the shallowest object or wall surface over 1-D points; +inf where
        there is none."""
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        out = np.full(x.shape, np.inf)
        if x.size == 0:
            return out
        order = np.argsort(x, kind="stable")
        xs = x[order]
        box = self.bbox
        lo = np.searchsorted(xs, box[:, 0], side="left")
        hi = np.searchsorted(xs, box[:, 1], side="right")
        for p in np.flatnonzero(hi > lo):
            idx = order[lo[p]:hi[p]]
            py = y[idx]
            idx = idx[(py >= box[p, 2]) & (py <= box[p, 3])]
            if idx.size:
                top = self._piece_top(int(p), x[idx], y[idx])
                np.minimum(out[idx], top, out=top)
                out[idx] = top
        return out

    def top_backscatter(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Over 1-D points: the depth of the shallowest object or wall surface (+inf where
        there is none) and that surface's backscatter (NaN where there is none)."""
        x = np.asarray(x, dtype=float).ravel()
        y = np.asarray(y, dtype=float).ravel()
        top = np.full(x.shape, np.inf)
        back = np.full(x.shape, np.nan)
        box = self.bbox
        for p in range(self.size):
            idx = np.flatnonzero((x >= box[p, 0]) & (x <= box[p, 1]) & (y >= box[p, 2]) & (y <= box[p, 3]))
            if idx.size:
                d = self._piece_top(p, x[idx], y[idx])
                better = d < top[idx]
                top[idx[better]] = d[better]
                back[idx[better]] = self.backscatter[p]
        return top, back

    def apply_depth(self, x: np.ndarray, y: np.ndarray, seabed: np.ndarray) -> np.ndarray:
        """The world's depth: ``min(seabed, object tops)`` (NaN where the seabed is NaN)."""
        return np.minimum(seabed, self.top_depth(x, y).reshape(np.shape(seabed)))

    def piece_tops(self, pieces: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Top surface depth of piece ``pieces[i]`` at point ``(x[i], y[i])`` (+inf outside
        its footprint), vectorised over points of any pieces: the arithmetic of
        :meth:`top_depth` for one piece, gathered per point."""
        p = np.asarray(pieces, dtype=np.intp)
        dx, dy = x - self.cx[p], y - self.cy[p]
        c, s = self.cos_h[p], self.sin_h[p]
        u = c * dx + s * dy
        v = -s * dx + c * dy
        inside = (np.abs(u) <= self.hu[p]) & (np.abs(v) <= self.hv[p])
        qh = (self.ku[p] * u) ** 2 + (self.kv[p] * v) ** 2
        inside &= qh <= 1.0
        kd = self.kd[p]
        curved = kd > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            dome = self.d_c[p] - np.sqrt(np.clip(1.0 - qh, 0.0, 1.0)) / np.where(curved, kd, 1.0)
        top = np.where(curved, np.maximum(dome, self.d_min[p]), self.d_min[p])
        return np.where(inside, top, np.inf)

    def _piece_top(self, p: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Top surface depth of piece ``p`` at points (+inf outside its footprint)."""
        dx, dy = x - self.cx[p], y - self.cy[p]
        u = self.cos_h[p] * dx + self.sin_h[p] * dy
        v = -self.sin_h[p] * dx + self.cos_h[p] * dy
        inside = (np.abs(u) <= self.hu[p]) & (np.abs(v) <= self.hv[p])
        qh = (self.ku[p] * u) ** 2 + (self.kv[p] * v) ** 2
        inside &= qh <= 1.0
        if self.kd[p] > 0:
            top = self.d_c[p] - np.sqrt(np.clip(1.0 - qh, 0.0, 1.0)) / self.kd[p]
            top = np.maximum(top, self.d_min[p])
        else:
            top = np.full(x.shape, self.d_min[p])
        return np.where(inside, top, np.inf)

    # -- ray casting -------------------------------------------------------------------
    def intersect(
        self, origins: np.ndarray, dirs: np.ndarray, t_max: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """First entry of rays into any piece within ``t_max``.

        ``origins`` (N, 3) ``[x, y, depth]``, ``dirs`` (N, 3) unit ``[dx, dy, d_depth]``
        (depth positive down), ``t_max`` (N,). Returns the range (N,; +inf: no hit), the
        piece index (N,; -1) and the outward unit normal at the entry point in the same
        ``[x, y, depth]`` axes (N, 3; NaN). A ray starting inside a piece enters it at 0
        with the normal ``-dir``."""
        o = np.asarray(origins, dtype=float).reshape(-1, 3)
        w = np.asarray(dirs, dtype=float).reshape(-1, 3)
        n = len(o)
        t_max = np.broadcast_to(np.asarray(t_max, dtype=float), (n,))
        best_t = np.full(n, np.inf)
        best_p = np.full(n, -1, dtype=np.int64)
        best_nrm = np.full((n, 3), np.nan)
        if n == 0:
            return best_t, best_p, best_nrm
        reach = np.where(np.isfinite(t_max), t_max, 0.0)
        ends_x, ends_y = o[:, 0] + reach * w[:, 0], o[:, 1] + reach * w[:, 1]
        box = self.bbox
        cand = np.flatnonzero((box[:, 1] >= min(o[:, 0].min(), ends_x.min()))
                              & (box[:, 0] <= max(o[:, 0].max(), ends_x.max()))
                              & (box[:, 3] >= min(o[:, 1].min(), ends_y.min()))
                              & (box[:, 2] <= max(o[:, 1].max(), ends_y.max())))
        chunk = max(1, _MAX_PAIRS // max(n, 1))
        for start in range(0, cand.size, chunk):
            self._intersect_chunk(o, w, t_max, cand[start:start + chunk], best_t, best_p, best_nrm)
        return best_t, best_p, best_nrm

    def _intersect_chunk(self, o: np.ndarray, w: np.ndarray, t_max: np.ndarray, ps: np.ndarray,
                         best_t: np.ndarray, best_p: np.ndarray, best_nrm: np.ndarray) -> None:
        """Test every ray against the pieces ``ps``; update the best hits in place."""
        c, s = self.cos_h[ps][None, :], self.sin_h[ps][None, :]
        rx = o[:, 0:1] - self.cx[ps][None, :]
        ry = o[:, 1:2] - self.cy[ps][None, :]
        lu, lv = c * rx + s * ry, -s * rx + c * ry
        ld = np.broadcast_to(o[:, 2:3], lu.shape)
        wu = c * w[:, 0:1] + s * w[:, 1:2]
        wv = -s * w[:, 0:1] + c * w[:, 1:2]
        wd = np.broadcast_to(w[:, 2:3], lu.shape)
        t_in = np.full(lu.shape, -np.inf)
        t_out = np.full(lu.shape, np.inf)
        face = np.full(lu.shape, -1, dtype=np.int8)
        hu, hv = self.hu[ps][None, :], self.hv[ps][None, :]
        for pos, vel, lo, hi, f_lo, f_hi in (
            (lu, wu, -hu, hu, _FACE_U_LO, _FACE_U_HI),
            (lv, wv, -hv, hv, _FACE_V_LO, _FACE_V_HI),
            (ld, wd, self.d_min[ps][None, :], self.d_max[ps][None, :], _FACE_TOP, _FACE_BOTTOM),
        ):
            _clip_slab(pos, vel, lo, hi, f_lo, f_hi, t_in, t_out, face)
        _clip_quadric(lu, lv, ld, wu, wv, wd, self.ku[ps][None, :], self.kv[ps][None, :],
                      self.kd[ps][None, :], self.d_c[ps][None, :], t_in, t_out, face)
        ok = (t_in <= t_out) & (t_out >= 0.0) & (t_in <= t_max[:, None])
        t_hit = np.where(ok, np.maximum(t_in, 0.0), np.inf)
        k = np.argmin(t_hit, axis=1)
        rows = np.arange(len(o))
        t_k = t_hit[rows, k]
        better = t_k < best_t
        if not better.any():
            return
        r = rows[better]
        kk = k[better]
        p = ps[kk]
        t = t_k[better]
        f = face[r, kk]
        # entry point in the piece frame and the entering constraint's normal there
        pu = lu[r, kk] + t * wu[r, kk]
        pv = lv[r, kk] + t * wv[r, kk]
        pd = ld[r, kk] + t * wd[r, kk]
        nu = np.select([f == _FACE_U_LO, f == _FACE_U_HI, f == _FACE_QUAD],
                       [-1.0, 1.0, self.ku[p] ** 2 * pu], 0.0)
        nv = np.select([f == _FACE_V_LO, f == _FACE_V_HI, f == _FACE_QUAD],
                       [-1.0, 1.0, self.kv[p] ** 2 * pv], 0.0)
        nd = np.select([f == _FACE_TOP, f == _FACE_BOTTOM, f == _FACE_QUAD],
                       [-1.0, 1.0, self.kd[p] ** 2 * (pd - self.d_c[p])], 0.0)
        nx = self.cos_h[p] * nu - self.sin_h[p] * nv
        ny = self.sin_h[p] * nu + self.cos_h[p] * nv
        nrm = np.stack([nx, ny, nd], axis=1)
        inside = t_in[r, kk] < 0.0
        nrm[inside] = -w[r[inside]]
        nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
        best_t[r] = t
        best_p[r] = p
        best_nrm[r] = nrm


def _clip_slab(pos: np.ndarray, vel: np.ndarray, lo: np.ndarray, hi: np.ndarray, f_lo: int,
               f_hi: int, t_in: np.ndarray, t_out: np.ndarray, face: np.ndarray) -> None:
    """Narrow ``[t_in, t_out]`` to where ``lo <= pos + t·vel <= hi``; record the entry face."""
    moving = vel != 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(moving, 1.0 / np.where(moving, vel, 1.0), 0.0)
        t_lo = (lo - pos) * inv
        t_hi = (hi - pos) * inv
    near = np.where(vel > 0, t_lo, t_hi)
    far = np.where(vel > 0, t_hi, t_lo)
    inside = (pos >= lo) & (pos <= hi)
    near = np.where(moving, near, np.where(inside, -np.inf, np.inf))
    far = np.where(moving, far, np.where(inside, np.inf, -np.inf))
    enter = near > t_in
    np.copyto(face, np.where(vel > 0, f_lo, f_hi).astype(np.int8), where=enter)
    np.maximum(t_in, near, out=t_in)
    np.minimum(t_out, far, out=t_out)


def _clip_quadric(lu: np.ndarray, lv: np.ndarray, ld: np.ndarray, wu: np.ndarray,
                  wv: np.ndarray, wd: np.ndarray, ku: np.ndarray, kv: np.ndarray,
                  kd: np.ndarray, d_c: np.ndarray, t_in: np.ndarray, t_out: np.ndarray,
                  face: np.ndarray) -> None:
    """Narrow ``[t_in, t_out]`` to the inside of the diagonal quadric (all ``k`` = 0: no
    constraint)."""
    q0u, q0v, q0d = ku * lu, kv * lv, kd * (ld - d_c)
    q1u, q1v, q1d = ku * wu, kv * wv, kd * wd
    a = q1u * q1u + q1v * q1v + q1d * q1d
    b = q0u * q1u + q0v * q1v + q0d * q1d
    c = q0u * q0u + q0v * q0v + q0d * q0d - 1.0
    disc = b * b - a * c
    moving = a > 1e-18
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(disc, 0.0))
        inv_a = np.where(moving, 1.0 / np.where(moving, a, 1.0), 0.0)
        near = (-b - root) * inv_a
        far = (-b + root) * inv_a
    inside = c <= 0.0
    empty = moving & (disc < 0.0)
    near = np.where(moving, np.where(empty, np.inf, near), np.where(inside, -np.inf, np.inf))
    far = np.where(moving, np.where(empty, -np.inf, far), np.where(inside, np.inf, -np.inf))
    enter = near > t_in
    face[enter] = _FACE_QUAD
    np.maximum(t_in, near, out=t_in)
    np.minimum(t_out, far, out=t_out)


def build_scene(cfg: Any, seabed_depth: DepthFn) -> Scene | None:
    """Pieces of a terrain config's ``objects`` and ``walls`` over the object-free seabed
    ``seabed_depth``; ``None`` when there are none. ``ConfigError`` names an object or
    wall with no seabed under it or whose top would break the surface."""
    objects: Sequence[Any] = getattr(cfg, "objects", None) or ()
    walls: Sequence[Any] = getattr(cfg, "walls", None) or ()
    if not objects and not walls:
        return None
    rows: list[tuple[float, ...]] = []
    built: list[SceneObject] = []
    for k, obj in enumerate(objects):
        where = f"terrain.objects.{k}"
        x, y = float(obj.position_m[0]), float(obj.position_m[1])
        base = float(np.asarray(seabed_depth(np.array([x]), np.array([y])))[0])
        if not np.isfinite(base):
            raise ConfigError(f"{where}.position_m", f"({x:g}, {y:g}) m is outside the terrain "
                              "or over no-data: an object needs a seabed to rest on")
        top = base - float(obj.height_m)
        if top <= 0.0:
            raise ConfigError(f"{where}.height_m", f"the top would be {-top:.1f} m above the "
                              f"surface (seabed {base:.1f} m there); use a wall for structures "
                              "that reach the surface")
        h = np.deg2rad(float(obj.heading_deg))
        pieces, radius = _object_pieces(obj, base, top)
        for hu, hv, d_min, d_max, ku, kv, kd, d_c in pieces:
            rows.append((x, y, h, hu, hv, d_min, d_max, ku, kv, kd, d_c, HIT_OBJECT, k,
                         float(obj.backscatter)))
        length, width = _footprint(obj)
        built.append(SceneObject(index=k, kind=obj.kind, x_m=x, y_m=y, heading_rad=float(h),
                                 base_depth_m=base, top_depth_m=top, radius_m=radius,
                                 backscatter=float(obj.backscatter), length_m=length,
                                 width_m=width))
    for k, wall in enumerate(walls):
        verts = [tuple(map(float, v)) for v in wall.vertices_m]
        ring = verts + ([verts[0]] if wall.closed else [])
        half_t = 0.5 * float(wall.thickness_m)
        for (xa, ya), (xb, yb) in itertools.pairwise(ring):
            mx, my = 0.5 * (xa + xb), 0.5 * (ya + yb)
            if wall.top_depth_m is not None:
                top = float(wall.top_depth_m)
            else:
                base = float(np.asarray(seabed_depth(np.array([mx]), np.array([my])))[0])
                if not np.isfinite(base):
                    raise ConfigError(f"terrain.walls.{k}.vertices_m", f"the segment midpoint "
                                      f"({mx:g}, {my:g}) m is outside the terrain or over "
                                      "no-data; give top_depth_m instead of height_m")
                top = max(base - float(wall.height_m), 0.0)
            length = float(np.hypot(xb - xa, yb - ya))
            rows.append((mx, my, float(np.arctan2(yb - ya, xb - xa)), 0.5 * length + half_t,
                         half_t, top, np.inf, 0.0, 0.0, 0.0, 0.0, HIT_WALL, k,
                         float(wall.backscatter)))
    a = np.array(rows, dtype=float)
    return Scene(cx=a[:, 0], cy=a[:, 1], cos_h=np.cos(a[:, 2]), sin_h=np.sin(a[:, 2]),
                 hu=a[:, 3], hv=a[:, 4], d_min=a[:, 5], d_max=a[:, 6], ku=a[:, 7],
                 kv=a[:, 8], kd=a[:, 9], d_c=a[:, 10], owner_kind=a[:, 11].astype(np.int8),
                 owner=a[:, 12].astype(np.int64), backscatter=a[:, 13], objects=tuple(built))


def _footprint(obj: Any) -> tuple[float, float]:
    """Footprint length and width of an object config (m)."""
    if obj.kind == "cylinder":
        d = 2.0 * float(obj.radius_m)
        return (float(obj.length_m), d) if obj.axis == "lying" else (d, d)
    return float(obj.length_m), float(obj.width_m)


def _object_pieces(obj: Any, base: float, top: float
                   ) -> tuple[list[tuple[float, ...]], float]:
    """Convex pieces ``(hu, hv, d_min, d_max, ku, kv, kd, d_c)`` of one object and the
    radius of the circle around its footprint."""
    inf = np.inf
    height = base - top
    if obj.kind == "box":
        hu, hv = 0.5 * obj.length_m, 0.5 * obj.width_m
        return [(hu, hv, top, inf, 0.0, 0.0, 0.0, 0.0)], float(np.hypot(hu, hv))
    if obj.kind == "boulder":
        a, b = 0.5 * obj.length_m, 0.5 * obj.width_m
        cap = (a, b, top, base, 1.0 / a, 1.0 / b, 1.0 / height, base)
        skirt = (a, b, base, inf, 1.0 / a, 1.0 / b, 0.0, 0.0)
        return [cap, skirt], float(max(a, b))
    if obj.kind == "cylinder":
        r = float(obj.radius_m)
        if obj.axis == "standing":
            return [(r, r, top, inf, 1.0 / r, 1.0 / r, 0.0, 0.0)], r
        half_l = 0.5 * float(obj.length_m)
        axis_d = top + r
        upper = (half_l, r, top, axis_d, 0.0, 1.0 / r, 1.0 / r, axis_d)
        lower = (half_l, r, axis_d, inf, 0.0, 0.0, 0.0, 0.0)
        return [upper, lower], float(np.hypot(half_l, r))
    raise ValueError(f"unknown object kind {obj.kind!r}")

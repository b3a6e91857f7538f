"""The submap store's data types and interface (docs/store.md).

What the server holds about every product it knows — received over the network or made
by itself — keyed by ``(mission, vehicle, product, idx)`` and indexed by footprint, so
that submaps can be stored and loaded by the vehicle's position in one global frame and
reused across runs (the multi-submap navigation-map paper, §3.3 "multi-submap
management": submaps stored to disk and reloaded when the vehicle comes near them).

- ``StoredSubmap``: one product as stored: the bytes received (``payload``), the decoded
  grid of a grid product (axis-aligned in the DR frame at creation) or the decoded
  ``content`` of one without a grid (its kind's own bytes: landmarks, scan lines), the
  navigation header (anchor time, DR anchor pose and covariance), the current anchor
  estimate with its covariance and a ``version`` bumped at every update, the Shape-BoW
  histogram and small metadata. A key of three parts ``(mission, vehicle, idx)`` names a
  bathymetric submap, as in format 1.
- ``Constraint``: a pose-graph edge between two stored submaps (odometry or loop).
- ``SubmapStore``: the protocol both back-ends (``MemoryStore``, ``SqliteStore``) follow.

Moving a submap is the rigid correction ``anchor ⊖ anchor_dr`` applied to its grid
(``placed_bounds`` is the footprint after that move; ``bounds`` the stored one).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.grid import Grid

FORMAT_VERSION = 2
"""Version of the on-disk layout; a reader refuses files with a newer one and reads format 1
(the bathymetry-only store, keyed ``(mission, vehicle, idx)``) read-only."""

SubmapKey = tuple[str, str, str, int]
"""``(mission, vehicle, product, idx)``."""

Bounds = tuple[float, float, float, float]
"""``(x_min, x_max, y_min, y_max)`` in metres."""

PRODUCT_NAME = re.compile(r"[a-z][a-z0-9_]{0,31}")
"""What a product kind's name looks like (the ``PRODUCTS`` registry's keys)."""
LEGACY_PRODUCT = "bathy"
"""The product a three-part key (and every format-1 row) names."""

CONSTRAINT_KINDS = ("odometry", "loop")

META_MISSION = "mission"
"""``meta`` key: the mission a run's store holds (``<scenario name>/seed<N>``)."""
META_BOW_VOCABULARY = "bow_vocabulary_sha256"
"""``meta`` key: SHA-256 of the vocabulary file the stored BoW histograms are in."""
META_TERRAIN = "terrain_sha256"
"""``meta`` key: SHA-256 of the surveyed seabed's true depth grid (prior maps check it)."""

GRID_DTYPES = (np.dtype(np.float32), np.dtype(np.float64))


DEPTH_PRODUCT = "bathy"
"""The product kind whose stored grid is depth (positive down, m)."""


@dataclass
class StoredSubmap:
    """One submap as the server holds it."""

    mission: str
    vehicle: str
    idx: int
    product: str
    """The product kind (``bathy``, ``landmarks``, ``mss_scan``, ...)."""
    codec: str
    """Codec label of the payload (``raw`` for the server's own products; the kind's name
    for a product that takes no codec)."""
    payload: bytes | None
    """The bytes exactly as received; ``None`` for the server's own products."""
    grid: Grid | None
    """The decoded grid, axis-aligned in the DR frame at creation (float32 or float64,
    NaN = no data; the dtype is kept); ``None`` for a product without a grid."""
    t_anchor_s: float
    """Simulated time of the anchor ping (navigation header)."""
    anchor_dr: np.ndarray
    """(3,) DR anchor pose ``x, y, yaw`` from the navigation header."""
    anchor_dr_cov: np.ndarray
    """(3, 3) cumulative DR covariance of the anchor (m², rad²)."""
    anchor: np.ndarray
    """(3,) current anchor estimate (starts equal to ``anchor_dr``)."""
    anchor_cov: np.ndarray
    """(3, 3) covariance of the estimate."""
    version: int = 0
    """Bumped each time the anchor estimate is updated."""
    bow: dict[int, float] | None = None
    """Sparse Shape-BoW histogram (word -> weight), or ``None``."""
    extra: dict = field(default_factory=dict)
    """Small JSON-able metadata (e.g. ``{"node": 3}``)."""
    content: bytes | None = None
    """A product without a grid: its decoded content in its kind's own encoding."""
    footprint: Bounds | None = None
    """A product without a grid: its footprint in the DR frame (where its content lies)."""

    @property
    def key(self) -> SubmapKey:
        return (self.mission, self.vehicle, self.product, int(self.idx))

    @property
    def has_depth_grid(self) -> bool:
        """A bathymetric submap's depth grid: what DEMs fuse and prior maps close loops on
        (a mosaic's grid holds backscatter, landmarks and scans hold none)."""
        return self.product == DEPTH_PRODUCT and self.grid is not None

    @property
    def bounds(self) -> Bounds:
        """The footprint where it was stored (DR frame): the grid's cell-edge extent, or
        the ``footprint`` of a product without a grid."""
        if self.grid is None:
            assert self.footprint is not None
            return tuple(float(v) for v in self.footprint)  # type: ignore[return-value]
        return tuple(float(v) for v in self.grid.extent)  # type: ignore[return-value]

    @property
    def placed_bounds(self) -> Bounds:
        """The footprint moved by the correction ``anchor ⊖ anchor_dr``: the bounding box
        of the grid extent's four corners after the rigid move."""
        return placed_bounds(self.bounds, self.anchor_dr, self.anchor)


@dataclass
class Constraint:
    """A pose-graph edge between two stored submaps."""

    a: SubmapKey
    b: SubmapKey
    kind: str
    """``odometry`` or ``loop``."""
    z: np.ndarray
    """(3,) measured ``between(anchor_a, anchor_b)``."""
    cov: np.ndarray
    """(3, 3) its covariance."""

    @property
    def key(self) -> tuple[SubmapKey, SubmapKey, str]:
        return (tuple(self.a), tuple(self.b), self.kind)  # type: ignore[return-value]


@runtime_checkable
class SubmapStore(Protocol):
    """What every back-end offers. Writes are atomic: each call is one transaction."""

    def put(self, sm: StoredSubmap) -> None:
        """Insert or replace one submap (with its anchor row), in one transaction."""

    def get(self, key: SubmapKey) -> StoredSubmap:
        """The stored submap; ``KeyError`` if absent."""

    def __contains__(self, key: object) -> bool: ...

    def __len__(self) -> int: ...

    def keys(self, mission: str | None = None, product: str | None = None) -> list[SubmapKey]:
        """All keys (of one mission, of one product kind), sorted."""

    def missions(self) -> list[str]:
        """Mission names, sorted."""

    def query_box(self, x_min: float, x_max: float, y_min: float, y_max: float,
                  mission: str | None = None, *, placed: bool = False) -> list[SubmapKey]:
        """Keys whose footprint overlaps the closed box, sorted (``placed``: the footprint
        moved to the current anchor estimate)."""

    def update_anchors(self, anchors: dict[SubmapKey, tuple[np.ndarray, np.ndarray]]) -> None:
        """Set ``(pose, cov)`` per key and bump each version, in one transaction; all or
        nothing (``KeyError`` for an unknown key, nothing changed)."""

    def anchors(self, mission: str | None = None) -> dict[SubmapKey, tuple[np.ndarray, np.ndarray, int]]:
        """``{key: (pose, cov, version)}``, keys sorted."""

    def put_constraints(self, cs: list[Constraint]) -> None:
        """Insert or replace edges (one per ``(a, b, kind)``), in one transaction."""

    def constraints(self, mission: str | None = None) -> list[Constraint]:
        """Edges (touching a submap of ``mission``), sorted by ``(a, b, kind)``."""

    def set_meta(self, key: str, value: str) -> None: ...

    def get_meta(self, key: str) -> str | None: ...

    def meta_keys(self) -> list[str]:
        """Names of the meta entries, sorted."""

    def close(self) -> None: ...


# -- validation and shared helpers ---------------------------------------------------------

def as_key(key: object) -> SubmapKey:
    """Normalise a key to ``(mission, vehicle, product, idx)``; a three-part key
    ``(mission, vehicle, idx)`` names a bathymetric submap. ``KeyError`` if it cannot be
    one."""
    try:
        parts: tuple[Any, ...] = tuple(key)  # type: ignore[arg-type]
        if len(parts) == 3:
            parts = (parts[0], parts[1], LEGACY_PRODUCT, parts[2])
        if len(parts) != 4 or isinstance(parts[3], bool) or int(parts[3]) != parts[3]:
            raise ValueError
        return (str(parts[0]), str(parts[1]), str(parts[2]), int(parts[3]))
    except (TypeError, ValueError):
        raise KeyError(key) from None


def pose3(value: object, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 3 finite values x, y, yaw, got {value!r}")
    return arr


def cov3(value: object, name: str) -> np.ndarray:
    arr = np.array(value, dtype=np.float64)
    if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be a finite 3x3 matrix, got shape {arr.shape}")
    return arr


def check_submap(sm: StoredSubmap) -> StoredSubmap:
    """A validated deep copy of ``sm`` (what a store keeps): numpy fields as float64
    arrays, the grid's z copied with its dtype, ``extra`` passed through JSON (so both
    back-ends return the same), ``bow`` as ``{int: float}``. ``ValueError`` if invalid."""
    label = sm.key if isinstance(sm.product, str) else (sm.mission, sm.vehicle, sm.idx)
    grid = None
    if sm.grid is not None:
        if not isinstance(sm.grid, Grid):
            raise TypeError(f"submap {label}: grid must be a Grid")
        z = np.asarray(sm.grid.z)
        if z.dtype.newbyteorder("=") not in GRID_DTYPES:
            raise ValueError(f"submap {label}: grid dtype must be float32 or float64, got {z.dtype}")
        res = float(sm.grid.resolution_m)
        x0, y0 = float(sm.grid.x0), float(sm.grid.y0)
        if not (math.isfinite(x0) and math.isfinite(y0) and math.isfinite(res)):
            raise ValueError(f"submap {label}: grid origin and resolution must be finite")
        z_native = np.array(z, dtype=z.dtype.newbyteorder("="), order="C", copy=True)
        grid = Grid(z=z_native, x0=x0, y0=y0, resolution_m=res)
    footprint = None
    if grid is None:
        if sm.footprint is None:
            raise ValueError(f"submap {label}: a product without a grid needs a footprint")
        footprint = tuple(float(v) for v in sm.footprint)
        if len(footprint) != 4 or not all(math.isfinite(v) for v in footprint) \
                or footprint[0] > footprint[1] or footprint[2] > footprint[3]:
            raise ValueError(f"submap {label}: footprint must be finite x_min <= x_max, y_min <= y_max")
        if sm.content is None and sm.payload is None:
            raise ValueError(f"submap {label}: a product without a grid needs its content or payload")
    if not isinstance(sm.product, str) or not PRODUCT_NAME.fullmatch(sm.product):
        raise ValueError(f"submap {label}: product must be a product kind's name, got {sm.product!r}")
    if not isinstance(sm.codec, str) or not sm.codec:
        raise ValueError(f"submap {label}: codec must be a non-empty label")
    for name in ("payload", "content"):
        value = getattr(sm, name)
        if value is not None and not isinstance(value, (bytes, bytearray, memoryview)):
            raise ValueError(f"submap {label}: {name} must be bytes or None")
    if not math.isfinite(float(sm.t_anchor_s)):
        raise ValueError(f"submap {label}: t_anchor_s must be finite")
    try:
        extra = json.loads(json.dumps(sm.extra, sort_keys=True, allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"submap {label}: extra must be JSON-able ({exc})") from None
    bow = None if sm.bow is None else {int(w): float(v) for w, v in sorted(sm.bow.items())}
    key = as_key((sm.mission, sm.vehicle, sm.product, sm.idx))
    return StoredSubmap(
        mission=key[0], vehicle=key[1], idx=key[3], product=key[2], codec=sm.codec,
        payload=None if sm.payload is None else bytes(sm.payload),
        grid=grid,
        t_anchor_s=float(sm.t_anchor_s),
        anchor_dr=pose3(sm.anchor_dr, "anchor_dr"),
        anchor_dr_cov=cov3(sm.anchor_dr_cov, "anchor_dr_cov"),
        anchor=pose3(sm.anchor, "anchor"),
        anchor_cov=cov3(sm.anchor_cov, "anchor_cov"),
        version=int(sm.version), bow=bow, extra=extra,
        content=None if sm.content is None else bytes(sm.content),
        footprint=footprint,  # type: ignore[arg-type]
    )


def copy_store(src: SubmapStore, dst: SubmapStore) -> None:
    """Copy every submap (with its anchor estimate and version), constraint and meta
    entry of ``src`` into ``dst`` — e.g. a run's ``MemoryStore`` into ``map.sqlite``, or
    a prior map into the server's store. ``format_version`` stays ``dst``'s own."""
    for key in src.keys(None):
        dst.put(src.get(key))
    dst.put_constraints(src.constraints())
    for name in src.meta_keys():
        if name != "format_version":
            value = src.get_meta(name)
            if value is not None:
                dst.set_meta(name, value)


def check_constraint(c: Constraint) -> Constraint:
    if c.kind not in CONSTRAINT_KINDS:
        raise ValueError(f"constraint kind must be one of {CONSTRAINT_KINDS}, got {c.kind!r}")
    return Constraint(a=as_key(c.a), b=as_key(c.b), kind=c.kind, z=pose3(c.z, "constraint z"),
                      cov=cov3(c.cov, "constraint cov"))


def check_box(x_min: float, x_max: float, y_min: float, y_max: float) -> Bounds:
    box = (float(x_min), float(x_max), float(y_min), float(y_max))
    if any(math.isnan(v) for v in box) or box[0] > box[1] or box[2] > box[3]:
        raise ValueError(f"query box must have x_min <= x_max and y_min <= y_max, got {box}")
    return box


def overlaps(bounds: Bounds, box: Bounds) -> bool:
    """Closed-interval overlap of two ``(x_min, x_max, y_min, y_max)`` rectangles."""
    return (bounds[0] <= box[1] and bounds[1] >= box[0]
            and bounds[2] <= box[3] and bounds[3] >= box[2])


def correction(anchor_dr: np.ndarray, anchor: np.ndarray) -> np.ndarray:
    """The world-frame rigid move ``anchor ⊕ anchor_dr⁻¹`` taking a submap from where DR
    put it to its estimate (points: ``transform_points(correction, p_world_dr)``)."""
    return se2.compose(np.asarray(anchor, dtype=float), se2.inverse(np.asarray(anchor_dr, dtype=float)))


def placed_bounds(bounds: Bounds, anchor_dr: np.ndarray, anchor: np.ndarray) -> Bounds:
    """Bounding box of ``bounds``' corners moved by ``correction(anchor_dr, anchor)``;
    ``bounds`` itself when the estimate equals the DR anchor. (Scalar arithmetic: this
    runs for every anchor of every optimisation.)"""
    xd, yd, yaw_d = (float(v) for v in anchor_dr)
    xe, ye, yaw_e = (float(v) for v in anchor)
    if (xd, yd, yaw_d) == (xe, ye, yaw_e):
        return bounds
    # q -> R(yaw_e - yaw_d) (q - p_dr) + p_est
    c, s = math.cos(yaw_e - yaw_d), math.sin(yaw_e - yaw_d)
    xs, ys = [], []
    for x in (bounds[0], bounds[1]):
        for y in (bounds[2], bounds[3]):
            dx, dy = x - xd, y - yd
            xs.append(xe + c * dx - s * dy)
            ys.append(ye + s * dx + c * dy)
    return (min(xs), max(xs), min(ys), max(ys))

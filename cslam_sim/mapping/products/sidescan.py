"""The side-scan products (docs/sidescan.md, "On the product path"): ``landmarks``, which
crosses the modem, and ``waterfall``, which stays on board.

**Landmarks.** The vehicle segments its pings into straight passes as it goes (the DR
heading, :class:`~cslam_sim.mapping.waterfall.PassSegmenter`) and detects landmarks
(:func:`~cslam_sim.mapping.landmarks.detect_landmarks`) on pieces of each pass of at most
``MAX_PIECE_PINGS`` pings (and ``MAX_PIECE_M`` of DR travel), each detected with
``MARGIN_PINGS`` of the neighbouring pings on either side so an object on a boundary is
found whole (a landmark belongs to the piece its mean ping falls in). Passes shorter than
1000 pings are dropped, as the paper does. A piece with landmarks closes a product: its
anchor is the DR pose at the piece's middle ping, its landmarks are positions in that
anchor's frame with covariances (the detector's, turned into the anchor frame, plus the
DR drift between the landmark's ping and the anchor) and descriptors. Its message is the
navigation header and ``3 + 10·n`` bytes (:func:`encode_landmarks`).

On the server each landmark is placed with the anchor's current estimate and associated
with the landmarks the server holds: gated by the Mahalanobis distance of the positions
and the descriptor distance (:class:`~cslam_sim.mapping.landmark_association.
AssociationConfig`), never with a landmark already seen on the same pass. No candidate: a
new landmark node; one or more: an observation factor to each, robust, so the GNC
back-end decides between ambiguous ones. The graph is optimised after a message that
associated anything.

**Waterfalls.** The same pings, cut at the same pass boundaries into waterfall products
with their DR navigation, stay on the vehicle (``onboard_only``); after the mission the run
writes them (PNG per straight pass, XTF per vehicle) and builds the ground-range mosaic
from them placed with the final estimate.

Truth goes to the truth table only: each landmark's position placed with the true pose at
its ping, each piece's true anchor, and nothing the detector or the server reads.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.truth import ProductTruth
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.landmark_association import AssociationConfig
from cslam_sim.mapping.landmarks import DetectorConfig, Landmark, detect_landmarks
from cslam_sim.mapping.products.base import (
    PRODUCTS,
    BuildContext,
    IngestView,
    MessageContext,
    ProductKind,
    Received,
)
from cslam_sim.mapping.products.navheader import NavHeader, pack_nav, unpack_nav
from cslam_sim.mapping.store.base import StoredSubmap
from cslam_sim.mapping.waterfall import PassConfig, PassSegmenter, Waterfall, waterfall_from_pings
from cslam_sim.world.dr import relative_dr_covariance

LANDMARKS_WIRE_ID = 1
"""The product type of a landmark message in the navigation header."""
MAX_PIECE_PINGS = 1000
"""Most pings of one landmark product (100 s at 10 pings/s): long passes are cut."""
MAX_PIECE_M = 500.0
"""Most DR travel of one landmark product (keeps anchor-frame positions within the
message's ±655 m)."""
MARGIN_PINGS = 64
"""Pings of the neighbouring pieces a piece's detection also sees (on either side)."""

# -- the message -------------------------------------------------------------------------
_HEAD = struct.Struct("<HB")  # pass id, landmark count
_ITEM = struct.Struct("<hhBBbBBB")  # x, y (2 cm); sigma_1, sigma_2 (log); rho; size, height, intensity
ITEM_BYTES = _ITEM.size
POS_STEP_M = 0.02
"""Position quantisation of a landmark in its anchor frame (m): ±655 m."""
SIGMA_MIN_M, SIGMA_RATIO = 0.01, 1.03
"""Standard deviations as ``SIGMA_MIN_M · SIGMA_RATIO^k`` (k 0-255: 1 cm to 19 m, 3 % steps)."""
SIZE_STEP_M, HEIGHT_STEP_M, INTENSITY_STEP_DB = 0.04, 0.02, 0.3
"""Descriptor quantisation: footprint size to 10.2 m, height to 5.1 m, intensity over
76.5 dB above the message's ``db_min``."""
INTENSITY_MIN_DB = -80.0


@dataclass(frozen=True, eq=False)
class LandmarkSet:
    """One landmark product: the landmarks a piece of a straight pass gave."""

    vehicle: str
    index: int
    pass_id: int
    t_anchor_s: float
    anchor_dr: np.ndarray
    anchor_cov: np.ndarray
    """Cumulative DR covariance at the anchor (as the navigation header carries it)."""
    xy: np.ndarray
    """(n, 2) landmark positions in the anchor's frame (m)."""
    cov: np.ndarray
    """(n, 2, 2) their covariances in the anchor frame (m²)."""
    descriptor: np.ndarray
    """(n, 3) ``[size_m, height_m, intensity_db]``."""
    t_s: np.ndarray
    """(n,) time of each landmark's mean ping."""
    t_span_s: tuple[float, float]
    """Times of the piece's first and last ping."""
    detections: tuple[Landmark, ...] = ()
    """The detector's landmarks (on board: diagnostics and the run's files)."""
    product: ClassVar[str] = "landmarks"


@dataclass(frozen=True, eq=False)
class PassWaterfall:
    """One waterfall product: the pings of one pass (or of a turn between passes)."""

    vehicle: str
    index: int
    pass_id: int
    """The landmarks' pass number of a straight pass; -1 for a turn or a short run."""
    waterfall: Waterfall
    product: ClassVar[str] = "waterfall"


class _Pings:
    """Pings of the current pass the builders keep (codes, DR, truth, times)."""

    def __init__(self) -> None:
        self.pings: list = []
        self.dr: list[np.ndarray] = []
        self.true: list[np.ndarray] = []
        self.cov: list[np.ndarray] = []
        self.t: list[float] = []

    def __len__(self) -> int:
        return len(self.pings)

    def add(self, t_s: float, dr: np.ndarray, true: np.ndarray, cov: np.ndarray, ping) -> None:  # noqa: ANN001
        self.pings.append(ping)
        self.dr.append(np.asarray(dr, dtype=float))
        self.true.append(np.asarray(true, dtype=float))
        self.cov.append(np.asarray(cov, dtype=float))
        self.t.append(float(t_s))

    def drop(self, n: int) -> None:
        for name in ("pings", "dr", "true", "cov", "t"):
            del getattr(self, name)[:n]

    def waterfall(self, start: int = 0, stop: int | None = None) -> Waterfall:
        stop = len(self) if stop is None else stop
        return waterfall_from_pings(self.pings[start:stop], np.array(self.dr[start:stop]),
                                    np.array(self.t[start:stop]))


def detector_config(sensor) -> DetectorConfig:  # noqa: ANN001 - a SidescanConfig
    """The detector a side-scan vehicle runs: the shipped thresholds, with its sensor's
    beam width and seabed relief (the on-board products and the scoring's re-detection
    both take it from here)."""
    return DetectorConfig(horizontal_beam_deg=sensor.horizontal_beam_deg, relief_sigma_m=sensor.relief_sigma_m)


class LandmarksBuilder:
    """Straight passes → landmark products (see the module docstring)."""

    def __init__(self, ctx: BuildContext, detector: DetectorConfig | None = None,
                 passes: PassConfig = PassConfig()) -> None:
        self.ctx = ctx
        self.detector = detector or detector_config(ctx.sensor)
        self.passes = passes
        self.segmenter = PassSegmenter(passes)
        self.buf = _Pings()
        self.done = 0  # pings of the buffer already handed to a piece (the rest is the open piece)
        self.pass_pings = 0  # pings of the current pass so far
        self.pass_id = 0
        self.count = 0

    def add(self, t_s, dr_pose, true_pose, dr_cov, measurement, dt_s):  # noqa: ANN001, ANN201
        out = None
        if self.segmenter.step(float(dr_pose[2]), float(t_s)):
            out = self._end_pass()
        self.buf.add(t_s, dr_pose, true_pose, dr_cov, measurement)
        self.pass_pings += 1
        start = self.done
        if len(self.buf) - start >= MAX_PIECE_PINGS + MARGIN_PINGS or self._travel(start) > MAX_PIECE_M + 10.0:
            out = self._piece(start, len(self.buf) - MARGIN_PINGS) if out is None else out
        return out

    def finish(self, final: bool = False):  # noqa: ANN201
        return self._end_pass()

    def _travel(self, start: int) -> float:
        if len(self.buf) - start < 2:
            return 0.0
        a, b = self.buf.dr[start], self.buf.dr[-1]
        return float(np.hypot(*(b[:2] - a[:2]))) if len(self.buf) - start > MARGIN_PINGS else 0.0

    def _end_pass(self):  # noqa: ANN202
        """The last piece of the pass ending now (if the pass is long enough)."""
        out = None
        if self.pass_pings >= self.passes.min_pings and len(self.buf) > self.done:
            out = self._piece(self.done, len(self.buf), last=True)
        if self.pass_pings:
            self.pass_id += 1
        self.buf = _Pings()
        self.done = 0
        self.pass_pings = 0
        return out

    def _piece(self, start: int, stop: int, last: bool = False) -> LandmarkSet | None:
        """Detect on ``[start - margin, stop + margin)`` and keep the landmarks of
        ``[start, stop)``; the pings no later piece needs are dropped."""
        lo, hi = max(start - MARGIN_PINGS, 0), min(stop + MARGIN_PINGS, len(self.buf))
        wf = self.buf.waterfall(lo, hi)
        found = [lm for lm in detect_landmarks(wf, self.detector, vehicle=self.ctx.vehicle, pass_id=self.pass_id)
                 if start - lo <= lm.ping < stop - lo]
        mid = (start + stop - 1) // 2
        anchor_dr, anchor_cov = self.buf.dr[mid], self.buf.cov[mid]
        anchor_true, t_anchor = self.buf.true[mid], self.buf.t[mid]
        t_span = (self.buf.t[start], self.buf.t[stop - 1])
        true_wf = replace(wf, poses=np.array(self.buf.true[lo:hi]))
        self.done = stop
        if not last and stop - MARGIN_PINGS > 0:
            cut = stop - MARGIN_PINGS
            self.buf.drop(cut)
            self.done -= cut
        if not found:
            return None
        inv = se2.inverse(anchor_dr)
        xy = np.array([se2.transform_points(inv, lm.xy[None, :])[0] for lm in found])
        cov = np.array([self._anchor_cov(lm, anchor_dr, t_anchor) for lm in found])
        xy_true = np.array([se2.transform_points(true_wf.pose_at(lm.ping), lm.body_xy[None, :])[0]
                            for lm in found])
        key = (self.ctx.vehicle, "landmarks", self.count)
        self.ctx.truth.record(key, ProductTruth(anchor_true=np.asarray(anchor_true),
                                                extra={"xy_true": xy_true}))
        out = LandmarkSet(self.ctx.vehicle, self.count, self.pass_id, float(t_anchor), np.asarray(anchor_dr),
                          np.asarray(anchor_cov), xy, cov, np.array([lm.descriptor for lm in found]),
                          np.array([lm.t_s for lm in found]), t_span, tuple(found))
        self.count += 1
        return out

    def _anchor_cov(self, lm: Landmark, anchor_dr: np.ndarray, t_anchor: float) -> np.ndarray:
        """The landmark's covariance in the anchor frame: the detector's (rotated) plus the
        DR drift between its ping and the anchor."""
        delta = se2.between(anchor_dr, lm.pose)
        r = se2.rot2(float(delta[2]))
        cov = r @ lm.body_cov @ r.T
        drift = relative_dr_covariance(delta, max(abs(lm.t_s - t_anchor), 1e-3), self.ctx.dr.noise_level)
        # the lever arm of a heading error over the landmark's offset from its ping
        off = se2.rot2(float(delta[2])) @ lm.body_xy
        jac = np.array([[1.0, 0.0, -off[1]], [0.0, 1.0, off[0]]])
        return cov + jac @ drift @ jac.T


class WaterfallBuilder:
    """The pings cut at the pass boundaries into on-board waterfall products."""

    def __init__(self, ctx: BuildContext, passes: PassConfig = PassConfig()) -> None:
        self.ctx, self.passes = ctx, passes
        self.segmenter = PassSegmenter(passes)
        self.buf = _Pings()
        self.pass_id = 0
        self.count = 0

    def add(self, t_s, dr_pose, true_pose, dr_cov, measurement, dt_s):  # noqa: ANN001, ANN201
        out = self._close() if self.segmenter.step(float(dr_pose[2]), float(t_s)) else None
        self.buf.add(t_s, dr_pose, true_pose, dr_cov, measurement)
        return out

    def finish(self, final: bool = False):  # noqa: ANN201
        return self._close()

    def _close(self) -> PassWaterfall | None:
        buf, self.buf = self.buf, _Pings()
        if not len(buf):
            return None
        straight = len(buf) >= self.passes.min_pings
        pass_id = self.pass_id if straight else -1
        self.pass_id += 1
        wf = buf.waterfall()
        self.ctx.truth.record((self.ctx.vehicle, "waterfall", self.count),
                              ProductTruth(anchor_true=buf.true[0], extra={"poses_true": np.array(buf.true)}))
        out = PassWaterfall(self.ctx.vehicle, self.count, pass_id, wf)
        self.count += 1
        return out


# -- the message -------------------------------------------------------------------------
def _q(value: float, step: float, lo: int, hi: int) -> int:
    return int(np.clip(np.rint(value / step), lo, hi))


def _sigma_code(sigma: float) -> int:
    return int(np.clip(np.rint(np.log(max(sigma, SIGMA_MIN_M) / SIGMA_MIN_M) / np.log(SIGMA_RATIO)), 0, 255))


def _nav(p: LandmarkSet, vehicle_index: int) -> NavHeader:
    return NavHeader(LANDMARKS_WIRE_ID, vehicle_index, p.index, p.t_anchor_s, p.anchor_dr, p.anchor_cov)


def _quantised(p: LandmarkSet) -> bytes:
    """The landmarks' bytes (pass id, count, then ``ITEM_BYTES`` each)."""
    if len(p.xy) > 255:
        raise ValueError(f"{p.vehicle}'s landmark product {p.index} holds {len(p.xy)} landmarks; at most 255 fit")
    return _pack(p.pass_id, p.xy, p.cov, p.descriptor)


def _pack(pass_id: int, xys: np.ndarray, covs: np.ndarray, descriptors: np.ndarray) -> bytes:
    out = [_HEAD.pack(pass_id & 0xFFFF, len(xys))]
    for xy, cov, d in zip(xys, covs, descriptors):
        lim = 32767 * POS_STEP_M
        if np.any(np.abs(xy) > lim):
            raise ValueError(f"landmark at {xy} m from its anchor is beyond the message's ±{lim:.0f} m")
        sx, sy = np.sqrt(max(cov[0, 0], 0.0)), np.sqrt(max(cov[1, 1], 0.0))
        rho = cov[0, 1] / max(sx * sy, 1e-12)
        out.append(_ITEM.pack(_q(xy[0], POS_STEP_M, -32767, 32767), _q(xy[1], POS_STEP_M, -32767, 32767),
                              _sigma_code(sx), _sigma_code(sy), _q(rho, 1 / 127, -127, 127),
                              _q(d[0], SIZE_STEP_M, 0, 255), _q(d[1], HEIGHT_STEP_M, 0, 255),
                              _q(d[2] - INTENSITY_MIN_DB, INTENSITY_STEP_DB, 0, 255)))
    return b"".join(out)


def _unpack(payload: bytes) -> dict:
    if len(payload) < _HEAD.size:
        raise DecodeError("landmark message shorter than its count")
    pass_id, n = _HEAD.unpack_from(payload)
    if len(payload) != _HEAD.size + n * ITEM_BYTES:
        raise DecodeError(f"landmark message of {len(payload)} bytes does not hold {n} landmarks")
    rows = np.array([_ITEM.unpack_from(payload, _HEAD.size + k * ITEM_BYTES) for k in range(n)],
                    dtype=float).reshape(n, 8)
    sx = SIGMA_MIN_M * SIGMA_RATIO ** rows[:, 2]
    sy = SIGMA_MIN_M * SIGMA_RATIO ** rows[:, 3]
    rho = rows[:, 4] / 127.0
    cov = np.zeros((n, 2, 2))
    cov[:, 0, 0], cov[:, 1, 1] = sx ** 2, sy ** 2
    cov[:, 0, 1] = cov[:, 1, 0] = rho * sx * sy
    desc = np.column_stack([rows[:, 5] * SIZE_STEP_M, rows[:, 6] * HEIGHT_STEP_M,
                            INTENSITY_MIN_DB + rows[:, 7] * INTENSITY_STEP_DB]).reshape(n, 3)
    return {"pass_id": int(pass_id), "xy": rows[:, :2] * POS_STEP_M, "cov": cov, "descriptor": desc}


def encode_landmarks(p: LandmarkSet, ctx: MessageContext) -> bytes:
    """Navigation header + pass id and count + ``ITEM_BYTES`` per landmark: exactly what
    the modem sends."""
    nav = _nav(p, ctx.vehicle_index)
    return pack_nav(LANDMARKS_WIRE_ID, nav.vehicle_index, nav.index, nav.t_anchor_s, nav.anchor_dr,
                    nav.anchor_cov) + _quantised(p)


def decode_landmarks(message: bytes, ctx: MessageContext) -> Received:
    """The header and the landmarks; ``DecodeError`` on bad bytes."""
    nav, payload = unpack_nav(message)
    return Received(nav, payload, _unpack(payload))


def own_landmarks(p: LandmarkSet, vehicle_index: int) -> Received:
    """The server vehicle's own landmarks: exact values, no quantisation."""
    return Received(_nav(p, vehicle_index), None,
                    {"pass_id": p.pass_id, "xy": p.xy, "cov": p.cov, "descriptor": p.descriptor})


# -- the server ----------------------------------------------------------------------------
@dataclass
class HeldLandmark:
    """A landmark node the server holds: what association compares against."""

    id: int
    descriptor_sum: np.ndarray
    observations: int
    info: np.ndarray
    """Sum of its observations' information matrices (world frame)."""
    seen: set = field(default_factory=set)
    """``(vehicle, pass)`` of every observation (a pass never sees one object twice)."""
    first: tuple = ()
    """``(vehicle, product index, k)`` of the detection that made it."""

    @property
    def descriptor(self) -> np.ndarray:
        return self.descriptor_sum / self.observations


@dataclass(frozen=True)
class Link:
    """What the server did with one received landmark (``state("landmarks")["links"]``,
    keyed ``(vehicle, product index, k)``)."""

    landmarks: list[int]
    """The landmark nodes it observes (one new one, or every associated candidate)."""
    merged_with: list[tuple]
    """The first detection ``(vehicle, product index, k)`` of each associated landmark
    (empty when it made a new landmark)."""
    observations: list[int]
    """The robust observation ids of those associations (GNC weighs them)."""

    @property
    def ambiguous(self) -> bool:
        return len(self.merged_with) > 1


ASSOCIATION = AssociationConfig()
"""The server's association gates (docs/sidescan.md, "Association")."""
NAV_SIGMA_MIN_M, NAV_SIGMA_MAX_M = 1.0, 6.0
"""Navigation uncertainty allowed per axis when gating (m): the anchor's DR standard
deviation from its header, within these bounds."""


def _nav_cov(anchor_cov: np.ndarray) -> np.ndarray:
    s2 = float(np.clip(0.5 * (anchor_cov[0, 0] + anchor_cov[1, 1]), NAV_SIGMA_MIN_M ** 2, NAV_SIGMA_MAX_M ** 2))
    return np.eye(2) * s2


def ingest_landmarks(rx: Received, vehicle: str, view: IngestView) -> None:
    """An anchor node, each landmark associated (or new), its observation factors, an
    optimisation when anything was associated, and the store row."""
    nav, c = rx.nav, rx.content
    node = view.add_anchor(vehicle, "landmarks", nav.index, nav)
    if node is None:
        return
    state = view.state("landmarks")
    held: list[HeldLandmark] = state.setdefault("held", [])
    links: dict = state.setdefault("links", {})
    est = view.estimate(vehicle, "landmarks", nav.index)
    rot = se2.rot2(float(est[2]))
    label = view.node(vehicle, node)
    nav_cov = _nav_cov(np.asarray(nav.anchor_cov))
    scale = np.array([ASSOCIATION.size_sigma_m, ASSOCIATION.height_sigma_m, ASSOCIATION.intensity_sigma_db])
    seen_key = (vehicle, c["pass_id"])
    associated = 0
    for k, (xy, cov, desc) in enumerate(zip(c["xy"], c["cov"], c["descriptor"])):
        w = se2.transform_points(est, xy[None, :])[0]
        s_obs = rot @ cov @ rot.T + nav_cov
        matches = []
        for lm in held:
            if seen_key in lm.seen:
                continue
            d = w - view.landmark(lm.id)
            m2 = float(d @ np.linalg.solve(s_obs + np.linalg.inv(lm.info), d))
            if m2 > ASSOCIATION.gate_chi2:
                continue
            q = (desc - lm.descriptor) / scale
            if float(q @ q) <= ASSOCIATION.descriptor_chi2:
                matches.append(lm)
        if not matches:
            lm = HeldLandmark(view.add_landmark(w), np.array(desc, dtype=float), 0, np.zeros((2, 2)),
                              first=(vehicle, nav.index, k))
            held.append(lm)
            matches = [lm]
            inlier = True
        else:
            inlier = False
            associated += 1
        obs = []
        for lm in matches:
            obs.append(view.add_landmark_observation(label, lm.id, xy, cov, known_inlier=inlier))
            if not inlier:
                lm.descriptor_sum = lm.descriptor_sum + desc
            lm.observations += 1
            lm.info = lm.info + np.linalg.inv(rot @ cov @ rot.T)
            lm.seen.add(seen_key)
        links[(vehicle, nav.index, k)] = Link([m.id for m in matches], [] if inlier else [m.first for m in matches],
                                              [] if inlier else obs)
    state["associations"] = state.get("associations", 0) + associated
    if associated:
        view.optimize()
    pts = c["xy"]
    world = se2.transform_points(np.asarray(nav.anchor_dr), pts)
    view.put_product(StoredSubmap(
        mission=view.mission, vehicle=vehicle, idx=nav.index, product="landmarks", codec="landmarks",
        payload=rx.payload, grid=None, t_anchor_s=float(nav.t_anchor_s), anchor_dr=np.asarray(nav.anchor_dr),
        anchor_dr_cov=np.asarray(nav.anchor_cov), anchor=view.estimate(vehicle, "landmarks", nav.index),
        anchor_cov=np.asarray(nav.anchor_cov), content=rx.payload if rx.payload is not None else _pack(c["pass_id"], c["xy"], c["cov"], c["descriptor"]),
        footprint=(float(world[:, 0].min()), float(world[:, 0].max()), float(world[:, 1].min()),
                   float(world[:, 1].max()))))


def build_landmarks(ctx: BuildContext) -> LandmarksBuilder:
    """A landmark builder for one vehicle's side-scan pings."""
    return LandmarksBuilder(ctx)


def build_waterfalls(ctx: BuildContext) -> WaterfallBuilder:
    """A waterfall builder for one vehicle's side-scan pings."""
    return WaterfallBuilder(ctx)


LANDMARKS = PRODUCTS.register("landmarks")(ProductKind(
    name="landmarks", builder=build_landmarks, wire_id=LANDMARKS_WIRE_ID, encode=encode_landmarks,
    decode=decode_landmarks, own=own_landmarks, ingest=ingest_landmarks, node_offset=100_000, link_priority=1,
    metadata={"doc": "docs/sidescan.md"}))

WATERFALL = PRODUCTS.register("waterfall")(ProductKind(
    name="waterfall", builder=build_waterfalls, onboard_only=True, metadata={"doc": "docs/sidescan.md"}))

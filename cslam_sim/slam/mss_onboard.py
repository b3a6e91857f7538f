"""The ``mss_onboard`` product kind: SSF on each MSS vehicle, compact scans over the modem,
and a server that forms and registers scans across vehicles (docs/mss.md, "Two vehicles").

**On the vehicle** (:class:`OnboardSsfBuilder`). The vehicle's scan-lines go, a block (a
quarter scan) at a time, into its own on-board SSF: a private
:class:`~cslam_sim.slam.server.Server` over the vehicle alone, with the ``mss_scan``
kind's ``ssf`` method only (``methods_of(..., ("ssf",))``: scan-line nodes, scans formed
from the current estimates, registered, re-rendered, iSAM2) — the same code as the
single-vehicle runs. Every ``onboard_ssf.send_every_s`` it makes a
:class:`~cslam_sim.mapping.products.mss_onboard.CompactScan` of its latest complete scan,
placed with its current on-board estimates: that is the product that crosses the channel.

**On the server** (:func:`ingest_compact_scan`). A compact scan becomes an anchor node in
its vehicle's chain (odometry between consecutive scans from the vehicles' on-board
estimates, weighted with the DR model: the server does not know how much better the
on-board estimate is). Its image is formed again from the returns with the lines placed
between the first and last line's relative poses, and registered against up to
``CANDIDATES`` scans of **other** vehicles whose current estimates lie within
``RADIUS`` × the range (nearest first; a vehicle's own scans were registered on board
already), with the single-vehicle runs' registration, DR gates, acceptance threshold and
covariance floor. A registration whose peak passes is refined by point-to-line ICP on the
two scans' returns (:func:`refine_by_returns`: the 0.47 m image cells of setting C limit
the Fourier peak) and **accepted only when the refinement confirms it** (converges with
a small residual close to the Fourier result); it becomes a robust between factor of the
two anchors.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import cKDTree

from cslam_sim.core import se2
from cslam_sim.core.rng import RngStreams
from cslam_sim.core.truth import ProductTruth, TruthTable
from cslam_sim.mapping.products import (
    PRODUCTS,
    BuildContext,
    IngestView,
    MessageContext,
    ProductKind,
    Received,
)
from cslam_sim.mapping.products import mss_scan as lines_kind
from cslam_sim.mapping.products.mss_onboard import (
    KIND,
    NODE_OFFSET,
    WIRE_ID,
    CompactScan,
    compact_scan,
    decode_compact_scan,
    encode_compact_scan,
    own_compact_scan,
)
from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES
from cslam_sim.mapping.ssf import ScanGrid, form_scan
from cslam_sim.mapping.store import StoredSubmap
from cslam_sim.slam.config import ServerConfig
from cslam_sim.slam.fourier import FourierParams, register_scans
from cslam_sim.slam.mss_scan import (
    MIN_PEAK,
    ROTATION_GATE_RAD,
    TRANSLATION_GATE,
    factor_cov,
    methods_of,
)
from cslam_sim.slam.server import Server

ICP_MAX_PAIR_M = 1.0
"""Refinement: returns further apart than this are not paired (m) ..."""
ICP_MAX_RMS_M = 0.25
"""... the refined registration counts when its point-to-line RMS is below this (m) ..."""
ICP_MIN_MATCHED = 0.3
"""... and this share of the newer scan's returns is paired ..."""
ICP_MAX_MOVE_M = 1.0
"""... and it moved the Fourier registration by less than this (m) and ``ICP_MAX_TURN_RAD``."""
ICP_MAX_TURN_RAD = float(np.deg2rad(2.0))
CANDIDATES = 3
"""Scans of other vehicles tried per received scan (nearest first)."""
RADIUS = 0.5
"""Candidates: current reference estimates closer than this fraction of the range."""
SUMMARY = f"{KIND}:onboard"
"""Truth-table product name of a vehicle's on-board summary (scoring only)."""


class OnboardSsfBuilder:
    """One vehicle's MSS lines through its own SSF; a compact scan every ``send_every_s``."""

    def __init__(self, ctx: BuildContext) -> None:
        self.ctx = ctx
        self.cfg = ctx.sensor.onboard_ssf
        self._truth = TruthTable()  # the line blocks' truth, kept on the vehicle for scoring only
        self.blocks = lines_kind.ScanLinesBuilder(replace(ctx, truth=self._truth))
        self.server = None
        self.sent = 0
        self.last_sent_t: float | None = None
        self.last_scan = -1
        self.line_true: list[np.ndarray] = []
        self.line_t: list[float] = []
        self.line_cov: list[np.ndarray] = []
        self.cpu_s = 0.0
        self.wall_s = 0.0

    def add(self, t_s: float, dr_pose: np.ndarray, true_pose: np.ndarray, dr_cov: np.ndarray,
            measurement, dt_s: float) -> CompactScan | None:
        self.line_t.append(float(t_s))
        self.line_cov.append(np.array(dr_cov, dtype=float))
        block = self.blocks.add(t_s, dr_pose, true_pose, dr_cov, measurement, dt_s)
        return self._take(block) if block is not None else None

    def finish(self, final: bool = False) -> CompactScan | None:
        block = self.blocks.finish(final)
        out = self._take(block, send=False) if block is not None else None
        if final and self.server is not None:
            m = self._ssf()
            self.ctx.truth.record((self.ctx.vehicle, SUMMARY, 0), ProductTruth(
                anchor_true=self.line_true[0][0], extra={
                    "line_true": np.vstack(self.line_true), "line_dr": m.vehicles[self.ctx.vehicle].dr_array(),
                    "line_est": m.line_poses(self.ctx.vehicle), "cpu_s": self.cpu_s, "wall_s": self.wall_s,
                    "scans": len(m.vehicles[self.ctx.vehicle].formation.scans),
                    "lines_per_scan": m.vehicles[self.ctx.vehicle].formation.lines_per_scan,
                    "registrations": m.tried, "accepted": m.accepted, "sent": self.sent}))
        return out

    def _ssf(self):
        return methods_of(self.server, ("ssf",))["ssf"]

    def _take(self, block: lines_kind.ScanLines, send: bool = True) -> CompactScan | None:
        w0, c0 = time.perf_counter(), time.process_time()
        vehicle = self.ctx.vehicle
        self.line_true.append(self._truth[(vehicle, lines_kind.KIND, block.index)].extra["line_true"])
        if self.server is None:
            cfg = ServerConfig.model_validate({"frontend": {"kind": "none"}, "backend": {"kind": "isam2"}})
            self.server = Server(cfg, None, [vehicle], {vehicle: block.dr[0]}, {vehicle: float(block.t_s[0])},
                                 {vehicle: float(self.ctx.dr.noise_level)}, RngStreams(0), owner=f"{vehicle}/onboard",
                                 mission="onboard", codec_label=lines_kind.KIND)
            methods_of(self.server, ("ssf",))
            self.last_sent_t = float(block.t_s[0])
        self.server.receive_own(block, 0, float(block.t_s[-1]))
        out = None
        v = self._ssf().vehicles[vehicle]
        latest = max(v.formation.scans) if v.formation.scans else -1
        t = float(block.t_s[-1])
        if send and latest > self.last_scan and t - self.last_sent_t >= self.cfg.send_every_s - 1e-9:
            out = self._compact(v, latest)
            self.last_scan, self.last_sent_t = latest, t
        self.wall_s += time.perf_counter() - w0
        self.cpu_s += time.process_time() - c0
        return out

    def _compact(self, v, scan_id: int) -> CompactScan:
        f = v.formation
        scan = f.scans[scan_id]
        rows = np.arange(scan.lines.start, scan.lines.stop)
        ref = scan.ref_index
        poses = v.poses
        rel = se2.between(poses[ref][None, :], poses[rows])
        true = np.vstack(self.line_true)
        dr = v.dr_array()
        p = compact_scan(self.ctx.vehicle, self.sent, self.line_t[ref], poses[ref], self.line_cov[ref],
                         int(rows[0]), int(ref - rows[0]), np.asarray(f._gamma)[rows], np.stack(f._intensity[scan.lines.start:scan.lines.stop]),
                         f.bin_m, rel, self.cfg.peaks_per_line, self.cfg.min_intensity)
        self.ctx.truth.record((self.ctx.vehicle, KIND, self.sent), ProductTruth(
            anchor_true=true[ref], extra={"ref_dr": dr[ref], "line_true": true[rows], "ref_line": int(ref)}))
        self.sent += 1
        return p


def build_onboard(ctx: BuildContext) -> OnboardSsfBuilder:
    return OnboardSsfBuilder(ctx)


# -- the server ----------------------------------------------------------------------


@dataclass
class ServerScan:
    """A received compact scan as the server holds it."""

    vehicle: str
    index: int
    node: int
    image: np.ndarray
    scan: CompactScan
    """The scan as received."""
    returns: np.ndarray
    """(m, 2) its returns in its reference frame (the ICP's points and the run's figure)."""


@dataclass
class InterPair:
    """A registration of two vehicles' scans (``a`` the older)."""

    vehicle_a: str
    index_a: int
    vehicle_b: str
    index_b: int
    delta: np.ndarray
    peak: float
    accepted: bool
    lc_id: int | None
    t_s: float


def scan_image(s: CompactScan) -> tuple[np.ndarray, ScanGrid]:
    """The scan's Cartesian image from its returns, the lines placed between its first
    and last line's relative poses (``cslam_sim.mapping.ssf.form_scan``)."""
    grid = ScanGrid(half_width_m=s.bin_m * s.bins)
    fill = 2 * np.pi / s.n_lines if s.n_lines < 200 else 0.0
    return form_scan(s.gammas(), s.intensities(), s.bin_m, s.line_poses(), grid, beam_fill_rad=fill), grid


def refine_by_returns(dst_xy: np.ndarray, src_xy: np.ndarray, delta: np.ndarray, iterations: int = 20
                      ) -> tuple[np.ndarray, float, float] | None:
    """Point-to-line ICP of the newer scan's returns ``src_xy`` (its frame) onto the older
    scan's ``dst_xy`` (its frame) from the Fourier registration ``delta`` (the newer
    scan's reference seen from the older's): the refined ``delta``, the RMS of the
    point-to-line residuals and the share of returns paired; ``None`` when too few pair.
    Each older return's line is the principal axis of its 6 nearest returns (walls and
    pillar faces are locally straight); pairs beyond ``ICP_MAX_PAIR_M`` or 2.5 times the
    median pair distance are dropped."""
    if len(dst_xy) < 10 or len(src_xy) < 10:
        return None
    tree = cKDTree(dst_xy)
    _, nb = tree.query(dst_xy, k=min(6, len(dst_xy)))
    centred = dst_xy[nb] - dst_xy[nb].mean(axis=1, keepdims=True)
    _, vecs = np.linalg.eigh(np.einsum("nki,nkj->nij", centred, centred))
    normals = vecs[:, :, 0]
    pose = np.asarray(delta, dtype=float).copy()
    rms, frac = np.inf, 0.0
    for _ in range(iterations):
        moved = se2.transform_points(pose, src_xy)
        dist, idx = tree.query(moved, distance_upper_bound=ICP_MAX_PAIR_M)
        ok = np.isfinite(dist)
        if ok.sum() < 10:
            return None
        ok &= dist <= 2.5 * float(np.median(dist[ok]))
        p, q, n = moved[ok], dst_xy[idx[ok]], normals[idx[ok]]
        r = np.einsum("ij,ij->i", n, p - q)
        rms, frac = float(np.sqrt(np.mean(r * r))), float(ok.mean())
        c = p.mean(axis=0)
        arm = p - c
        jac = np.column_stack([n[:, 0], n[:, 1], -n[:, 0] * arm[:, 1] + n[:, 1] * arm[:, 0]])
        step = -np.linalg.solve(jac.T @ jac + 1e-9 * np.eye(3), jac.T @ r)
        t = se2.rot2(step[2]) @ (pose[:2] - c) + c + step[:2]
        pose = np.array([t[0], t[1], float(se2.wrap_angle(pose[2] + step[2]))])
        if np.hypot(step[0], step[1]) + abs(step[2]) * 10.0 < 1e-3:
            break
    return pose, rms, frac


def confirmed(dst_xy: np.ndarray, src_xy: np.ndarray, delta: np.ndarray) -> np.ndarray | None:
    """The Fourier registration ``delta`` refined by :func:`refine_by_returns`, or ``None``
    when the refinement does not confirm it (too few pairs, a large residual, or a
    refined pose beyond ``ICP_MAX_MOVE_M`` / ``ICP_MAX_TURN_RAD`` of ``delta``)."""
    fine = refine_by_returns(dst_xy, src_xy, delta)
    if fine is None or fine[1] > ICP_MAX_RMS_M or fine[2] < ICP_MIN_MATCHED:
        return None
    move = fine[0] - delta
    if np.hypot(move[0], move[1]) >= ICP_MAX_MOVE_M or abs(float(se2.wrap_angle(move[2]))) >= ICP_MAX_TURN_RAD:
        return None
    return fine[0]


def ingest_compact_scan(rx: Received, vehicle: str, view: IngestView) -> None:
    """Anchor node, image, registrations against the other vehicles' scans, optimisation."""
    s: CompactScan = rx.content
    state = view.state(KIND)
    node = view.add_anchor(vehicle, KIND, s.index, rx.nav)
    if node is None:
        return
    w0, c0 = time.perf_counter(), time.process_time()
    image, grid = scan_image(s)
    scans: dict[tuple[str, int], ServerScan] = state.setdefault("scans", {})
    pairs: list[InterPair] = state.setdefault("pairs", [])
    new = scans[(vehicle, s.index)] = ServerScan(vehicle, s.index, node, image, s, s.returns_xy())
    est_b = view.estimate(vehicle, KIND, s.index)
    near = []
    for (va, ia), old in scans.items():
        if va == vehicle:
            continue
        est_a = view.estimate(va, KIND, ia)
        d = float(np.hypot(*(est_a[:2] - est_b[:2])))
        if d < RADIUS * grid.half_width_m:
            near.append((d, va, ia, est_a))
    near.sort(key=lambda n: n[:3])
    params = FourierParams(rotation_gate_rad=ROTATION_GATE_RAD, translation_gate_m=TRANSLATION_GATE * grid.half_width_m)
    accepted = 0
    for _, va, ia, est_a in near[:CANDIDATES]:
        old = scans[(va, ia)]
        prior = se2.between(est_a, est_b)
        try:
            reg = register_scans(old.image, new.image, grid.cell_m, params, prior_yaw_rad=float(prior[2]),
                                 prior_xy_m=prior[:2])
        except ValueError:  # the gate left the image
            continue
        delta = np.asarray(reg.delta, dtype=float)
        # the returns' ICP must confirm the Fourier peak, or the pair is refused
        fine = confirmed(old.returns, new.returns, delta) if reg.peak >= MIN_PEAK else None
        lc = None
        if fine is not None:
            delta = fine
            lc = view.add_between(view.node(va, old.node), view.node(vehicle, node), delta,
                                  factor_cov(reg, grid.cell_m), known_inlier=False)
            accepted += 1
        pairs.append(InterPair(va, ia, vehicle, s.index, delta, float(reg.peak), fine is not None, lc,
                               float(view.t_s)))
    if accepted:
        view.optimize()
    state["cpu_s"] = state.get("cpu_s", 0.0) + time.process_time() - c0
    state["wall_s"] = state.get("wall_s", 0.0) + time.perf_counter() - w0
    r = s.bin_m * s.bins
    xy = rx.nav.anchor_dr[:2]
    content = rx.payload if rx.payload is not None else encode_compact_scan(s, MessageContext(None, None))[NAV_HEADER_BYTES:]
    view.put_product(StoredSubmap(
        mission=view.mission, vehicle=vehicle, idx=s.index, product=KIND, codec=KIND, payload=rx.payload, grid=None,
        t_anchor_s=s.t_ref_s, anchor_dr=rx.nav.anchor_dr, anchor_dr_cov=rx.nav.anchor_cov,
        anchor=view.estimate(vehicle, KIND, s.index), anchor_cov=rx.nav.anchor_cov, content=content,
        footprint=(float(xy[0] - r), float(xy[0] + r), float(xy[1] - r), float(xy[1] + r))))


MSS_ONBOARD = PRODUCTS.register(KIND)(ProductKind(
    name=KIND, builder=build_onboard, wire_id=WIRE_ID, encode=encode_compact_scan, decode=decode_compact_scan,
    own=own_compact_scan, ingest=ingest_compact_scan, node_offset=NODE_OFFSET, metadata={"doc": "docs/mss.md"}))

"""The ``mss_scan`` product kind on the server: MSS scan-lines as pose-graph nodes, scans
formed from them, registered and re-rendered — three methods on the same lines (MSS paper
sections II–IV, Algorithm 2, Fig. 5; docs/mss.md, "Three methods").

Every block of scan-lines (``cslam_sim.mapping.products.mss_scan``: a quarter scan) is
ingested by three methods, each in its own graph:

- ``dr``: no registration; its line poses are the navigation's, its scans formed from them.
- ``sota``: each scan formed *once*, from navigation (the lines' DR poses relative to the
  scan's reference line), registered, and the graph optimised.
- ``ssf``: synthetic scan formation: a scan is formed from the lines' *current* estimates,
  and re-rendered after an optimisation when one of its lines moved, in the scan's
  frame, by more than a quarter of a range bin (:class:`cslam_sim.mapping.ssf.ScanFormation`);
  a re-rendered scan is registered again and its constraint *replaces* the old one in
  the back-end (iSAM2 swaps the factor, it never holds two).

``ssf`` works in the server's own graph (so the run's estimated trajectory is SSF's),
``sota`` in a sibling server's graph of the same back-end (``IngestView.sibling``). Both
have the same graph structure — the block's anchor in its vehicle's chain (odometry from
the previous block), every line a scan-line node, the first tied to the anchor, all of a
vehicle's lines one chain of DR between factors (across blocks too, when no block was
lost: without that link a scan rendered from the estimates could tear at every block
boundary) — and share everything else: the registration (:func:`cslam_sim.slam.fourier.register_scans`
with the DR gates), its acceptance threshold, the candidate selection and the back-end.
Only how a scan's image is formed differs.

**Candidates.** When a block completes a scan ``b``: the scan one rotation earlier
(``b − k/hop``: no line in common, a local registration every quarter scan) and up to
``GLOBAL_PER_SCAN`` older scans whose reference estimates lie within
``GLOBAL_RADIUS`` × the range (nearest first): proximity-based global registrations. A
registration is accepted when its phase-correlation peak reaches ``MIN_PEAK``; it becomes
a robust between factor from scan a's reference line to scan b's.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from cslam_sim.core import se2
from cslam_sim.mapping.products import PRODUCTS, IngestView, ProductKind, Received
from cslam_sim.mapping.products.mss_scan import (
    KIND,
    NODE_OFFSET,
    WIRE_ID,
    ScanLines,
    block_lines,
    build_scan_lines,
    decode_scan_lines,
    encode_scan_lines,
    own_scan_lines,
)
from cslam_sim.mapping.ssf import ScanFormation, ScanGrid
from cslam_sim.mapping.store import StoredSubmap
from cslam_sim.slam.fourier import FourierParams, Registration, register_scans

METHODS = ("dr", "sota", "ssf")
"""The three methods, in the order they are reported."""
ROTATION_GATE_RAD = float(np.deg2rad(10.0))
"""DR gate on a registration's rotation (around the current relative estimate)."""
TRANSLATION_GATE = 0.15
"""DR gate on its translation, as a fraction of the sonar's range (0.45 m at 3 m)."""
MIN_PEAK = 0.12
"""Smallest normalised phase-correlation peak of an accepted registration."""
LOCAL_SCANS = 1
"""Local candidates: this many scans of the previous rotation, newest first (1: the scan one
rotation earlier only; up to a rotation's scans share no line with the new one). The
alternatives measured are in results/mss/variants.md."""
GLOBAL_RADIUS = 0.5
"""Global candidates: reference estimates closer than this fraction of the range."""
GLOBAL_PER_SCAN = 2
"""Global candidates tried per new scan (nearest first)."""
GLOBAL_MIN_GAP = 2
"""Global candidates are at least this many rotations older than the new scan."""
YAW_SIGMA_MIN_RAD = float(np.deg2rad(2.0))
"""Floor of a registration's rotation standard deviation in the graph (rad): scans smeared
by DR register with rotation errors of 2-3° (the DR heading itself drifts by hundredths of
a degree per scan) while the angular peak stays narrow."""
XY_SIGMA_MIN_CELLS = 1.0
"""Floor of its translation standard deviation, in image cells (4.7 cm at setting A): the
peak's shape does not see the smear (docs/mss.md, "Fourier registration")."""
COV_SCALE = 1.0
"""Factor on the registration's peak covariance in the graph."""
EXTRA_XY_VAR_M2 = 0.0
"""Translation variance added to every registration factor (m²): 0 here; a variant of
results/mss/variants.md adds the DR smear a scan is expected to hold."""
REREGISTER_PER_BLOCK = 4
"""SSF: most pairs of re-rendered scans registered again per block (longest-standing first)."""
ANCHOR_LINK_COV = np.diag([1e-6, 1e-6, 1e-8])
"""A block's anchor node and its first line node are one pose."""
YAW_NOISE_DEG2 = 0.1
"""The DR model's yaw noise per unit noise level (deg² per second)."""


class _Line(NamedTuple):
    gamma_rad: float
    intensity: np.ndarray
    bin_m: float


def line_between_cov(dt_s: float, noise_level: float) -> np.ndarray:
    """Covariance of the DR motion between two lines ``dt_s`` apart (body frame): the DR
    model's ``Q·dt`` (docs/dr.md), which at a line's few centimetres of travel needs no
    heading coupling."""
    dt = max(float(dt_s), 1e-3)
    q = max(float(noise_level), 1e-9) * dt
    return np.diag([q, q, q * YAW_NOISE_DEG2 * np.deg2rad(1.0) ** 2])


@dataclass
class PairRecord:
    """A registration of two scans and the factor it became."""

    vehicle_a: str
    scan_a: int
    vehicle_b: str
    scan_b: int
    lc_id: int | None
    versions: tuple[int, int]
    """The scans' versions (rounds) it was registered with."""
    delta: np.ndarray | None
    peak: float
    kind: str
    """``local`` or ``global``."""
    t_s: float
    registrations: int = 1
    """How often the pair was registered (re-rendered scans are registered again)."""


@dataclass
class VehicleLines:
    """One vehicle's lines as one method holds them."""

    formation: ScanFormation
    labels: list[Any] = field(default_factory=list)
    """Scan-line node of each received line (none for ``dr``)."""
    dr: list[np.ndarray] = field(default_factory=list)
    blocks: list[tuple[int, int]] = field(default_factory=list)
    """(block index, first row) of each received block."""
    poses: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """Current estimate of each line (row = received line)."""
    dr_poses: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    """The lines' DR poses as one array (row = received line)."""
    next_line: int = 0
    """Number of the line after the last one received."""
    last_t_s: float = 0.0
    """Time of the last line received."""

    def dr_array(self) -> np.ndarray:
        return self.dr_poses.copy()


@dataclass
class Method:
    """One method's memory: its graph (through a view), its scans and registrations."""

    name: str
    view: IngestView | None
    """The server (or sibling) whose graph it works in; ``None`` for ``dr``."""
    rerender: bool
    form_from_navigation: bool
    vehicles: dict[str, VehicleLines] = field(default_factory=dict)
    pairs: dict[tuple[str, int, str, int], PairRecord] = field(default_factory=dict)
    tried: int = 0
    accepted: int = 0
    replaced: int = 0
    rerendered: int = 0
    wall_s: float = 0.0
    """Wall seconds it spent on its blocks (and its re-rendering)."""
    cpu_s: float = 0.0
    """Process CPU seconds of the same (not inflated by other processes on the machine)."""
    _busy: bool = False

    # -- lines ----------------------------------------------------------------------
    def add_block(self, rx: Received, vehicle: str, t_s: float) -> None:
        w0, c0 = time.perf_counter(), time.process_time()
        self._busy = True
        try:
            self._add_block(rx, vehicle, t_s)
        finally:
            self._busy = False
            self.wall_s += time.perf_counter() - w0
            self.cpu_s += time.process_time() - c0

    def _add_block(self, rx: Received, vehicle: str, t_s: float) -> None:
        b: ScanLines = rx.content
        v = self.vehicles.get(vehicle)
        if v is None:
            hop = block_lines(b.lines_per_scan)
            grid = ScanGrid(half_width_m=b.bin_m * b.intensity.shape[1])
            fill = 2 * np.pi / b.lines_per_scan if b.lines_per_scan < 200 else 0.0
            v = self.vehicles[vehicle] = VehicleLines(ScanFormation(grid, b.bin_m, b.lines_per_scan, hop,
                                                                    beam_fill_rad=fill))
        if any(idx == b.index for idx, _ in v.blocks):
            return  # a duplicate (a broadcast echo)
        rel = se2.between(b.dr[0][None, :], b.dr)
        initial = rel
        if self.view is not None:
            view = self.view
            node = view.add_anchor(vehicle, KIND, b.index, rx.nav)
            if node is None:
                return
            follows = bool(v.labels) and v.next_line == b.first_line
            if follows:  # the chain goes on from the vehicle's last line
                initial = se2.compose(v.poses[-1][None, :], se2.between(v.dr[-1][None, :], b.dr))
            else:
                initial = se2.compose(view.estimate(vehicle, KIND, b.index)[None, :], rel)
            prev = view.node(vehicle, node)
            for j in range(b.n_lines):
                label = view.add_scanline(vehicle, b.first_line + j, initial[j])
                if j == 0:
                    view.add_between(prev, label, np.zeros(3), ANCHOR_LINK_COV)
                    if follows:
                        view.add_between(v.labels[-1], label, se2.between(v.dr[-1], b.dr[0]),
                                         line_between_cov(b.t_s[0] - v.last_t_s, b.noise_level))
                else:
                    view.add_between(prev, label, se2.between(b.dr[j - 1], b.dr[j]),
                                     line_between_cov(b.t_s[j] - b.t_s[j - 1], b.noise_level))
                v.labels.append(label)
                prev = label
        else:
            initial = b.dr
        v.blocks.append((b.index, len(v.dr)))
        v.next_line, v.last_t_s = b.first_line + b.n_lines, float(b.t_s[-1])
        v.dr.extend(np.asarray(b.dr, dtype=float))
        v.dr_poses = np.vstack([v.dr_poses, np.asarray(b.dr, dtype=float).reshape(-1, 3)])
        v.poses = np.vstack([v.poses, initial])
        v.formation.add_lines([_Line(float(g), i, b.bin_m) for g, i in zip(b.gamma_rad, b.intensity)])
        new = v.formation.form_new(v.dr_poses if self.form_from_navigation else v.poses)
        if self.view is None:
            return
        if self.rerender:
            self._register_again(t_s)
        for scan_id in new:
            self._register_new(vehicle, scan_id, t_s)
        self.view.optimize()
        self.refresh()

    def refresh(self) -> None:
        """Current estimates of every line from the method's graph."""
        if self.view is None:
            return
        for v in self.vehicles.values():
            v.poses = self.view.poses(v.labels)

    def after_optimize(self) -> None:
        """SSF: re-render the scans whose lines moved (Fig. 5)."""
        w0, c0 = time.perf_counter(), time.process_time()
        self.refresh()
        for v in self.vehicles.values():
            self.rerendered += len(v.formation.rerender(v.poses))
        if not self._busy:
            self.wall_s += time.perf_counter() - w0
            self.cpu_s += time.process_time() - c0

    # -- registration (shared by sota and ssf) ----------------------------------------
    def _candidates(self, vehicle: str, scan_id: int) -> list[tuple[str, int, str]]:
        v = self.vehicles[vehicle]
        f = v.formation
        per_rotation = max(f.lines_per_scan // f.hop, 1)
        out = []
        previous = [scan_id - per_rotation - j for j in range(min(LOCAL_SCANS, per_rotation))]
        out += [(vehicle, sid, "local") for sid in previous if sid in f.scans]
        ref = v.poses[f.scans[scan_id].ref_index]
        radius = GLOBAL_RADIUS * f.grid.half_width_m
        near = []
        for other, ov in self.vehicles.items():
            ids = [sid for sid in ov.formation.scans
                   if not (other == vehicle and sid > scan_id - GLOBAL_MIN_GAP * per_rotation)
                   and not (other == vehicle and sid in previous)]
            if not ids:
                continue
            refs = ov.poses[[ov.formation.scans[sid].ref_index for sid in ids]][:, :2] - ref[:2]
            dist = np.hypot(refs[:, 0], refs[:, 1])  # each scan's reference from the new one's
            near += [(float(d), other, sid) for d, sid in zip(dist, ids, strict=True) if d < radius]
        near.sort()
        out += [(other, sid, "global") for _, other, sid in near[:GLOBAL_PER_SCAN]]
        return out

    def _register(self, va: str, a: int, vb: str, b: int) -> tuple[Registration, Any, Any]:
        fa, fb = self.vehicles[va], self.vehicles[vb]
        sa, sb = fa.formation.scans[a], fb.formation.scans[b]
        prior = se2.between(fa.poses[sa.ref_index], fb.poses[sb.ref_index])
        params = FourierParams(rotation_gate_rad=ROTATION_GATE_RAD,
                               translation_gate_m=TRANSLATION_GATE * fa.formation.grid.half_width_m)
        reg = register_scans(sa.image, sb.image, fa.formation.grid.cell_m, params,
                             prior_yaw_rad=float(prior[2]), prior_xy_m=prior[:2])
        return reg, fa.labels[sa.ref_index], fb.labels[sb.ref_index]

    def _cov(self, reg: Registration) -> np.ndarray:
        return factor_cov(reg, next(iter(self.vehicles.values())).formation.grid.cell_m)

    def _register_new(self, vehicle: str, scan_id: int, t_s: float) -> None:
        assert self.view is not None
        for other, sid, kind in self._candidates(vehicle, scan_id):
            try:
                reg, la, lb = self._register(other, sid, vehicle, scan_id)
            except ValueError:  # the gate left the image
                continue
            self.tried += 1
            ok = reg.peak >= MIN_PEAK
            lc = None
            if ok:
                self.accepted += 1
                lc = self.view.add_between(la, lb, reg.delta, self._cov(reg), known_inlier=False)
            versions = (self.vehicles[other].formation.scans[sid].version,
                        self.vehicles[vehicle].formation.scans[scan_id].version)
            self.pairs[(other, sid, vehicle, scan_id)] = PairRecord(
                other, sid, vehicle, scan_id, lc, versions, reg.delta if ok else None, reg.peak, kind, t_s)

    def _register_again(self, t_s: float) -> None:
        """Pairs whose scans were re-rendered since they were registered: registered again,
        the new constraint replacing the old (or, for a pair refused before, added)."""
        assert self.view is not None
        due = []
        for key, p in self.pairs.items():
            va, a, vb, b = key
            versions = (self.vehicles[va].formation.scans[a].version, self.vehicles[vb].formation.scans[b].version)
            if versions != p.versions:
                due.append((p.t_s, key, versions))
        due.sort(key=lambda d: d[0])  # the longest-standing registrations first
        for _, key, versions in due[:REREGISTER_PER_BLOCK]:
            va, a, vb, b = key
            p = self.pairs[key]
            try:
                reg, la, lb = self._register(va, a, vb, b)
            except ValueError:
                continue
            self.tried += 1
            p.versions, p.registrations, p.t_s = versions, p.registrations + 1, t_s
            if reg.peak < MIN_PEAK:
                continue  # keep the constraint it has (if any)
            if p.lc_id is None:
                self.accepted += 1
                p.lc_id = self.view.add_between(la, lb, reg.delta, self._cov(reg), known_inlier=False)
            else:
                self.replaced += 1
                self.view.add_between(la, lb, reg.delta, self._cov(reg), known_inlier=False, replaces=p.lc_id)
            p.delta, p.peak = reg.delta, reg.peak

    # -- results ----------------------------------------------------------------------
    def line_poses(self, vehicle: str) -> np.ndarray:
        """Final estimate of each received line of ``vehicle`` (DR for ``dr``)."""
        v = self.vehicles[vehicle]
        if self.view is None:
            return v.dr_array()
        return self.view.poses(v.labels)


def factor_cov(reg: Registration, cell_m: float) -> np.ndarray:
    """A registration's covariance as a factor: the peak's, its rotation no tighter than
    ``YAW_SIGMA_MIN_RAD`` and its translation no tighter than ``XY_SIGMA_MIN_CELLS`` image
    cells of ``cell_m``."""
    cov = COV_SCALE * np.array(reg.cov, dtype=float)
    cov[:2, :2] += np.eye(2) * max((XY_SIGMA_MIN_CELLS * cell_m) ** 2 - float(np.min(np.linalg.eigvalsh(cov[:2, :2]))), 0.0)
    cov[2, 2] = max(cov[2, 2], YAW_SIGMA_MIN_RAD**2)
    if EXTRA_XY_VAR_M2:
        cov[:2, :2] += np.eye(2) * EXTRA_XY_VAR_M2
    return cov


def methods_of(view: IngestView, names: tuple[str, ...] = METHODS) -> dict[str, Method]:
    """The methods' memory on a server (made at its first block): all three by default;
    a vehicle running SSF on board asks for ``("ssf",)`` alone before its first block."""
    state = view.state(KIND)
    if "methods" not in state:
        unknown = set(names) - set(METHODS)
        if unknown:
            raise ValueError(f"unknown MSS methods {sorted(unknown)} (known: {', '.join(METHODS)})")
        make = {
            "dr": lambda: Method("dr", None, rerender=False, form_from_navigation=True),
            "sota": lambda: Method("sota", view.sibling("sota"), rerender=False, form_from_navigation=True),
            "ssf": lambda: Method("ssf", view, rerender=True, form_from_navigation=False),
        }
        state["methods"] = {name: make[name]() for name in METHODS if name in names}
    return state["methods"]


def ingest_scan_lines(rx: Received, vehicle: str, view: IngestView) -> None:
    """Every method takes the block (its nodes, scans, registrations and optimisation);
    the block is stored with its payload."""
    b: ScanLines = rx.content
    methods = methods_of(view)
    if (vehicle, b.index) in view.state(KIND).setdefault("seen", set()):
        return
    view.state(KIND)["seen"].add((vehicle, b.index))
    for method in methods.values():
        method.add_block(rx, vehicle, float(view.t_s))
    xy = b.dr[:, :2]
    r = b.bin_m * b.intensity.shape[1]
    view.put_product(StoredSubmap(
        mission=view.mission, vehicle=vehicle, idx=b.index, product=KIND, codec=KIND,
        payload=rx.payload, grid=None, t_anchor_s=float(b.t_s[0]), anchor_dr=rx.nav.anchor_dr,
        anchor_dr_cov=rx.nav.anchor_cov, anchor=view.estimate(vehicle, KIND, b.index),
        anchor_cov=rx.nav.anchor_cov,
        content=np.column_stack([b.t_s, b.dr, b.gamma_rad]).astype("<f4").tobytes(),
        footprint=(float(xy[:, 0].min() - r), float(xy[:, 0].max() + r), float(xy[:, 1].min() - r),
                   float(xy[:, 1].max() + r))))


def rerender_scans(view: IngestView) -> None:
    """After an optimisation of the server's graph: SSF re-renders its stale scans."""
    methods = view.state(KIND).get("methods")
    if methods is not None and "ssf" in methods:
        methods["ssf"].after_optimize()


MSS_SCAN = PRODUCTS.register(KIND)(ProductKind(
    name=KIND, builder=build_scan_lines, wire_id=WIRE_ID, encode=encode_scan_lines, decode=decode_scan_lines,
    own=own_scan_lines, ingest=ingest_scan_lines, after_optimize=rerender_scans, node_offset=NODE_OFFSET,
    metadata={"doc": "docs/mss.md"}))

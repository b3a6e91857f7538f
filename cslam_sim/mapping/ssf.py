"""Synthetic scan formation (SSF): MSS scan-lines projected into scans with their pose
estimates, and re-rendered when those estimates move (MSS paper section II, Algorithm 2,
Figs. 2 and 5).

A scan ``sc(t)`` is ``k`` consecutive scan-lines ``sl(t) … sl(t+k-1)``; scans start every
``hop`` lines (``hop < k``: consecutive scans overlap; the paper forms a scan per full
rotation and tries local loop closures every quarter of one). Each scan is drawn in the
frame of its *reference pose*, the pose estimate of one of its lines (``reference``:
``middle`` by default, like a submap's anchor; ``first`` is Algorithm 2's ``p(t)``,
``last`` the pose at which the scan is complete): line ``j`` with pose ``p_j`` and beam
angle ``gamma_j`` puts sample ``i`` (range ``(i + 0.5)·Δd``) at
``p_ref⁻¹ ⊕ p_j ⊕ (r cos gamma_j, r sin gamma_j)`` — Algorithm 2 with each line's own
position, which its pseudo-code leaves out. The Cartesian image is
``size_px × size_px`` (128, the FS2D grid the paper uses, section IV) centred on the
reference pose, x to the right (columns), y up (rows), ``2·half_width_m`` wide. Samples are
splatted bilinearly and each pixel holds the weighted mean of the samples that reached it
(the paper writes the last one; the mean is order-independent). ``beam_fill_rad`` > 0
draws each line as a fan of rays over that angle (e.g. the step between lines), which
fills the gaps between sparse lines at long range; 0 is Algorithm 2's single ray. The
polar image ``I[gamma][d]`` of a scan (for a sensor at rest) is :func:`polar_image`.

Re-rendering (Fig. 5): with new pose estimates of the lines (after the back-end moved
them), a scan must be formed again when one of its lines moved, *in the scan's own
frame*, by more than a quarter of a range bin at any of its samples
(:func:`line_displacement_m`; a rigid move of the whole scan changes nothing in its
image). :meth:`ScanFormation.rerender` re-renders exactly those scans. See docs/mss.md.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np

from cslam_sim.core import se2

Reference = Literal["first", "middle", "last"]


class ScanLineLike(Protocol):
    """What a scan-line must offer (``cslam_sim.sensors.mss.MssLine`` does)."""

    gamma_rad: float
    intensity: np.ndarray
    bin_m: float


@dataclass(frozen=True)
class ScanGrid:
    """The Cartesian scan image: ``size_px`` square pixels over ``±half_width_m``."""

    half_width_m: float
    """Half the image width (m); the sonar's maximum range covers the whole disc."""
    size_px: int = 128

    @property
    def cell_m(self) -> float:
        """Pixel size (m)."""
        return 2.0 * self.half_width_m / self.size_px

    def to_pixel(self, x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fractional (column, row) of points in the reference frame (pixel centres at
        integers; the reference pose sits between the four central pixels)."""
        c = 0.5 * self.size_px - 0.5
        return x_m / self.cell_m + c, y_m / self.cell_m + c


@dataclass(frozen=True, eq=False)  # identity equality: holds arrays
class Scan:
    """One formed scan ``sc(t) ⇌ p(t)`` (a round of :class:`ScanFormation`)."""

    scan_id: int
    lines: range
    """Indices of the scan-lines it is formed from."""
    ref_index: int
    """The line whose pose is the scan's reference pose (its node in the pose graph)."""
    ref_pose: np.ndarray
    """The reference pose estimate [x, y, yaw] it was rendered with (world)."""
    rel_poses: np.ndarray
    """(k, 3) its lines' poses in the reference frame, as rendered."""
    image: np.ndarray
    """(size_px, size_px) float32 mean intensities; rows are y, columns x."""
    version: int = 0
    """How often it has been rendered before (0: first formation, from navigation)."""


def scan_windows(n_lines: int, lines_per_scan: int, hop: int) -> list[range]:
    """The complete scans among ``n_lines`` lines: ``[s, s + k)`` for ``s = 0, hop, …``."""
    if lines_per_scan < 1 or hop < 1:
        raise ValueError("lines_per_scan and hop must be >= 1")
    return [range(s, s + lines_per_scan) for s in range(0, n_lines - lines_per_scan + 1, hop)]


def reference_index(lines: range, reference: Reference = "middle") -> int:
    """The line of ``lines`` whose pose is the scan's reference pose."""
    if reference == "first":
        return lines.start
    if reference == "last":
        return lines.stop - 1
    return lines.start + len(lines) // 2


def form_scan(gamma_rad: np.ndarray, intensity: np.ndarray, bin_m: float, rel_poses: np.ndarray,
              grid: ScanGrid, beam_fill_rad: float = 0.0) -> np.ndarray:
    """Algorithm 2: the image of lines with beam angles ``gamma_rad`` (k,), intensities
    (k, bins) and poses ``rel_poses`` (k, 3) in the reference frame. Returns a
    (size_px, size_px) float32 image of weighted mean intensities (0 where no sample)."""
    gamma = np.asarray(gamma_rad, dtype=float).reshape(-1)
    inten = np.asarray(intensity, dtype=float).reshape(len(gamma), -1)
    rel = np.asarray(rel_poses, dtype=float).reshape(len(gamma), 3)
    n, bins = grid.size_px, inten.shape[1]
    n_sub = 1 if beam_fill_rad <= 0 else max(int(np.ceil(beam_fill_rad * bins * bin_m / grid.cell_m)), 1)
    offsets = (np.arange(n_sub) + 0.5) / n_sub * beam_fill_rad - 0.5 * beam_fill_rad
    r = (np.arange(bins) + 0.5) * bin_m
    phi = (rel[:, 2] + gamma)[:, None] + offsets[None, :]  # (k, n_sub)
    x = rel[:, 0, None, None] + r[None, None, :] * np.cos(phi)[:, :, None]
    y = rel[:, 1, None, None] + r[None, None, :] * np.sin(phi)[:, :, None]
    val = np.broadcast_to(inten[:, None, :], x.shape)
    u, v = grid.to_pixel(x.ravel(), y.ravel())
    val = val.ravel()
    num = np.zeros(n * n)
    den = np.zeros(n * n)
    u0, v0 = np.floor(u), np.floor(v)  # integral floats: exact
    fu, fv = u - u0, v - v0
    gu, gv = 1 - fu, 1 - fv
    inside_u = ((u0 >= 0) & (u0 < n), (u0 >= -1) & (u0 < n - 1))  # column u0 + du in the image
    inside_v = ((v0 >= 0) & (v0 < n), (v0 >= -1) & (v0 < n - 1))
    base = (v0 * n + u0).astype(np.int64)
    for du, dv, w in ((0, 0, gu * gv), (1, 0, fu * gv), (0, 1, gu * fv), (1, 1, fu * fv)):
        # samples off the image or of no weight go to one more bin, dropped: the image's
        # bins sum the same samples in the same order as if those were left out
        flat = np.where(inside_u[du] & inside_v[dv] & (w > 0), base + (dv * n + du), n * n)
        num += np.bincount(flat, weights=w * val, minlength=n * n + 1)[:-1]
        den += np.bincount(flat, weights=w, minlength=n * n + 1)[:-1]
    img = np.divide(num, den, out=np.zeros_like(num), where=den > 1e-12)
    return img.reshape(n, n).astype(np.float32)


def polar_image(gamma_rad: np.ndarray, intensity: np.ndarray, n_angles: int) -> np.ndarray:
    """The polar image ``I[gamma][d]`` of lines from a sensor at rest: row ``a`` holds the
    mean of the lines whose beam angle falls in ``[-pi, pi)``'s ``a``-th of ``n_angles``
    sectors (0 where none), columns are the range bins."""
    gamma = np.asarray(gamma_rad, dtype=float).reshape(-1)
    inten = np.asarray(intensity, dtype=float).reshape(len(gamma), -1)
    row = np.floor((se2.wrap_angle(gamma) + np.pi) / (2 * np.pi) * n_angles).astype(np.int64) % n_angles
    out = np.zeros((n_angles, inten.shape[1]))
    count = np.bincount(row, minlength=n_angles).astype(float)
    np.add.at(out, row, inten)
    return np.divide(out, count[:, None], out=out, where=count[:, None] > 0).astype(np.float32)


def image_entropy(image: np.ndarray) -> float:
    """Shannon entropy (nats) of an image's power ``I²`` taken as a distribution, the
    focus measure of minimum-entropy autofocus in synthetic-aperture imaging: lower is
    more focused (a blurred scan spreads the same echoes over more pixels; squaring
    weights the echoes over the noise floor)."""
    v = np.asarray(image, dtype=float).ravel() ** 2
    v = v[v > 0]
    if not v.size:
        return 0.0
    p = v / v.sum()
    return float(-(p * np.log(p)).sum())


def line_displacement_m(rel_old: np.ndarray, rel_new: np.ndarray, gamma_rad: np.ndarray,
                        max_range_m: float) -> np.ndarray:
    """(k,) largest displacement of any sample of each line between two renderings, in
    the scan's frame: lines are straight, so it is at the origin or at ``max_range_m``.
    Broadcasts over leading axes (poses (..., k, 3), beam angles (..., k), ranges (..., 1, 1))."""
    a, b = np.asarray(rel_old, dtype=float), np.asarray(rel_new, dtype=float)
    gamma = np.asarray(gamma_rad, dtype=float)
    shift = b[..., :2] - a[..., :2]
    ua = np.stack([np.cos(a[..., 2] + gamma), np.sin(a[..., 2] + gamma)], axis=-1)
    ub = np.stack([np.cos(b[..., 2] + gamma), np.sin(b[..., 2] + gamma)], axis=-1)
    far = shift + max_range_m * (ub - ua)
    return np.maximum(np.linalg.norm(shift, axis=-1), np.linalg.norm(far, axis=-1))


@dataclass
class ScanFormation:
    """The scans of one sonar's scan-lines, formed and re-rendered round by round.

    Lines are added as they arrive (:meth:`add_lines`); ``poses`` arguments are the
    current estimates of *every* line so far, (n_lines, 3), row = line index."""

    grid: ScanGrid
    bin_m: float
    """Range of one bin (m), the same for every line."""
    lines_per_scan: int
    """``k``: lines per scan (a full rotation: Table 1)."""
    hop: int
    """Lines between the starts of consecutive scans (``hop < k``: overlap)."""
    reference: Reference = "middle"
    beam_fill_rad: float = 0.0
    tolerance_m: float | None = None
    """A line that moved more than this (m) in its scan's frame makes the scan stale;
    default a quarter of a range bin."""
    scans: dict[int, Scan] = field(default_factory=dict)
    """Formed scans by id (the id is the window's position: scan ``i`` starts at line
    ``i·hop``)."""
    _gamma: list[float] = field(default_factory=list)
    _intensity: list[np.ndarray] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.tolerance_m is None:
            self.tolerance_m = 0.25 * self.bin_m

    @property
    def n_lines(self) -> int:
        return len(self._gamma)

    def add_lines(self, lines: Sequence[ScanLineLike]) -> None:
        """Append scan-lines (in order of their index)."""
        for line in lines:
            if abs(line.bin_m - self.bin_m) > 1e-9 * max(abs(self.bin_m), 1.0):
                raise ValueError(f"line bin {line.bin_m} m differs from the formation's {self.bin_m} m")
            self._gamma.append(float(line.gamma_rad))
            self._intensity.append(np.asarray(line.intensity, dtype=np.float32))

    def windows(self) -> list[range]:
        """Every complete scan window among the lines so far."""
        return scan_windows(self.n_lines, self.lines_per_scan, self.hop)

    def render(self, scan_id: int, poses: np.ndarray) -> Scan:
        """Form scan ``scan_id`` with the line pose estimates ``poses`` (stored)."""
        lines = self.windows()[scan_id]
        poses = np.asarray(poses, dtype=float)
        ref = reference_index(lines, self.reference)
        rel = se2.between(poses[ref][None, :], poses[lines.start:lines.stop])
        idx = slice(lines.start, lines.stop)
        image = form_scan(np.asarray(self._gamma[idx]), np.stack(self._intensity[idx]), self.bin_m,
                          rel, self.grid, self.beam_fill_rad)
        old = self.scans.get(scan_id)
        scan = Scan(scan_id, lines, ref, poses[ref].copy(), rel, image,
                    0 if old is None else old.version + 1)
        self.scans[scan_id] = scan
        return scan

    def form_new(self, poses: np.ndarray) -> list[int]:
        """Form every complete scan not formed yet (round 0: with what ``poses`` holds,
        the navigation estimates); returns their ids."""
        new = [i for i in range(len(self.windows())) if i not in self.scans]
        for i in new:
            self.render(i, poses)
        return new

    def stale(self, poses: np.ndarray) -> list[int]:
        """Ids of formed scans with a line that moved more than ``tolerance_m`` in the
        scan's frame since it was rendered."""
        poses = np.asarray(poses, dtype=float)
        gamma = np.asarray(self._gamma, dtype=float)
        by_length: dict[int, list[tuple[int, Scan]]] = {}
        for i, scan in self.scans.items():
            by_length.setdefault(len(scan.lines), []).append((i, scan))
        out = []
        for k, scans in by_length.items():  # all of them at once: every scan has k lines
            lines = np.array([scan.lines.start for _, scan in scans])[:, None] + np.arange(k)
            refs = np.array([scan.ref_index for _, scan in scans])
            rel = se2.between(poses[refs][:, None, :], poses[lines])
            max_range_m = np.array([self.bin_m * self._intensity[scan.lines.start].size for _, scan in scans])
            moved = line_displacement_m(np.stack([scan.rel_poses for _, scan in scans]), rel, gamma[lines],
                                        max_range_m[:, None, None])
            stale = moved.max(axis=1) > float(self.tolerance_m)  # type: ignore[arg-type]
            out += [i for (i, _), s in zip(scans, stale, strict=True) if s]
        return sorted(out)

    def rerender(self, poses: np.ndarray) -> list[int]:
        """Re-render exactly the stale scans (a new round for them); returns their ids."""
        ids = self.stale(poses)
        for i in ids:
            self.render(i, poses)
        return ids

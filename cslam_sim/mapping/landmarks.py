"""Side-scan landmarks: detection on the waterfall of a straight pass, position with its
covariance, and a range-invariant descriptor.

The detector follows the paper's image pipeline (C-SLAM for UUVs using side-scan sonar
data, §7: contrast and brightness, grayscale, Gaussian blur, Canny edges, contours, the
mean of a contour as the landmark) on each side of the pass, and adds what the paper
leaves out, a shadow test (an object is a bright return followed by a shadow further out)
and a measurement from the geometry:

1. **Contrast** (``contrast_db``): the codes are decoded to dB and the seabed's level is
   removed: per range bin, the median over blocks of ``background_block_pings`` pings,
   interpolated along track and smoothed over ``background_smooth_bins`` bins. This
   takes out the beam pattern, the Lambert fall-off and slow sediment changes.
2. **Grayscale**: ``128 + gray_per_db · contrast`` clipped to 0..255, then a
   **Gaussian blur** of ``blur_m`` (converted to pixels along and across track), then
   **Canny** (``canny_low``, ``canny_high`` on the blurred grayscale) and the external
   **contours** of the edge map (closed by a 3 x 3 dilation).
3. **Shadow-aware check**: a *highlight* is a connected blob where the blurred contrast
   exceeds ``bright_db`` that a contour outlines (meets the contour's filled area); on
   each of its pings the *shadow* is the run of bins below ``-shadow_db`` that starts
   within ``shadow_gap_m`` beyond the highlight's far edge.
   A candidate needs a highlight of at least ``min_highlight_px`` pixels and a shadow on
   at least half of its pings, ``min_shadow_m`` long (median).
4. **Geometry**, per candidate, from the medians over its pings of the highlight's first
   bin ``s_n``, its far edge ``s_t`` (where the shadow starts) and the shadow's end
   ``s_e`` (slant ranges), with the altitude ``a`` the sonar read at its mean ping: the
   shadow's far end lies on the seabed on the ray that grazes the top's far edge, so
   the height is ``h = a·(s_e − s_t)/s_e`` — the paper-style ``h = a·L/(x + L)`` with
   ground shadow length ``L`` behind the far edge at ground range ``x`` (both on that ray:
   ``x = s_t·g_e/s_e``, ``g_e = sqrt(s_e² − a²)``). The near edge is at ground range
   ``sqrt(s_n² − (a − h)²)`` (the first return comes from the front face's top), the
   landmark at the middle of the two edges, along track at the highlight's
   contrast-weighted mean ping: the flat-bed slant-to-ground conversion at the measured
   altitude, corrected for the object's height.
5. **Covariance** in the body frame (along, across): along track the beam footprint
   ``s·θ_h`` and the ping spacing (uniform spreads: width²/12) plus ``floor_sigma_m``²;
   across track the slant measurement (``edge_sigma_bins`` bins through ``ds/dg = s/g``)
   and the altitude reading (``altitude_sigma_m`` through ``a/g``) plus the floor; on
   uneven ground the seabed's unknown height at the landmark (``relief_sigma_m``, the
   sensor's setting) enters as an altitude error there, also through ``a/g``.
   ``Landmark.cov_xy`` rotates it into the navigation frame (pose uncertainty is the
   back-end's to add).
6. **Descriptor** (``size_m``, ``height_m``, ``intensity_db``): the footprint size
   ``sqrt(along · across)`` with the along-track extent less the beam footprint, the
   height from the shadow, and the highlight's 90th-percentile intensity in dB (the gain
   compensates spreading and absorption, so it does not fall with range). Candidates with
   ``height_m < min_height_m`` or ``size_m < min_size_m`` are clutter and dropped; two
   candidates of one side closer than ``merge_m`` are one landmark (the larger kept).

Nothing here reads the truth: the input is a ``Waterfall`` (codes, navigation, altitude
readings) and the sonar's beam width. The thresholds are the shipped defaults of
``DetectorConfig``, fixed before any scoring (docs/sidescan.md).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy.ndimage import uniform_filter1d

from cslam_sim.core import se2
from cslam_sim.core.sonar_codes import dequantise_db
from cslam_sim.mapping.waterfall import Waterfall

SIDES = ("port", "starboard")


@dataclass(frozen=True)
class DetectorConfig:
    """Landmark detector parameters: the shipped defaults (see the module docstring)."""

    background_block_pings: int = 128
    background_smooth_bins: int = 15
    gray_per_db: float = 4.0
    blur_m: float = 0.2
    canny_low: float = 20.0
    canny_high: float = 45.0
    bright_db: float = 3.0
    shadow_db: float = 6.0
    shadow_gap_m: float = 0.6
    min_highlight_px: int = 12
    min_shadow_m: float = 0.4
    min_height_m: float = 0.25
    min_size_m: float = 0.7
    merge_m: float = 2.0
    horizontal_beam_deg: float = 0.3
    """The sonar's horizontal beam width (its along-track footprint is removed)."""
    edge_sigma_bins: float = 1.0
    altitude_sigma_m: float = 0.05
    relief_sigma_m: float = 0.0
    """The seabed's height at the landmark relative to nadir (standard deviation, m): on
    a flat-bed conversion it acts as an altitude error at the landmark (0: a flat bed)."""
    floor_sigma_m: float = 0.15


@dataclass(frozen=True, eq=False)
class Landmark:
    """One detected landmark (no truth in it)."""

    vehicle: str
    pass_id: int
    side: str
    """``port`` or ``starboard``."""
    ping: float
    """Fractional ping index in the pass's waterfall."""
    t_s: float
    pose: np.ndarray
    """Navigation pose at ``ping`` [x, y, yaw]."""
    body_xy: np.ndarray
    """Position in the body frame of ``pose``: [along track, across (+ port)] (m)."""
    body_cov: np.ndarray
    """(2, 2) covariance of ``body_xy`` (m²)."""
    ground_range_m: float
    size_m: float
    height_m: float
    intensity_db: float
    shadow_m: float
    """Ground length of the shadow behind the far edge (m)."""
    extra: dict = field(default_factory=dict)
    """Diagnostics (slant edges, pings spanned)."""

    @property
    def xy(self) -> np.ndarray:
        """Position in the navigation frame (m)."""
        return se2.transform_points(self.pose, self.body_xy[None, :])[0]

    @property
    def cov_xy(self) -> np.ndarray:
        """Covariance of ``xy`` from the measurement alone (m²)."""
        r = se2.rot2(float(self.pose[2]))
        return r @ self.body_cov @ r.T

    @property
    def descriptor(self) -> np.ndarray:
        """[size_m, height_m, intensity_db]."""
        return np.array([self.size_m, self.height_m, self.intensity_db])


def contrast_db(codes: np.ndarray, db_min: float, db_max: float,
                cfg: DetectorConfig = DetectorConfig()) -> np.ndarray:
    """(N, bins) intensity above the seabed's local level (dB; NaN: no data), from the
    waterfall codes of one side: the level is the median code per range bin over blocks
    of pings (:func:`block_median_codes`), interpolated along track and smoothed across."""
    codes = np.asarray(codes, dtype=np.uint8)
    n = len(codes)
    block = max(1, int(cfg.background_block_pings))
    edges = list(range(0, n, block))
    median, seen = block_median_codes(codes, block)
    levels = np.where(seen, dequantise_db(median, db_min, db_max), np.nan)
    fill = np.nanmin(levels) if np.isfinite(levels).any() else db_min
    levels = np.where(np.isfinite(levels), levels, fill)
    levels = uniform_filter1d(levels, max(1, int(cfg.background_smooth_bins)), axis=1,
                              mode="nearest")
    out = dequantise_db(codes, db_min, db_max)
    if len(edges) == 1:
        out -= levels
        return out
    centres = np.array([a + 0.5 * (min(a + block, n) - a) - 0.5 for a in edges])
    rows = np.arange(n, dtype=float)
    idx = np.clip(np.searchsorted(centres, rows) - 1, 0, len(edges) - 2)
    f = np.clip((rows - centres[idx]) / (centres[idx + 1] - centres[idx]), 0.0, 1.0)[:, None]
    # the rows between two block centres (idx is sorted) take their background together
    starts = np.flatnonzero(np.diff(idx, prepend=-1))
    for a, b in zip(starts, [*starts[1:], n]):
        k = idx[a]
        background = levels[k] * (1.0 - f[a:b])
        background += levels[k + 1] * f[a:b]
        out[a:b] -= background
    return out


def block_median_codes(codes: np.ndarray, block: int) -> tuple[np.ndarray, np.ndarray]:
    """Per block of ``block`` rows (the last one may be shorter) and per column: the
    lower median of the codes with data (``(m + 1) // 2``-th smallest of the ``m`` codes
    above 0; 1 where there are none) and whether there are any, both (blocks, bins). Each
    median is found by bisection on the code: eight rounds, each counting the codes at or
    below a trial value in every column of every block at once."""
    n, bins = codes.shape
    full = n // block
    parts = [codes[:full * block].reshape(full, block, bins)] if full else []
    if n > full * block:
        parts.append(codes[full * block:][None])
    medians, seen = [], []
    for x in parts:
        m = x.shape[1]
        count = np.uint8 if m < 256 else np.intp  # holds up to m without overflow
        empty = np.add.reduce(x == 0, axis=1, dtype=np.intp)
        target = empty + (m - empty + 1) // 2  # codes at or below the median
        lo = np.ones((len(x), bins), dtype=np.uint8)
        hi = np.full((len(x), bins), 255, dtype=np.uint8)
        for _ in range(8):  # the least code c in [lo, hi] with at least target codes <= c
            mid = ((lo.astype(np.uint16) + hi) >> 1).astype(np.uint8)
            enough = np.add.reduce(x <= mid[:, None, :], axis=1, dtype=count) >= target
            hi = np.where(enough, mid, hi)
            lo = np.where(enough, lo, mid + 1)
        medians.append(lo)
        seen.append(empty < m)
    return np.concatenate(medians), np.concatenate(seen)


def detect_landmarks(wf: Waterfall, cfg: DetectorConfig = DetectorConfig(), *,
                     vehicle: str = "", pass_id: int = 0) -> list[Landmark]:
    """Landmarks of a straight pass's waterfall, both sides (see the module docstring)."""
    return detect_landmarks_at(wf, [(cfg.canny_low, cfg.canny_high)], cfg, vehicle=vehicle,
                               pass_id=pass_id)[0]


def detect_landmarks_at(wf: Waterfall, canny: Sequence[tuple[float, float]],
                        cfg: DetectorConfig = DetectorConfig(), *, vehicle: str = "",
                        pass_id: int = 0) -> list[list[Landmark]]:
    """The landmarks :func:`detect_landmarks` finds with each ``(low, high)`` Canny
    threshold pair (the precision-recall curve's sweep): the steps before the edges run
    once, and each highlight is measured once."""
    out: list[list[Landmark]] = [[] for _ in canny]
    with _one_opencv_thread():
        for side in SIDES:
            for k, found in enumerate(_detect_side(wf, side, cfg, vehicle, pass_id, canny)):
                out[k] += found
    return out


@contextmanager
def _one_opencv_thread() -> Iterator[None]:
    """OpenCV on one thread inside the block (its setting restored after): on the images
    of a pass its thread pool costs more CPU than it saves (a whole ``sidescan_targets``
    run took 8 % less CPU with it, and no more wall-clock time on two cores); the results
    do not depend on it."""
    before = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(before)


def _pixels(wf: Waterfall, cfg: DetectorConfig) -> tuple[float, float]:
    """Blur sigma in pixels (along track, across track)."""
    steps = np.hypot(*np.diff(wf.poses[:, :2], axis=0).T) if len(wf) > 1 else np.array([0.15])
    spacing = float(np.median(steps)) if steps.size else 0.15
    return max(cfg.blur_m / max(spacing, 1e-3), 0.5), max(cfg.blur_m / wf.bin_m, 0.5)


def _detect_side(wf: Waterfall, side: str, cfg: DetectorConfig, vehicle: str,
                 pass_id: int, canny: Sequence[tuple[float, float]]) -> list[list[Landmark]]:
    codes = wf.side(side)
    gray = contrast_db(codes, wf.db_min, wf.db_max, cfg)
    # 1-2. grayscale (contrast and brightness), Gaussian blur, Canny, contours
    gray[np.isnan(gray)] = 0.0  # no data: the seabed's level
    gray *= cfg.gray_per_db
    gray += 128.0
    gray = np.clip(gray, 0, 255, out=gray).astype(np.uint8)
    sig_y, sig_x = _pixels(wf, cfg)
    blur = cv2.GaussianBlur(gray, (0, 0), sigmaX=sig_x, sigmaY=sig_y)
    # the blurred contrast (dB) is (blur - 128) / gray_per_db, increasing with the gray
    # level: above bright_db and below -shadow_db are ranges of gray levels
    level_db = (np.arange(256) - 128.0) / cfg.gray_per_db
    bright = blur >= np.searchsorted(level_db, cfg.bright_db, side="right")
    dark = blur < np.searchsorted(level_db, -cfg.shadow_db, side="left")
    # the highlights: connected bright blobs that a contour outlines (an open edge gives a
    # thin contour band, a long one may hold several objects: the blob is the candidate);
    # Grana's block-based labelling numbers the blobs as OpenCV's default does
    _, blobs, stats, _ = cv2.connectedComponentsWithStatsWithAlgorithm(
        bright.view(np.uint8), 8, cv2.CV_32S, cv2.CCL_GRANA)
    big = np.flatnonzero(stats[:, cv2.CC_STAT_AREA] >= cfg.min_highlight_px)
    big = big[big > 0]
    # each big blob's pixels in its bounding box
    boxes = {k: (slice(top, top + h), slice(left, left + w))
             for k, (left, top, w, h) in zip(big.tolist(), stats[big, :4].tolist())}
    regions = {k: blobs[box] == k for k, box in boxes.items()}
    # their pixels' flat indices, blob after blob (``starts``: where each blob's begin)
    width = gray.shape[1]
    pixels = [(np.nonzero(regions[k]), box) for k, box in boxes.items()]
    flat = np.concatenate([(ys + box[0].start) * width + xs + box[1].start
                           for (ys, xs), box in pixels] or [np.zeros(0, np.intp)])
    starts = np.cumsum([0] + [ys.size for (ys, _), _ in pixels[:-1]]) if pixels else np.zeros(0, np.intp)
    # big-blob pixels counted over any rectangle in O(1): an integral image
    is_big = np.zeros(gray.shape, np.uint8)
    is_big.ravel()[flat] = 1
    big_sum = cv2.integral(is_big)
    # the derivatives Canny takes (its own 3 x 3 Sobel, replicated border), once for all
    # thresholds
    dx = cv2.Sobel(blur, cv2.CV_16S, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
    dy = cv2.Sobel(blur, cv2.CV_16S, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
    spacing = _spacing(wf)
    measured: dict[int, Landmark | None] = {}
    results: list[list[Landmark]] = []
    for low, high in canny:
        edges = cv2.Canny(dx, dy, low, high)
        edges = cv2.dilate(edges, np.ones((3, 3), np.uint8))
        contours, _ = cv2.findContours(edges, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        # fill every contour whose bounding box holds a big blob's pixel (most contours
        # are speckle); outer contours of distinct edge components never overlap, so
        # filling the kept ones together is the union of filling each
        mask = np.zeros(gray.shape, np.uint8)
        if contours:
            x0, y0, w, h = np.array([cv2.boundingRect(c) for c in contours]).T
            inside = (big_sum[y0 + h, x0 + w] - big_sum[y0, x0 + w] - big_sum[y0 + h, x0]
                      + big_sum[y0, x0])
            keep = [contours[k] for k in np.flatnonzero(inside > 0)]
            if keep:
                cv2.drawContours(mask, keep, -1, 1, thickness=cv2.FILLED)
        # the big blobs some filled contour meets
        met = np.maximum.reduceat(mask.ravel()[flat], starts) > 0 if flat.size else []
        found: list[Landmark] = []
        for (k, box), hit in zip(boxes.items(), met):
            if not hit:
                continue
            if k not in measured:
                measured[k] = _measure(wf, side, regions[k], (box[0].start, box[1].start), blur,
                                       dark, codes, spacing, cfg, vehicle, pass_id)
            lm = measured[k]
            if lm is not None:
                found.append(lm)
        results.append(_merge_close(found, cfg.merge_m))
    return results


def _measure(wf: Waterfall, side: str, region: np.ndarray, origin: tuple[int, int],
             blur: np.ndarray, dark: np.ndarray, codes: np.ndarray, spacing: float,
             cfg: DetectorConfig, vehicle: str, pass_id: int) -> Landmark | None:
    """Shadow check and geometry of one highlight (``region`` in its bounding box):
    ``blur`` is the blurred gray image, ``codes`` the side's waterfall codes, ``spacing``
    the median distance between pings (:func:`_spacing`)."""
    y0, x0 = origin
    bins = blur.shape[1]
    gap = max(1, round(cfg.shadow_gap_m / wf.bin_m))
    # per row of the highlight: its nearest and farthest bin, the shadow's first bin within
    # ``gap`` beyond the far edge and the end of that dark run (rows without one drop out)
    rr = np.flatnonzero(region.any(axis=1))
    sub = region[rr]
    w = sub.shape[1]
    far = x0 + (w - 1 - np.argmax(sub[:, ::-1], axis=1))
    near_all = x0 + np.argmax(sub, axis=1)
    p = y0 + rr
    lo = far + 1
    off = np.arange(gap)
    cols = lo[:, None] + off[None, :]
    inside = cols < bins
    window = np.zeros(cols.shape, dtype=bool)
    window[inside] = dark[np.broadcast_to(p[:, None], cols.shape)[inside], cols[inside]]
    has = window.any(axis=1)
    n_rows = int(rr.size)
    if int(has.sum()) < max(1, (n_rows + 1) // 2):
        return None
    p, lo, near_all, window = p[has], lo[has], near_all[has], window[has]
    k = lo + np.argmax(window, axis=1)
    lit = ~dark[p]
    idx = np.where(lit, np.arange(bins)[None, :], bins)
    next_lit = np.minimum.accumulate(idx[:, ::-1], axis=1)[:, ::-1]  # first lit bin at or after each bin
    near, top, end = near_all.tolist(), k.tolist(), next_lit[np.arange(len(k)), k].tolist()
    bm = wf.bin_m
    s_n = (float(np.median(near)) + 0.5) * bm
    s_t = float(np.median(top)) * bm  # the shadow starts at this bin's near edge
    s_e = float(np.median(end)) * bm
    ys, xs = np.nonzero(region)
    smooth = (blur[ys + y0, xs + x0].astype(float) - 128.0) / cfg.gray_per_db  # contrast, dB
    weights = 10.0 ** (smooth / 10.0)
    ping = float(np.sum((ys + y0) * weights) / np.sum(weights))
    a = wf.value_at(wf.altitude_m, ping)
    if not (np.isfinite(a) and a > 0 and s_e > a and s_e - s_t >= cfg.min_shadow_m * 0.5):
        return None
    g_e = float(np.sqrt(s_e * s_e - a * a))
    x_far = s_t * g_e / s_e
    shadow_m = g_e - x_far
    height = a * (s_e - s_t) / s_e
    if shadow_m < cfg.min_shadow_m or height < cfg.min_height_m or height >= a:
        return None
    x_near = float(np.sqrt(max(s_n * s_n - (a - height) ** 2, 0.0)))
    across = max(x_far - x_near, 0.0)
    ground = 0.5 * (x_near + x_far)
    s_c = float(np.hypot(ground, a))
    beam = np.deg2rad(cfg.horizontal_beam_deg) * s_c
    along = max(n_rows * spacing - beam, spacing)
    size = float(np.sqrt(along * max(across, bm)))
    if size < cfg.min_size_m:
        return None
    db = dequantise_db(codes[ys + y0, xs + x0], wf.db_min, wf.db_max)
    intensity = float(np.nanpercentile(db, 90))
    sign = 1.0 if side == "port" else -1.0
    var_along = (beam ** 2 + spacing ** 2) / 12.0 + cfg.floor_sigma_m ** 2
    dgs, dga = s_c / max(ground, 1e-3), a / max(ground, 1e-3)  # dg/ds, |dg/da|
    var_across = ((dgs * cfg.edge_sigma_bins * bm) ** 2 + (dga * cfg.altitude_sigma_m) ** 2
                  + cfg.floor_sigma_m ** 2 + (dga * cfg.relief_sigma_m) ** 2)
    return Landmark(vehicle=vehicle, pass_id=pass_id, side=side, ping=ping,
                    t_s=wf.value_at(wf.t_s, ping), pose=wf.pose_at(ping),
                    body_xy=np.array([0.0, sign * ground]),
                    body_cov=np.diag([var_along, var_across]), ground_range_m=ground,
                    size_m=size, height_m=float(height), intensity_db=intensity,
                    shadow_m=float(shadow_m),
                    extra={"slant_near_m": s_n, "slant_top_m": s_t, "slant_end_m": s_e,
                           "pings": n_rows, "altitude_m": a})


def _spacing(wf: Waterfall) -> float:
    """Median distance between consecutive pings (m)."""
    if len(wf) < 2:
        return 0.0
    return float(np.median(np.hypot(*np.diff(wf.poses[:, :2], axis=0).T)))


def _merge_close(found: list[Landmark], merge_m: float) -> list[Landmark]:
    """One landmark per object: of candidates closer than ``merge_m``, the largest."""
    keep: list[Landmark] = []
    for lm in sorted(found, key=lambda m: (-m.size_m * m.height_m, m.ping)):
        if all(np.hypot(*(lm.xy - k.xy)) >= merge_m for k in keep):
            keep.append(lm)
    return sorted(keep, key=lambda m: (m.ping, m.ground_range_m))

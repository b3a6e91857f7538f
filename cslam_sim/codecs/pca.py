"""PCA (eigen-surface) baseline codec (ID(O) paper §II-A [30], Table I "PCA", Table III).

Each J×J block (J = 9, as ID(O)) is represented by its mean depth plus coefficients on
an eigen-surface basis ``e_1, e_2, …`` (principal components of mean-removed blocks of
the training terrains ``ripples`` and ``reef``, the ones the Shape BoW is trained on;
``cslam-sim train-pca``; shipped as ``cslam_sim/data/pca_basis.npz``).

**Which are "the top two coefficients".** The paper transmits "the top two coefficients
of each submap block" by default plus N "third coefficients". We read coefficient 1 as
the block mean (the projection on the constant surface, which is the first principal
component of raw bathymetric blocks whose variance is dominated by depth) and
coefficient 2 as the first eigen-surface; the "third coefficient" is the second
eigen-surface. So PCA-S sends (mean, c₁) and PCA-F (mean, c₁, c₂) per block — one byte
fewer per block than ID / IDO (u16 index + u8 depth [+ u8 orientation]). The paper's
Table III packets are nearly equal for PCA and ID(O); its byte layout is not given.

**Variants** (docs/codecs.md#pca-its-variants-and-byte-matching-with-ido): ``paper`` as above, no post-smoothing; ``smooth`` adds the
Gaussian smoothing ID(O) applies after restoration (σ = ``smooth_sigma_cells``, default
``IdoParams``' 0.8 cells); ``plus1`` sends one more eigen-coefficient for every block
(mean, c₁, c₂ [+ c₃]), which makes it byte-matched with ID(O) by construction at every
number of third elements: 3 B/block for PCA-S-plus1 vs ID, 4 B/block for PCA-F-plus1 vs
IDO, and the same selection-index encoding for ``pca-N`` vs ID(O)-N. The fixed part
differs only by the per-rank scales (2 B per transmitted coefficient rank).

**Third coefficients for N < all** go to the N blocks with the largest |third
coefficient| — with an orthonormal basis the squared coefficient is exactly the error
reduction it buys, so this is the greedy MSE-optimal choice.

Quantisation: block means as u8 offsets from their minimum at ``(max − min)/255`` (as ID(O)
quantises D); each coefficient rank k has a float16 scale ``s_k = max|c_k|/127`` and
every coefficient is one signed byte ``round(c/s_k)``.

Blocks: the grid is padded to whole blocks (``ceil``), holes and padding filled by DCT-PLS;
only blocks with at least one covered cell ("active", row-major) are sent. A block wholly
inside the grid is projected on the basis (mean, then ``c_k = e_k·(b − mean)``); a block
cut by the grid edge gets (mean, c) by least squares over its in-grid cells only, so the
extrapolated padding (cropped on decode) does not distort the part that is kept.

Payload (little endian)::

    common header (18 B; flags = third mode (0 none, 1 all, 2 N) | plus1 << 2 |
                   smooth << 3 | selection format << 4)
    coverage mask (base.encode_mask)
    basis tag u16 | mean_min f32 | mean_step f32 | [n_third u16 if mode 2] |
    [sigma u8 (cells × 20) if smooth] | scale f16 × ranks (1 + plus1 + [third])
    means u8 × n_active
    c_1 i8 × n_active [| c_2 i8 × n_active if plus1]
    [selection: bitmap ceil(n_active/8) B | u8 × n | u16 × n, the smallest, if mode 2]
    third i8 × n_third (n_active if mode 1)
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy import ndimage

from cslam_sim.codecs.base import CODECS, HEADER_BYTES, CodecContext, encode_mask, pack_header
from cslam_sim.codecs.common import read_frame, restore_grid
from cslam_sim.codecs.index_packing import (
    INDEX_BITMAP,
    INDEX_U8,
    INDEX_U16,
    index_bytes,
    index_format,
    pack_indices,
    unpack_indices,
)
from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError, DecodeError
from cslam_sim.mapping.inpaint import inpaint_dctpls, nearest_fill

CODEC_ID = 6
VERSION = 1
BASIS_PATH = Path(__file__).resolve().parent.parent / "data" / "pca_basis.npz"
"""The shipped eigen-surface basis (package data)."""
MODE_NONE, MODE_ALL, MODE_SOME = 0, 1, 2
SEL_BITMAP, SEL_U8, SEL_U16 = INDEX_BITMAP, INDEX_U8, INDEX_U16
"""Formats of the third-coefficient selection (``cslam_sim.codecs.index_packing``)."""
FILL_S = 0.01
"""DCT-PLS smoothing parameter of the hole / padding fill."""
_SUB = struct.Struct("<Hff")
EDGE_RIDGE = 0.1
"""Ridge weight (m² per unit coefficient²) of the edge-block least-squares fit."""


def _ido_sigma_default() -> float:
    """ID(O)'s restoration smoothing σ (cells), so ``pca-smooth`` uses the same."""
    try:
        from cslam_sim.codecs.ido import IdoParams

        return float(IdoParams.model_fields["smooth_sigma_cells"].default)
    except (ImportError, KeyError):  # pragma: no cover - ido.py ships with the package
        return 0.8


class PcaParams(BaseModel):
    """Eigen-surface PCA codec (labels ``pca-s``, ``pca-f``, ``pca-N``,
    variants suffixed ``-smooth`` / ``-plus1``)."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["pca"] = Field(
        "pca", description="Codec kind; aliases `pca-s` (third 0) and `pca-f` (third all).")
    third: int | Literal["all"] = Field(
        "all", description="Number of transmitted third coefficients: 0 (PCA-S), N, or `all` "
        "(PCA-F); Table I sweeps 0:5:all.")
    variant: Literal["paper", "smooth", "plus1"] = Field(
        "paper", description="`paper`: as the paper (no smoothing); `smooth`: ID(O)'s Gaussian "
        "smoothing after restoration; `plus1`: one more coefficient per block (byte-matched "
        "with ID(O)).")
    smooth_sigma_cells: float = Field(
        default_factory=_ido_sigma_default, gt=0.0, le=12.75,
        description="Gaussian smoothing σ in cells for variant `smooth` (default: ID(O)'s).")

    @model_validator(mode="after")
    def _check(self) -> PcaParams:
        if isinstance(self.third, int) and self.third < 0:
            raise ValueError("third must be >= 0 or 'all'")
        return self

    @property
    def param(self) -> str:
        """The ``codecs.csv`` param column: the number of third elements or ``all``."""
        return str(self.third)

    @property
    def method(self) -> str:
        """The ``codecs.csv`` method column: ``pca``, ``pca-smooth`` or ``pca-plus1``."""
        return "pca" if self.variant == "paper" else f"pca-{self.variant}"

    @property
    def label(self) -> str:
        base = {0: "pca-s", "all": "pca-f"}.get(self.third, f"pca-{self.third}")
        return base if self.variant == "paper" else f"{base}-{self.variant}"


@dataclass(frozen=True)
class PcaBasis:
    """Orthonormal eigen-surfaces ``components`` (K, J²) float32, strongest first."""

    components: np.ndarray
    block: int

    @property
    def tag(self) -> int:
        """16-bit fingerprint carried in every payload and checked on decode."""
        return zlib.crc32(np.ascontiguousarray(self.components, dtype="<f4").tobytes()) & 0xFFFF


def load_basis(path: Path = BASIS_PATH) -> PcaBasis:
    """Read a basis written by ``train_pca.save_basis``."""
    try:
        with np.load(path) as f:
            comps = np.asarray(f["components"], dtype=np.float32)
            block = int(f["block"])
    except (OSError, KeyError, ValueError) as exc:
        raise ConfigError(str(path), f"cannot read the PCA basis: {exc}") from None
    if comps.ndim != 2 or comps.shape[1] != block * block or comps.shape[0] < 3:
        raise ConfigError(str(path), f"PCA basis has shape {comps.shape}, need (≥3, {block}²)")
    return PcaBasis(comps, block)


def basis_from_context(ctx: CodecContext) -> PcaBasis:
    """``ctx.assets['pca_basis']`` (a ``PcaBasis``), loading the shipped one on first use."""
    basis = ctx.assets.get("pca_basis")
    if basis is None:
        basis = ctx.assets.setdefault("pca_basis", load_basis())
    if not isinstance(basis, PcaBasis):
        raise ConfigError("pca_basis", f"asset is a {type(basis).__name__}, not a PcaBasis")
    return basis


# -- block geometry ------------------------------------------------------------------------

def block_grid(shape: tuple[int, int], block: int) -> tuple[int, int]:
    return (-(-shape[0] // block), -(-shape[1] // block))


def active_blocks(mask: np.ndarray, block: int) -> np.ndarray:
    """Row-major flat indices of blocks holding at least one covered cell."""
    nbr, nbc = block_grid(mask.shape, block)
    padded = np.zeros((nbr * block, nbc * block), dtype=bool)
    padded[: mask.shape[0], : mask.shape[1]] = mask
    return np.flatnonzero(padded.reshape(nbr, block, nbc, block).any(axis=(1, 3)).ravel())


def _blocks(canvas: np.ndarray, block: int, active: np.ndarray) -> np.ndarray:
    """(n_active, J²) blocks of a canvas of whole blocks."""
    nbr, nbc = canvas.shape[0] // block, canvas.shape[1] // block
    view = canvas.reshape(nbr, block, nbc, block).transpose(0, 2, 1, 3).reshape(nbr * nbc, -1)
    return view[active]


def _inside_canvas(shape: tuple[int, int], block: int) -> np.ndarray:
    nbr, nbc = block_grid(shape, block)
    inside = np.zeros((nbr * block, nbc * block), dtype=bool)
    inside[: shape[0], : shape[1]] = True
    return inside


def block_coefficients(blocks: np.ndarray, inside: np.ndarray,
                       comps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(means (n,), coef (n, K))`` of blocks (n, J²) on ``comps`` (K, J²): projection for
    whole blocks; for blocks cut by the grid edge, least squares over the in-grid cells
    with a small ridge (``EDGE_RIDGE``) on the coefficients, because an eigen-surface
    restricted to a few rows is nearly collinear with the mean."""
    e = comps.astype(float)
    means = blocks.mean(axis=1)
    coef = (blocks - means[:, None]) @ e.T
    k = e.shape[0]
    design = np.column_stack([np.ones(e.shape[1]), e.T])
    ridge = np.hstack([np.zeros((k, 1)), np.sqrt(EDGE_RIDGE) * np.eye(k)])
    for b in np.flatnonzero(~inside.all(axis=1)):
        keep = inside[b]
        a = np.vstack([design[keep], ridge])
        rhs = np.concatenate([blocks[b, keep], np.zeros(k)])
        sol = np.linalg.lstsq(a, rhs, rcond=None)[0]
        means[b], coef[b] = sol[0], sol[1:]
    return means, coef


# -- quantisation --------------------------------------------------------------------------

def _scale16(c: np.ndarray) -> float:
    """float16 scale with ``max|c|/scale ≤ 127``."""
    peak = float(np.max(np.abs(c))) if c.size else 0.0
    s = np.float16(peak / 127.0) if peak > 0 else np.float16(1.0)
    while float(s) * 127.0 < peak:
        s = np.nextafter(s, np.float16(np.inf))
    return float(s)


def _quantise_means(m: np.ndarray) -> tuple[np.ndarray, float, float]:
    lo = float(np.float32(m.min())) if m.size else 0.0
    span = float(m.max()) - lo if m.size else 0.0
    step = float(np.float32(span / 255.0)) if span > 0 else 0.0
    if step > 0 and (m.max() - lo) / step > 255.5:
        step = float(np.nextafter(np.float32(step), np.float32(np.inf)))
    q = np.zeros(m.size) if step == 0 else np.clip(np.rint((m - lo) / step), 0, 255)
    return q.astype(np.uint8), lo, step


def packet_size(mask_bytes: int, n_active: int, third: int | str, variant: str) -> int:
    """Payload bytes of the documented layout for ``n_active`` blocks."""
    mode, n = _mode(third, n_active)
    shape_ranks = 2 if variant == "plus1" else 1
    ranks = shape_ranks + (mode != MODE_NONE)
    size = HEADER_BYTES + mask_bytes + _SUB.size + 2 * ranks + (variant == "smooth")
    size += n_active * (1 + shape_ranks) + n
    if mode == MODE_SOME:
        size += 2 + index_bytes(index_format(n_active, n), n_active, n)
    return size


def _mode(third: int | str, n_active: int) -> tuple[int, int]:
    if third == "all" or (isinstance(third, int) and third >= n_active and third > 0):
        return MODE_ALL, n_active
    if third == 0 or n_active == 0:
        return MODE_NONE, 0
    return MODE_SOME, int(third)


# -- the codec -----------------------------------------------------------------------------

@CODECS.register("pca", config=PcaParams, presets={"pca-s": {"third": 0}, "pca-f": {"third": "all"}})
class PcaCodec:
    """Block mean + eigen-surface coefficients (see module docstring)."""

    codec_id = CODEC_ID

    def __init__(self, params: PcaParams | None = None) -> None:
        self.params = params or PcaParams()
        self.label = self.params.label

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        basis = basis_from_context(ctx)
        j = basis.block
        z = np.asarray(grid.z, dtype=float)
        mask = np.isfinite(z)
        active = active_blocks(mask, j)
        n = active.size
        nbr, nbc = block_grid(z.shape, j)
        plus1 = self.params.variant == "plus1"
        smooth = self.params.variant == "smooth"
        mode, n_third = _mode(self.params.third, n)
        shape_ranks = 2 if plus1 else 1
        if n:
            canvas = np.full((nbr * j, nbc * j), np.nan)
            canvas[: z.shape[0], : z.shape[1]] = z
            canvas = inpaint_dctpls(canvas, s=FILL_S, n_iter=60, keep_known=True)
            blocks = _blocks(canvas, j, active)
        else:
            blocks = np.zeros((0, j * j))
        inside = _blocks(_inside_canvas(z.shape, j), j, active) if n else blocks.astype(bool)
        # Fit with and without the third eigen-surface: identical for whole blocks
        # (orthonormal basis), different for edge blocks fitted by least squares.
        means, coef = block_coefficients(blocks, inside, basis.components[: shape_ranks + 1])
        third = coef[:, shape_ranks]
        sel = np.arange(n) if mode == MODE_ALL else np.zeros(0, dtype=np.int64)
        if mode == MODE_SOME:
            sel = np.sort(np.argsort(-np.abs(third), kind="stable")[:n_third])
        if mode != MODE_ALL:
            base_means, base_coef = block_coefficients(blocks, inside, basis.components[:shape_ranks])
            without = np.ones(n, dtype=bool)
            without[sel] = False
            means[without] = base_means[without]
            coef[without, :shape_ranks] = base_coef[without]
        mean_q, mean_min, mean_step = _quantise_means(means)
        ranks = [coef[:, k] for k in range(shape_ranks)]
        if mode != MODE_NONE:
            ranks.append(third[sel])
        scales = [_scale16(c) for c in ranks]
        flags = mode | (int(plus1) << 2) | (int(smooth) << 3)
        fmt = index_format(n, n_third) if mode == MODE_SOME else 0
        flags |= fmt << 4
        out = bytearray(pack_header(CODEC_ID, VERSION, grid, flags))
        out += encode_mask(mask)
        out += _SUB.pack(basis.tag, mean_min, mean_step)
        if mode == MODE_SOME:
            out += struct.pack("<H", n_third)
        if smooth:
            out += struct.pack("<B", round(self.params.smooth_sigma_cells * 20))
        out += np.asarray(scales, dtype="<f2").tobytes()
        out += mean_q.tobytes()
        for c, s in zip(ranks[:shape_ranks], scales):
            out += np.clip(np.rint(c / s), -127, 127).astype("i1").tobytes()
        if mode == MODE_SOME:
            out += pack_indices(fmt, sel, n)
        if mode != MODE_NONE:
            out += np.clip(np.rint(ranks[-1] / scales[-1]), -127, 127).astype("i1").tobytes()
        return bytes(out)

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        basis = basis_from_context(ctx)
        j = basis.block
        hdr, mask, body = read_frame(data, CODEC_ID, VERSION)
        mode, plus1, smooth, fmt = hdr.flags & 3, bool(hdr.flags >> 2 & 1), bool(hdr.flags >> 3 & 1), hdr.flags >> 4
        if mode == 3 or fmt > SEL_U16 or (mode != MODE_SOME and fmt):
            raise DecodeError(f"bad PCA flags 0x{hdr.flags:02x}")
        tag, mean_min, mean_step = body.unpack("Hff")
        if tag != basis.tag:
            raise DecodeError(f"payload was made with PCA basis {tag:04x}, this vehicle has {basis.tag:04x}")
        if mean_step < 0:
            raise DecodeError("negative mean step")
        active = active_blocks(mask, j)
        n = active.size
        n_third = n if mode == MODE_ALL else 0
        if mode == MODE_SOME:
            (n_third,) = body.unpack("H")
            if not 0 < n_third < n or (fmt == SEL_U8 and n > 256):
                raise DecodeError(f"bad third-coefficient count {n_third} for {n} blocks")
            if fmt != index_format(n, n_third):
                raise DecodeError("unexpected selection format")
        sigma = body.unpack("B")[0] / 20.0 if smooth else 0.0
        shape_ranks = 2 if plus1 else 1
        scales = body.array("f2", shape_ranks + (mode != MODE_NONE)).astype(float)
        if not np.all(np.isfinite(scales)) or np.any(scales <= 0):
            raise DecodeError("bad coefficient scales")
        means = mean_min + body.array("u1", n).astype(float) * mean_step
        coef = np.zeros((n, shape_ranks + 1))
        for k in range(shape_ranks):
            coef[:, k] = body.array("i1", n) * scales[k]
        sel = np.arange(n)
        if mode == MODE_SOME:
            sel = unpack_indices(fmt, body.take(index_bytes(fmt, n, n_third)), n, n_third, "third-coefficient")
        if mode != MODE_NONE:
            coef[sel, shape_ranks] = body.array("i1", n_third) * scales[-1]
        body.finish()
        z = self._restore(basis, (hdr.rows, hdr.cols), active, means, coef, sigma)
        return restore_grid(hdr, z, mask)

    @staticmethod
    def _restore(basis: PcaBasis, shape: tuple[int, int], active: np.ndarray, means: np.ndarray,
                 coef: np.ndarray, sigma: float) -> np.ndarray:
        j = basis.block
        nbr, nbc = block_grid(shape, j)
        blocks = means[:, None] + coef @ basis.components[: coef.shape[1]].astype(float)
        flat = np.full((nbr * nbc, j * j), np.nan)
        flat[active] = blocks
        canvas = flat.reshape(nbr, nbc, j, j).transpose(0, 2, 1, 3).reshape(nbr * j, nbc * j)
        if sigma > 0 and active.size:
            known = np.isfinite(canvas)
            canvas = ndimage.gaussian_filter(nearest_fill(np.where(known, canvas, 0.0), known),
                                             sigma, mode="nearest")
        return canvas[: shape[0], : shape[1]]

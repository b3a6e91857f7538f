"""The ID(O) codec: vector quantisation of map blocks with a Shape-BoW codebook (ID(O)
paper §III-B eq. 1, §IV eqs. 2–8, §V eqs. 9–11, §VI Algorithms 1–2 via ``ido_orient``).

Encoding a submap grid (``encode``):

1. Holes: every cell without data is filled by DCT-PLS (``mapping.inpaint``); the
   coverage mask (``base.encode_mask``) goes into the payload and the decoder restores
   NaN outside it.
2. Blocks (eqs. 2–3): the grid is padded up to whole J×J blocks (``ceil(a/J)×ceil(b/J)``
   instead of the paper's ``floor``): the padding cells are DCT-PLS extrapolations and
   are cropped on decode, so the whole submap is restored. Blocks holding no covered
   cell are not transmitted (the decoder knows them from the mask).
3. Main orientation θ of each block (``mapping.orientation.main_orientations``); the
   aligned block (eq. 4) is sampled bilinearly from the filled grid at
   ``centre + R(θ)·offset``, so it has no empty corners.
4. Centre depth subtraction (eq. 5) and nearest codeword (eq. 6) in
   ``V = {k_i·W}`` (eq. 1): one matmul gives ``b·w`` for all words; for each word the
   best scale is the one nearest ``k* = b·w/|w|²`` (the error is quadratic in ``k``).
   Default ``depth_fit="offset"``: shapes and words are compared mean-removed and D is
   the codeword's least-squares offset (≈ the centre depth, lower error);
   ``depth_fit="centre"`` is eq. 5 exactly.
5. Packing (eq. 8, with a deviation): I = ``scale_index·W + word_index`` as uint16;
   D as an offset from the submap's minimum centre depth, ``round((d − d_min)/step)`` as
   uint8 with ``step = (d_max − d_min)/255`` (eq. 8 as printed, ``f_d = 255/d_min``,
   overflows for positive-down depths and gives metre-sized steps at 500 m depth), or
   with a fixed ``depth_step_m`` as uint8/uint16; O as uint8 over [0, 2π)
   (``round(θ·256/2π) mod 256``, 1.41° steps) instead of ``255/θ_max``.

Payload layout (little endian; ``packet_size`` computes it)::

    common header (18 B, base.py; flags = mode | d16<<2 | ess_format<<3)
    coverage mask (base.encode_mask)
    codebook tag u16 | d_min f32 | d_step f32 | [n_ess u16 if mode = essential]
    I  u16 × n_active   (blocks in row-major order of the block grid, active only)
    D  u8 × n_active    (u16 if the d16 flag is set)
    [ess indices: bitmap ceil(n_active/8) B | u8 × n_ess | u16 × n_ess — the smallest]
    O  u8 × n_O         (n_O = n_active for IDO, n_ess for ID(O)-N, 0 for ID)

Modes: 0 = ID (no orientations; estimated by Algorithm 1), 1 = IDO (all), 2 = ID(O)-N
(Algorithm 2: the N blocks with the highest error after an ID restoration send theirs).

Decoding (eqs. 9–11): codeword·scale + D, rotate back by θ (default: each rotated
codeword also covers a 2-cell ring round its block at weight ``blend_ring_weight``;
0 = the paper's own-cells-only), fill the cells still empty by DCT-PLS, Gaussian
smoothing (``smooth_sigma_cells``), crop, NaN outside coverage.
"""

from __future__ import annotations

import functools
import struct
import zlib
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator
from scipy import ndimage

from cslam_sim.codecs.base import (
    CODECS,
    CodecContext,
    decode_mask,
    encode_mask,
    header_grid,
    pack_header,
    unpack_header,
)
from cslam_sim.codecs.index_packing import (
    INDEX_BITMAP,
    INDEX_U8,
    INDEX_U16,
    index_bytes,
    index_format,
    pack_indices,
    unpack_indices,
)
from cslam_sim.codecs.ido_orient import (
    SearchBudget,
    block_errors,
    estimate_orientations_banded,
    orientation_errors_deg,
    pad_blocks,
    select_essential,
    single_thread_blas,
)
from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError, DecodeError
from cslam_sim.mapping.inpaint import inpaint_dctpls
from cslam_sim.mapping.orientation import main_orientations, rotate_blocks

CODEC_ID = 0x49
"""Codec id byte of ID(O) in the common header ('I')."""
VERSION = 1
MODE_ID, MODE_IDO, MODE_ESSENTIAL = 0, 1, 2
ESS_BITMAP, ESS_U8, ESS_U16 = INDEX_BITMAP, INDEX_U8, INDEX_U16
"""Formats of the essential-orientation indices (``cslam_sim.codecs.index_packing``)."""
ess_format = index_format
_SUB = struct.Struct("<Hff")
_MARGIN = 2
"""Extra cells around the block grid so rotated sampling stays inside (J=9 needs 1.7)."""
_MAX_ABS_DEPTH_M = 1.0e6
_ENCODE_FILL_ITER = 15
"""DCT-PLS iterations of the encoder's hole/padding fill."""
_MAX_SEARCH_BLOCKS = 1024
"""Orientation search: blocks per band (memory ~0.2 MB per block)."""
_BLEND_PAD = 2
"""Ring (cells) around each block that its rotated codeword also covers when blending."""
_DECODE_FILL_ITER = 10
"""DCT-PLS iterations of the decoder's corner fill (gaps of 1–2 cells)."""
_O_LEVELS = 256
DEFAULT_SCALES = [float(0.25 * 2.0 ** (k / 2.0)) for k in range(13)]
"""13 geometric scaling factors 0.25 … 16 (ratio √2)."""


class IdoParams(BaseModel):
    """Parameters of the ID(O) codec (labels ``id``, ``ido``, ``ido-N``)."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["ido", "id"] = Field("ido", description="Codec kind; `id` = ID(O) with orientations 0.")
    orientations: int | Literal["all"] = Field(
        "all", description="Main orientations transmitted: `all` (IDO), 0 (ID: all estimated), "
        "or N (ID(O)-N: the N essential ones of Algorithm 2).")
    words: int = Field(4096, gt=0, le=65536, description="Shape BoW size W; must match the vocabulary.")
    scales: list[float] = Field(
        default_factory=lambda: list(DEFAULT_SCALES), min_length=1,
        description="Codebook scaling factors k_i (eq. 1), > 0; words × scales ≤ 65536.")
    block: int = Field(9, ge=3, le=31, description="Block size J in cells (odd); must match the vocabulary.")
    smooth_sigma_cells: float = Field(0.8, ge=0.0, le=10.0,
                                      description="Gaussian smoothing after restoration, in cells (0 = off).")
    blend_ring_weight: float = Field(
        0.2, ge=0.0, le=1.0, description="Restoration: weight of a rotated codeword on the "
        "2-cell ring around its own block (overlap blending; own cells weigh 1); 0 = each block "
        "fills only its own cells and DCT-PLS fills the corners (the paper).")
    fill_s: float = Field(0.01, gt=0.0, le=100.0,
                          description="DCT-PLS smoothing parameter of the hole and corner fills.")
    depth_fit: Literal["centre", "offset"] = Field(
        "offset", description="D per block: `centre` = the centre cell's depth (eq. 5); "
        "`offset` = the least-squares offset of the chosen codeword (lower error).")
    depth_step_m: float | None = Field(
        None, gt=0.0, description="Fixed quantisation step of the centre depths D (uint8, or uint16 "
        "when the range needs it); None = (max − min)/255 in uint8.")
    essential_rounds: int = Field(1, ge=1, le=10,
                                  description="ID(O)-N: pick the N essential orientations in this "
                                  "many rounds, re-estimating the rest in between (the paper: 1).")
    max_bytes: int | None = Field(
        None, ge=64, le=65535,
        description="Payload budget (bytes, the codec's own header included): a payload that would "
        "be larger sends the orientations of only the N essential blocks (ID(O)-N, Algorithm 2) "
        "with the largest N that fits, or none (ID) when even one does not; a grid whose ID "
        "payload is still larger is sent as ID, over the budget. None = no budget.")
    search_angles: int = Field(72, ge=8, le=720,
                               description="Orientation estimation: coarse angles over 360°.")
    search_levels: int = Field(3, ge=0, le=8,
                               description="Orientation estimation: coarse-to-fine refinement levels.")
    search_sweeps: int = Field(4, ge=1, le=50,
                               description="Orientation estimation: coordinate-descent sweeps per level.")
    coarse_weight: float = Field(0.5, ge=0.0, le=100.0,
                                 description="Orientation estimation: weight of E^r (coarse-map term) "
                                 "relative to E^b (the paper: 1).")
    search_pad_cells: int = Field(2, ge=1, le=4,
                                  description="Orientation estimation: pad width of each block; "
                                  "neighbours overlap 2·pad cells (the paper: 1).")

    @model_validator(mode="after")
    def _check(self) -> IdoParams:
        if self.kind == "id" and self.orientations != 0:
            raise ValueError("kind `id` means orientations 0")
        if isinstance(self.orientations, int) and self.orientations < 0:
            raise ValueError("orientations must be >= 0 or 'all'")
        if self.block % 2 == 0:
            raise ValueError("block must be odd (the centre cell carries the depth)")
        if any(not (k > 0 and np.isfinite(k)) for k in self.scales):
            raise ValueError("scales must be finite and > 0")
        if len(set(self.scales)) != len(self.scales):
            raise ValueError("scales must be distinct")
        if self.words * len(self.scales) > 65536:
            raise ValueError("words × len(scales) must fit uint16 (≤ 65536)")
        return self

    @property
    def label(self) -> str:
        if self.orientations == "all":
            return "ido"
        return "id" if self.orientations == 0 else f"ido-{self.orientations}"

    def budget(self) -> SearchBudget:
        return SearchBudget(self.search_angles, self.search_levels, self.search_sweeps,
                            self.coarse_weight, self.search_pad_cells)


# -- codebook (eq. 1, eq. 6) ------------------------------------------------------------

@dataclass(frozen=True)
class Codebook:
    """``V = {k_i·W}``: centre-zeroed words (W, J²) float32 and sorted scales (F,)."""

    words: np.ndarray
    scales: np.ndarray
    block: int
    tag: int
    """16-bit fingerprint of words and scales, checked on decode."""

    @classmethod
    def build(cls, vocabulary: np.ndarray, scales: list[float], block: int) -> Codebook:
        v = np.asarray(vocabulary, dtype=np.float32)
        if v.ndim != 2 or v.shape[1] != block * block or not np.isfinite(v).all():
            raise ConfigError("codec.block", f"vocabulary of shape {v.shape} is not finite (W, {block}²)")
        centre = (block * block) // 2
        words = np.ascontiguousarray(v - v[:, centre:centre + 1])  # eq. 5 convention
        k = np.array(sorted(scales), dtype=np.float32)
        tag = zlib.crc32(words.tobytes() + k.tobytes()) & 0xFFFF
        return cls(words, k, block, tag)

    @property
    def size(self) -> int:
        return int(self.words.shape[0] * self.scales.shape[0])

    def vectors(self, index: np.ndarray) -> np.ndarray:
        """Codewords ``k·w`` (n, J²) float64 of codebook indices."""
        n_words = self.words.shape[0]
        index = np.asarray(index, dtype=np.int64)
        return self.scales[index // n_words, None].astype(float) * self.words[index % n_words]

    def nearest(self, shapes: np.ndarray, weights: np.ndarray | None = None,
                free_offset: bool = False) -> np.ndarray:
        """Index of the nearest codeword (eq. 6) of every row of ``shapes`` (n, J²).

        With ``weights`` (n, J²) the error is the weighted one, ``Σ m(b − k·w)²``; with
        ``free_offset`` it is ``min_c |b − k·w − c|²`` (mean-removed shapes and words;
        unweighted only). Per word the
        best scale is the one nearest ``k* = (m⊙b)·w / m·w²``: the error is quadratic."""
        b = np.asarray(shapes, dtype=np.float32)
        if b.shape[0] == 0:
            return np.zeros(0, dtype=np.int64)
        words_t, squares_t = self._transposed_zero_mean if free_offset else self._transposed
        if free_offset:
            b = b - b.mean(axis=1, keepdims=True)
            weights = None
        with single_thread_blas():
            if weights is None:
                dot = b @ words_t                                            # (n, W)
                norm2 = squares_t.sum(axis=0, keepdims=True)                 # (1, W)
            else:
                m = np.asarray(weights, dtype=np.float32)
                dot = (m * b) @ words_t
                norm2 = m @ squares_t
        k_star = dot / np.maximum(norm2, np.float32(1e-12))
        f = np.zeros(dot.shape, dtype=np.uint8)
        for mid in 0.5 * (self.scales[1:] + self.scales[:-1]):
            f += k_star > mid
        k = self.scales[f]
        err = k * (k * norm2 - 2.0 * dot)                                    # |b|² dropped
        w = np.argmin(err, axis=1)
        rows = np.arange(b.shape[0])
        return f[rows, w].astype(np.int64) * self.words.shape[0] + w

    @functools.cached_property
    def _transposed_zero_mean(self) -> tuple[np.ndarray, np.ndarray]:
        """As ``_transposed`` for the mean-removed words."""
        zm = self.words - self.words.mean(axis=1, keepdims=True)
        return np.ascontiguousarray(zm.T), np.ascontiguousarray((zm**2).T)

    def word_means(self, index: np.ndarray) -> np.ndarray:
        """Mean of the (centre-zero) codewords ``k·w`` of ``index``."""
        return self.vectors(index).mean(axis=1)

    @functools.cached_property
    def _transposed(self) -> tuple[np.ndarray, np.ndarray]:
        """Words and squared words as contiguous (J², W) float32 (fast matmuls)."""
        return np.ascontiguousarray(self.words.T), np.ascontiguousarray((self.words**2).T)


def default_vocabulary() -> np.ndarray:
    """The shipped Shape BoW vocabulary (``mapping.bow.load_vocabulary``)."""
    from cslam_sim.mapping.bow import VOCAB_PATH, load_vocabulary

    try:
        return np.asarray(load_vocabulary(), dtype=np.float32)
    except FileNotFoundError:
        raise ConfigError(str(VOCAB_PATH), "no Shape BoW vocabulary; run `cslam-sim train-bow`") from None


# -- block geometry ---------------------------------------------------------------------

@dataclass(frozen=True)
class BlockLayout:
    """Block grid of a ``rows×cols`` raster: ``nb = (ceil(rows/J), ceil(cols/J))`` blocks;
    ``active`` (row-major flat indices) are the blocks with at least one covered cell."""

    rows: int
    cols: int
    block: int
    active: np.ndarray

    @classmethod
    def from_mask(cls, mask: np.ndarray, block: int) -> BlockLayout:
        rows, cols = mask.shape
        nbr, nbc = -(-rows // block), -(-cols // block)
        padded = np.zeros((nbr * block, nbc * block), dtype=bool)
        padded[:rows, :cols] = mask
        any_cov = padded.reshape(nbr, block, nbc, block).any(axis=(1, 3))
        return cls(rows, cols, block, np.flatnonzero(any_cov.ravel()))

    @property
    def nb(self) -> tuple[int, int]:
        return (-(-self.rows // self.block), -(-self.cols // self.block))

    @property
    def n_active(self) -> int:
        return int(self.active.size)

    def block_rc(self) -> np.ndarray:
        """(n_active, 2) block row/col of each active block."""
        return np.stack(np.divmod(self.active, self.nb[1]), axis=1)

    def centres(self, margin: int) -> np.ndarray:
        """(n_active, 2) centre cell (row, col) of active blocks in a canvas with margin."""
        half = (self.block - 1) // 2
        return self.block_rc() * self.block + half + margin


def sample_aligned(canvas: np.ndarray, centres: np.ndarray, theta: np.ndarray, block: int) -> np.ndarray:
    """Blocks aligned to their main orientation (eq. 4): content rotated by −θ, i.e.
    ``aligned[p] = canvas[centre + R(θ)·p]`` (bilinear), shape (n, J, J). ``canvas`` may
    be a stack (c, H, W) of rasters sampled alike -> (c, n, J, J)."""
    half = (block - 1) / 2.0
    off = np.arange(block) - half
    dy, dx = np.meshgrid(off, off, indexing="ij")
    c = np.cos(theta)[:, None, None]
    s = np.sin(theta)[:, None, None]
    src_r = centres[:, 0, None, None] + s * dx + c * dy
    src_c = centres[:, 1, None, None] + c * dx - s * dy
    coords = np.stack([src_r.ravel(), src_c.ravel()])
    layers = canvas if canvas.ndim == 3 else canvas[None]
    out = np.stack([ndimage.map_coordinates(layer, coords, order=1, mode="nearest")
                    for layer in layers]).reshape(len(layers), theta.shape[0], block, block)
    return out if canvas.ndim == 3 else out[0]


def _canvas(z: np.ndarray, mask: np.ndarray, layout: BlockLayout, fill_s: float) -> np.ndarray:
    """The grid on the padded block canvas (+margin), every unknown cell DCT-PLS filled.
    The codeword search then uses all J² cells of a block, filled ones included: a
    coverage-weighted search (``Codebook.nearest(..., weights)``) was tried and gave the
    same IDO error but worse ID orientation estimates (unconstrained block parts)."""
    nbr, nbc = layout.nb
    j = layout.block
    canvas = np.full((nbr * j + 2 * _MARGIN, nbc * j + 2 * _MARGIN), np.nan)
    inner = (slice(_MARGIN, _MARGIN + layout.rows), slice(_MARGIN, _MARGIN + layout.cols))
    canvas[inner] = np.where(mask, z, np.nan)
    return inpaint_dctpls(canvas, s=fill_s, n_iter=_ENCODE_FILL_ITER, keep_known=True)


# -- restoration (eqs. 9–11) ------------------------------------------------------------

def codeword_blocks(codebook: Codebook, index: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
    """``M̌_i = V_{I_i} + m_i^c`` (eq. 10), shape (n, J, J)."""
    j = codebook.block
    return codebook.vectors(index).reshape(-1, j, j) + depth_m[:, None, None]


def _blend_blocks(codebook: Codebook, layout: BlockLayout, index: np.ndarray, depth_m: np.ndarray,
                  theta: np.ndarray, ring_weight: float) -> np.ndarray:
    """Rotated codewords pasted with overlap: each block's codeword, padded by
    ``_BLEND_PAD`` cells (linear extrapolation), rotated by θ and accumulated over its
    own cells (weight 1) and the ring around them (``ring_weight``); a cell takes the
    weighted mean of the blocks covering it, NaN where none does."""
    j, e = layout.block, _BLEND_PAD
    nbr, nbc = layout.nb
    size = j + 2 * e
    rot = rotate_blocks(pad_blocks(codeword_blocks(codebook, index, depth_m), e), theta)
    weight = np.full((size, size), ring_weight)
    weight[e:e + j, e:e + j] = 1.0
    w = np.where(np.isfinite(rot), weight, 0.0)
    acc = np.zeros((nbr * j + 2 * e, nbc * j + 2 * e))
    wsum = np.zeros_like(acc)
    rc = layout.block_rc()
    rr = (rc[:, 0, None] * j + np.arange(size)[None, :])[:, :, None]
    cc = (rc[:, 1, None] * j + np.arange(size)[None, :])[:, None, :]
    np.add.at(acc, (rr, cc), np.where(w > 0, rot, 0.0) * w)
    np.add.at(wsum, (rr, cc), w)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = acc / wsum
    return out[e:e + nbr * j, e:e + nbc * j]


def restore(codebook: Codebook, layout: BlockLayout, index: np.ndarray, depth_m: np.ndarray,
            theta: np.ndarray, params: IdoParams) -> np.ndarray:
    """Restored raster (rows, cols), filled everywhere (no mask applied): eqs. 10–11,
    DCT-PLS for the cells no rotated codeword covers, Gaussian smoothing."""
    j = layout.block
    nbr, nbc = layout.nb
    canvas = np.full((nbr * j, nbc * j), np.nan)
    if layout.n_active == 0:
        return canvas[:layout.rows, :layout.cols]
    if params.blend_ring_weight > 0:
        canvas = _blend_blocks(codebook, layout, index, depth_m, theta, params.blend_ring_weight)
    else:
        blocks = rotate_blocks(codeword_blocks(codebook, index, depth_m), theta)  # eq. 11
        rc = layout.block_rc()
        view = canvas.reshape(nbr, j, nbc, j)
        view[rc[:, 0], :, rc[:, 1], :] = blocks
    if not np.isfinite(canvas).all():
        canvas = inpaint_dctpls(canvas, s=params.fill_s, n_iter=_DECODE_FILL_ITER, keep_known=True,
                                s_start=params.fill_s)
    if params.smooth_sigma_cells > 0:
        canvas = ndimage.gaussian_filter(canvas, params.smooth_sigma_cells, mode="nearest")
    return canvas[:layout.rows, :layout.cols]


# -- quantisation (eq. 8) ---------------------------------------------------------------

def quantise_depths(d: np.ndarray, step_m: float | None) -> tuple[np.ndarray, float, float, bool]:
    """``(q, d_min, step, wide)``: D as offsets from the minimum; ``wide`` = uint16."""
    if d.size == 0:
        return np.zeros(0, dtype=np.uint8), 0.0, 0.0, False
    d_min = float(np.float32(d.min()))
    span = float(d.max()) - d_min
    if step_m is None:
        step = float(np.float32(span / 255.0)) if span > 0 else 0.0
        if step > 0 and round(span / step) > 255:
            step = float(np.nextafter(np.float32(step), np.float32(np.inf)))
        wide = False
    else:
        step = float(np.float32(step_m))
        wide = span / step > 255.0
        if span / step > 65535.0:
            step = float(np.float32(span / 65535.0 * (1 + 1e-6)))
    top = 65535 if wide else 255
    q = np.zeros(d.size) if step == 0 else np.clip(np.rint((d - d_min) / step), 0, top)
    return q.astype(np.uint16 if wide else np.uint8), d_min, step, wide


def quantise_angles(theta: np.ndarray) -> np.ndarray:
    return (np.rint(np.mod(theta, 2 * np.pi) * _O_LEVELS / (2 * np.pi)).astype(np.int64) % _O_LEVELS).astype(np.uint8)


def dequantise_angles(q: np.ndarray) -> np.ndarray:
    return q.astype(float) * (2 * np.pi / _O_LEVELS)


def packet_size(mask_bytes: int, n_active: int, mode: int, n_ess: int = 0, wide_depth: bool = False) -> int:
    """Payload bytes of the documented layout (module docstring)."""
    from cslam_sim.codecs.base import HEADER_BYTES

    size = HEADER_BYTES + mask_bytes + _SUB.size + (2 if mode == MODE_ESSENTIAL else 0)
    size += n_active * (2 + (2 if wide_depth else 1))
    if mode == MODE_IDO:
        size += n_active
    elif mode == MODE_ESSENTIAL:
        size += index_bytes(ess_format(n_active, n_ess), n_active, n_ess) + n_ess
    return size


# -- the codec ------------------------------------------------------------------------------

@dataclass(frozen=True)
class IdoEncoding:
    """Everything the encoder computed (what ``encode`` packs), for benchmarks/MEOE."""

    layout: BlockLayout
    mask: np.ndarray
    index: np.ndarray
    """(n_active,) codebook indices I."""
    depth_q: np.ndarray
    d_min: float
    d_step: float
    wide_depth: bool
    theta_q: np.ndarray
    """(n_active,) uint8 quantised main orientations (the 'true' ones for MEOE)."""
    mode: int
    essential: np.ndarray
    """Sorted active-block positions whose orientation is sent (mode 2)."""

    @property
    def theta(self) -> np.ndarray:
        return dequantise_angles(self.theta_q)

    @property
    def depth_m(self) -> np.ndarray:
        return self.d_min + self.depth_q.astype(float) * self.d_step


@dataclass(frozen=True)
class IdoDecoding:
    grid: Grid
    theta: np.ndarray
    """(n_active,) orientations used for the restoration (sent or estimated)."""
    estimated: np.ndarray
    """(n_active,) True where the orientation was estimated."""


class IdoCodec:
    """ID / IDO / ID(O)-N codec (see module docstring)."""

    codec_id = CODEC_ID

    def __init__(self, params: IdoParams) -> None:
        self.params = params
        self.label = params.label
        self._cache: tuple[Any, Codebook] | None = None
        """(vocabulary object the codebook was built from, codebook)."""

    # codebook -----------------------------------------------------------------------
    def codebook(self, ctx: CodecContext) -> Codebook:
        """The codebook from ``ctx.assets['vocabulary']`` (a (W, J²) array or a
        ``mapping.bow.Vocabulary``) or, if absent, the shipped Shape BoW."""
        vocab = ctx.assets.get("vocabulary")
        if vocab is None:
            vocab = ctx.assets.setdefault("vocabulary", default_vocabulary())
        if self._cache is None or self._cache[0] is not vocab:
            source = vocab
            vocab = np.asarray(getattr(vocab, "words", vocab))
            p = self.params
            if vocab.ndim != 2 or vocab.shape[0] != p.words or vocab.shape[1] != p.block ** 2:
                raise ConfigError("codec.words", f"vocabulary has shape {vocab.shape}, params "
                                  f"need ({p.words}, {p.block}²)")
            self._cache = (source, Codebook.build(vocab, p.scales, p.block))
        return self._cache[1]

    # encode -------------------------------------------------------------------------
    def analyse(self, grid: Grid, ctx: CodecContext) -> IdoEncoding:
        """Eqs. 2–8 (+ Algorithm 2 for ID(O)-N) without packing."""
        p = self.params
        cb = self.codebook(ctx)
        z = np.asarray(grid.z, dtype=float)
        mask = np.isfinite(z)
        layout = BlockLayout.from_mask(mask, p.block)
        n = layout.n_active
        if n == 0:
            return IdoEncoding(layout, mask, np.zeros(0, np.int64), np.zeros(0, np.uint8), 0.0, 0.0,
                               False, np.zeros(0, np.uint8), MODE_IDO, np.zeros(0, np.int64))
        canvas = _canvas(z, mask, layout, p.fill_s)
        centres = layout.centres(_MARGIN)
        half = (p.block - 1) // 2
        blocks = np.stack([canvas[r - half:r + half + 1, c - half:c + half + 1] for r, c in centres])
        theta_q = quantise_angles(main_orientations(blocks, grid.resolution_m))
        aligned = sample_aligned(canvas, centres, dequantise_angles(theta_q), p.block)  # eq. 4
        depth = canvas[centres[:, 0], centres[:, 1]]
        shapes = (aligned - depth[:, None, None]).reshape(n, -1)                       # eq. 5
        if p.depth_fit == "offset":
            index = cb.nearest(shapes, free_offset=True)
            depth = depth + shapes.mean(axis=1) - cb.word_means(index)
        else:
            index = cb.nearest(shapes)                                                 # eq. 6
        depth_q, d_min, d_step, wide = quantise_depths(depth, p.depth_step_m)
        count = self._orientation_count(n, mask, wide)
        mode, essential = self._mode(n, count)
        enc = IdoEncoding(layout, mask, index, depth_q, d_min, d_step, wide, theta_q, mode, essential)
        if mode == MODE_ESSENTIAL:
            essential = self._essential(enc, cb, canvas, mask, count)
            enc = IdoEncoding(layout, mask, index, depth_q, d_min, d_step, wide, theta_q, mode, essential)
        return enc

    def _orientation_count(self, n_active: int, mask: np.ndarray, wide_depth: bool) -> int:
        """How many main orientations go into the payload: ``orientations`` (all = every
        active block), cut to the largest count whose payload fits ``max_bytes`` (the
        coverage mask is coded for its length only then)."""
        o = self.params.orientations
        want = n_active if o == "all" else min(int(o), n_active)
        budget = self.params.max_bytes
        if budget is None:
            return want
        mask_bytes = len(encode_mask(mask))

        def size(count: int) -> int:
            mode = MODE_IDO if count >= n_active else MODE_ID if count == 0 else MODE_ESSENTIAL
            return packet_size(mask_bytes, n_active, mode, count, wide_depth)

        if size(want) <= budget:
            return want
        # below all, the payload grows with the count (an index and an angle each): the
        # largest count that fits, by bisection over [0, want)
        lo, hi = 0, want - 1
        if size(lo) > budget:
            return 0
        while lo < hi:
            mid = (lo + hi + 1) // 2
            lo, hi = (mid, hi) if size(mid) <= budget else (lo, mid - 1)
        return lo

    def _mode(self, n_active: int, count: int) -> tuple[int, np.ndarray]:
        if count >= n_active:
            return MODE_IDO, np.arange(n_active)
        if count == 0:
            return MODE_ID, np.zeros(0, np.int64)
        return MODE_ESSENTIAL, np.zeros(0, np.int64)

    def _essential(self, enc: IdoEncoding, cb: Codebook, canvas: np.ndarray, mask: np.ndarray,
                   total: int) -> np.ndarray:
        """Algorithm 2: the ``total`` blocks with the highest error (eq. 18, covered cells)
        after an ID restoration. With ``essential_rounds`` R > 1 the picks are made in R
        rounds, each re-estimating the others with the picks so far held fixed."""
        lay = enc.layout
        truth = canvas[_MARGIN:_MARGIN + lay.rows, _MARGIN:_MARGIN + lay.cols]
        rounds = max(1, min(self.params.essential_rounds, total))
        chosen = np.zeros(0, np.int64)
        fixed = np.full(lay.n_active, np.nan)
        for r in range(rounds):
            theta = self._estimate(cb, lay, enc.index, enc.depth_m, fixed if chosen.size else None)
            restored = restore(cb, lay, enc.index, enc.depth_m, theta, self.params)
            err = block_errors(restored, truth, mask, lay.block, lay.block_rc())
            err[chosen] = -np.inf
            want = total * (r + 1) // rounds - chosen.size
            chosen = np.sort(np.concatenate([chosen, select_essential(err, want)]))
            fixed[chosen] = enc.theta[chosen]
        return chosen

    def pack(self, grid: Grid, enc: IdoEncoding) -> bytes:
        """The payload (layout in the module docstring)."""
        n, n_ess = enc.layout.n_active, enc.essential.size
        fmt = ess_format(n, n_ess) if enc.mode == MODE_ESSENTIAL else 0
        flags = enc.mode | (int(enc.wide_depth) << 2) | (fmt << 3)
        out = bytearray(pack_header(CODEC_ID, VERSION, grid, flags))
        out += encode_mask(enc.mask)
        out += _SUB.pack(self.codebook_tag, enc.d_min, enc.d_step)
        if enc.mode == MODE_ESSENTIAL:
            out += struct.pack("<H", n_ess)
        out += enc.index.astype("<u2").tobytes()
        out += enc.depth_q.astype("<u2" if enc.wide_depth else "u1").tobytes()
        if enc.mode == MODE_IDO:
            out += enc.theta_q.tobytes()
        elif enc.mode == MODE_ESSENTIAL:
            out += pack_indices(fmt, enc.essential, n)
            out += enc.theta_q[enc.essential].tobytes()
        return bytes(out)

    @property
    def codebook_tag(self) -> int:
        if self._cache is None:
            raise RuntimeError("codebook not loaded")
        return self._cache[1].tag

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        return self.pack(grid, self.analyse(grid, ctx))

    # decode -------------------------------------------------------------------------
    def _estimate(self, cb: Codebook, lay: BlockLayout, index: np.ndarray, depth_m: np.ndarray,
                  fixed: np.ndarray | None) -> np.ndarray:
        """Algorithm 1 over the active blocks (in bands of block rows on large grids)."""
        return estimate_orientations_banded(codeword_blocks(cb, index, depth_m), lay.block_rc(), lay.nb,
                                            depth_m, fixed, self.params.budget(), _MAX_SEARCH_BLOCKS)

    def decode_detailed(self, data: bytes, ctx: CodecContext) -> IdoDecoding:
        """Decode and also return the orientations used (for MEOE)."""
        cb = self.codebook(ctx)
        hdr, body = unpack_header(bytes(data), CODEC_ID, VERSION)
        mode, wide, fmt = hdr.flags & 3, bool(hdr.flags >> 2 & 1), hdr.flags >> 3
        if mode > MODE_ESSENTIAL or fmt > ESS_U16 or (mode != MODE_ESSENTIAL and fmt):
            raise DecodeError(f"bad ID(O) flags 0x{hdr.flags:02x}")
        mask, used = decode_mask(body, (hdr.rows, hdr.cols))
        lay = BlockLayout.from_mask(mask, cb.block)
        n = lay.n_active
        reader = _Reader(body[used:])
        tag, d_min, d_step = _SUB.unpack(reader.take(_SUB.size))
        if tag != cb.tag:
            raise DecodeError(f"payload codebook tag 0x{tag:04x} does not match 0x{cb.tag:04x}")
        if not (np.isfinite(d_min) and np.isfinite(d_step) and abs(d_min) < _MAX_ABS_DEPTH_M
                and 0.0 <= d_step < _MAX_ABS_DEPTH_M / 65536):
            raise DecodeError("bad depth offset/step")
        n_ess = struct.unpack("<H", reader.take(2))[0] if mode == MODE_ESSENTIAL else 0
        if n_ess > n or (mode == MODE_ESSENTIAL and fmt == ESS_U8 and n > 256):
            raise DecodeError("bad essential-orientation count or format")
        index = np.frombuffer(reader.take(2 * n), "<u2").astype(np.int64)
        if index.size and index.max() >= cb.size:
            raise DecodeError(f"codebook index {index.max()} out of range ({cb.size} words)")
        depth_q = np.frombuffer(reader.take(n * (2 if wide else 1)), "<u2" if wide else "u1")
        depth_m = d_min + depth_q.astype(float) * d_step
        fixed = np.full(n, np.nan)
        if mode == MODE_IDO:
            fixed = dequantise_angles(np.frombuffer(reader.take(n), np.uint8))
        elif mode == MODE_ESSENTIAL:
            ess = unpack_indices(fmt, reader.take(index_bytes(fmt, n, n_ess)), n, n_ess, "essential-orientation")
            fixed[ess] = dequantise_angles(np.frombuffer(reader.take(n_ess), np.uint8))
        if reader.remaining:
            raise DecodeError(f"{reader.remaining} trailing bytes after the ID(O) body")
        estimated = ~np.isfinite(fixed)
        theta = fixed if not estimated.any() else self._estimate(cb, lay, index, depth_m, fixed)
        z = restore(cb, lay, index, depth_m, theta, self.params)
        out = np.where(mask, z, np.nan).astype(np.float32)
        return IdoDecoding(header_grid(hdr, out), theta, estimated)

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        return self.decode_detailed(data, ctx).grid


class _Reader:
    """Bounded reader: truncation is a DecodeError."""

    def __init__(self, buf: memoryview) -> None:
        self.buf, self.pos = buf, 0

    @property
    def remaining(self) -> int:
        return len(self.buf) - self.pos

    def take(self, n: int) -> bytes:
        if self.pos + n > len(self.buf):
            raise DecodeError(f"truncated ID(O) body: need {n} bytes at offset {self.pos}")
        out = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        return out


@CODECS.register("ido", config=IdoParams, presets={"id": {"orientations": 0}})
def make_ido(params: IdoParams | dict[str, Any] | None = None) -> IdoCodec:
    """Factory registered in ``CODECS`` (kinds ``ido``, alias ``id``)."""
    if params is None:
        params = IdoParams()
    elif isinstance(params, dict):
        params = IdoParams.model_validate(params)
    return IdoCodec(params)


__all__ = ["Codebook", "IdoCodec", "IdoDecoding", "IdoEncoding", "IdoParams", "make_ido",
           "orientation_errors_deg", "packet_size", "restore"]

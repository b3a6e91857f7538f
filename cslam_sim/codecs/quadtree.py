"""Quad-tree baseline codec with a min–max split threshold (ID(O) paper §II-A [33] and
Table I "Quad", threshold 1:3:30 m).

The grid is embedded in the smallest power-of-two square of side ``S``; a node of level
``k`` is an ``S/2^k`` square clipped to the grid (nodes wholly outside are absent). A node
is split while the depth range (max − min of the hole-filled grid) inside it exceeds
``threshold_m``; single cells are always leaves. Each leaf stores its mean depth,
quantised at ``threshold_m/4`` above the grid minimum (so quantisation adds at most
threshold/8 to the within-leaf error; the step is widened if more than 24 bits would be
needed). Restoration paints every leaf with its value (hence the blocking artefacts the
paper reports).

Body (after the common header and coverage mask)::

    offset_m f32 | step_m f32 | value_bits u8 (1–24) |
    bit stream: split flags in breadth-first order (one per present node above the
    single-cell level; the children of a split node in (row, col) offset order
    (0,0), (0,1), (1,0), (1,1), i.e. SW, SE, NW, NE), then one ``value_bits``-bit
    unsigned value per leaf in the same breadth-first order, MSB first, zero-padded
    to a whole byte.

The decoder walks the tree level by level (vectorised), so its work is bounded by the
grid size from the header and by the number of bits actually present.
"""

from __future__ import annotations

import math
import struct
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cslam_sim.codecs.base import CODECS, CodecContext
from cslam_sim.codecs.common import (
    prepare_grid,
    quantise_depths,
    read_frame,
    restore_grid,
    write_frame,
)
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError

CODEC_ID = 5
VERSION = 1
MAX_VALUE_BITS = 24
_CHILD_OFFSETS = np.array([(0, 0), (0, 1), (1, 0), (1, 1)])


class QuadtreeParams(BaseModel):
    """Quad-tree with leaf means."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["quadtree"] = Field("quadtree", description="Codec kind.")
    threshold_m: float = Field(
        1.0, gt=0, le=10_000,
        description="Min–max split threshold in metres: a node is split while max − min of "
        "its depths exceeds it (Table I sweeps 1:3:30).",
    )


def _levels(shape: tuple[int, int]) -> int:
    """``K`` with ``S = 2^K`` the smallest power-of-two side holding the grid."""
    return max(0, math.ceil(math.log2(max(shape))))


def _halve(a: np.ndarray, f: np.ufunc) -> np.ndarray:
    """Reduce 2×2 groups of a square power-of-two array with ``f``."""
    n = a.shape[0] // 2
    return f.reduce(f.reduce(a.reshape(n, 2, n, 2), axis=3), axis=1)


def _pyramids(z: np.ndarray, n_levels: int) -> list[tuple[np.ndarray, ...]]:
    """Per level ``k = 0..K``: (min, max, sum, count) of the clipped nodes."""
    side = 1 << n_levels
    rows, cols = z.shape
    pad = ((0, side - rows), (0, side - cols))
    lo = np.pad(z, pad, constant_values=np.inf)
    hi = np.pad(z, pad, constant_values=-np.inf)
    total = np.pad(z, pad, constant_values=0.0)
    count = np.pad(np.ones_like(z), pad, constant_values=0.0)
    out = [(lo, hi, total, count)]
    for _ in range(n_levels):
        lo, hi = _halve(lo, np.minimum), _halve(hi, np.maximum)
        total, count = _halve(total, np.add), _halve(count, np.add)
        out.append((lo, hi, total, count))
    return out[::-1]  # index = level k (0 = root)


def _children(bi: np.ndarray, bj: np.ndarray, node_side: int,
              shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Children (level k+1 indices) of the given nodes that intersect the grid."""
    ci = (2 * bi[:, None] + _CHILD_OFFSETS[None, :, 0]).ravel()
    cj = (2 * bj[:, None] + _CHILD_OFFSETS[None, :, 1]).ravel()
    keep = (ci * node_side < shape[0]) & (cj * node_side < shape[1])
    return ci[keep], cj[keep]


def build_tree(z: np.ndarray, threshold_m: float) -> tuple[list[np.ndarray], list[tuple]]:
    """Split flags per level and leaves ``(level, bi, bj, mean)`` per level."""
    n_levels = _levels(z.shape)
    pyr = _pyramids(z, n_levels)
    bi = np.zeros(1, dtype=np.int64)
    bj = np.zeros(1, dtype=np.int64)
    flags: list[np.ndarray] = []
    leaves: list[tuple] = []
    for k in range(n_levels + 1):
        lo, hi, total, count = pyr[k]
        if k == n_levels:
            split = np.zeros(bi.size, dtype=bool)
        else:
            split = (hi[bi, bj] - lo[bi, bj]) > threshold_m
            flags.append(split)
        leaf = ~split
        leaves.append((k, bi[leaf], bj[leaf], total[bi[leaf], bj[leaf]] / count[bi[leaf], bj[leaf]]))
        if not split.any():
            break
        bi, bj = _children(bi[split], bj[split], (1 << n_levels) >> (k + 1), z.shape)
    return flags, leaves


def _value_bits(span_m: float, step_m: float) -> int:
    levels = span_m / step_m + 1.0
    return int(min(MAX_VALUE_BITS, max(1, math.ceil(math.log2(levels)))))


def _paint(shape: tuple[int, int], n_levels: int, leaves: list[tuple], values: np.ndarray) -> np.ndarray:
    side = 1 << n_levels
    canvas = np.full((side, side), np.nan)
    pos = 0
    for k, bi, bj, _ in leaves:
        n = bi.size
        if n == 0:
            continue
        node_side = side >> k
        level_img = np.full((1 << k, 1 << k), np.nan)
        level_img[bi, bj] = values[pos:pos + n]
        pos += n
        up = np.repeat(np.repeat(level_img, node_side, axis=0), node_side, axis=1)
        canvas = np.where(np.isnan(canvas), up, canvas)
    return canvas[: shape[0], : shape[1]]


@CODECS.register("quadtree", config=QuadtreeParams)
class QuadtreeCodec:
    """Min–max quad-tree, leaf means."""

    codec_id = CODEC_ID

    def __init__(self, params: QuadtreeParams | None = None) -> None:
        self.params = params or QuadtreeParams()
        self.label = "quadtree"

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        filled, mask = prepare_grid(grid)
        thr = self.params.threshold_m
        flags, leaves = build_tree(filled, thr)
        means = np.concatenate([m for *_, m in leaves])
        span = float(np.ptp(filled))
        bits = _value_bits(span, thr / 4.0)
        q, offset, step = quantise_depths(means, thr / 4.0, 1 << bits)
        q = q.astype(np.int64)
        value_bits = ((q[:, None] >> np.arange(bits - 1, -1, -1)[None, :]) & 1).astype(np.uint8)
        stream = np.concatenate([np.concatenate(flags).astype(np.uint8) if flags else
                                 np.zeros(0, np.uint8), value_bits.ravel()])
        body = struct.pack("<ffB", offset, step, bits) + np.packbits(stream).tobytes()
        return write_frame(CODEC_ID, VERSION, grid, mask, body)

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        hdr, mask, body = read_frame(data, CODEC_ID, VERSION)
        offset, step = body.unpack("ff")
        (bits,) = body.unpack("B")
        if not step > 0 or not 1 <= bits <= MAX_VALUE_BITS:
            raise DecodeError(f"bad quad-tree quantisation (step {step}, {bits} bits)")
        raw = body.rest()
        stream = np.unpackbits(np.frombuffer(raw, dtype=np.uint8))
        shape = (hdr.rows, hdr.cols)
        leaves, used = _read_tree(stream, shape)
        n_leaves = sum(bi.size for _, bi, _, _ in leaves)
        need = used + n_leaves * bits
        if (need + 7) // 8 != len(raw):
            raise DecodeError(f"quad-tree body holds {len(raw)} bytes, the tree needs {(need + 7) // 8}")
        vbits = stream[used:need].reshape(n_leaves, bits).astype(np.int64)
        q = vbits @ (1 << np.arange(bits - 1, -1, -1, dtype=np.int64))
        z = _paint(shape, _levels(shape), leaves, offset + q * step)
        return restore_grid(hdr, z, mask)


def _read_tree(stream: np.ndarray, shape: tuple[int, int]) -> tuple[list[tuple], int]:
    """Leaves per level (as in ``build_tree``, without means) and the bits consumed."""
    n_levels = _levels(shape)
    bi = np.zeros(1, dtype=np.int64)
    bj = np.zeros(1, dtype=np.int64)
    pos = 0
    leaves: list[tuple] = []
    for k in range(n_levels + 1):
        if k == n_levels:
            split = np.zeros(bi.size, dtype=bool)
        else:
            if pos + bi.size > stream.size:
                raise DecodeError("quad-tree bit stream is truncated")
            split = stream[pos:pos + bi.size].astype(bool)
            pos += bi.size
        leaves.append((k, bi[~split], bj[~split], None))
        if not split.any():
            break
        bi, bj = _children(bi[split], bj[split], (1 << n_levels) >> (k + 1), shape)
    return leaves, pos

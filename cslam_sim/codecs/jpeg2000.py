"""JPEG 2000 baseline codec at a target compression ratio (ID(O) paper Table I
"JPEG 2K", CR 1:4:40), via OpenCV's OpenJPEG back end.

Body (after the common header and coverage mask)::

    offset_m f32 | step_m f32 | JPEG 2000 codestream (J2K, 16-bit grey, one tile)

The hole-filled depth is mapped linearly onto 0…65535 over its range. ``ratio`` is the
JPEG 2000 rate target relative to that 16-bit raster (OpenCV
``IMWRITE_JPEG2000_COMPRESSION_X1000 = 1000/ratio``), so the benchmark's CR (float32 input)
is about twice ``ratio`` plus the header overhead; OpenJPEG stops at its lossless size,
so large ``ratio`` values are honoured and small ones saturate. OpenCV writes a JP2 file;
only its codestream box content (``FF4F FF51 …``) is transmitted — the JP2 wrapper
(≈85 bytes of boxes with nothing the decoder needs) is dropped, and OpenCV decodes the
bare codestream. Before decoding, the SIZ segment is checked: one component, the
header's size, one tile. OpenJPEG's six resolution levels need at least 32 samples per
side, so smaller grids are edge-padded to 32 before encoding and cropped after decoding
(the codestream then declares the padded size).
"""

from __future__ import annotations

import struct
from typing import Literal

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from cslam_sim.codecs.base import CODECS, CodecContext
from cslam_sim.codecs.common import (
    imencode_checked,
    prepare_grid,
    range_scale,
    read_scaled_image,
    write_scaled_image,
)
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError

CODEC_ID = 3
VERSION = 1
_CODESTREAM_START = b"\xff\x4f\xff\x51"
MIN_SIDE = 32
"""Smallest raster side OpenJPEG encodes with its default six resolution levels."""


def coded_shape(shape: tuple[int, int]) -> tuple[int, int]:
    """Raster size inside the codestream: each side at least ``MIN_SIDE``."""
    return (max(shape[0], MIN_SIDE), max(shape[1], MIN_SIDE))


class Jpeg2000Params(BaseModel):
    """JPEG 2000 of the 16-bit depth range at a target compression ratio."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["jpeg2000"] = Field("jpeg2000", description="Codec kind.")
    ratio: float = Field(
        10.0, ge=1, le=1000,
        description="Target compression ratio of the JPEG 2000 rate control, relative to the "
        "16-bit depth raster (Table I sweeps 1:4:40).",
    )


def check_j2k_size(stream: bytes, shape: tuple[int, int]) -> None:
    """Raise unless ``stream`` is a J2K codestream of one 16-bit-or-less component of
    ``shape`` in a single tile."""
    if len(stream) < 47 or stream[:4] != _CODESTREAM_START:
        raise DecodeError("body is not a JPEG 2000 codestream")
    if not stream.endswith(b"\xff\xd9"):
        raise DecodeError("J2K codestream is truncated (no EOC marker)")
    xsiz, ysiz, xo, yo, xt, yt, xto, yto, ncomp = struct.unpack(">IIIIIIIIH", stream[8:42])
    width, height = xsiz - xo if xsiz > xo else 0, ysiz - yo if ysiz > yo else 0
    if (height, width) != tuple(shape) or ncomp != 1:
        raise DecodeError(f"J2K image is {height}x{width}x{ncomp}, expected {shape[0]}x{shape[1]}x1")
    if xto > xo or yto > yo or xt < xsiz - xto or yt < ysiz - yto:
        raise DecodeError("J2K codestream is not a single tile")
    if (stream[42] & 0x7F) + 1 > 16:
        raise DecodeError("J2K component deeper than 16 bits")


@CODECS.register("jpeg2000", config=Jpeg2000Params)
class Jpeg2000Codec:
    """Scale the depth range to 16 bits, store as a JPEG 2000 codestream at ``ratio``."""

    codec_id = CODEC_ID

    def __init__(self, params: Jpeg2000Params | None = None) -> None:
        self.params = params or Jpeg2000Params()
        self.label = "jpeg2000"

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        filled, mask = prepare_grid(grid)
        q, offset, step = range_scale(filled, 65536)
        rate_x1000 = int(np.clip(round(1000.0 / self.params.ratio), 1, 1000))
        rows, cols = coded_shape(q.shape)
        raster = np.pad(q, ((0, rows - q.shape[0]), (0, cols - q.shape[1])), mode="edge")
        jp2 = imencode_checked(".jp2", raster.astype(np.uint16), [
            cv2.IMWRITE_JPEG2000_COMPRESSION_X1000, rate_x1000])
        start = jp2.find(_CODESTREAM_START)
        if start < 0:
            raise RuntimeError("OpenCV JP2 output holds no codestream")
        return write_scaled_image(CODEC_ID, VERSION, grid, mask, offset, step, jp2[start:])

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        return read_scaled_image(data, CODEC_ID, VERSION, check_j2k_size, np.uint16, coded_shape)

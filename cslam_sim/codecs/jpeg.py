"""JPEG baseline codec: 8-bit quantisation of the depth range + baseline JPEG
(ID(O) paper Table I "JPEG", image quality 0:10:90).

Body (after the common header and coverage mask)::

    offset_m f32 | step_m f32 | JPEG stream (8-bit grey, OpenCV/libjpeg)

The hole-filled depth is mapped linearly onto 0…255 over its range (step = range/255),
encoded at ``quality`` with optimised Huffman tables (OpenCV ``IMWRITE_JPEG_OPTIMIZE``;
MATLAB's ``imwrite`` uses the standard tables, so the paper's JPEG packets are slightly
larger at the same quality). Before decoding, the frame header (SOFn) is located and its
size checked against the common header.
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

CODEC_ID = 2
VERSION = 1
_SOF_MARKERS = frozenset(range(0xC0, 0xD0)) - {0xC4, 0xC8, 0xCC}


class JpegParams(BaseModel):
    """8-bit JPEG of the depth range."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["jpeg"] = Field("jpeg", description="Codec kind.")
    quality: int = Field(
        50, ge=0, le=100, description="JPEG image quality 0–100 (Table I sweeps 0:10:90)."
    )


def check_jpeg_size(stream: bytes, shape: tuple[int, int]) -> None:
    """Raise unless ``stream`` is a JPEG ending with EOI whose first frame header is
    1-channel ``shape`` (libjpeg would decode a truncated stream with a warning)."""
    if len(stream) < 4 or stream[:2] != b"\xff\xd8":
        raise DecodeError("body is not a JPEG stream")
    if not stream.endswith(b"\xff\xd9"):
        raise DecodeError("JPEG stream is truncated (no EOI marker)")
    pos = 2
    while pos + 4 <= len(stream):
        if stream[pos] != 0xFF:
            raise DecodeError("corrupt JPEG marker sequence")
        marker = stream[pos + 1]
        if marker == 0xFF:  # fill byte
            pos += 1
            continue
        (length,) = struct.unpack(">H", stream[pos + 2:pos + 4])
        if marker in _SOF_MARKERS:
            if length < 8 or pos + 10 > len(stream):
                raise DecodeError("truncated JPEG frame header")
            height, width = struct.unpack(">HH", stream[pos + 5:pos + 9])
            channels = stream[pos + 9]
            if (height, width) != tuple(shape) or channels != 1:
                raise DecodeError(f"JPEG frame is {height}x{width}x{channels}, expected "
                                  f"{shape[0]}x{shape[1]}x1")
            return
        if marker == 0xDA or length < 2:
            break
        pos += 2 + length
    raise DecodeError("JPEG stream has no frame header")


@CODECS.register("jpeg", config=JpegParams)
class JpegCodec:
    """Scale the depth range to 8 bits, store as JPEG at ``quality``."""

    codec_id = CODEC_ID

    def __init__(self, params: JpegParams | None = None) -> None:
        self.params = params or JpegParams()
        self.label = "jpeg"

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        filled, mask = prepare_grid(grid)
        q, offset, step = range_scale(filled, 256)
        stream = imencode_checked(".jpg", q.astype(np.uint8), [
            cv2.IMWRITE_JPEG_QUALITY, int(self.params.quality), cv2.IMWRITE_JPEG_OPTIMIZE, 1])
        return write_scaled_image(CODEC_ID, VERSION, grid, mask, offset, step, stream)

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        return read_scaled_image(data, CODEC_ID, VERSION, check_jpeg_size, np.uint8)

"""PNG baseline codec: lossless 16-bit PNG of the depth quantised at a stated step
(ID(O) paper Table I "PNG", the lossless reference of Table II).

Body (after the common header and coverage mask)::

    offset_m f32 | step_m f32 | PNG stream (16-bit grey, zlib level 9, OpenCV)

Depth = offset + q·step with q the uint16 PNG sample; offset is the minimum depth of the
hole-filled grid. The round trip is exact at the step (error ≤ step/2 on covered
cells). If the depth range exceeds 65535 steps the step is widened and the wider step
is what the body carries. Before decoding the PNG signature and IHDR size are checked
against the header, so a payload can never make the decoder allocate another shape.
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
    quantise_depths,
    read_scaled_image,
    write_scaled_image,
)
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError

CODEC_ID = 1
VERSION = 1
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_IEND = b"\x00\x00\x00\x00IEND\xaeB`\x82"


class PngParams(BaseModel):
    """Lossless 16-bit PNG of the quantised depth."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["png"] = Field("png", description="Codec kind.")
    step_m: float = Field(
        0.1, gt=0, le=1000,
        description="Depth quantisation step in metres (the PNG size depends strongly on it; "
        "reports name it).",
    )


def check_png_size(stream: bytes, shape: tuple[int, int]) -> None:
    """Raise unless ``stream`` starts with a PNG signature and an IHDR of ``shape`` and
    ends with the IEND chunk (so a truncated stream is caught before libpng sees it)."""
    if len(stream) < 45 or stream[:8] != _PNG_SIGNATURE or stream[12:16] != b"IHDR":
        raise DecodeError("body is not a PNG stream")
    if not stream.endswith(_PNG_IEND):
        raise DecodeError("PNG stream is truncated (no IEND chunk)")
    width, height = struct.unpack(">II", stream[16:24])
    if (height, width) != tuple(shape):
        raise DecodeError(f"PNG is {height}x{width}, header says {shape[0]}x{shape[1]}")


@CODECS.register("png", config=PngParams)
class PngCodec:
    """Quantise at ``step_m``, store as a 16-bit PNG."""

    codec_id = CODEC_ID

    def __init__(self, params: PngParams | None = None) -> None:
        self.params = params or PngParams()
        self.label = "png"

    def encode(self, grid: Grid, ctx: CodecContext) -> bytes:
        filled, mask = prepare_grid(grid)
        q, offset, step = quantise_depths(filled, self.params.step_m, 65536)
        stream = imencode_checked(".png", q.astype(np.uint16), [cv2.IMWRITE_PNG_COMPRESSION, 9])
        return write_scaled_image(CODEC_ID, VERSION, grid, mask, offset, step, stream)

    def decode(self, data: bytes, ctx: CodecContext) -> Grid:
        return read_scaled_image(data, CODEC_ID, VERSION, check_png_size, np.uint16)

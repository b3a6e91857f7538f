"""Honest bytes for ID(O): any byte string either raises DecodeError or
decodes to a grid of the declared shape — never another exception. Thousands of
hypothesis cases (derandomized): random bytes, random bytes behind a valid header,
truncations, bit flips anywhere in the header/sub-header and byte edits in the body."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from tests.codecs.conftest import make_context, params, swath_grid

from cslam_sim.codecs.base import HEADER_BYTES, MAGIC
from cslam_sim.codecs.ido import CODEC_ID, VERSION, make_ido
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError

CTX = make_context()
CODECS_BY_MODE = {o: make_ido(params(orientations=o, search_angles=24, search_levels=1))
                  for o in ("all", 0, 3)}
GRID = swath_grid((24, 29), seed=3)
PAYLOADS = {o: c.encode(GRID, CTX) for o, c in CODECS_BY_MODE.items()}
FUZZ = settings(derandomize=True, deadline=None, max_examples=600,
                suppress_health_check=[HealthCheck.too_slow])


def _check(data: bytes, codec=CODECS_BY_MODE["all"]) -> None:
    try:
        out = codec.decode(data, CTX)
    except DecodeError:
        return
    assert isinstance(out, Grid)
    rows, cols = struct.unpack_from("<HH", data, 4)
    assert out.shape == (rows, cols)
    assert out.z.dtype == np.float32


def test_valid_payloads_decode() -> None:
    for o, data in PAYLOADS.items():
        out = CODECS_BY_MODE[o].decode(data, CTX)
        assert out.shape == GRID.shape


@FUZZ
@given(st.binary(max_size=400))
def test_random_bytes(data: bytes) -> None:
    _check(data)


@FUZZ
@given(st.binary(min_size=0, max_size=300), st.integers(0, 255), st.integers(1, 40), st.integers(1, 40))
def test_random_body_behind_valid_header(body: bytes, flags: int, rows: int, cols: int) -> None:
    header = struct.pack("<BBBBHHHff", MAGIC, CODEC_ID, VERSION, flags, rows, cols, 500, 0.0, 0.0)
    _check(header + body)


@settings(derandomize=True, deadline=None, max_examples=300)
@given(st.sampled_from(["all", 0, 3]), st.data())
def test_truncated_payloads(mode, data) -> None:
    payload = PAYLOADS[mode]
    cut = data.draw(st.integers(0, len(payload) - 1))
    with pytest.raises(DecodeError):
        CODECS_BY_MODE[mode].decode(payload[:cut], CTX)


@FUZZ
@given(st.sampled_from(["all", 0, 3]), st.data())
def test_bit_flips_in_header_and_subheader(mode, data) -> None:
    payload = bytearray(PAYLOADS[mode])
    limit = min(len(payload), HEADER_BYTES + 40) * 8
    for _ in range(data.draw(st.integers(1, 3))):
        bit = data.draw(st.integers(0, limit - 1))
        payload[bit // 8] ^= 1 << (bit % 8)
    _check(bytes(payload), CODECS_BY_MODE[mode])


@FUZZ
@given(st.sampled_from(["all", 0, 3]), st.data())
def test_byte_edits_anywhere(mode, data) -> None:
    payload = bytearray(PAYLOADS[mode])
    for _ in range(data.draw(st.integers(1, 4))):
        pos = data.draw(st.integers(0, len(payload) - 1))
        payload[pos] = data.draw(st.integers(0, 255))
    if data.draw(st.booleans()):
        payload += data.draw(st.binary(max_size=8))
    _check(bytes(payload), CODECS_BY_MODE[mode])


def test_trailing_and_foreign_codec_rejected() -> None:
    data = PAYLOADS["all"]
    with pytest.raises(DecodeError):
        CODECS_BY_MODE["all"].decode(data + b"\0\0", CTX)
    foreign = bytearray(data)
    foreign[1] = (CODEC_ID + 1) % 256
    with pytest.raises(DecodeError):
        CODECS_BY_MODE["all"].decode(bytes(foreign), CTX)

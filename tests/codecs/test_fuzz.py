"""Honest bytes: for every registered codec, any byte string either
raises ``DecodeError`` or decodes to a grid of the shape its header declares — never
another exception. Every strict prefix of a valid payload raises ``DecodeError``.

hypothesis, derandomized: random strings, random bodies behind a valid header (and behind
a valid header + coverage mask), and 1–4 bit flips / byte overwrites of valid payloads;
several thousand cases in all.
"""

from __future__ import annotations

import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cslam_sim.codecs.base import CODECS, HEADER_BYTES, CodecContext, decode_mask
from cslam_sim.codecs.config import CODEC_KINDS, build_codec
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError
from cslam_sim.mapping.bow import VOCAB_PATH

FUZZ = settings(derandomize=True, deadline=None, max_examples=150,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

# Default parameters of every kind, plus the modes whose payload layouts differ.
CONFIGS = [{"kind": k} for k in CODEC_KINDS] + [
    {"kind": "pca", "third": 7, "variant": "plus1"},
    {"kind": "pca", "third": 0, "variant": "smooth"},
    {"kind": "sgp", "inducing": 12},
]
IDS = ["-".join(str(v) for v in c.values()) for c in CONFIGS]
_SKIP_IDO = pytest.mark.skipif(not VOCAB_PATH.exists(),
                               reason="Shape BoW vocabulary not shipped yet (cslam-sim train-bow)")
CASES = [pytest.param(i, id=IDS[i], marks=[_SKIP_IDO] if c["kind"] == "ido" else [])
         for i, c in enumerate(CONFIGS)]


def _surface() -> Grid:
    i, j = np.mgrid[0:30, 0:27].astype(float)
    z = 120.0 + 4.0 * np.sin(j / 5.0) + 3.0 * np.cos(i / 7.0) + 0.3 * np.sin(i * j / 40.0)
    z[:, :3] = np.nan
    z[12:16, 10:15] = np.nan
    return Grid(z=z, x0=10.0, y0=20.0, resolution_m=5.0)


_PAYLOADS: dict[int, bytes] = {}


def payload(idx: int) -> bytes:
    if idx not in _PAYLOADS:
        _PAYLOADS[idx] = build_codec(CONFIGS[idx]).encode(_surface(), CodecContext())
    return _PAYLOADS[idx]


def check_decode(idx: int, data: bytes, ctx: CodecContext) -> bool:
    """Decode ``data``; True if it decoded (to the header's shape), False on DecodeError.
    Any other exception propagates and fails the test."""
    try:
        grid = build_codec(CONFIGS[idx]).decode(data, ctx)
    except DecodeError:
        return False
    rows, cols = struct.unpack_from("<HH", data, 4)
    assert grid.shape == (rows, cols)
    return True


def test_every_registered_kind_is_fuzzed() -> None:
    assert {CODECS.canonical(c["kind"]) for c in CONFIGS} == set(CODECS.kinds())


@pytest.mark.parametrize("idx", CASES)
def test_valid_payload_decodes(idx: int) -> None:
    """The unmutated payload decodes (the baseline of the mutations below)."""
    assert check_decode(idx, payload(idx), CodecContext())


@pytest.mark.parametrize("idx", CASES)
def test_every_truncation_raises(idx: int) -> None:
    """Every strict prefix of a valid payload is a DecodeError (no partial decode)."""
    data = payload(idx)
    ctx = CodecContext()
    for n in range(len(data)):
        assert not check_decode(idx, data[:n], ctx), f"prefix of {n}/{len(data)} bytes decoded"


@pytest.mark.parametrize("idx", CASES)
@FUZZ
@given(data=st.binary(max_size=600))
def test_random_bytes(idx: int, data: bytes) -> None:
    """Arbitrary strings never escape as anything but DecodeError."""
    check_decode(idx, data, CodecContext())


@pytest.mark.parametrize("idx", CASES)
@FUZZ
@given(body=st.binary(max_size=600), keep_mask=st.booleans())
def test_random_body_behind_valid_header(idx: int, body: bytes, keep_mask: bool) -> None:
    """A valid header (and optionally the valid coverage mask) followed by garbage."""
    data = payload(idx)
    prefix = data[:HEADER_BYTES]
    if keep_mask:
        rows, cols = struct.unpack_from("<HH", data, 4)
        _, used = decode_mask(memoryview(data)[HEADER_BYTES:], (rows, cols))
        prefix = data[:HEADER_BYTES + used]
    check_decode(idx, prefix + body, CodecContext())


@pytest.mark.parametrize("idx", CASES)
@FUZZ
@given(st.data())
def test_bit_flips_and_overwrites(idx: int, data: st.DataObject) -> None:
    """1–4 bit flips or byte overwrites anywhere in a valid payload."""
    raw = bytearray(payload(idx))
    for _ in range(data.draw(st.integers(1, 4), label="n_mutations")):
        pos = data.draw(st.integers(0, len(raw) - 1), label="pos")
        if data.draw(st.booleans(), label="flip"):
            raw[pos] ^= 1 << data.draw(st.integers(0, 7), label="bit")
        else:
            raw[pos] = data.draw(st.integers(0, 255), label="byte")
    check_decode(idx, bytes(raw), CodecContext())


@pytest.mark.parametrize("idx", CASES)
def test_wrong_codec_and_version_rejected(idx: int) -> None:
    """Another codec's id or an unknown version in the header is a DecodeError."""
    data = bytearray(payload(idx))
    for pos, value in ((1, (data[1] + 1) % 256), (2, (data[2] + 1) % 256), (0, 0)):
        bad = bytearray(data)
        bad[pos] = value
        with pytest.raises(DecodeError):
            build_codec(CONFIGS[idx]).decode(bytes(bad), CodecContext())

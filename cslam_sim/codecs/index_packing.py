"""Packing a sorted subset of block indices into the fewest bytes, shared by the codecs
that send one (ID(O)'s essential orientations, PCA's third-coefficient selection).

``n`` of ``n_active`` indices go as whichever is smallest — a little-endian bitmap of
``ceil(n_active / 8)`` bytes, one ``u8`` per index (only while ``n_active <= 256``) or
one ``u16`` per index — ties going to the lowest format code. Decoding checks what a
corrupted payload could break: a bitmap's count and trailing bits, a list's order,
uniqueness and range (``DecodeError``).
"""

from __future__ import annotations

import numpy as np

from cslam_sim.errors import DecodeError

INDEX_BITMAP, INDEX_U8, INDEX_U16 = 0, 1, 2
"""Format codes, as stored in the codecs' payloads."""


def index_format(n_active: int, n: int) -> int:
    """Smallest of bitmap / u8 list / u16 list for ``n`` of ``n_active`` indices."""
    sizes = {INDEX_BITMAP: -(-n_active // 8), INDEX_U16: 2 * n}
    if n_active <= 256:
        sizes[INDEX_U8] = n
    return min(sizes, key=lambda f: (sizes[f], f))


def index_bytes(fmt: int, n_active: int, n: int) -> int:
    """Bytes of ``n`` of ``n_active`` indices in format ``fmt``."""
    return {INDEX_BITMAP: -(-n_active // 8), INDEX_U8: n, INDEX_U16: 2 * n}[fmt]


def pack_indices(fmt: int, idx: np.ndarray, n_active: int) -> bytes:
    """The sorted, unique indices ``idx`` (< ``n_active``) in format ``fmt``."""
    if fmt == INDEX_BITMAP:
        bits = np.zeros(-(-n_active // 8) * 8, dtype=bool)
        bits[idx] = True
        return np.packbits(bits, bitorder="little").tobytes()
    return idx.astype("<u1" if fmt == INDEX_U8 else "<u2").tobytes()


def unpack_indices(fmt: int, raw: bytes, n_active: int, n: int, what: str) -> np.ndarray:
    """The ``n`` indices packed in ``raw``; ``what`` names them in the ``DecodeError``."""
    if fmt == INDEX_BITMAP:
        bits = np.unpackbits(np.frombuffer(raw, np.uint8), bitorder="little")
        if bits[n_active:].any() or int(bits.sum()) != n:
            raise DecodeError(f"{what} bitmap does not match its count")
        return np.flatnonzero(bits[:n_active])
    idx = np.frombuffer(raw, "<u1" if fmt == INDEX_U8 else "<u2").astype(np.int64)
    if idx.size and (np.any(np.diff(idx) <= 0) or idx[-1] >= n_active):
        raise DecodeError(f"{what} indices are not sorted, unique and in range")
    return idx

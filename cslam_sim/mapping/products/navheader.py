"""The navigation header that starts every product message (docs/comms.md, "Messages").

With it the server can form odometry between *any* two received products of a vehicle
(``DR_j ⊖ DR_i``), so a lost message never breaks the chain, and knows which kind of
product follows. Layout (little endian, ``NAV_HEADER_BYTES`` = 44)::

    byte 0: product type (high 4 bits) | header version (low 4 bits)
    vehicle index u8 | product index u16 | anchor time f32 (s) |
    anchor DR pose x, y, yaw f32 | cumulative DR covariance upper triangle 6 × f32

followed by the product's payload (for a bathymetric submap, the codec's bytes). The
product type is the kind's ``wire_id`` (``bathy`` is 0, so a submap's first byte is the
version alone, 0x01, as before product types existed). Positions as float32 are good to
≈1 mm at 10 km.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from cslam_sim.errors import DecodeError

NAV_VERSION = 1
_NAV = struct.Struct("<BBHf3f6f")
NAV_HEADER_BYTES = _NAV.size
_TRI = np.triu_indices(3)


@dataclass(frozen=True)
class NavHeader:
    product_type: int
    """The product kind's ``wire_id`` (0–15)."""
    vehicle_index: int
    index: int
    """The product's index among its vehicle's products of its kind."""
    t_anchor_s: float
    anchor_dr: np.ndarray
    anchor_cov: np.ndarray

    @property
    def submap_index(self) -> int:
        """The index, under the name it had when only submaps were sent."""
        return self.index


def pack_nav(product_type: int, vehicle_index: int, index: int, t_anchor_s: float,
             anchor_dr: np.ndarray, anchor_cov: np.ndarray) -> bytes:
    if not 0 <= product_type <= 15:
        raise ValueError(f"product type {product_type} does not fit the header's 4 bits")
    cov = np.asarray(anchor_cov, dtype=float)[_TRI]
    return _NAV.pack((product_type << 4) | NAV_VERSION, vehicle_index, index, t_anchor_s,
                     *map(float, anchor_dr), *map(float, cov))


def product_type_of(message: bytes) -> int:
    """The product type a message's first byte announces (``DecodeError`` if the message
    is empty or its header version is unknown)."""
    if not message:
        raise DecodeError("empty message")
    if message[0] & 0x0F != NAV_VERSION:
        raise DecodeError(f"unsupported navigation header version {message[0] & 0x0F}")
    return message[0] >> 4


def unpack_nav(message: bytes) -> tuple[NavHeader, bytes]:
    """Split a product message into its navigation header and payload."""
    if len(message) < NAV_HEADER_BYTES:
        raise DecodeError(f"product message of {len(message)} bytes is shorter than its header")
    head, vid, sid, t, x, y, yaw, *tri = _NAV.unpack_from(message, 0)
    if head & 0x0F != NAV_VERSION:
        raise DecodeError(f"unsupported navigation header version {head & 0x0F}")
    cov = np.zeros((3, 3))
    cov[_TRI] = tri
    cov = cov + np.triu(cov, 1).T
    pose = np.array([x, y, yaw], dtype=float)
    if not (np.all(np.isfinite(pose)) and np.all(np.isfinite(cov)) and np.isfinite(t)):
        raise DecodeError("non-finite navigation header")
    return NavHeader(head >> 4, vid, sid, float(t), pose, cov), message[NAV_HEADER_BYTES:]

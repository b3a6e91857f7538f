"""The side-scan waterfall's encoding and the flat-seabed range geometry: what crosses the
seam between the sensor that writes a waterfall (``cslam_sim.sensors.sidescan``) and the
products that read it (``cslam_sim.mapping.waterfall``, ``landmarks``, ``sidescan_io``).

Intensities are kept as uint8 codes of dB: code 0 is no data, codes 1..255 span
``[db_min, db_max]`` in ``CODE_LEVELS`` equal steps (docs/sidescan.md, "Intensity unit and
quantisation").
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

CODE_NO_DATA = 0
"""Waterfall code of a bin without data."""
CODE_LEVELS = 254
"""Codes 1..255 span ``[db_min, db_max]`` in 254 steps."""


_TABLE_BITS = 12
"""Mantissa bits of the quantisation table's index (buckets of 0.001 dB)."""


@lru_cache(maxsize=8)
def _code_table(db_min: float, db_max: float) -> tuple[int, int, np.ndarray]:
    """(lowest index, highest index, codes): the code of every float64 bucket (exponent
    and top mantissa bits) between the intensities of codes 1 and 255 widened by a step."""
    step = (db_max - db_min) / CODE_LEVELS
    lo_x = 10.0 ** ((db_min - step) / 10.0)
    hi_x = 10.0 ** ((db_max + step) / 10.0)
    shift = 52 - _TABLE_BITS
    lo = int(np.array(lo_x).view(np.int64)) >> shift
    hi = int(np.array(hi_x).view(np.int64)) >> shift
    keys = np.arange(lo, hi + 1, dtype=np.int64)
    mid = ((keys << shift) + (1 << (shift - 1))).view(np.float64)  # each bucket's middle
    q = np.rint((10.0 * np.log10(mid) - db_min) * (CODE_LEVELS / (db_max - db_min))) + 1.0
    return lo, hi, np.clip(q, 1.0, 255.0).astype(np.uint8)


def quantise_db(intensity: np.ndarray, db_min: float, db_max: float) -> np.ndarray:
    """uint8 codes 1..255 of linear intensities (see the module docstring); 0 where the
    intensity is NaN (no data). The dB value is read through a table over the float's
    exponent and top 12 mantissa bits: exact but within 0.001 dB of a step's edge."""
    lo, hi, table = _code_table(float(db_min), float(db_max))
    x = np.asarray(intensity, dtype=np.float64)
    nan = np.isnan(x)
    with np.errstate(invalid="ignore"):
        key = np.clip(x, 1e-300, None).view(np.int64) >> (52 - _TABLE_BITS)
    np.clip(key, lo, hi, out=key)
    key -= lo
    codes = table.take(key)
    codes[nan] = CODE_NO_DATA
    return codes


def dequantise_db(codes: np.ndarray, db_min: float, db_max: float) -> np.ndarray:
    """Intensity in dB of each code's level (the inverse of :func:`quantise_db` to within
    half a step); NaN for code 0 (no data)."""
    table = db_min + (np.arange(256, dtype=float) - 1.0) * ((db_max - db_min) / CODE_LEVELS)
    table[CODE_NO_DATA] = np.nan
    return table.take(np.asarray(codes, dtype=np.uint8))


def slant_to_ground_flat(slant_m: np.ndarray, altitude_m: np.ndarray | float) -> np.ndarray:
    """Ground range of slant ranges over a flat seabed at ``altitude_m`` below the
    transducer: ``sqrt(s² − a²)``; NaN inside the water column (``s < a``)."""
    s = np.asarray(slant_m, dtype=float)
    a = np.asarray(altitude_m, dtype=float)
    with np.errstate(invalid="ignore"):
        g = np.asarray(s * s - a * a)
        return np.sqrt(g, out=g)  # NaN where s² − a² < 0


def ground_to_slant_flat(ground_m: np.ndarray, altitude_m: np.ndarray | float) -> np.ndarray:
    """Slant range of ground ranges over a flat seabed: ``hypot(g, a)``."""
    return np.hypot(np.asarray(ground_m, dtype=float), np.asarray(altitude_m, dtype=float))

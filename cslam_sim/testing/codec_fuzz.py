"""Codec fuzzing: mutated payloads of real encoded grids, decoded with every outcome, time
and allocation recorded (the codec fuzz tests and ``benchmarks/faults/codecs_fuzz.py``;
docs/codecs.md).

Four mutation kinds: a random strict prefix (**truncation**), 1–8 random **bit flips**, the
valid header followed by random bytes (**random body**), and a valid payload with its
header fields replaced at random (**forged header**). A decode passes when it gives a grid
of the header's shape or raises ``DecodeError``, within ``TIME_LIMIT_S`` of CPU and within
the allocation bound the header's shape allows (``alloc_bound``)."""

from __future__ import annotations

import contextlib
import os
import struct
import sys
import time
import tracemalloc
from collections import Counter

import numpy as np

from cslam_sim.codecs.base import HEADER_BYTES, MAX_CELLS, CodecContext, decode_mask, encode_mask
from cslam_sim.codecs.config import CODEC_KINDS, build_codec, codec_label
from cslam_sim.core.rng import RngStreams
from cslam_sim.errors import DecodeError

SETTINGS: list[dict] = [{"kind": k} for k in CODEC_KINDS] + [
    {"kind": "pca", "third": 7, "variant": "plus1"},
    {"kind": "pca", "third": 0, "variant": "smooth"},
]
MUTATIONS = ("truncation", "bit_flips", "random_body", "forged_header")
TIME_LIMIT_S = 1.0
ALLOC_BYTES_PER_CELL = 64
"""Allowed decode working memory per declared cell: eight float64 rasters."""
ALLOC_SLACK_BYTES = 8 * 2**20
"""Allowed fixed decode working memory (tables, small buffers, the payload copies)."""
_HEADER = struct.Struct("<BBBBHHHff")


def declared_cells(data: bytes) -> int:
    """rows x cols of the payload's header (0 without one); the decoders refuse shapes
    above ``MAX_CELLS``, so the bound never exceeds that."""
    if len(data) < 8:
        return 0
    rows, cols = struct.unpack_from("<HH", data, 4)
    return min(rows * cols, MAX_CELLS)


SGP_BYTES_PER_KERNEL_ENTRY = 48
"""SGP's sub-header declares M inducing points: its M x M kernel solve may use this much
per entry (the kernel, its factor and temporaries, float64)."""


def alloc_bound(data: bytes, kind: str = "") -> int:
    """Peak decode allocation the payload's declared sizes allow: per declared cell of the
    common header, plus for SGP the M x M kernel of the M its sub-header declares."""
    bound = ALLOC_BYTES_PER_CELL * declared_cells(data) + ALLOC_SLACK_BYTES
    if kind == "sgp" and declared_cells(data):
        try:
            used = _mask_bytes(data)
            (m,) = struct.unpack_from("<H", data, HEADER_BYTES + used)
        except (DecodeError, struct.error):
            m = 0
        bound += SGP_BYTES_PER_KERNEL_ENTRY * m * m
    return bound


def _mask_bytes(data: bytes) -> int:
    rows, cols = struct.unpack_from("<HH", data, 4)
    _, used = decode_mask(memoryview(data)[HEADER_BYTES:], (rows, cols))
    return used


def mutate(kind: str, data: bytes, rng: np.random.Generator) -> bytes:
    """One mutated payload of ``kind`` from valid ``data``."""
    n = len(data)
    if kind == "truncation":
        return data[: int(rng.integers(0, n))]
    if kind == "bit_flips":
        raw = bytearray(data)
        for pos in rng.integers(0, 8 * n, size=int(rng.integers(1, 9))):
            raw[pos // 8] ^= 1 << (pos % 8)
        return bytes(raw)
    if kind == "random_body":
        keep = HEADER_BYTES + (_mask_bytes(data) if rng.random() < 0.5 else 0)
        return data[:keep] + rng.bytes(int(rng.integers(0, 2 * n + 1)))
    if kind == "forged_header":
        return forge_header(data, rng)
    raise ValueError(kind)


def forge_header(data: bytes, rng: np.random.Generator) -> bytes:
    magic, cid, ver, flags, rows, cols, res_cm, x0, y0 = _HEADER.unpack_from(data, 0)
    shape_mode = int(rng.integers(0, 4))
    if shape_mode == 0:  # near the true shape
        rows = int(np.clip(rows + rng.integers(-2, 3), 0, 65535))
        cols = int(np.clip(cols + rng.integers(-2, 3), 0, 65535))
    elif shape_mode == 1:  # anything a u16 holds
        rows, cols = (int(v) for v in rng.integers(0, 65536, size=2))
    elif shape_mode == 2:  # large but within the decoders' cell bound
        rows = int(rng.integers(1, 4097))
        cols = int(rng.integers(1, MAX_CELLS // rows + 1))
        cols = min(cols, 65535)
    else:  # swapped / degenerate
        rows, cols = (cols, rows) if rng.random() < 0.5 else (int(rng.integers(0, 3)), cols)
    if rng.random() < 0.3:
        res_cm = int(rng.integers(0, 65536))
    if rng.random() < 0.3:
        flags = int(rng.integers(0, 256))
    if rng.random() < 0.3:
        x0, y0 = (float(v) for v in np.frombuffer(rng.bytes(8), dtype="<f4"))
    r = rng.random()
    if r < 0.05:
        magic = int(rng.integers(0, 256))
    elif r < 0.10:
        cid = int(rng.integers(0, 256))
    elif r < 0.15:
        ver = int(rng.integers(0, 256))
    header = _HEADER.pack(magic, cid, ver, flags, rows, cols, res_cm, x0, y0)
    body = data[HEADER_BYTES + _mask_bytes(data):]
    if rng.random() < 0.5 and 0 < rows * cols <= MAX_CELLS:
        # a valid mask for the forged shape: all covered, or a few random runs
        if rng.random() < 0.5:
            mask = np.ones((rows, cols), dtype=bool)
        else:
            mask = rng.random((rows, cols)) < 0.5 if rows * cols <= 1 << 16 else np.ones((rows, cols), bool)
        return header + encode_mask(mask) + body
    return header + data[HEADER_BYTES:]


@contextlib.contextmanager
def _quiet_stderr():
    """Silence the C libraries' own messages (libpng, libjpeg) for corrupt streams: the
    outcome of each decode is what is counted."""
    sys.stderr.flush()
    saved = os.dup(2)
    with open(os.devnull, "wb") as null:
        os.dup2(null.fileno(), 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def fuzz_setting(cfg: dict, grids: list, per_kind: int, seed: int) -> dict:
    """Decode ``per_kind`` mutations of each kind; the setting's figures."""
    codec = build_codec(cfg)
    label = codec_label(cfg)
    ctx = CodecContext()
    payloads = [codec.encode(g, ctx) for _, g in grids]
    for p in payloads:  # warm-up: lazy assets (codebook, basis, vocabulary) load here
        codec.decode(p, ctx)
    rng = RngStreams(seed).get(f"bench/codecs_fuzz/{label}-{cfg.get('variant', '')}")
    outcome: Counter = Counter()
    failures: list[str] = []
    worst_time = (0.0, "")  # CPU seconds of this process (BLAS pinned to one thread)
    worst_wall = 0.0
    worst_alloc = (0.0, 0, 0, "")  # (peak / bound, peak, bound, kind)
    tracemalloc.start()
    with _quiet_stderr():
        for kind in MUTATIONS:
            for i in range(per_kind):
                data = mutate(kind, payloads[i % len(payloads)], rng)
                tracemalloc.reset_peak()
                base = tracemalloc.get_traced_memory()[0]
                c0, t0 = time.process_time(), time.perf_counter()
                try:
                    grid = codec.decode(data, ctx)
                    if grid.shape != struct.unpack_from("<HH", data, 4):
                        raise AssertionError(f"decoded {grid.shape}, header says otherwise")
                    outcome[(kind, "decoded")] += 1
                except DecodeError:
                    outcome[(kind, "DecodeError")] += 1
                except Exception as exc:  # noqa: BLE001 - counting what escapes is the point
                    outcome[(kind, "other")] += 1
                    if len(failures) < 10:
                        failures.append(f"{kind} #{i}: {type(exc).__name__}: {exc}"[:200])
                dt, wall = time.process_time() - c0, time.perf_counter() - t0
                peak = tracemalloc.get_traced_memory()[1] - base
                bound = alloc_bound(data, cfg["kind"])
                worst_wall = max(worst_wall, wall)
                if dt > worst_time[0]:
                    worst_time = (dt, kind)
                if peak / bound > worst_alloc[0]:
                    worst_alloc = (peak / bound, peak, bound, kind)
    tracemalloc.stop()
    others = sum(v for (k, o), v in outcome.items() if o == "other")
    return {
        "setting": label + (f" ({cfg['variant']})" if "variant" in cfg else ""),
        "count": sum(outcome.values()),
        "decoded": sum(v for (k, o), v in outcome.items() if o == "decoded"),
        "decode_error": sum(v for (k, o), v in outcome.items() if o == "DecodeError"),
        "other": others,
        "by_kind": {k: {o: outcome[(k, o)] for o in ("decoded", "DecodeError", "other")} for k in MUTATIONS},
        "max_time_s": worst_time[0],
        "max_time_kind": worst_time[1],
        "max_wall_s": worst_wall,
        "alloc_ratio": worst_alloc[0],
        "alloc_peak_b": worst_alloc[1],
        "alloc_bound_b": worst_alloc[2],
        "alloc_kind": worst_alloc[3],
        "payload_bytes": [len(p) for p in payloads],
        "failures": failures,
        "ok": others == 0 and worst_time[0] < TIME_LIMIT_S and worst_alloc[0] <= 1.0,
    }

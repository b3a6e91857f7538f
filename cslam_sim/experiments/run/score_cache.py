"""A content-addressed cache of scores for the runs of one sweep (docs/sweeps.md).

Many runs of a sweep score the same input: the dead-reckoned and true-pose clouds of a
seed do not depend on the codec or the channel, so the 30 runs of one seed in the
packet-loss study compute the same consistency-based error of those clouds 30 times, at
about 2 s each. A :class:`ScoreCache` keys a score by a hash of everything it is computed
from — the input arrays' bytes, dtypes and shapes, the random stream that drives it, its
parameters, the source of the code that computes it and the installed numeric libraries'
versions — so a hit returns the value the computation would give, bit for bit, and any
change to the input, to that code or to the libraries misses.

The cache is a folder of small files, ``<key>.json``, written atomically (a temporary
file renamed into place), so concurrent workers can share it; a folder that cannot be
written (a remote Dask worker without the sweep's disk) only loses the reuse.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

_FORMAT = 2
"""Layout of the cache files; part of every key."""


@functools.lru_cache(maxsize=1)
def _environment() -> dict:
    from cslam_sim.experiments.run.identity import environment

    return environment()


@dataclass(frozen=True)
class StreamedArray:
    """An array too large to hold, hashed by :meth:`ScoreCache.key` as the array itself
    would be: its dtype and shape, then its bytes block by block (consecutive row blocks
    of a C-ordered array), or, for 1-D integers given by their runs, the run starts and
    values (so a key made from a merged cloud given submap by submap equals the key of
    the merged arrays)."""

    dtype: np.dtype
    shape: tuple[int, ...]
    blocks: Callable[[], Iterable[np.ndarray]] | None = None
    """Called once: the array's consecutive row blocks, in order."""
    runs: tuple[np.ndarray, np.ndarray] | None = None
    """For 1-D integers: (start of each run, its value), as ``key`` encodes them."""


class ScoreCache:
    """Float scores by content key, in the folder ``root`` (created on first write)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.hits = 0
        self.misses = 0

    @staticmethod
    def key(name: str, arrays: Iterable[np.ndarray | StreamedArray], params: dict) -> str:
        """Key of score ``name`` of ``arrays`` (hashed with their dtype and shape) under
        ``params`` (JSON-serialisable: the stream, parameters and code fingerprint)."""
        h = hashlib.sha1()  # the fastest of hashlib's here; no adversary picks the inputs
        # the installed numeric libraries too: another numpy may change the last digits
        head = {"format": _FORMAT, "name": name, "params": params, "environment": _environment()}
        h.update(json.dumps(head, sort_keys=True).encode())
        for a in arrays:
            if isinstance(a, StreamedArray):
                h.update(f"|{np.dtype(a.dtype).str}{tuple(a.shape)}|".encode())
                if a.runs is not None:
                    if a.shape[0]:
                        h.update(b"runs")
                        h.update(memoryview(np.asarray(a.runs[0], dtype=np.int64)).cast("B"))
                        h.update(memoryview(np.ascontiguousarray(a.runs[1], dtype=a.dtype)).cast("B"))
                else:
                    for block in a.blocks():
                        h.update(memoryview(np.ascontiguousarray(block, dtype=a.dtype)).cast("B"))
                continue
            a = np.ascontiguousarray(a)
            h.update(f"|{a.dtype.str}{a.shape}|".encode())
            if a.ndim == 1 and a.dtype.kind in "iu" and a.size:
                # submap ids come in long runs: the run starts and values determine the
                # array and are a few hundred bytes instead of megabytes
                starts = np.flatnonzero(np.r_[True, a[1:] != a[:-1]])
                h.update(b"runs")
                h.update(memoryview(starts.astype(np.int64)).cast("B"))
                h.update(memoryview(np.ascontiguousarray(a[starts])).cast("B"))
            else:
                h.update(memoryview(a).cast("B"))
        return h.hexdigest()

    def get(self, key: str) -> float | None:
        """The stored value, or None (absent or unreadable)."""
        try:
            rec = json.loads((self.root / f"{key}.json").read_text())
            return float.fromhex(rec["value"])
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def put(self, key: str, value: float, label: str = "") -> None:
        """Store ``value`` (exactly, as a hex float); a failed write is ignored."""
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=self.root, prefix=".tmp-", suffix=".json")
            with os.fdopen(fd, "w") as f:
                json.dump({"value": float(value).hex(), "label": label}, f)
            os.replace(tmp, self.root / f"{key}.json")
        except OSError:
            return

    def memo(self, name: str, arrays: Iterable[np.ndarray], params: dict,
             compute: Callable[[], float]) -> float:
        """``compute()``, or its stored value for the same key."""
        arrays = list(arrays)
        key = self.key(name, arrays, params)
        value = self.get(key)
        if value is not None:
            self.hits += 1
            return value
        self.misses += 1
        value = float(compute())
        self.put(key, value, label=name)
        return value

"""Big arrays of closed products kept on disk instead of in memory (docs/performance.md).

A mission keeps every closed bathymetric submap's soundings for scoring: the float32
points in the anchor frame, each point's ping number and the true-pose points of its
truth row — 14 + 12 bytes a sounding, gigabytes over a fleet's day, though nothing reads
them until the mission is scored. A :class:`SpillFile` is an anonymous temporary file
(under ``TMPDIR``, as :mod:`tempfile` chooses; no name stays in the folder) to which such
arrays are appended when their product closes; each becomes a :class:`SpilledArray`, a
small handle that stands in for it and reads it back when asked.

The bytes are read back with ``os.preadv`` (``os.pread`` where that is missing) into a
fresh numpy array on every read, not mapped with ``np.memmap``: mapped file pages count
in the process's resident set, which is the memory a long mission must bound, while a
fresh array is freed as soon as its reader drops it. The values are the written bytes
with the written dtype and shape, so a reader cannot tell a handle's array from the
original. Reading costs a copy from the page cache each time, so a reader that needs an
array twice takes it once into a local.

The file lives as long as something refers to it: the spill itself or any handle (a
handle holds its spill). When the last reference goes, ``weakref.finalize`` closes it and
the system frees its blocks.
"""

from __future__ import annotations

import os
import tempfile
import threading
import weakref
from typing import Any

import numpy as np

_MAX_IO = 1 << 30
"""Bytes moved by one system call at most (Linux moves at most about 2 GiB a call)."""


class SpillFile:
    """An append-only anonymous temporary file of array bytes.

    ``dir``: the folder of the file (default: :func:`tempfile.gettempdir`, which follows
    ``TMPDIR``). The file is unlinked at once (``tempfile.TemporaryFile``), so it leaves
    nothing behind even if the process is killed."""

    def __init__(self, dir: str | os.PathLike | None = None) -> None:
        self._file = tempfile.TemporaryFile(dir=dir)  # noqa: SIM115 - closed by the finalizer
        self._fd = self._file.fileno()
        self._size = 0
        self._lock = threading.Lock()  # appends reserve their offsets one at a time
        self._finalizer = weakref.finalize(self, self._file.close)

    @property
    def nbytes(self) -> int:
        """Bytes written so far."""
        return self._size

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def close(self) -> None:
        """Close (and so free) the file now; its handles cannot be read afterwards."""
        self._finalizer()

    def write(self, array: np.ndarray) -> SpilledArray:
        """Append ``array``'s bytes (C order) and return the handle that reads them back."""
        a = np.asarray(array, order="C")  # (ascontiguousarray would make a 0-d array 1-d)
        if a.dtype.hasobject:
            raise TypeError("only arrays of plain values can be spilled, not objects")
        with self._lock:
            offset = self._size
            self._size += a.nbytes
        view = memoryview(a.reshape(-1).view(np.uint8))
        done = 0
        while done < len(view):
            done += os.pwrite(self._fd, view[done:done + _MAX_IO], offset + done)
        return SpilledArray(self, offset, a.shape, a.dtype)

    def read_into(self, out: np.ndarray, offset: int) -> None:
        """Fill the contiguous array ``out`` with the bytes written at ``offset``."""
        if self.closed:
            raise ValueError("the spill file is closed")
        view = memoryview(out.reshape(-1).view(np.uint8))
        done = 0
        while done < len(view):
            chunk = view[done:done + _MAX_IO]
            if hasattr(os, "preadv"):
                n = os.preadv(self._fd, [chunk], offset + done)
            else:
                data = os.pread(self._fd, len(chunk), offset + done)
                n = len(data)
                chunk[:n] = data
            if n == 0:
                raise OSError(f"the spill file ends at {offset + done} bytes, short of {offset + len(view)}")
            done += n


class SpilledArray:
    """A handle standing for an array written to a :class:`SpillFile`.

    It answers ``shape``, ``dtype``, ``ndim``, ``size``, ``nbytes`` and ``len()`` without
    reading; ``np.asarray(h)``, ``h.load()`` and ``h[...]`` read the bytes into a fresh,
    writable array (each call its own copy: writing into it changes nothing stored).
    Item assignment is refused as on a read-only array. Pickling gives the plain array,
    so a handle never travels to another process as a file offset."""

    __slots__ = ("_offset", "_spill", "dtype", "shape")

    def __init__(self, spill: SpillFile, offset: int, shape: tuple[int, ...], dtype: np.dtype) -> None:
        self._spill = spill
        self._offset = offset
        self.shape = tuple(int(n) for n in shape)
        self.dtype = np.dtype(dtype)

    @property
    def ndim(self) -> int:
        return len(self.shape)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def nbytes(self) -> int:
        return self.size * self.dtype.itemsize

    def __len__(self) -> int:
        if not self.shape:
            raise TypeError("len() of a 0-d spilled array")
        return self.shape[0]

    def load(self) -> np.ndarray:
        """The array, read afresh from the file."""
        out = np.empty(self.shape, dtype=self.dtype)
        if out.nbytes:
            self._spill.read_into(out, self._offset)
        return out

    def __array__(self, dtype: Any = None, copy: bool | None = None) -> np.ndarray:
        a = self.load()
        return a if dtype is None else a.astype(dtype, copy=False)

    def __getitem__(self, index: Any) -> Any:
        return self.load()[index]

    def __setitem__(self, index: Any, value: Any) -> None:
        raise ValueError("assignment destination is read-only (a spilled array: write into "
                         "the array np.asarray gives)")

    def __reduce__(self) -> tuple:
        return self.load().__reduce__()

    def __repr__(self) -> str:
        return f"SpilledArray(shape={self.shape}, dtype={self.dtype}, offset={self._offset})"


def spill_or_keep(spill: SpillFile | None, array: np.ndarray) -> np.ndarray | SpilledArray:
    """``array`` written to ``spill`` (its handle), or ``array`` itself without a spill."""
    return array if spill is None else spill.write(array)

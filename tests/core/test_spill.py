"""Spilled arrays: the bytes written read back bit for bit with their dtype and shape,
into a fresh array each time; a handle pickles as its array; the file goes with the last
reference to it."""

from __future__ import annotations

import gc
import os
import pickle
import tempfile
from pathlib import Path

import numpy as np
import pytest

from cslam_sim.core.spill import SpilledArray, SpillFile, spill_or_keep


def _open_files_in(folder: Path) -> list[str]:
    """Where this process's open descriptors point, for those inside ``folder`` (an
    unlinked file's link still names its folder)."""
    out = []
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
        if target.startswith(str(folder)):
            out.append(target)
    return out


def _arrays() -> list[np.ndarray]:
    rng = np.random.default_rng(5)
    pts = rng.normal(0.0, 100.0, (1001, 3)).astype(np.float32)
    pts[3, 1] = np.nan  # a NaN's bytes too
    return [pts, rng.integers(-30000, 30000, 1001).astype(np.int16),
            rng.integers(0, 2**31 - 1, 77).astype(np.int32), np.zeros((0, 3), np.float32),
            rng.normal(size=(40, 6))[:, ::2],  # not contiguous: read back in C order
            np.array(2.5)]


def test_spilled_arrays_read_back_bit_for_bit():
    spill = SpillFile()
    arrays = _arrays()
    handles = [spill.write(a) for a in arrays]
    assert spill.nbytes == sum(a.nbytes for a in arrays)
    for a, h in zip(arrays, handles):
        assert isinstance(h, SpilledArray)
        assert h.shape == a.shape and h.dtype == a.dtype and h.ndim == a.ndim
        assert h.nbytes == a.nbytes and h.size == a.size
        if a.ndim:
            assert len(h) == len(a)
        got = np.asarray(h)
        assert got.dtype == a.dtype and got.shape == a.shape
        assert got.tobytes() == a.tobytes()  # (tobytes is C order)
    pts, ping = handles[0], handles[1]
    assert np.array_equal(pts[5], arrays[0][5]) and np.array_equal(pts[:, 2], arrays[0][:, 2])
    assert np.array_equal(ping[ping.shape[0] // 2:], arrays[1][len(arrays[1]) // 2:])
    assert np.asarray(pts, dtype=float).dtype == np.float64


def test_every_read_is_a_fresh_array_of_its_own():
    spill = SpillFile()
    h = spill.write(np.arange(12, dtype=np.float32).reshape(4, 3))
    a, b = np.asarray(h), np.asarray(h)
    assert a is not b and not np.shares_memory(a, b)
    assert a.flags.owndata and a.flags.writeable and not isinstance(a, np.memmap)
    a[0, 0] = 99.0  # a reader's copy: the stored bytes stay
    assert np.asarray(h)[0, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        h[0, 0] = 1.0


def test_a_pickled_handle_is_its_array():
    spill = SpillFile()
    a = _arrays()[0]
    back = pickle.loads(pickle.dumps(spill.write(a)))
    assert type(back) is np.ndarray and back.dtype == a.dtype and back.tobytes() == a.tobytes()


def test_without_a_spill_the_array_is_kept():
    a = np.ones(3)
    assert spill_or_keep(None, a) is a
    assert isinstance(spill_or_keep(SpillFile(), a), SpilledArray)


def test_the_file_goes_with_the_last_reference(tmp_path, monkeypatch):
    if not Path("/proc/self/fd").is_dir():
        pytest.skip("needs /proc to see the open files")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # as TMPDIR would
    spill = SpillFile()
    h = spill.write(np.arange(1000.0))
    assert len(_open_files_in(tmp_path)) == 1
    assert list(tmp_path.iterdir()) == []  # anonymous: no name in the folder
    del spill
    gc.collect()
    assert len(_open_files_in(tmp_path)) == 1  # the handle keeps it
    assert np.array_equal(np.asarray(h), np.arange(1000.0))
    del h
    gc.collect()
    assert _open_files_in(tmp_path) == []


def test_a_closed_spill_refuses_to_read():
    spill = SpillFile()
    h = spill.write(np.arange(4))
    spill.close()
    assert spill.closed
    with pytest.raises(ValueError, match="closed"):
        np.asarray(h)

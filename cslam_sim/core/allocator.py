"""Keep freed memory in the process for reuse (glibc ``mallopt``).

A run allocates and frees many arrays of tens of megabytes (the fleet's merged point
clouds and their sort keys while scoring). By default glibc hands large freed blocks back
to the system and the next allocation faults in fresh zeroed pages, a measurable share of
a run's CPU time. ``keep_freed_memory`` raises the trim threshold and the heap padding so
freed memory is reused; the process's resident size then stays near its peak. Results
are unchanged (allocation never changes a computed value). Elsewhere than glibc it does
nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

_M_TRIM_THRESHOLD = -1
_M_TOP_PAD = -2
_M_MMAP_THRESHOLD = -3

_done = False


def keep_freed_memory(trim_threshold: int = 2**31 - 1, top_pad: int = 1 << 28,
                      mmap_threshold: int = 1 << 25) -> bool:
    """Tell glibc to keep up to ``trim_threshold`` bytes of freed heap, grow the heap by
    ``top_pad`` extra bytes at a time and serve blocks below ``mmap_threshold`` (its
    maximum, 32 MiB) from the heap. Once per process; True if applied."""
    global _done
    if _done:
        return True
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    ok = all(mallopt(param, int(value)) == 1 for param, value in (
        (_M_MMAP_THRESHOLD, mmap_threshold), (_M_TRIM_THRESHOLD, trim_threshold), (_M_TOP_PAD, top_pad)))
    _done = ok
    return ok

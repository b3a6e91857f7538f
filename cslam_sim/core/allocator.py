"""Keep freed memory in the process for reuse (glibc ``mallopt``).

A run allocates and frees many arrays of tens of megabytes (the fleet's merged point
clouds and their sort keys while scoring). By default glibc hands large freed blocks back
to the system and the next allocation faults in fresh zeroed pages, a measurable share of
a run's CPU time. ``keep_freed_memory`` raises the trim threshold and the heap padding so
freed memory is reused; the process's resident size then stays near its peak. Results
are unchanged (allocation never changes a computed value). Elsewhere than glibc it does
nothing.

``release_freed_memory`` hands the freed heap back to the system when the big arrays are
done (after scoring, before the run folder is written): what comes after allocates
mostly small objects outside the heap, which would otherwise add to the resident size
that the kept heap already holds.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

_M_TRIM_THRESHOLD = -1
_M_TOP_PAD = -2
_M_MMAP_THRESHOLD = -3

_done = False
_libc = None


def keep_freed_memory(trim_threshold: int = 2**31 - 1, top_pad: int = 1 << 28,
                      mmap_threshold: int = 1 << 25) -> bool:
    """Tell glibc to keep up to ``trim_threshold`` bytes of freed heap, grow the heap by
    ``top_pad`` extra bytes at a time and serve blocks below ``mmap_threshold`` (its
    maximum, 32 MiB) from the heap. Once per process; True if applied."""
    global _done
    if _done:
        return True
    libc = _glibc()
    if libc is None:
        return False
    ok = all(libc.mallopt(param, int(value)) == 1 for param, value in (
        (_M_MMAP_THRESHOLD, mmap_threshold), (_M_TRIM_THRESHOLD, trim_threshold), (_M_TOP_PAD, top_pad)))
    _done = ok
    return ok


def release_freed_memory() -> bool:
    """Return the heap's free pages to the system (glibc ``malloc_trim(0)``); True if
    done. The next allocations fault pages in afresh, so call it when no big arrays are
    to come."""
    libc = _glibc()
    if libc is None:
        return False
    libc.malloc_trim(0)
    return True


def _glibc() -> ctypes.CDLL | None:
    """The C library when it has glibc's ``mallopt`` and ``malloc_trim`` (Linux), else None."""
    global _libc
    if not sys.platform.startswith("linux"):
        return None
    if _libc is None:
        try:
            libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
            libc.mallopt.argtypes = [ctypes.c_int, ctypes.c_int]  # glibc's, absent elsewhere
            libc.malloc_trim.argtypes = [ctypes.c_size_t]
            libc.malloc_trim.restype = ctypes.c_int
        except (OSError, AttributeError):
            return None
        _libc = libc
    return _libc


def resident_gb() -> dict[str, float | None]:
    """The process's resident set now and its peak so far, in GB as ``/usr/bin/time -v``
    and ``/proc`` give them (their kB, 1024 bytes, over 10⁶): ``now`` and ``peak`` from
    ``/proc/self/status`` (Linux), else ``peak`` from ``getrusage`` and ``now`` None. Both
    None where neither is available."""
    try:
        with open("/proc/self/status") as fh:
            fields = dict(line.split(":", 1) for line in fh if ":" in line)
        return {"now": int(fields["VmRSS"].split()[0]) / 1e6, "peak": int(fields["VmHWM"].split()[0]) / 1e6}
    except (OSError, KeyError, ValueError, IndexError):
        pass
    try:
        import resource

        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kB on Linux, bytes on macOS
        return {"now": None, "peak": (peak / 1024 if sys.platform == "darwin" else peak) / 1e6}
    except (ImportError, OSError):
        return {"now": None, "peak": None}

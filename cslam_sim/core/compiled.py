"""Compiled loops (numba, a declared dependency) and when to take them.

A few numeric floors — the CBEE's nearest-other-submap search, the consistency error's
per-bin sums, IDW gridding, bilinear sampling, the multibeam's ray march, scoring's
placement of points, block rotation — have a compiled loop beside their numpy code. The numpy
code is the tested reference and the path without numba; each loop adds or compares the
same numbers in the same order, so both give the same results bit for bit (tested
module by module). numba is imported at the first compiled call only: it costs a process
~0.15 GB and ~0.5 s, which a small computation need not pay, so a loop is taken once
numba is loaded or for inputs of ``MIN_POINTS`` points or more (:func:`wanted`). The
compiled code is cached on disk next to its module (numba's ``cache=True``).
"""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Callable

MIN_POINTS = 200_000
"""Points from which a compiled loop is worth loading numba for."""


def available() -> bool:
    """True when numba is installed."""
    return importlib.util.find_spec("numba") is not None


def loaded() -> bool:
    """True once this process has imported numba (a compiled loop ran)."""
    return "numba" in sys.modules


def preload() -> None:
    """Import numba now (when installed), so that every compiled loop is taken from here
    on, also for small inputs: for work known to be large, e.g. a long mission, whose
    many small calls (a submap's gridding, a verification's sampling) then save more than
    the import costs."""
    if available() and not loaded():
        import numba  # noqa: F401 - loaded for the loops to come


def wanted(n_points: int, min_points: int = MIN_POINTS) -> bool:
    """Whether a computation over ``n_points`` points should take its compiled loop."""
    return available() and (loaded() or n_points >= min_points)


class Kernel:
    """A Python function compiled by numba at its first call (nopython, one thread, cached
    on disk).

    ``calls``: plain Python functions the loop calls, made callable from compiled code
    (numba's ``register_jitable``: compiled into the loop, and still plain Python outside
    it). Keep them in the loop's own module: numba's disk cache is refreshed when the
    loop's source file changes, not when another file does."""

    def __init__(self, fn: Callable, calls: tuple[Callable, ...] = ()) -> None:
        self.fn = fn
        self.calls = calls
        self._compiled = None

    def __call__(self, *args):  # noqa: ANN002, ANN204 - the loop's own arguments
        if self._compiled is None:
            import numba
            from numba.extending import register_jitable

            for fn in self.calls:
                if fn not in _JITABLE:
                    register_jitable(fn)
                    _JITABLE.add(fn)
            self._compiled = numba.njit(cache=True, nogil=True)(self.fn)
        return self._compiled(*args)


_JITABLE: set[Callable] = set()
"""The functions made callable from compiled code so far (each registered once)."""

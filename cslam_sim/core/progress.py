"""Progress where a person watches, one line per stage where a log is written.

``progress_bar(total, desc, unit)`` is a tqdm bar when standard error is a terminal;
otherwise (a run piped to a file, CI, a batch job) a ``StageLog`` that writes one line
when the stage starts and one when it closes, never a bar refresh.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO


def on_terminal(stream: TextIO | None = None) -> bool:
    """Whether ``stream`` (standard error by default) is an interactive terminal."""
    stream = stream if stream is not None else sys.stderr
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or replaced streams
        return False


class StageLog:
    """The bar's small interface (``n``, ``update``, ``set_postfix_str``, ``close``),
    logging ``desc: started`` and ``desc: done (N unit, S s wall)`` as single lines."""

    def __init__(self, total: int | None, desc: str, unit: str, stream: TextIO | None = None,
                 initial: int = 0, **_ignored: Any) -> None:
        self.total, self.desc, self.unit = total, desc, unit
        self.n = initial
        self._stream = stream if stream is not None else sys.stderr
        self._t0 = time.perf_counter()
        self._closed = False
        self._write(f"{desc}: started" + (f" ({total} {unit})" if total is not None else ""))

    def _write(self, line: str) -> None:
        print(line, file=self._stream, flush=True)

    def update(self, n: int = 1) -> None:
        self.n += n

    def write(self, line: str) -> None:
        """A message line (tqdm's ``write``: printed without disturbing a bar)."""
        self._write(line)

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        return None

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self._write(f"{self.desc}: done ({self.n} {self.unit}, {time.perf_counter() - self._t0:.1f} s wall)")

    def __enter__(self) -> StageLog:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def progress_bar(total: int | None, desc: str, unit: str = "it", **kwargs: Any) -> Any:
    """A tqdm bar on a terminal, else a ``StageLog`` (same calls, one line per stage)."""
    if on_terminal():
        from tqdm import tqdm

        return tqdm(total=total, desc=desc, unit=unit, **kwargs)
    return StageLog(total, desc, unit, initial=kwargs.get("initial", 0))

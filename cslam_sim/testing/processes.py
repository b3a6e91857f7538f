"""Child processes of a running process, read from ``/proc`` (Linux): the sweep's
lost-worker tests and ``benchmarks/faults/sweep_lost_worker.py`` find the workers to kill
with it."""

from __future__ import annotations

from pathlib import Path


def child_pids(pid: int) -> list[int]:
    """The process ids whose parent is ``pid`` (processes that exit meanwhile are skipped)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out

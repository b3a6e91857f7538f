"""Two ``cslam-sim run`` processes started at the same moment into one ``--out``: where
each finished run ends up (docs/outputs.md#run-folder-lifecycle). Shared by the slow race
test and ``benchmarks/faults/field_cases.py``.

A pair's outcome is one of:

- ``in place + kept``: both ran; one is ``DIR``, the other is where its message says
  (``DIR.kept-<pid>``), complete and of its own seed;
- ``in place + refused``: the second started after the first had finished (or, under
  ``--overwrite``, replaced it in turn), so it was refused before its mission or replaced
  the first as asked; every finished run is accounted for;
- ``LOST``: a run that exited 0, or whose message names a kept folder, is not found
  where it should be — the failure the lifecycle rules out.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path


def finished_seed(folder: Path) -> int | None:
    """The seed of the complete run in ``folder`` (its ``run.json`` says ``complete`` and
    every file it lists is there), else None. Read from the files, as a user would: this
    floor does not import the run's own reader."""
    try:
        info = json.loads((folder / "run.json").read_text())
    except (OSError, ValueError):
        return None
    files = info.get("files") if isinstance(info, dict) else None
    if info.get("status") != "complete" or not isinstance(files, list):
        return None
    return info.get("seed") if all((folder / f).is_file() for f in files) else None


@dataclass
class PairOutcome:
    """What a pair of simultaneous runs left."""

    kind: str
    codes: tuple[int, int]
    lines: tuple[str, str]
    leftovers: list[str]
    """Siblings of ``DIR`` other than kept runs (temporary folders left behind)."""


def run_command(scenario: Path, out: Path, seed: int, overwrite: bool) -> list[str]:
    return [sys.executable, "-m", "cslam_sim", "run", str(scenario), "--out", str(out), "--quiet",
            "--seed", str(seed), *(["--overwrite"] if overwrite else [])]


def race_pair(scenario: Path, out: Path, seeds: tuple[int, int] = (1, 2), overwrite: bool = False,
              env: dict | None = None, cwd: Path | None = None) -> PairOutcome:
    """Start two runs of ``scenario`` (seeds ``seeds``) into ``out`` at once and judge
    where their results went."""
    procs = [subprocess.Popen(run_command(scenario, out, s, overwrite), stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True, env=env, cwd=cwd) for s in seeds]
    errs = [p.communicate(timeout=600)[1] for p in procs]
    codes = tuple(p.returncode for p in procs)
    lines = tuple(e.strip().splitlines()[-1] if e.strip() else "" for e in errs)
    in_place = finished_seed(out)
    lost = False
    accounted = 0
    for seed, code, line in zip(seeds, codes, lines):
        kept = re.search(r"this run is kept in (\S+)$", line)
        if code == 0:
            # exit 0: in place, unless a later --overwrite replaced it as asked
            ok = in_place == seed or (overwrite and in_place is not None)
            lost |= not ok
            accounted += ok
        elif kept:
            k = Path(kept.group(1))
            ok = finished_seed(k) == seed
            lost |= not ok
            accounted += ok
        elif code == 2 and "holds a run" in line:
            pass  # refused before its mission: nothing was computed
        else:
            lost = True
    siblings = sorted(p.name for p in out.parent.iterdir()
                      if p.name.startswith(out.name + ".") and ".kept-" not in p.name)
    if lost or in_place is None:
        kind = "LOST"
    elif any(re.search(r"kept in", line) for line in lines):
        kind = "in place + kept"
    else:
        kind = "in place + refused" if not overwrite else "in place + replaced in turn"
    return PairOutcome(kind, codes, lines, siblings)

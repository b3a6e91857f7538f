"""``cslam-sim replay RUN_DIR [--out FILE]``: (re)make a run's ``replay.html``.

The page is built from the run folder's own files (docs/outputs.md#replayhtml), so a run
made with ``outputs.replay: false`` — or by an older version — gets its page afterwards.
A folder that is not a finished run exits 2 naming it.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "replay", help="write a run folder's replay.html (the self-contained replay page)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", help="a run folder written by cslam-sim run")
    p.add_argument("--out", default=None, help="page to write (default: RUN_DIR/replay.html)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cslam_sim.experiments.run.replay import read_run_scenario, write_replay

    run_dir = Path(args.run_dir)
    read_run_scenario(run_dir)  # exit 2 naming a folder that is not a run
    t0 = time.perf_counter()
    path = write_replay(run_dir, out=args.out)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.2f} MB in {time.perf_counter() - t0:.1f} s)",
          file=sys.stderr)
    return 0

"""``cslam-sim report DIR [--reference VARIANT] [--no-figures]``: ``DIR/report.md`` and
``DIR/figures/*.png`` from a sweep's ``DIR/runs.csv`` (docs/sweeps.md).

Exit 0 with the report of the whole table; 1 with the report of its readable rows when
some lines could not be read (each named on stderr and in ``report.md``); 2 when there is
no table to read (missing, empty, not a runs table)."""

from __future__ import annotations

import argparse
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="statistics and figures of a finished sweep (from its runs.csv)")
    p.add_argument("dir", help="the sweep's output folder (holding runs.csv)")
    p.add_argument("--reference", default=None, metavar="VARIANT",
                   help="variant the paired per-seed ratios divide by (default: png if present, else the first)")
    p.add_argument("--no-figures", action="store_true", help="only write report.md")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cslam_sim.experiments.sweep.report import write_report

    problems: list[str] = []
    path = write_report(args.dir, reference=args.reference, figures=not args.no_figures, problems=problems)
    for line in problems:
        print(f"warning: {line}", file=sys.stderr)
    print(f"report -> {path}" + (f" ({len(problems)} unreadable lines of runs.csv left out)" if problems else ""))
    return 1 if problems else 0

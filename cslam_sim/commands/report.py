"""``cslam-sim report DIR [--reference VARIANT] [--no-figures]``: ``DIR/report.md`` and
``DIR/figures/*.png`` from a sweep's ``DIR/runs.csv`` (docs/sweeps.md)."""

from __future__ import annotations

import argparse


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="statistics and figures of a finished sweep (from its runs.csv)")
    p.add_argument("dir", help="the sweep's output folder (holding runs.csv)")
    p.add_argument("--reference", default=None, metavar="VARIANT",
                   help="variant the paired per-seed ratios divide by (default: png if present, else the first)")
    p.add_argument("--no-figures", action="store_true", help="only write report.md")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cslam_sim.experiments.sweep.report import write_report

    path = write_report(args.dir, reference=args.reference, figures=not args.no_figures)
    print(f"report -> {path}")
    return 0

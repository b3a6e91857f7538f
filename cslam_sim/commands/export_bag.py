"""``cslam-sim export-bag RUN_DIR --out run.mcap``: a run folder as a ROS 2 bag (MCAP).

Poses (true, DR, final and online estimate) with ``/tf``, the server's map as point
clouds, the accepted loop closures as markers and every ``packets.csv`` row as a
``cslam_sim_msgs/msg/Packet``; stamps are simulated time. No ROS installation is needed.
Topics, types and frames: docs/outputs.md#ros-2-bag-export-bag. A folder that is not a
finished run exits 2 naming it.
"""

from __future__ import annotations

import argparse
import sys


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-bag", help="write a run folder as a ROS 2 bag in MCAP storage (for Foxglove, ros2 bag)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", help="a run folder written by cslam-sim run")
    p.add_argument("--out", required=True, help="the .mcap file to write")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cslam_sim.experiments.run.rosbag_export import export_bag

    counts = export_bag(args.run_dir, args.out)
    print(f"wrote {args.out}: {sum(counts.values())} messages on {len(counts)} topics", file=sys.stderr)
    for topic in sorted(counts):
        print(f"  {topic:28s} {counts[topic]:7d}", file=sys.stderr)
    return 0

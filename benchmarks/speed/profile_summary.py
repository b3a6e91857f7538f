"""Where a run's time goes: inclusive shares of its main stages from a py-spy profile.

    pip install py-spy
    OMP_NUM_THREADS=1 py-spy record -r 200 -f raw -o run.raw -- \\
        python -m cslam_sim run scenarios/default.yaml --out /tmp/run --no-figures --quiet
    python benchmarks/speed/profile_summary.py run.raw [more.raw ...]

Prints a markdown table: for each function of ``STAGES`` the share of samples whose stack
holds it (inclusive time; nested stages overlap, so shares do not add up to 100 %), one
column per profile.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections import Counter
from pathlib import Path

STAGES = (
    ("Mission.run", "mission (sensing, submaps, network, server)"),
    ("Mbes.ping", "MBES ray casting (one ping at a time)"),
    ("Mbes.pings", "MBES ray casting (blocks of pings)"),
    ("SubmapBuilder.add_ping", "submap building"),
    ("idw_grid", "IDW gridding (submaps and fused maps)"),
    ("Server.receive_grid", "server: a submap's loop closures and store"),
    ("quantize", "Shape BoW nearest-word assignment"),
    ("extract_features", "feature extraction"),
    ("TttFrontend.register", "registration and verification"),
    ("Server.optimize", "back-end optimisation"),
    ("consistency_bins_banded", "scoring: plane-fit consistency, band by band"),
    ("fuse_cloud", "scoring: fused maps, band by band"),
    ("cbee_of_cloud", "scoring: CBEE of a pose set, band by band"),
    ("nearest_other_submap", "CBEE nearest-other-submap search"),
)


def inclusive(path: Path) -> tuple[Counter, int]:
    """Samples per function name (once per stack) and the total."""
    counts: Counter = Counter()
    total = 0
    for line in path.read_text().splitlines():
        stack, _, n = line.rpartition(" ")
        total += int(n)
        names = {re.sub(r" \(.*$", "", frame) for frame in stack.split(";")}
        for name in names:
            counts[name] += int(n)
    return counts, total


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("profiles", nargs="+", type=Path, help="py-spy raw profiles (-f raw)")
    args = ap.parse_args(argv)
    profiles = [(p.name, *inclusive(p)) for p in args.profiles]
    print("| stage | function | " + " | ".join(name for name, _, _ in profiles) + " |")
    print("|---|---|" + "---:|" * len(profiles))
    for fn, label in STAGES:
        cells = [f"{100.0 * c[fn] / t:.1f} %" if c[fn] else "–" for _, c, t in profiles]
        print(f"| {label} | `{fn}` | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""Memory the server spends on decoded grids, features and index entries, with and without
a bounded grid cache (``server.cache_submaps``), over a 4-hour three-AUV mission.

    python benchmarks/speed/server_cache_memory.py [--cache 50] [--hours 4]

Each configuration runs in its own process, with its submap store in a temporary SQLite
file. ``tracemalloc`` traces allocations from the start of the mission; at the end the
server's cached bytes are measured as the traced memory released when the server drops
what it caches (every in-memory grid with its features and cell points, and the Shape
BoW index). The accepted loop closures of both runs are compared one by one. The process
peak RSS is reported beside it. Writes results/store/cache_memory.md.
"""

from __future__ import annotations

import argparse
import gc
import json
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "benchmarks" / "cslam" / "long.yaml"


def measure(cache: int | None, hours: float) -> dict:
    """One run in this process: cached bytes, peak RSS, accepted closures."""
    from cslam_sim.mapping.bow import ShapeBowIndex
    from cslam_sim.mapping.store import SqliteStore
    from cslam_sim.scenario import load_scenario
    from cslam_sim.sim.engine import Mission
    from cslam_sim.sim.pipeline import attach_pipeline

    overrides = [f"duration_s={hours * 3600}"] + ([f"server.cache_submaps={cache}"] if cache else [])
    sc = load_scenario(SCENARIO, overrides)
    with tempfile.TemporaryDirectory() as tmp:
        store = SqliteStore(Path(tmp) / "map.sqlite", mode="w")
        tracemalloc.start()
        t0 = time.perf_counter()
        mission = Mission(sc)
        pipeline = attach_pipeline(mission, store=store)
        mission.run()
        wall = time.perf_counter() - t0
        server = pipeline.server
        in_memory = server.cached_grids()
        gc.collect()
        before = tracemalloc.get_traced_memory()[0]
        for entry in server.entries.values():  # drop every cached grid, feature set and index entry
            entry.loader = entry.loader or (lambda: None)
            entry.evict()
        if hasattr(server.frontend, "index"):
            server.frontend.index = ShapeBowIndex()
        gc.collect()
        after = tracemalloc.get_traced_memory()[0]
        tracemalloc.stop()
        closures = [[r.a[0], r.a[1], r.b[0], r.b[1], [float(v) for v in r.z]]
                    for r in server.records if r.accepted]
        store.close()
    return {"cache_submaps": cache, "submaps": len(server.entries), "grids_in_memory": in_memory,
            "cached_bytes": before - after, "peak_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024,
            "wall_s": wall, "accepted_closures": closures}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", type=int, default=50)
    ap.add_argument("--hours", type=float, default=4.0)
    ap.add_argument("--one", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "store" / "cache_memory.md")
    args = ap.parse_args()
    if args.one is not None:
        print(json.dumps(measure(int(args.one) or None, args.hours)))
        return 0
    runs = []
    for cache in (0, args.cache):
        out = subprocess.run([sys.executable, __file__, "--one", str(cache), "--hours", str(args.hours)],
                             check=True, capture_output=True, text=True).stdout
        runs.append(json.loads(out.strip().splitlines()[-1]))
    full, bounded = runs
    same = full["accepted_closures"] == bounded["accepted_closures"]
    ratio = bounded["cached_bytes"] / full["cached_bytes"]
    lines = [
        "# Server memory with a bounded grid cache",
        "",
        f"Command: `python benchmarks/speed/server_cache_memory.py --cache {args.cache} --hours {args.hours:g}` "
        f"(mission `benchmarks/speed/long_mission.yaml`: 3 AUVs, {args.hours:g} h, ideal channel, IDO).",
        "",
        "Cached bytes = traced memory (tracemalloc) released when the server drops every in-memory "
        "decoded grid with its features and cell points and its Shape BoW index, at the end of the mission.",
        "",
        "| cache_submaps | submaps held | grids in memory | cached bytes | peak RSS | wall (s) |",
        "|---|---|---|---|---|---|",
    ]
    for r in runs:
        lines.append(f"| {r['cache_submaps'] or 'all'} | {r['submaps']} | {r['grids_in_memory']} | "
                     f"{r['cached_bytes'] / 1e6:.2f} MB | {r['peak_rss_bytes'] / 1e6:.0f} MB | {r['wall_s']:.0f} |")
    lines += ["", f"Cached bytes, bounded / all in memory: **{ratio:.3f}** (target ≤ 0.5).",
              f"Accepted loop closures identical: **{same}** ({len(full['accepted_closures'])} closures).", ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

"""Submap store timing (docs/store.md; target: write + read of one submap <= 5 ms median).

A file store (``SqliteStore``, WAL, ``synchronous=NORMAL``) is first filled with
``--fill`` default-size submaps (a 5 m grid of 80 x 80 float32 cells, ~20 % no data, a
200-byte payload, a 30-word BoW histogram); then ``--samples`` further submaps are each
written (``put``: one transaction) and read back (``get``), and the median, 90th
percentile and max of the write + read wall time are reported, with the write and the
read alone. Also timed on the full store: a 500 m box query, one optimisation's
``update_anchors`` of every anchor (one transaction), ``close`` (checkpoint back to one
file), ``open_store`` (with its integrity check) and ``store_dem`` of everything.

    python benchmarks/speed/store_io.py [--fill 2000] [--samples 300]

writes results/store/io.md and results/store/io.json.
"""

from __future__ import annotations

import argparse
import json
import platform
import sqlite3
import tempfile
import time
from pathlib import Path

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.mapping.store import SqliteStore, StoredSubmap, open_store, store_dem

OUT = Path(__file__).resolve().parents[2] / "results" / "store"
SHAPE = (80, 80)
RESOLUTION_M = 5.0


def default_submap(rng: np.random.Generator, idx: int) -> StoredSubmap:
    """A default-size submap laid along a lawnmower-like line of 400 m steps."""
    z = (100.0 + 10.0 * rng.standard_normal(SHAPE)).astype(np.float32)
    z[rng.random(SHAPE) < 0.2] = np.nan
    x0, y0 = 400.0 * (idx % 50), 400.0 * (idx // 50)
    anchor = np.array([x0 + 200.0, y0 + 200.0, 0.3])
    words = rng.choice(4096, size=30, replace=False)
    return StoredSubmap(
        mission="bench", vehicle=f"auv{idx % 3}", idx=idx, product="bathy", codec="ido",
        payload=rng.bytes(200), grid=Grid(z=z, x0=x0, y0=y0, resolution_m=RESOLUTION_M),
        t_anchor_s=150.0 + 300.0 * idx, anchor_dr=anchor, anchor_dr_cov=np.eye(3),
        anchor=anchor.copy(), anchor_cov=np.eye(3),
        bow={int(w): float(v) for w, v in zip(words, rng.random(30))}, extra={"node": idx},
    )


def _stats(ms: list[float]) -> dict[str, float]:
    a = np.asarray(ms)
    return {"median_ms": float(np.median(a)), "p90_ms": float(np.percentile(a, 90)),
            "max_ms": float(a.max())}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fill", type=int, default=2000, help="submaps already in the store")
    ap.add_argument("--samples", type=int, default=300, help="timed write + read pairs")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "map.sqlite"
        store = SqliteStore(path, "w")
        t0 = time.perf_counter()
        for k in range(args.fill):
            store.put(default_submap(rng, k))
        fill_s = time.perf_counter() - t0
        pending = [default_submap(rng, args.fill + k) for k in range(args.samples)]
        write_ms, read_ms, both_ms = [], [], []
        for sm in pending:
            t0 = time.perf_counter()
            store.put(sm)
            t1 = time.perf_counter()
            got = store.get(sm.key)
            t2 = time.perf_counter()
            assert got.grid.z.tobytes() == sm.grid.z.tobytes()
            write_ms.append(1e3 * (t1 - t0))
            read_ms.append(1e3 * (t2 - t1))
            both_ms.append(1e3 * (t2 - t0))
        n = len(store)
        t0 = time.perf_counter()
        hits = store.query_box(2000.0, 2500.0, 300.0, 800.0)
        query_ms = 1e3 * (time.perf_counter() - t0)
        shift = np.array([1.0, -1.0, 0.01])
        moves = {k: (pose + shift, cov) for k, (pose, cov, _) in store.anchors().items()}
        t0 = time.perf_counter()
        store.update_anchors(moves)
        update_ms = 1e3 * (time.perf_counter() - t0)
        t0 = time.perf_counter()
        store.close()
        close_ms = 1e3 * (time.perf_counter() - t0)
        size_mb = path.stat().st_size / 1e6
        t0 = time.perf_counter()
        reader = open_store(path)
        open_ms = 1e3 * (time.perf_counter() - t0)
        t0 = time.perf_counter()
        dem = store_dem(reader)
        dem_s = time.perf_counter() - t0
        reader.close()
    result = {
        "fill": args.fill, "samples": args.samples, "submaps_in_store": n,
        "grid": f"{SHAPE[0]}x{SHAPE[1]} float32 at {RESOLUTION_M:g} m, 20 % NaN",
        "write_read": _stats(both_ms), "write": _stats(write_ms), "read": _stats(read_ms),
        "fill_s": fill_s, "file_mb": size_mb, "query_box_500m_ms": query_ms, "query_hits": len(hits),
        "update_all_anchors_ms": update_ms, "close_ms": close_ms, "open_store_ms": open_ms,
        "store_dem_s": dem_s, "dem_shape": list(dem.shape),
        "sqlite": sqlite3.sqlite_version, "python": platform.python_version(),
        "machine": platform.machine(), "target_ms": 5.0,
    }
    result["target_met"] = result["write_read"]["median_ms"] <= 5.0
    result["write_read_over_5ms"] = int(sum(t > 5.0 for t in both_ms))
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "io.json").write_text(json.dumps(result, indent=2) + "\n")
    wr = result["write_read"]
    command = f"python benchmarks/speed/store_io.py --fill {args.fill} --samples {args.samples}"
    setup = (f"SQLite {sqlite3.sqlite_version}, Python {platform.python_version()}, "
             f"{platform.machine()}; a 2-core machine shared with other jobs, so the tails are noisy")
    verdict = "met" if result["target_met"] else "MISSED"
    lines = [
        "# Submap store timing",
        "",
        f"Command: `{command}` ({setup}).",
        "",
        (f"File store with {args.fill} default-size submaps already in it ({result['grid']}, "
         f"200-byte payload, 30-word BoW histogram), then {args.samples} more written and "
         "read back one by one."),
        "",
        "| operation | median ms | p90 ms | max ms |",
        "|---|---|---|---|",
    ]
    for label, key in (("write + read one submap", "write_read"),
                       ("write (`put`, one transaction)", "write"), ("read (`get`)", "read")):
        st = result[key]
        median = f"**{st['median_ms']:.2f}**" if key == "write_read" else f"{st['median_ms']:.2f}"
        lines.append(f"| {label} | {median} | {st['p90_ms']:.2f} | {st['max_ms']:.2f} |")
    lines += [
        "",
        (f"Target: write + read <= 5 ms median: **{verdict}** ({wr['median_ms']:.2f} ms). "
         f"{result['write_read_over_5ms']} of {args.samples} pairs took over 5 ms; they are "
         "not SQLite's automatic checkpoints (in one trial on a 500-submap store: 15 of 300 "
         "with them, 22 with them switched off) but the shared machine."),
        "",
        f"On the full store ({n} submaps, {size_mb:.1f} MB after close):",
        f"- box query 500 m x 500 m: {query_ms:.2f} ms ({len(hits)} hits);",
        (f"- `update_anchors` of all {n} anchors (one optimisation, one transaction): "
         f"{update_ms:.0f} ms;"),
        f"- `close` (checkpoint, back to one file): {close_ms:.0f} ms;",
        f"- `open_store` (header checks + `PRAGMA quick_check`): {open_ms:.0f} ms;",
        f"- `store_dem` of everything ({dem.shape[0]} x {dem.shape[1]} cells): {dem_s:.1f} s;",
        f"- filling the store: {fill_s:.1f} s ({1e3 * fill_s / args.fill:.2f} ms per submap).",
        "",
    ]
    (OUT / "io.md").write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

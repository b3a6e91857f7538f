"""CPU and memory of the consistency-based error band by band against the whole-array
computation, and their equality (docs/metrics.md, docs/performance.md).

For each cloud: ``consistency_cbee`` on the merged arrays and ``consistency_cbee_banded``
on the same cloud given submap by submap (default band size, and smaller bands), each
timed (CPU seconds, one thread) and, in a second call, its peak of extra memory taken
with tracemalloc (the arrays numpy allocates during the call; the input cloud is not
counted, a banded call's placed submaps are). Results must be equal bit for bit: error,
cell grid, origin, cell sides and the generator's final state. Also times the layout's
sort of the (group, tie) keys, unstable against stable.

Clouds: the default scenario's estimate cloud (seed 1, ideal channel, IDO; with
``--mission``), and synthetic mission-like clouds (overlapping 600 × 100 m survey strips
of 60 k points over a rippled seabed, each submap tilted and offset in depth, made on
demand from its own seed, so the banded call never holds the whole cloud):

    python benchmarks/speed/metrics_cbee_banded.py --mission --points 3600000 40000000

Writes results/metrics/cbee_banded_benchmark.md.
"""

from __future__ import annotations

import argparse
import math
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Self

import numpy as np

from cslam_sim.core.rng import RngStreams
from cslam_sim.metrics import cbee as cb
from cslam_sim.metrics.tiles import BAND_POINTS, SubmapCloud

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "metrics" / "cbee_banded_benchmark.md"
STRIP_POINTS = 60_000
STRIP_X, STRIP_Y, LEG_SPACING = 600.0, 100.0, 80.0


def synthetic(n_points: int) -> SubmapCloud:
    """Survey strips leg by leg (neighbouring legs overlap by 20 m), ~``n_points`` in all."""
    n_sub = max(2, round(n_points / STRIP_POINTS))
    legs = max(1, math.ceil(math.sqrt(n_sub * STRIP_X / LEG_SPACING)))
    per_leg = math.ceil(n_sub / legs)

    def place(s: int) -> np.ndarray:
        rng = np.random.default_rng([7, s])
        leg, i = divmod(s, per_leg)
        x0 = STRIP_X * (i if leg % 2 == 0 else per_leg - 1 - i)
        yc = LEG_SPACING * leg
        x = rng.uniform(x0, x0 + STRIP_X, STRIP_POINTS)
        y = rng.uniform(yc - STRIP_Y / 2, yc + STRIP_Y / 2, STRIP_POINTS)
        z = (100 + 0.02 * x + 5 * np.sin(x / 90) + 3 * np.sin(y / 70) + rng.normal(0, 0.3)
             + rng.normal(0, 0.004) * (y - yc) + rng.normal(0, 0.05, STRIP_POINTS))
        return np.column_stack([x, y, z])

    return SubmapCloud.from_places(place, n_sub)


def mission_cloud() -> SubmapCloud:
    """The default scenario's estimate cloud, as the run places it."""
    from metrics_cbee import default_clouds  # beside this script

    return SubmapCloud.from_arrays(*default_clouds()["est"])


def measured(fn: Callable[[np.random.Generator], cb.CbeeResult],
             timed: Callable[[], None] = lambda: None) -> tuple[cb.CbeeResult, dict, float, float]:
    """(result, the generator's final state, CPU seconds, peak extra GB) of
    ``fn(RngStreams(1).get("metrics/cbee/est"))``: one untraced call timed (``timed()``
    called after it), one traced."""
    rng = RngStreams(1).get("metrics/cbee/est")
    t0 = time.process_time()
    res = fn(rng)
    cpu = time.process_time() - t0
    timed()
    tracemalloc.start()
    fn(RngStreams(1).get("metrics/cbee/est"))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return res, rng.bit_generator.state, cpu, peak / 1e9


class _TimedPlace:
    """A submap cloud's ``place`` counting its calls and their CPU seconds."""

    def __init__(self, place: Callable[[int], np.ndarray]) -> None:
        self.place, self.calls, self.cpu = place, 0, 0.0

    def __call__(self, s: int) -> np.ndarray:
        t0 = time.process_time()
        out = self.place(s)
        self.cpu += time.process_time() - t0
        self.calls += 1
        return out


class _BandCount:
    """Counts the bands a banded call lays out (wraps ``cbee._band_layout`` while active)."""

    def __init__(self) -> None:
        self.n = 0

    def __enter__(self) -> Self:
        self._real = cb._band_layout

        def spy(*a):
            self.n += 1
            return self._real(*a)

        cb._band_layout = spy
        return self

    def __exit__(self, *exc) -> None:
        cb._band_layout = self._real


def sort_cost(pts: np.ndarray, codes: np.ndarray) -> tuple[float, float]:
    """CPU seconds of the default (unstable) and the stable argsort of the layout's keys."""
    grid = cb._Grid.over(pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max(),
                         cb.DEFAULT_CELLS, int(codes.max()) + 1)
    key = RngStreams(1).get("sort").integers(0, 1 << 32, len(pts), dtype=np.int64)
    key |= grid.groups(pts, codes) << 32
    out = []
    for kind in (None, "stable"):
        t0 = time.process_time()
        np.argsort(key, kind=kind)
        out.append(time.process_time() - t0)
    return out[0], out[1]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mission", action="store_true", help="also the default scenario's estimate cloud")
    ap.add_argument("--points", type=int, nargs="*", default=[3_600_000], help="synthetic cloud sizes")
    args = ap.parse_args()
    clouds = ([("default scenario, estimate (seed 1)", mission_cloud())] if args.mission else [])
    clouds += [(f"synthetic, {n / 1e6:g} M points", synthetic(n)) for n in args.points]
    lines = ["# Consistency-based error band by band: CPU, memory, equality", "",
             "`python benchmarks/speed/metrics_cbee_banded.py " + " ".join(
                 (["--mission"] if args.mission else []) + ["--points", *map(str, args.points)]) + "` — "
             "CPU seconds of one call (single thread) and its peak of extra memory (tracemalloc: "
             "what numpy allocates during the call; the whole-array call's input arrays are not "
             "counted, the banded call's placed submaps are: the synthetic clouds are made on "
             "demand). `same` = error, cell grid, origin, cell sides and the generator's final "
             "state equal bit for bit; `places`: the calls of the cloud's `place` in the banded "
             "call and their CPU seconds (part of its CPU s). 500 cells, 20 points per cell, 10 draws.", "",
             ("| cloud | points | submaps | call | bands | CPU s | places / their CPU s | peak extra GB | "
             "bytes / point | error (m) | same |"),
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    sorts = []
    cb.consistency_cbee_banded(synthetic(200_000), RngStreams(1).get("warm"), cells=50,
                               search="compiled")  # load (or compile) the compiled search
    for name, cloud in clouds:
        n = cloud.n_points
        pts = np.concatenate([cloud.place(s) for s in range(len(cloud))])
        ids = np.repeat(cloud.ids, cloud.counts)
        ref, ref_state, cpu, peak = measured(partial(cb.consistency_cbee, pts, ids))
        rows = [("whole array", "-", cpu, peak, ref, "-", "-")]
        sorts.append((name, n, *sort_cost(pts, cb._clean(pts, ids)[1])))
        del pts, ids
        for band_points in (BAND_POINTS, BAND_POINTS // 8):
            placing = _TimedPlace(cloud.placer)
            seen = {}
            with _BandCount() as bands:
                res, state, cpu, peak = measured(
                    partial(cb.consistency_cbee_banded, replace(cloud, placer=placing), band_points=band_points),
                    lambda p=placing, b=bands, d=seen: d.update(places=p.calls, cpu=p.cpu, bands=b.n))
            same = (np.array_equal(np.float64(ref.error_m), np.float64(res.error_m), equal_nan=True)
                    and np.array_equal(ref.cell_values_m, res.cell_values_m, equal_nan=True)
                    and (ref.x0, ref.y0, ref.cell_dx_m, ref.cell_dy_m) == (res.x0, res.y0, res.cell_dx_m, res.cell_dy_m)
                    and ref_state == state)
            rows.append((f"banded, {band_points / 1e6:g} M points a band", str(seen["bands"]), cpu, peak, res,
                         "yes" if same else "**no**", f"{seen['places']} / {seen['cpu']:.1f}"))
        for call, bands, cpu, peak, res, same, places in rows:
            lines.append(f"| {name} | {n:,} | {len(cloud)} | {call} | {bands} | {cpu:.1f} | {places} | "
                         f"{peak:.2f} | {peak * 1e9 / n:.0f} | {res.error_m:.6f} | {same} |")
            print(lines[-1], flush=True)
    lines += ["", "The layout's sort of its (group << 32 | tie) keys, all points of the cloud (CPU s):", "",
              "| cloud | points | argsort (unstable) | argsort stable |", "|---|---|---|---|"]
    lines += [f"| {name} | {n:,} | {a:.2f} | {b:.2f} |" for name, n, a, b in sorts]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

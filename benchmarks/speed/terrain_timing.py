"""Terrain generation and query timing, plus the relief statistics of each default kind
(targets, docs/terrain.md: a 3 km x 3 km terrain at 2 m generated well under 2 s; depth() of
1e6 points well under 0.2 s).

For each synthetic kind with its defaults: wall time of ``build_terrain`` (best of
``--repeat``), and on the 5 m submap grid the median / 25th percentile depth standard
deviation in 5 x 5-cell windows and the fraction of windows above 1 m and 1.5 m, plus the
median slope. Then ``Terrain.depth`` on 1e6 uniform points (bilinear and bicubic; first
call and best of the rest) and loading the bundled Monterey mosaic.

    python benchmarks/speed/terrain_timing.py [--repeat 3]

writes results/terrain/timing.md and results/terrain/timing.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
from scipy.ndimage import uniform_filter

from cslam_sim.world.terrain import build_terrain

KINDS = ["fractal", "ripples", "reef", "seamount", "canyon", "plane", "sine"]
OUT = Path(__file__).resolve().parents[2] / "results" / "terrain"


def _best(fn, repeat: int) -> tuple[float, float, object]:
    """(first-call seconds, best seconds over ``repeat`` calls, last result)."""
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return times[0], min(times), result


def _relief(kind: str) -> dict:
    z = build_terrain({"kind": kind, "resolution_m": 5.0}, np.random.default_rng(0)).grid.z
    mean = uniform_filter(z, 5)
    std = np.sqrt(np.maximum(uniform_filter(z * z, 5) - mean**2, 0.0))
    gy, gx = np.gradient(z, 5.0)
    return {
        "lstd_median_m": float(np.median(std)),
        "lstd_p25_m": float(np.percentile(std, 25)),
        "frac_lstd_gt_1m": float(np.mean(std > 1.0)),
        "frac_lstd_gt_1p5m": float(np.mean(std > 1.5)),
        "slope_median_deg": float(np.degrees(np.arctan(np.median(np.hypot(gx, gy))))),
        "range_m": float(np.ptp(z)),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = []
    for kind in KINDS:
        first, best, _ = _best(
            lambda kind=kind: build_terrain({"kind": kind}, np.random.default_rng(1)), args.repeat
        )
        rows.append({"kind": kind, "build_first_s": first, "build_best_s": best, **_relief(kind)})
    terrain = build_terrain({"kind": "fractal"}, np.random.default_rng(1))
    x0, x1, y0, y1 = terrain.extent
    pts = np.random.default_rng(0).uniform((x0, y0), (x1, y1), size=(1_000_000, 2))
    lin_first, lin_best, _ = _best(lambda: terrain.depth(pts[:, 0], pts[:, 1]), args.repeat + 1)
    # a survey-like query: 1000 pings x 1000 beams across a 200 m swath along a 2 km leg
    along = np.linspace(500.0, 2500.0, 1000)[:, None]
    across = np.linspace(-100.0, 100.0, 1000)[None, :]
    sx, sy = (along + 0.0 * across).ravel(), (1500.0 + across + 0.0 * along).ravel()
    swath_first, swath_best, _ = _best(lambda: terrain.depth(sx, sy), args.repeat + 1)
    cub_first, cub_best, _ = _best(
        lambda: terrain.depth(pts[:, 0], pts[:, 1], method="bicubic"), args.repeat + 1
    )
    mont_first, mont_best, _ = _best(
        lambda: build_terrain({"kind": "grid", "path": "builtin:monterey"}, None), args.repeat
    )
    result = {
        "machine": platform.platform(),
        "python": platform.python_version(),
        "load_average_1min": os.getloadavg()[0],
        "kinds": rows,
        "depth_1e6": {
            "bilinear_first_s": lin_first,
            "bilinear_best_s": lin_best,
            "swath_first_s": swath_first,
            "swath_best_s": swath_best,
            "bicubic_first_s": cub_first,
            "bicubic_best_s": cub_best,
        },
        "monterey_load": {"first_s": mont_first, "best_s": mont_best},
    }
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "timing.json").write_text(json.dumps(result, indent=2) + "\n")
    (OUT / "timing.md").write_text(_markdown(result))
    print(_markdown(result))
    return 0


def _markdown(res: dict) -> str:
    lines = [
        "# Terrain timing and relief",
        "",
        (
            "Produced by `python benchmarks/speed/terrain_timing.py` on "
            f"{res['machine']} (Python {res['python']}); wall-clock, shared 2-core machine, "
            f"1-min load average {res['load_average_1min']:.1f} at the end of the run."
        ),
        "",
        (
            "Generation: defaults, 3 km x 3 km at 2 m (1500 x 1500 cells). Relief: the same kind "
            "at 5 m; `lstd` = depth std in 5 x 5-cell windows."
        ),
        "",
        (
            "| kind | build first s | build best s | lstd median m | lstd p25 m | >1 m | >1.5 m "
            "| median slope deg | range m |"
        ),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in res["kinds"]:
        lines.append(
            f"| {r['kind']} | {r['build_first_s']:.3f} | {r['build_best_s']:.3f} | "
            f"{r['lstd_median_m']:.2f} | {r['lstd_p25_m']:.2f} | {r['frac_lstd_gt_1m']:.2f} | "
            f"{r['frac_lstd_gt_1p5m']:.2f} | {r['slope_median_deg']:.1f} | {r['range_m']:.1f} |"
        )
    d, m = res["depth_1e6"], res["monterey_load"]
    lines += [
        "",
        (
            "`Terrain.depth` on 1e6 points (fractal, 1500 x 1500 grid; uniform random "
            "points, the cache-unfriendly worst case):"
        ),
        "",
        f"- bilinear: first call {d['bilinear_first_s']:.3f} s, best {d['bilinear_best_s']:.3f} s",
        (
            f"- bilinear, swath-ordered (1000 pings x 1000 beams): first call "
            f"{d['swath_first_s']:.3f} s, best {d['swath_best_s']:.3f} s"
        ),
        f"- bicubic: first call {d['bicubic_first_s']:.3f} s, best {d['bicubic_best_s']:.3f} s",
        "",
        (
            f"Monterey mosaic (4 tiles -> 292 x 234 at 8 m): first {m['first_s']:.3f} s, "
            f"best {m['best_s']:.3f} s"
        ),
        "",
    ]
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(main())

"""The multibeam's ray march, scoring's ping-by-ping placement and the descriptors' block
rotation: compiled loop against the numpy reference (docs/performance.md, "Compiled loops").

Ray march: ``Mbes.slant_ranges_many`` of blocks of 32 pings (the engine's block) of the
default 256-beam multibeam at 75 m altitude over the fleet's 4.6 km fractal seabed (2 m
cells), the ranges checked equal bit for bit. Placement: ``scoring.rerender`` of one
submap of a short mission at a pose set away from DR, checked equal bit for bit. Rotation:
the Shape BoW retrieval features of that submap's grid (``extract_features``, whose
descriptors turn every keypoint's patch to its main orientation), checked equal. Strip
order: the y strips and their stable order that a scoring band's search reads in that
submap's placed points (``metrics.tiles``), checked equal. Each
timing is the best of ``--repeat`` (after one call that compiles or loads the cache).

    python benchmarks/speed/compiled_loops.py [--repeat 5]

writes results/speed/compiled_loops.md.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cslam_sim.core import compiled, se2
from cslam_sim.experiments.run.scoring import rerender
from cslam_sim.mapping.bow import RETRIEVAL_FEATURES
from cslam_sim.mapping.features import extract_features
from cslam_sim.metrics.tiles import _Placed
from cslam_sim.scenario import load_scenario
from cslam_sim.sensors.config import MbesConfig
from cslam_sim.sensors.mbes import Mbes
from cslam_sim.sim.engine import Mission
from cslam_sim.world.terrain import build_terrain

OUT = Path(__file__).resolve().parents[2] / "results" / "speed" / "compiled_loops.md"
FLEET_SEABED = {"kind": "fractal", "extent_m": [4600, 4600], "resolution_m": 2.0,
                "mean_depth_m": 150, "relief_m": 80, "corner_wavelength_m": 800,
                "roughness": 0.15}


def _best(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """(best seconds over ``repeat`` calls, the last result), after one warm-up call."""
    result = fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), result


def _both(fn: Callable[[], np.ndarray], repeat: int) -> tuple[float, float]:
    """(numpy s, compiled s) of ``fn``, whose results must be equal bit for bit."""
    wanted = compiled.wanted
    try:
        compiled.wanted = lambda n_points, min_points=0: False
        t_np, ref = _best(fn, repeat)
        compiled.wanted = lambda n_points, min_points=0: True
        t_c, got = _best(fn, repeat)
    finally:
        compiled.wanted = wanted
    if not np.array_equal(np.asarray(ref), np.asarray(got), equal_nan=True):
        raise SystemExit("the compiled loop's result differs from the numpy reference")
    return t_np, t_c


def march(repeat: int) -> tuple[float, float, int]:
    terrain = build_terrain(FLEET_SEABED, np.random.default_rng(1))
    mbes = Mbes(MbesConfig(), terrain, np.random.default_rng(0))
    rng = np.random.default_rng(2)
    n = 32
    poses = np.column_stack([rng.uniform(300, 4300, n), rng.uniform(300, 4300, n),
                             np.full(n, rng.uniform(-np.pi, np.pi))])
    depth = terrain.seabed_depth(poses[:, 0], poses[:, 1]) - 75.0
    t_np, t_c = _both(lambda: mbes.slant_ranges_many(poses, depth), repeat)
    return t_np, t_c, n


def _short_mission() -> Mission:
    scenario = load_scenario({
        "duration_s": 400, "seed": 5,
        "terrain": {"kind": "fractal", "extent_m": [1800, 1800], "mean_depth_m": 120},
        "vehicles": [{"name": "a", "plan": {"kind": "lawnmower", "origin": [300, 300],
                                            "leg_length_m": 1200, "spacing_m": 200, "legs": 3},
                      "altitude_m": 60}],
    })
    mission = Mission(scenario)
    mission.run()
    return mission


def placement(mission: Mission, repeat: int) -> tuple[float, float, int]:
    sm = mission.submaps[0]
    track = mission.tracks[sm.vehicle]
    poses = se2.compose(np.array([40.0, -25.0, 0.2]),
                        track.dr[np.searchsorted(track.t_s, sm.ping_times_s)])
    t_np, t_c = _both(lambda: rerender(sm, poses), repeat)
    return t_np, t_c, len(sm.points_anchor)


def rotation(mission: Mission, repeat: int) -> tuple[float, float, int]:
    grid = mission.submaps[0].grid

    def shapes() -> np.ndarray:
        return extract_features(grid, RETRIEVAL_FEATURES).shape

    t_np, t_c = _both(shapes, repeat)
    return t_np, t_c, len(shapes())


def strip_order(mission: Mission, repeat: int) -> tuple[float, float, int]:
    sm = mission.submaps[0]
    track = mission.tracks[sm.vehicle]
    pts = rerender(sm, track.dr[np.searchsorted(track.t_s, sm.ping_times_s)])

    def order() -> np.ndarray:
        placed = _Placed(pts)
        placed.between(0.0, 0.0)
        return np.concatenate([placed.order, placed.strips])

    t_np, t_c = _both(order, repeat)
    return t_np, t_c, len(pts)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="timed calls per variant (best kept)")
    ap.add_argument("--out", type=Path, default=OUT, help="where to write the table")
    args = ap.parse_args()
    if not compiled.available():
        raise SystemExit("numba is not installed: there is no compiled loop to time")
    rows = []
    m_np, m_c, pings = march(args.repeat)
    rows.append(f"| ray march (`Mbes.slant_ranges_many`, {pings} pings x 256 beams) | "
                f"{m_np * 1e3:.1f} | {m_c * 1e3:.1f} | {m_np / m_c:.2f}x |")
    mission = _short_mission()
    p_np, p_c, points = placement(mission, args.repeat)
    rows.append(f"| placement (`scoring.rerender`, one submap of {points} points) | "
                f"{p_np * 1e3:.2f} | {p_c * 1e3:.2f} | {p_np / p_c:.2f}x |")
    r_np, r_c, keypoints = rotation(mission, args.repeat)
    rows.append(f"| rotation (`extract_features`, one submap's {keypoints} retrieval descriptors) | "
                f"{r_np * 1e3:.2f} | {r_c * 1e3:.2f} | {r_np / r_c:.2f}x |")
    o_np, o_c, points = strip_order(mission, args.repeat)
    rows.append(f"| strip order (`metrics.tiles`, one placed submap of {points} points) | "
                f"{o_np * 1e3:.2f} | {o_c * 1e3:.2f} | {o_np / o_c:.2f}x |")
    text = "\n".join([
        "# Compiled loops: the ray march, the placement, the rotation and the strip order",
        "",
        "`python benchmarks/speed/compiled_loops.py` (best of "
        f"{args.repeat} calls after a warm-up; one thread; {platform.machine()}, "
        f"Python {platform.python_version()}). The compiled results equal the numpy ones "
        "bit for bit (checked by the script).",
        "",
        "| loop | numpy ms | compiled ms | speed-up |",
        "|---|---:|---:|---:|",
        *rows,
        "",
    ])
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

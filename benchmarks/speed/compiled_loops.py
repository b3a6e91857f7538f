"""The multibeam's ray march and scoring's ping-by-ping placement: compiled loop against
the numpy reference, on the fleet scenario's seabed (docs/performance.md, "Compiled loops").

Ray march: ``Mbes.slant_ranges_many`` of blocks of 32 pings (the engine's block) of the
default 256-beam multibeam at 75 m altitude over the fleet's 4.6 km fractal seabed (2 m
cells), the ranges checked equal bit for bit. Placement: ``scoring.rerender`` of one
submap of a short mission at a pose set away from DR, checked equal bit for bit. Each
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


def placement(repeat: int) -> tuple[float, float, int]:
    scenario = load_scenario({
        "duration_s": 400, "seed": 5,
        "terrain": {"kind": "fractal", "extent_m": [1800, 1800], "mean_depth_m": 120},
        "vehicles": [{"name": "a", "plan": {"kind": "lawnmower", "origin": [300, 300],
                                            "leg_length_m": 1200, "spacing_m": 200, "legs": 3},
                      "altitude_m": 60}],
    })
    mission = Mission(scenario)
    mission.run()
    sm = mission.submaps[0]
    track = mission.tracks[sm.vehicle]
    poses = se2.compose(np.array([40.0, -25.0, 0.2]),
                        track.dr[np.searchsorted(track.t_s, sm.ping_times_s)])
    t_np, t_c = _both(lambda: rerender(sm, poses), repeat)
    return t_np, t_c, len(sm.points_anchor)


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
    p_np, p_c, points = placement(args.repeat)
    rows.append(f"| placement (`scoring.rerender`, one submap of {points} points) | "
                f"{p_np * 1e3:.2f} | {p_c * 1e3:.2f} | {p_np / p_c:.2f}x |")
    text = "\n".join([
        "# Compiled loops: the ray march and the placement",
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

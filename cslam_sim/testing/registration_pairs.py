"""Submap pairs whose true relative pose is known, for the registration chain's tests and
benchmarks (docs/registration.md): two noisy 80 × 80-cell grids of 5 m cropped from a true
terrain, the source's frame rotated (±30°) and shifted, 50–70 % overlapping (same place)
or disjoint (different places), with a depth offset of up to ±3 m; and the TTT chain
(features → mutual matches → solver → verification) run on one pair."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.core.se2 import inverse, transform_points, wrap_angle
from cslam_sim.mapping.features import extract_features, match_features
from cslam_sim.slam.registration import register_correspondences
from cslam_sim.slam.verify import verify_alignment
from cslam_sim.world.terrain import Terrain, build_terrain

CELL_M = 5.0
CELLS = 80  # a 400 m × 400 m submap
NOISE_M = 0.2


@dataclass
class Pair:
    src: Grid
    dst: Grid
    true_pose: np.ndarray
    """Maps the source grid's frame onto the destination's (the world)."""
    true_dz: float
    overlap: float


def grid_in_frame(terrain: Terrain, frame: np.ndarray, x0: float, y0: float,
                  rng: np.random.Generator, dz: float = 0.0) -> Grid:
    """A CELLS × CELLS grid, axis-aligned in ``frame``: cell centre p shows the true seabed
    at ``frame(p)``, plus depth noise, minus ``dz``."""
    xs = x0 + (np.arange(CELLS) + 0.5) * CELL_M
    ys = y0 + (np.arange(CELLS) + 0.5) * CELL_M
    gx, gy = np.meshgrid(xs, ys)
    world = transform_points(frame, np.column_stack([gx.ravel(), gy.ravel()]))
    z = terrain.depth(world[:, 0], world[:, 1]).reshape(CELLS, CELLS)
    return Grid(z + rng.normal(0.0, NOISE_M, z.shape) - dz, x0, y0, CELL_M)


def make_pair(terrain: Terrain, rng: np.random.Generator, same_place: bool = True) -> Pair:
    """Destination: an axis-aligned true-world crop. Source: a crop whose frame is off by a
    random transform (yaw ±30°, ±100 m) with depth offset ±3 m; its footprint overlaps the
    destination by 50-70 % (same place) or not at all (different places)."""
    x_min, x_max, y_min, y_max = terrain.extent
    side = CELLS * CELL_M
    centre_idx = (np.arange(CELLS) + 0.5) * CELL_M
    for _ in range(500):
        ax0 = rng.uniform(x_min + 50, x_max - side - 50)
        ay0 = rng.uniform(y_min + 50, y_max - side - 50)
        pose = np.array([rng.uniform(-100, 100), rng.uniform(-100, 100),
                         np.radians(rng.uniform(-30, 30))])
        ang = rng.uniform(0, 2 * np.pi)
        dist = rng.uniform(0.2, 0.5) * side if same_place else rng.uniform(1.6, 3.5) * side
        centre_b = np.array([ax0 + side / 2 + dist * np.cos(ang), ay0 + side / 2 + dist * np.sin(ang)])
        frame_centre = transform_points(inverse(pose), centre_b[None])[0]
        bx0, by0 = frame_centre - side / 2
        gx, gy = np.meshgrid(bx0 + centre_idx, by0 + centre_idx)
        world = transform_points(pose, np.column_stack([gx.ravel(), gy.ravel()]))
        in_terrain = ((world[:, 0] > x_min) & (world[:, 0] < x_max)
                      & (world[:, 1] > y_min) & (world[:, 1] < y_max))
        if not in_terrain.all():
            continue
        in_a = ((world[:, 0] > ax0) & (world[:, 0] < ax0 + side)
                & (world[:, 1] > ay0) & (world[:, 1] < ay0 + side))
        overlap = float(in_a.mean())
        if (same_place and 0.5 <= overlap <= 0.7) or (not same_place and overlap == 0.0):
            dz = rng.uniform(-3.0, 3.0)
            dst = grid_in_frame(terrain, np.zeros(3), ax0, ay0, rng)
            src = grid_in_frame(terrain, pose, bx0, by0, rng, dz)
            return Pair(src, dst, pose, dz, overlap)
    raise RuntimeError("could not place a submap pair")


def register_grids(src: Grid, dst: Grid) -> tuple[bool, np.ndarray, float]:
    """The TTT front-end chain on one pair: (accepted, pose, dz)."""
    fa, fb = extract_features(src), extract_features(dst)
    m = match_features(fa, fb, ratio=None, mutual=True)
    src_xyz = np.column_stack([fa.xy[m[:, 0]], fa.depth[m[:, 0]]])
    dst_xyz = np.column_stack([fb.xy[m[:, 1]], fb.depth[m[:, 1]]])
    res = register_correspondences(src_xyz, dst_xyz)
    if not res.success:
        return False, res.pose, res.dz
    v = verify_alignment(src, dst, res.pose, res.dz)
    return v.accepted, v.pose, v.dz


def is_correct(pair: Pair, pose: np.ndarray) -> bool:
    """< 1 cell displacement at the source submap's centre and < 2° yaw."""
    c = np.array([[pair.src.x0 + pair.src.width_m / 2, pair.src.y0 + pair.src.height_m / 2]])
    shift = np.linalg.norm(transform_points(pose, c) - transform_points(pair.true_pose, c))
    yaw = np.degrees(abs(float(wrap_angle(pose[2] - pair.true_pose[2]))))
    return bool(shift < CELL_M and yaw < 2.0)


def relief_std(pair: Pair) -> float:
    """The smaller of the two grids' depth standard deviations (m): how rough the pair is."""
    return float(min(np.nanstd(pair.src.z), np.nanstd(pair.dst.z)))


TERRAINS = {
    "fractal": {"kind": "fractal", "extent_m": [2000, 2000], "seed": 3},
    "seamount": {"kind": "seamount", "extent_m": [2000, 2000], "seed": 4},
    "canyon": {"kind": "canyon", "extent_m": [2000, 2000], "seed": 5},
    "reef": {"kind": "reef", "extent_m": [2000, 2000], "seed": 6},
    "ripples": {"kind": "ripples", "extent_m": [2000, 2000], "seed": 7},
}


def terrain_of(kind: str) -> Terrain:
    """The seabed of one of ``TERRAINS`` (fixed seeds)."""
    return build_terrain(TERRAINS[kind], np.random.default_rng(0))

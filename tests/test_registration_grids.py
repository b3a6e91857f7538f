"""Submap-pair registration end to end: terrain gradient features →
mutual-nearest-neighbour matches → TEASER-style solver (no initial guess) → overlap-MSE
verification, on noisy 50-70 % overlapping submap grids cropped, rotated (±30°) and
resampled at 5 m from a true terrain."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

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
    return float(min(np.nanstd(pair.src.z), np.nanstd(pair.dst.z)))


TERRAINS = {
    "fractal": {"kind": "fractal", "extent_m": [2000, 2000], "seed": 3},
    "seamount": {"kind": "seamount", "extent_m": [2000, 2000], "seed": 4},
    "canyon": {"kind": "canyon", "extent_m": [2000, 2000], "seed": 5},
    "reef": {"kind": "reef", "extent_m": [2000, 2000], "seed": 6},
    "ripples": {"kind": "ripples", "extent_m": [2000, 2000], "seed": 7},
}


def _terrain(kind: str) -> Terrain:
    return build_terrain(TERRAINS[kind], np.random.default_rng(0))


def _run_same_place(kinds: list[str], pairs_per_kind: int, seed: int
                    ) -> tuple[int, int, int, int]:
    """(correct among rough, rough pairs, accepted, accepted but wrong) over all kinds."""
    correct = rough = accepted = wrong = 0
    for kind in kinds:
        terrain = _terrain(kind)
        rng = np.random.default_rng(seed)
        for _ in range(pairs_per_kind):
            pair = make_pair(terrain, rng)
            ok, pose, dz = register_grids(pair.src, pair.dst)
            good = ok and is_correct(pair, pose) and abs(dz - pair.true_dz) < 1.0
            accepted += ok
            wrong += ok and not good
            if relief_std(pair) > 5.0:
                rough += 1
                correct += good
    return correct, rough, accepted, wrong


def test_recovers_known_transform_without_initial_guess() -> None:
    """≥ 90 % of the same-place pairs with > 5 m depth std are registered within a cell and
    2° (and dz within 1 m) from no initial guess; no accepted pair is wrong."""
    correct, rough, _, wrong = _run_same_place(["fractal", "seamount", "canyon"], 10, 21)
    assert rough >= 20
    assert correct >= 0.9 * rough, f"{correct}/{rough} correct"
    assert wrong == 0


def test_different_places_are_never_accepted() -> None:
    """0 of 60 pairs of non-overlapping submaps (same terrains) is accepted."""
    accepted = 0
    for kind in ["fractal", "seamount", "canyon"]:
        terrain = _terrain(kind)
        rng = np.random.default_rng(31)
        for _ in range(20):
            pair = make_pair(terrain, rng, same_place=False)
            accepted += register_grids(pair.src, pair.dst)[0]
    assert accepted == 0


def _swath_mask(grid: Grid, rng: np.random.Generator) -> Grid:
    """Keep a 60-cell-wide band of random direction (an MBES swath footprint); NaN elsewhere."""
    ii, jj = np.mgrid[0:CELLS, 0:CELLS] - CELLS / 2
    a = rng.uniform(0, np.pi)
    z = grid.z.copy()
    z[np.abs(jj * np.cos(a) + ii * np.sin(a)) > 30] = np.nan
    return grid.with_z(z)


def test_swath_shaped_coverage_with_no_data_cells() -> None:
    """Submaps whose coverage is a swath band (NaN outside) register as well: ≥ 90 % of 12
    fractal pairs correct, none accepted wrongly."""
    terrain = _terrain("fractal")
    rng = np.random.default_rng(51)
    correct = wrong = 0
    for _ in range(12):
        pair = make_pair(terrain, rng)
        pair.src, pair.dst = _swath_mask(pair.src, rng), _swath_mask(pair.dst, rng)
        ok, pose, _ = register_grids(pair.src, pair.dst)
        correct += ok and is_correct(pair, pose)
        wrong += ok and not is_correct(pair, pose)
    assert correct >= 11 and wrong == 0


@pytest.mark.parametrize("cfg", [
    {"kind": "plane", "extent_m": [2000, 2000], "slope_deg": 4.0, "seed": 1},
    {"kind": "fractal", "extent_m": [2000, 2000], "relief_m": 1.0, "seed": 2},
], ids=["tilted-plane", "gentle-fractal"])
def test_flat_submaps_are_refused(cfg: dict) -> None:
    """Overlapping submaps of featureless seabed (a tilted plane; 1 m relief) are never
    accepted: any shift fits them."""
    terrain = build_terrain(cfg, np.random.default_rng(0))
    rng = np.random.default_rng(41)
    accepted = sum(register_grids(p.src, p.dst)[0]
                   for p in (make_pair(terrain, rng) for _ in range(10)))
    assert accepted == 0


@pytest.mark.slow
def test_large_registration_campaign() -> None:
    """The same properties over 5 terrain kinds × 60 pairs and 150 different-place pairs."""
    correct, rough, _, wrong = _run_same_place(list(TERRAINS), 60, 22)
    assert correct >= 0.9 * rough and wrong == 0
    false_accepts = 0
    for kind in TERRAINS:
        terrain = _terrain(kind)
        rng = np.random.default_rng(32)
        for _ in range(30):
            pair = make_pair(terrain, rng, same_place=False)
            false_accepts += register_grids(pair.src, pair.dst)[0]
    assert false_accepts == 0

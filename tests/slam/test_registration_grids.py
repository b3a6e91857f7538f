"""Submap-pair registration end to end: terrain gradient features →
mutual-nearest-neighbour matches → TEASER-style solver (no initial guess) → overlap-MSE
verification, on noisy 50-70 % overlapping submap grids cropped, rotated (±30°) and
resampled at 5 m from a true terrain."""

from __future__ import annotations


import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.testing.registration_pairs import (
    CELLS,
    TERRAINS,
    is_correct,
    make_pair,
    register_grids,
    relief_std,
    terrain_of,
)
from cslam_sim.world.terrain import build_terrain


def _run_same_place(kinds: list[str], pairs_per_kind: int, seed: int
                    ) -> tuple[int, int, int, int]:
    """(correct among rough, rough pairs, accepted, accepted but wrong) over all kinds."""
    correct = rough = accepted = wrong = 0
    for kind in kinds:
        terrain = terrain_of(kind)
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
        terrain = terrain_of(kind)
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
    terrain = terrain_of("fractal")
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
        terrain = terrain_of(kind)
        rng = np.random.default_rng(32)
        for _ in range(30):
            pair = make_pair(terrain, rng, same_place=False)
            false_accepts += register_grids(pair.src, pair.dst)[0]
    assert false_accepts == 0

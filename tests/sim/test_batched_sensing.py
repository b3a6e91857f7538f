"""Faster paths that must not change a number: an MBES block of pings cast together gives
the points single pings give (noise and dropouts drawn in the same order, holes refined
ping by ping), the Shape BoW index queried and filled with one vector per submap ranks as
the feature-based calls do, and the buffered nearest-word search equals the plain one."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.allocator import keep_freed_memory, release_freed_memory
from cslam_sim.core.grid import Grid
from cslam_sim.mapping.bow import ShapeBowIndex, load_vocabulary_full, quantize
from cslam_sim.sensors.config import MbesConfig
from cslam_sim.sensors.mbes import Mbes
from cslam_sim.world.terrain import Terrain, build_terrain


def _holey_terrain() -> Terrain:
    """A fractal seabed with square no-data patches (20-60 m) every 100 m."""
    t = build_terrain({"kind": "fractal", "extent_m": [1500, 1500], "resolution_m": 5.0,
                       "mean_depth_m": 120.0, "relief_m": 60.0}, np.random.default_rng(3))
    z = t.grid.z.copy()
    for k, i in enumerate(range(0, z.shape[0], 20)):
        for j in range(0, z.shape[1], 20):
            w = 4 + (k + j) % 9
            z[i:i + w, j:j + w] = np.nan
    return Terrain(grid=t.grid.with_z(z), name="holes")


def _track(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    x = 300.0 + np.cumsum(rng.uniform(0.5, 3.0, n))
    y = 750.0 + 200.0 * np.sin(np.arange(n) / 40.0)
    yaw = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([x, y, yaw]), rng.uniform(20.0, 60.0, n)


@pytest.mark.parametrize("world", ["holes", "objects"])
def test_a_block_of_pings_equals_single_pings_bit_for_bit(world):
    """Same points, same count, same random draws afterwards, over holes (the extra
    bisections after a hole are counted per ping) and over objects."""
    if world == "holes":
        terrain = _holey_terrain()
    else:
        terrain = build_terrain({"kind": "fractal", "extent_m": [1500, 1500], "resolution_m": 5.0,
                                 "mean_depth_m": 120.0, "relief_m": 60.0,
                                 "objects": [{"kind": "box", "position_m": [x, 750], "length_m": 20,
                                              "width_m": 10, "height_m": 6} for x in (350, 420, 500)]},
                                np.random.default_rng(3))
    poses, depths = _track(150, 7)
    cfg = MbesConfig(beams=64, dropout_prob=0.1)
    single = Mbes(cfg, terrain, np.random.default_rng(11))
    batched = Mbes(cfg, terrain, np.random.default_rng(11))
    one = [single.ping(p, d) for p, d in zip(poses, depths)]
    many = batched.pings(poses[:70], depths[:70]) + batched.pings(poses[70:], depths[70:])
    assert len(one) == len(many) == len(poses)
    assert sum(len(p) for p in one) > 0.3 * 64 * len(poses)  # the swaths did hit the seabed
    if world == "holes":
        assert sum(len(p) for p in one) < 0.97 * 0.9 * 64 * len(poses)  # and the holes
    for a, b in zip(one, many):
        assert a.shape == b.shape and np.array_equal(a, b)
    assert single.rng.random() == batched.rng.random()


def test_quantize_is_the_nearest_word():
    words = load_vocabulary_full().words
    rng = np.random.default_rng(0)
    shapes = (words[rng.integers(0, len(words), 300)]
              + rng.normal(0.0, 0.2, (300, words.shape[1]))).astype(np.float32)
    got = quantize(shapes, words, batch=128)  # several batches, the last one short
    d2 = ((shapes[:, None, :].astype(np.float64) - words[None, :, :]) ** 2).sum(axis=2)
    best = d2[np.arange(len(shapes)), got]
    assert np.all(best <= d2.min(axis=1) + 1e-4)


def test_one_vector_per_submap_ranks_as_feature_calls_do():
    """``grid_vector`` + ``query_vector`` + ``add_vector`` (what the server does) and
    ``query_grid`` + ``add_grid`` give the same scores and the same stored vectors."""
    terrain = build_terrain({"kind": "fractal", "extent_m": [1200, 1200], "resolution_m": 5.0},
                            np.random.default_rng(5))
    z, r = terrain.grid.z, terrain.grid.resolution_m
    grids = [Grid(z=z[i:i + 60, j:j + 60].copy(), x0=j * r, y0=i * r, resolution_m=r)
             for i, j in [(0, 0), (0, 50), (40, 100), (120, 0), (4, 52), (140, 140)]]
    a, b = ShapeBowIndex(), ShapeBowIndex()
    for k, g in enumerate(grids):
        vec = a.grid_vector(g)
        assert a.query_vector(vec, top_n=4) == b.query_grid(g, top_n=4)
        assert a.add_vector(k, vec) == b.add_grid(k, g)
    assert a.query_grid(grids[1], top_n=6) == b.query_grid(grids[1], top_n=6)


def test_keep_freed_memory_applies_once_under_glibc():
    import platform
    import sys

    if not (sys.platform.startswith("linux") and platform.libc_ver()[0] == "glibc"):
        pytest.skip("mallopt is glibc's")
    assert keep_freed_memory() is True
    assert keep_freed_memory() is True  # a second call is a no-op that still reports it applied


def test_release_freed_memory_hands_the_kept_heap_back_under_glibc():
    """Freed arrays the kept heap holds leave the resident set once released."""
    import platform
    import sys

    if not (sys.platform.startswith("linux") and platform.libc_ver()[0] == "glibc"):
        pytest.skip("malloc_trim is glibc's")

    def resident_mb() -> float:
        with open("/proc/self/status") as f:
            return next(int(line.split()[1]) for line in f if line.startswith("VmRSS")) / 1024

    assert keep_freed_memory() is True
    blocks = [np.ones(1 << 20) for _ in range(8)]  # 8 x 8 MB, each served from the heap
    del blocks  # kept by the heap: still resident
    before = resident_mb()
    assert release_freed_memory() is True
    assert before - resident_mb() >= 48

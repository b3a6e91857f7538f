"""Helpers shared by the codec tests: a smooth synthetic seabed,
swath-like coverage, and a small test-only vocabulary (k-means over aligned, centre-
normalised 9×9 patches of *other* synthetic terrain). The shipped vocabulary comes from
``mapping.bow``; tests inject this one through ``CodecContext.assets['vocabulary']`` so
they do not depend on the package data."""

from __future__ import annotations

import functools

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.ido import IdoParams, sample_aligned
from cslam_sim.core.grid import Grid
from cslam_sim.mapping.orientation import main_orientations

J = 9
TEST_WORDS = 256


def smooth_surface(shape: tuple[int, int], seed: int, relief_m: float = 20.0,
                   mean_depth_m: float = 100.0) -> np.ndarray:
    """Sum of random Gaussian hills and long sinusoids (5 m cells), depth positive down."""
    rng = np.random.default_rng(seed)
    rows, cols = shape
    yy, xx = np.mgrid[0:rows, 0:cols].astype(float)
    z = np.zeros(shape)
    for _ in range(12):
        cy, cx = rng.uniform(-10, rows + 10), rng.uniform(-10, cols + 10)
        w = rng.uniform(6, 20)
        z += rng.normal() * np.exp(-((yy - cy) ** 2 + (xx - cx) ** 2) / (2 * w * w))
    for _ in range(3):
        k = rng.uniform(0.03, 0.12)
        a = rng.uniform(0, np.pi)
        z += 0.4 * np.sin(k * (xx * np.cos(a) + yy * np.sin(a)) + rng.uniform(0, 6))
    z = (z - z.min()) / max(np.ptp(z), 1e-9)
    return mean_depth_m + relief_m * z


def swath_grid(shape: tuple[int, int], seed: int, relief_m: float = 20.0,
               mean_depth_m: float = 100.0, holes: float = 0.02) -> Grid:
    """A submap-like grid: smooth surface, NaN outside a diagonal swath and a few holes."""
    rng = np.random.default_rng(seed + 1000)
    z = smooth_surface(shape, seed, relief_m, mean_depth_m)
    rows, cols = shape
    yy, xx = np.mgrid[0:rows, 0:cols]
    a = rng.uniform(0, np.pi)
    d = (xx - cols / 2) * np.sin(a) - (yy - rows / 2) * np.cos(a)
    z[np.abs(d) > 0.38 * min(rows, cols)] = np.nan
    z[rng.random(shape) < holes] = np.nan
    return Grid(z=z.astype(np.float32), x0=1234.5, y0=-678.0, resolution_m=5.0)


@functools.lru_cache(maxsize=1)
def make_vocabulary() -> np.ndarray:
    """(TEST_WORDS, 81) float32 k-means words of aligned centre-normalised patches."""
    shapes = []
    for seed in (101, 102, 103):
        for relief in (5.0, 30.0):
            z = smooth_surface((120, 120), seed, relief)
            rng = np.random.default_rng(seed)
            n = 1500
            centres = rng.integers(8, 112, size=(n, 2))
            blocks = np.stack([z[r - 4:r + 5, c - 4:c + 5] for r, c in centres])
            theta = main_orientations(blocks, 5.0)
            al = sample_aligned(z, centres.astype(float), theta, J)
            shapes.append((al - al[:, 4:5, 4:5]).reshape(n, -1))
    return _lloyd(np.concatenate(shapes), TEST_WORDS, iterations=8)


def _lloyd(x: np.ndarray, k: int, iterations: int) -> np.ndarray:
    """Plain seeded k-means (a few Lloyd iterations): fast and enough for tests."""
    rng = np.random.default_rng(0)
    centres = x[rng.choice(len(x), k, replace=False)].copy()
    for _ in range(iterations):
        d = (centres**2).sum(1)[None, :] - 2.0 * x @ centres.T
        label = np.argmin(d, axis=1)
        for c in range(k):
            members = x[label == c]
            if len(members):
                centres[c] = members.mean(axis=0)
    return centres.astype(np.float32)


def make_context() -> CodecContext:
    return CodecContext(assets={"vocabulary": make_vocabulary().copy()})


def params(**kw: object) -> IdoParams:
    return IdoParams(words=TEST_WORDS, **kw)

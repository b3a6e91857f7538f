"""Seeded stored submaps with random depths, payloads and BoW histograms, for the store's
tests (a test's writer subprocess imports them too)."""

from __future__ import annotations

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.mapping.store import StoredSubmap


def make_submap(rng: np.random.Generator, mission: str = "m1", vehicle: str = "auv0",
                idx: int = 0, *, shape: tuple[int, int] = (80, 80), dtype=np.float32,
                x0: float = 0.0, y0: float = 0.0, resolution_m: float = 5.0,
                payload: bytes | None = b"", holes: float = 0.2,
                anchor_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> StoredSubmap:
    """A submap with random depths (a fraction ``holes`` NaN), a ~200-byte payload, a
    BoW histogram and an anchor estimate ``anchor_dr + anchor_offset``."""
    z = (100.0 + 10.0 * rng.standard_normal(shape)).astype(dtype)
    z[rng.random(shape) < holes] = np.nan
    grid = Grid(z=z, x0=x0, y0=y0, resolution_m=resolution_m)
    ext = grid.extent
    anchor_dr = np.array([(ext[0] + ext[1]) / 2, (ext[2] + ext[3]) / 2, rng.uniform(-np.pi, np.pi)])
    cov = np.diag(rng.uniform(0.1, 5.0, 3))
    cov[0, 1] = cov[1, 0] = 0.05
    words = rng.choice(4096, size=30, replace=False)
    if payload == b"":
        payload = rng.bytes(200)
    return StoredSubmap(
        mission=mission, vehicle=vehicle, idx=idx, product="bathy", codec="ido",
        payload=payload, grid=grid, t_anchor_s=float(idx * 300 + 150),
        anchor_dr=anchor_dr, anchor_dr_cov=cov,
        anchor=anchor_dr + np.asarray(anchor_offset), anchor_cov=cov * 0.5,
        bow={int(w): float(v) for w, v in zip(words, rng.random(30))},
        extra={"node": idx, "label": f"{vehicle}-{idx}"},
    )

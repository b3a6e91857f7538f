"""A small run of the codec fuzz (``cslam_sim.testing.codec_fuzz``; the benchmark
``benchmarks/faults/codecs_fuzz.py`` runs it at scale, its 10,000-payload figures are in ``results/codecs/fuzz.md``): every registered codec, four mutation kinds, no
exception but ``DecodeError``, CPU time per decode under 1 s, peak allocation within the
bound the payload's header declares. Plus the SGP kernel's memory bound for a large M."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from cslam_sim.codecs import sgp
from cslam_sim.core.grid import Grid
from cslam_sim.testing import codec_fuzz as BENCH


def _grid() -> Grid:
    i, j = np.mgrid[0:34, 0:31].astype(float)
    z = 130.0 + 4.0 * np.sin(j / 5.0) + 3.0 * np.cos(i / 7.0)
    z[:, :4] = np.nan
    z[14:18, 11:16] = np.nan
    return Grid(z=z, x0=5.0, y0=10.0, resolution_m=5.0)


@pytest.mark.parametrize("cfg", BENCH.SETTINGS, ids=lambda c: "-".join(str(v) for v in c.values()))
def test_fuzz_sample_only_decode_errors_fast_and_bounded(cfg):
    r = BENCH.fuzz_setting(cfg, [("synthetic", _grid())], per_kind=12, seed=3)
    assert r["count"] == 12 * len(BENCH.MUTATIONS)
    assert r["other"] == 0, r["failures"]
    assert r["max_time_s"] < BENCH.TIME_LIMIT_S
    assert r["alloc_ratio"] <= 1.0
    # the mutations really exercise the decoder: truncations never decode
    assert r["by_kind"]["truncation"]["decoded"] == 0


def test_mutations_are_of_their_kind():
    rng = np.random.default_rng(0)
    data = bytes(range(256)) * 2
    assert len(BENCH.mutate("truncation", data, rng)) < len(data)
    flipped = BENCH.mutate("bit_flips", data, rng)
    diff = np.unpackbits(np.frombuffer(flipped, np.uint8) ^ np.frombuffer(data, np.uint8)).sum()
    assert len(flipped) == len(data) and 1 <= diff <= 8


def test_sgp_prediction_memory_does_not_grow_with_inducing_count():
    """M = 1000 inducing points over 20,000 cells: the kernel is evaluated in bounded
    blocks (a 16,384-row block would hold 131 MB per temporary)."""
    rng = np.random.default_rng(1)
    xu = rng.uniform(0, 150, (1000, 2))
    xs = rng.uniform(0, 150, (20000, 2))
    u = rng.normal(size=1000)
    tracemalloc.start()
    try:
        out = sgp.predict(xu, u, xs, 6.0, 1e-3)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert out.shape == (20000,) and np.isfinite(out).all()
    assert peak < 40 * 2**20  # the 8 MB M x M system and its factor, plus small blocks
    # blocks give the same values as one big evaluation (rows are independent)
    w_full = sgp.rbf(xs[:500], xu, 6.0) @ np.linalg.solve(sgp.rbf(xu, xu, 6.0) + 1e-3 * np.eye(1000), u)
    np.testing.assert_allclose(out[:500], w_full, rtol=1e-6, atol=1e-6)

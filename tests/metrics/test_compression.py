"""Compression metrics (paper eqs. 20–21; docs/metrics.md) on toy codecs with known answers."""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.mapping.features import extract_features
from cslam_sim.metrics.compression import (
    METRIC_FEATURES,
    compression_ratio,
    covered_mse,
    evaluate_codec,
    feature_scores,
    meoe_deg,
)


def _seabed(n: int = 60, seed: int = 0) -> Grid:
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:n, 0:n] * 5.0
    z = 100.0 + 0.01 * x
    for _ in range(20):
        k, a, p = rng.uniform(0.03, 0.15), rng.uniform(0, 6.3), rng.uniform(0, 6.3)
        z = z + rng.uniform(0.5, 2.0) * np.sin(k * (np.cos(a) * x + np.sin(a) * y) + p)
    z[:, :6] = np.nan  # outside the swath
    return Grid(z=z, x0=100.0, y0=200.0, resolution_m=5.0)


class RawCodec:
    """Float32 dump: lossless; optionally adds a fixed depth offset or moves the map."""

    codec_id = 250
    label = "raw"

    def __init__(self, offset_m: float = 0.0, roll_cells: int = 0) -> None:
        self.offset_m, self.roll_cells = offset_m, roll_cells

    def encode(self, grid: Grid, ctx: object) -> bytes:
        rows, cols = grid.shape
        return struct.pack("<HH", rows, cols) + grid.z.astype("<f4").tobytes()

    def decode(self, data: bytes, ctx: object) -> Grid:
        rows, cols = struct.unpack_from("<HH", data)
        z = np.frombuffer(data[4:], "<f4").reshape(rows, cols).astype(float) + self.offset_m
        z = np.roll(z, self.roll_cells, axis=1)
        return Grid(z=z, x0=100.0, y0=200.0, resolution_m=5.0)


@dataclass
class _State:
    theta: np.ndarray


@dataclass
class _Decoded:
    grid: Grid
    theta: np.ndarray


class OrientedCodec(RawCodec):
    """Exposes ``analyse`` / ``pack`` / ``decode_detailed`` like the ID(O) codec."""

    true = np.radians([10.0, 350.0, 90.0, 180.0, 45.0])
    used = np.radians([12.0, 2.0, 90.0, 150.0, 44.0])  # errors 2, 12, 0, 30, 1 -> median 2

    def analyse(self, grid: Grid, ctx: object) -> _State:
        return _State(self.true)

    def pack(self, grid: Grid, state: _State) -> bytes:
        return self.encode(grid, None)

    def decode_detailed(self, data: bytes, ctx: object) -> _Decoded:
        return _Decoded(self.decode(data, ctx), self.used)


def test_compression_ratio_is_float32_cells_over_bytes() -> None:
    assert compression_ratio((40, 50), 100) == pytest.approx(80.0)
    assert compression_ratio((1, 1), 0) == float("inf")


def test_mse_uses_covered_cells_only() -> None:
    a = np.array([[1.0, 2.0, np.nan], [4.0, np.nan, 6.0]])
    b = np.array([[1.0, 4.0, 99.0], [np.nan, 7.0, 3.0]])
    mse, missing = covered_mse(a, b)
    assert mse == pytest.approx((0 + 4 + 9) / 3)
    assert missing == 1
    with pytest.raises(ValueError):
        covered_mse(a, b[:, :2])


def test_meoe_wraps_angles() -> None:
    assert meoe_deg(np.array([359.0, 10.0, 180.0]), np.array([1.0, 10.0, -170.0])) == pytest.approx(2.0)
    assert np.isnan(meoe_deg(np.zeros(0), np.zeros(0)))


def test_lossless_codec_scores_perfectly() -> None:
    grid = _seabed()
    out = evaluate_codec(RawCodec(), grid, None)
    assert out["packet_bytes"] == 4 + grid.z.size * 4
    assert out["cr"] == pytest.approx(grid.z.size * 4 / (4 + grid.z.size * 4))
    assert out["mse"] < 1e-9
    assert out["n_input"] > 200
    assert out["fpr"] > 0.97 and out["fmr"] < 0.03
    assert out["nmf"] == pytest.approx(out["fpr"] * out["n_input"])
    assert np.isnan(out["meoe_deg"])
    assert out["encode_s"] >= 0 and out["decode_s"] >= 0


def test_depth_offset_hurts_mse_and_depth_carrying_features_only() -> None:
    """A restored map 2 m too deep: the legacy shape-only descriptors do not see it; the
    paper mode's descriptors carry absolute depth (ID(O) paper §III-A), so its matches
    move to patches at the wrong place and are no longer correct."""
    grid = _seabed()
    legacy = evaluate_codec(RawCodec(offset_m=2.0), grid, None, features="legacy")
    assert legacy["mse"] == pytest.approx(4.0, rel=1e-4)
    assert legacy["fpr"] > 0.97  # descriptors are depth-normalised shapes
    paper = evaluate_codec(RawCodec(offset_m=2.0), grid, None)
    assert paper["mse"] == pytest.approx(4.0, rel=1e-4)
    assert paper["fpr"] < 0.2
    assert evaluate_codec(RawCodec(), grid, None)["fpr"] > 0.97  # lossless: still perfect


def test_paper_mode_is_selective_and_cr_f64_doubles_cr() -> None:
    """The paper mode keeps only high-TSD cells (fewer than legacy's nearly-all cells), and
    a smoothed restoration loses features (restored < input)."""
    grid = _seabed()
    legacy = evaluate_codec(RawCodec(), grid, None, features="legacy")
    paper = evaluate_codec(RawCodec(), grid, None)
    assert 0 < paper["n_input"] < legacy["n_input"]
    assert paper["cr_f64"] == pytest.approx(2 * paper["cr"])

    class Smoothing(RawCodec):
        def decode(self, data: bytes, ctx: object) -> Grid:
            from scipy import ndimage

            g = super().decode(data, ctx)
            filled = np.where(np.isfinite(g.z), g.z, np.nanmean(g.z))
            return g.with_z(np.where(np.isfinite(g.z), ndimage.uniform_filter(filled, 3), np.nan))

    smooth = evaluate_codec(Smoothing(), grid, None)
    assert smooth["n_restored"] < smooth["n_input"]
    with pytest.raises(ValueError, match="unknown feature mode"):
        evaluate_codec(RawCodec(), grid, None, features="nope")


def test_moved_map_has_no_correct_matches() -> None:
    grid = _seabed()
    f_in = extract_features(grid, METRIC_FEATURES)
    out = evaluate_codec(RawCodec(roll_cells=4), grid, None, input_features=f_in, features="legacy")
    # Same shapes, but four cells away: matched, yet not "correct" (within one cell).
    assert out["fpr"] < 0.05 and out["fmr"] > 0.9


def test_feature_scores_follow_eq_20() -> None:
    grid = _seabed()
    f = extract_features(grid, METRIC_FEATURES)
    half = f.subset(np.arange(len(f) // 2))
    s = feature_scores(f, half)
    assert s.nmf == len(half)
    assert s.fpr == pytest.approx(len(half) / len(f))
    assert s.fmr == pytest.approx(0.0)
    s2 = feature_scores(half, f)
    assert s2.fpr == pytest.approx(1.0)
    assert s2.fmr == pytest.approx((len(f) - len(half)) / len(f))


def test_meoe_from_codec_orientations() -> None:
    out = evaluate_codec(OrientedCodec(), _seabed(), None)
    assert out["meoe_deg"] == pytest.approx(2.0)
    assert np.isnan(evaluate_codec(OrientedCodec(), _seabed(), None, with_meoe=False)["meoe_deg"])

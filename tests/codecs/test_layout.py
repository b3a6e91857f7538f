"""Packet layouts equal their documentation; PCA byte-matching with ID(O); PCA basis,
selection and variants; SGP and quad-tree specifics."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cslam_sim.codecs import ido, pca, quadtree, sgp
from cslam_sim.codecs.base import HEADER_BYTES, CodecContext, encode_mask
from cslam_sim.codecs.config import build_codec
from cslam_sim.codecs.train_pca import block_moments, build_basis, fit_basis
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError


def rough_surface(rows: int = 60, cols: int = 50, seed: int = 3) -> Grid:
    """Undulating seabed with fine roughness, a swath edge and a hole."""
    rng = np.random.default_rng(seed)
    i, j = np.mgrid[0:rows, 0:cols].astype(float)
    z = 300.0 + 6.0 * np.sin(j / 4.0) * np.cos(i / 6.0) + rng.normal(0.0, 0.3, (rows, cols))
    z[:, -4:] = np.nan
    z[20:26, 10:18] = np.nan
    return Grid(z=z, x0=0.0, y0=0.0, resolution_m=5.0)


def covered_mse(cfg: dict, grid: Grid) -> float:
    codec = build_codec(cfg)
    out = codec.decode(codec.encode(grid, CodecContext()), CodecContext())
    m = np.isfinite(grid.z)
    return float(np.mean((out.z[m] - grid.z[m]) ** 2))


# -- PCA -----------------------------------------------------------------------------------

@pytest.mark.parametrize("third", [0, 1, 7, 25, "all"])
@pytest.mark.parametrize("variant", ["paper", "smooth", "plus1"])
def test_pca_packet_size_matches_layout(third: int | str, variant: str) -> None:
    grid = rough_surface()
    mask = np.isfinite(grid.z)
    n_active = pca.active_blocks(mask, 9).size
    data = build_codec({"kind": "pca", "third": third, "variant": variant}).encode(grid, CodecContext())
    assert len(data) == pca.packet_size(len(encode_mask(mask)), n_active, third, variant)


@pytest.mark.parametrize("n_active", [1, 12, 40, 255, 256, 300, 2000])
@pytest.mark.parametrize("third", [0, 1, 5, 30, "all"])
def test_pca_plus1_byte_matched_with_ido(n_active: int, third: int | str) -> None:
    """pca-plus1 = ID(O) at the same number of third elements, per block and in the
    selection indices; only the per-rank float16 scales (2 B each) differ. The paper
    variant is one byte per block smaller."""
    mask_bytes = 37
    if third == "all" or (isinstance(third, int) and third >= n_active):
        mode, n_ess, ranks = ido.MODE_IDO, n_active, 3
    elif third == 0:
        mode, n_ess, ranks = ido.MODE_ID, 0, 2
    else:
        mode, n_ess, ranks = ido.MODE_ESSENTIAL, third, 3
    ido_size = ido.packet_size(mask_bytes, n_active, mode, n_ess)
    assert pca.packet_size(mask_bytes, n_active, third, "plus1") == ido_size + 2 * ranks
    assert pca.packet_size(mask_bytes, n_active, third, "paper") == ido_size - n_active + 2 * (ranks - 1)


def test_pca_basis_is_orthonormal_and_mean_free() -> None:
    basis = pca.load_basis()
    e = basis.components.astype(float)
    assert basis.block == 9 and e.shape[1] == 81 and e.shape[0] >= 3
    np.testing.assert_allclose(e @ e.T, np.eye(len(e)), atol=1e-5)
    np.testing.assert_allclose(e.sum(axis=1), 0.0, atol=1e-4)


def test_pca_more_third_coefficients_never_hurt() -> None:
    """MSE falls as third coefficients are added (N largest |c3| first), and plus1
    (one more coefficient per block) beats the paper layout at the same N."""
    grid = rough_surface()
    mses = [covered_mse({"kind": "pca", "third": t}, grid) for t in (0, 5, 20, "all")]
    assert all(a >= b - 1e-9 for a, b in itertools.pairwise(mses)), mses
    assert mses[0] > 1.2 * mses[-1]
    for t in (0, 20, "all"):
        assert covered_mse({"kind": "pca", "third": t, "variant": "plus1"}, grid) < \
            covered_mse({"kind": "pca", "third": t}, grid)


def test_pca_third_goes_to_largest_coefficients() -> None:
    """With N third coefficients, the selection list in the payload names exactly the N
    active blocks with the largest |third coefficient|."""
    from cslam_sim.mapping.inpaint import inpaint_dctpls

    grid = rough_surface()
    mask = np.isfinite(grid.z)
    active = pca.active_blocks(mask, 9)
    n, n_third = active.size, 5
    data = build_codec({"kind": "pca", "third": n_third}).encode(grid, CodecContext())
    # Body: tag u16, mean_min f32, mean_step f32, N u16, 2 scales f16, means, c1, selection.
    start = HEADER_BYTES + len(encode_mask(mask)) + 10 + 2 + 4 + 2 * n
    assert n <= 256   # u8 list (5 B) is the smallest selection format here
    sel = np.frombuffer(data[start:start + n_third], np.uint8).astype(int)
    nbr, nbc = pca.block_grid(grid.shape, 9)
    canvas = np.full((nbr * 9, nbc * 9), np.nan)
    canvas[: grid.shape[0], : grid.shape[1]] = grid.z
    canvas = inpaint_dctpls(canvas, s=pca.FILL_S, n_iter=60, keep_known=True)
    blocks = pca._blocks(canvas, 9, active)
    inside = pca._blocks(pca._inside_canvas(grid.shape, 9), 9, active)
    _, coef = pca.block_coefficients(blocks, inside, pca.load_basis().components[:2])
    expected = np.sort(np.argsort(-np.abs(coef[:, 1]), kind="stable")[:n_third])
    np.testing.assert_array_equal(sel, expected)
    assert len(data) == pca.packet_size(len(encode_mask(mask)), n, n_third, "paper")


def test_pca_smooth_sigma_travels_in_the_bytes() -> None:
    grid = rough_surface()
    enc = build_codec({"kind": "pca", "variant": "smooth", "smooth_sigma_cells": 1.5})
    data = enc.encode(grid, CodecContext())
    a = enc.decode(data, CodecContext()).z
    b = build_codec({"kind": "pca", "variant": "smooth"}).decode(data, CodecContext()).z
    np.testing.assert_array_equal(a, b)
    paper = build_codec({"kind": "pca"})
    c = paper.decode(paper.encode(grid, CodecContext()), CodecContext()).z
    assert np.nanmax(np.abs(a - c)) > 0.05


def test_pca_rejects_payload_of_another_basis() -> None:
    grid = rough_surface()
    data = build_codec("pca").encode(grid, CodecContext())
    shipped = pca.load_basis()
    other = pca.PcaBasis(np.ascontiguousarray(shipped.components[::-1]), 9)
    with pytest.raises(DecodeError, match="basis"):
        build_codec("pca").decode(data, CodecContext(assets={"pca_basis": other}))


def test_fit_basis_recovers_known_directions() -> None:
    """Blocks drawn along three known orthonormal mean-free surfaces with variances
    9 > 4 > 1 give those surfaces back, in order."""
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.normal(size=(81, 81)))
    dirs = q[:, :3].T
    dirs -= dirs.mean(axis=1, keepdims=True)
    dirs, _ = np.linalg.qr(dirs.T)
    dirs = dirs.T
    coeffs = rng.normal(size=(5000, 3)) * np.array([3.0, 2.0, 1.0])
    blocks = coeffs @ dirs + rng.normal(size=(5000, 1)) * 10.0   # random block means
    z = blocks.reshape(50, 100, 9, 9).transpose(0, 2, 1, 3).reshape(450, 900)
    moment, n = block_moments(z, 9)
    assert n == 5000
    comps, var = fit_basis(moment / n, 3)
    np.testing.assert_allclose(np.abs(np.sum(comps * dirs, axis=1)), 1.0, atol=1e-2)
    np.testing.assert_allclose(var, [9.0, 4.0, 1.0], rtol=0.1)


def test_train_pca_is_deterministic_small() -> None:
    a, meta_a = build_basis(n_components=4, terrain_seeds=(5,), extent_m=400.0)
    b, _ = build_basis(n_components=4, terrain_seeds=(5,), extent_m=400.0)
    np.testing.assert_array_equal(a.components, b.components)
    assert meta_a["n_blocks"] > 0 and a.components.shape == (4, 81)


@pytest.mark.slow
def test_shipped_basis_is_reproducible() -> None:
    """``cslam-sim train-pca`` with its defaults regenerates the shipped basis."""
    fresh, _ = build_basis()
    np.testing.assert_allclose(fresh.components, pca.load_basis().components, atol=1e-6)


# -- SGP -----------------------------------------------------------------------------------

@pytest.mark.parametrize("shape,idx_bytes", [((40, 30), 2), ((300, 240), 4)])
def test_sgp_packet_size_matches_layout(shape: tuple[int, int], idx_bytes: int) -> None:
    i, j = np.mgrid[0:shape[0], 0:shape[1]].astype(float)
    z = 50.0 + np.sin(i / 9.0) + np.cos(j / 7.0)
    z[:5] = np.nan
    grid = Grid(z=z, x0=0.0, y0=0.0, resolution_m=5.0)
    m = 12
    data = build_codec({"kind": "sgp", "inducing": m}).encode(grid, CodecContext())
    mask_bytes = len(encode_mask(np.isfinite(z)))
    assert len(data) == HEADER_BYTES + mask_bytes + 22 + m * (idx_bytes + 2)


def test_sgp_error_falls_with_inducing_points() -> None:
    grid = rough_surface()
    mses = [covered_mse({"kind": "sgp", "inducing": m}, grid) for m in (10, 40, 120)]
    assert mses[0] > mses[1] > mses[2]


def test_sgp_inducing_points_are_spread() -> None:
    pts = np.column_stack(np.nonzero(np.ones((40, 40)))).astype(float)
    sel = pts[sgp.select_inducing(pts, 16)]
    d = np.sqrt(((sel[:, None] - sel[None]) ** 2).sum(-1)) + np.eye(len(sel)) * 1e9
    assert len(sel) == 16 and d.min() >= 5.0     # a 4x4 lattice has spacing 10


# -- quad-tree -----------------------------------------------------------------------------

def test_quadtree_constant_grid_is_one_leaf() -> None:
    grid = Grid(z=np.full((37, 21), 42.0), x0=0.0, y0=0.0, resolution_m=1.0)
    data = build_codec("quadtree").encode(grid, CodecContext())
    mask_bytes = len(encode_mask(np.ones((37, 21), bool)))
    assert len(data) == HEADER_BYTES + mask_bytes + 9 + 1   # root flag + 1-bit value
    out = build_codec("quadtree").decode(data, CodecContext())
    np.testing.assert_allclose(out.z, 42.0, atol=1e-4)


@pytest.mark.parametrize("threshold", [0.2, 1.0, 5.0])
def test_quadtree_packet_size_and_error_bound(threshold: float) -> None:
    grid = rough_surface()
    codec = build_codec({"kind": "quadtree", "threshold_m": threshold})
    data = codec.encode(grid, CodecContext())
    from cslam_sim.codecs.common import prepare_grid

    filled, mask = prepare_grid(grid)
    flags, leaves = quadtree.build_tree(filled, threshold)
    n_flags = sum(f.size for f in flags)
    n_leaves = sum(bi.size for _, bi, _, _ in leaves)
    bits = quadtree._value_bits(float(np.ptp(filled)), threshold / 4)
    assert len(data) == HEADER_BYTES + len(encode_mask(mask)) + 9 + -(-(n_flags + n_leaves * bits) // 8)
    out = codec.decode(data, CodecContext())
    err = np.abs(out.z - grid.z)[mask]
    assert err.max() <= threshold + threshold / 8 + 1e-3   # range ≤ threshold, step/2


def test_train_pca_command_writes_a_loadable_basis(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """``cslam-sim train-pca --out`` writes a basis ``load_basis`` reads; bad arguments
    exit 2 with one line naming the option."""
    import argparse

    from cslam_sim.commands import train_pca as cmd

    parser = argparse.ArgumentParser()
    cmd.register(parser.add_subparsers())
    out = tmp_path / "basis.npz"
    args = parser.parse_args(["train-pca", "--out", str(out), "--components", "4",
                              "--terrain-seeds", "5", "--extent-m", "400"])
    assert args.func(args) == 0
    basis = pca.load_basis(out)
    assert basis.components.shape == (4, 81)
    assert f"{basis.tag:04x}" in capsys.readouterr().out
    bad = parser.parse_args(["train-pca", "--out", str(out), "--components", "2"])
    assert bad.func(bad) == 2
    assert "--components" in capsys.readouterr().err

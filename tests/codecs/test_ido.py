"""ID(O) codec (cslam_sim.codecs.ido): round-trip error bounds, holes and coverage,
documented packet size, decoding from bytes only, the codebook search, quantisation and
the payload checks. Uses a small test vocabulary (see test_codec_ido_support)."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError
from tests.codecs.conftest import (
    TEST_WORDS,
    make_context,
    make_vocabulary,
    params,
    smooth_surface,
    swath_grid,
)

from cslam_sim.codecs.base import CODECS, HEADER_BYTES, encode_mask
from cslam_sim.codecs.index_packing import pack_indices, unpack_indices
from cslam_sim.codecs.ido import (
    ESS_BITMAP,
    ESS_U8,
    ESS_U16,
    MODE_ESSENTIAL,
    MODE_ID,
    MODE_IDO,
    Codebook,
    IdoCodec,
    IdoParams,
    dequantise_angles,
    ess_format,
    make_ido,
    orientation_errors_deg,
    packet_size,
    quantise_angles,
    quantise_depths,
)
from cslam_sim.core.grid import Grid
from cslam_sim.errors import DecodeError


def _mse(a: Grid, b: Grid) -> float:
    m = np.isfinite(a.z)
    return float(np.mean((a.z[m].astype(float) - b.z[m]) ** 2))


@pytest.fixture(scope="module")
def ctx():
    return make_context()


def test_ido_round_trip_error_bound_on_smooth_surface(ctx) -> None:
    """IDO on a smooth 20 m-relief surface: RMSE < 0.15 m (0.75 % of relief), shape,
    georeference and the NaN pattern (coverage) restored exactly."""
    grid = swath_grid((80, 95), seed=1)
    codec = make_ido(params())
    out = codec.decode(codec.encode(grid, ctx), ctx)
    assert out.shape == grid.shape
    assert (out.x0, out.y0, out.resolution_m) == (grid.x0, grid.y0, grid.resolution_m)
    np.testing.assert_array_equal(np.isfinite(out.z), np.isfinite(grid.z))
    assert np.sqrt(_mse(grid, out)) < 0.15


def test_modes_order_and_id_still_bounded(ctx) -> None:
    """Over several surfaces, sending orientations helps: MSE(IDO) ≤ MSE(ID(O)-10) ≤
    MSE(ID) (small slack), and ID stays within RMSE < 0.3 m."""
    res = {"ido": [], "ido-10": [], "id": []}
    for seed in (2, 3, 4):
        grid = swath_grid((64, 64), seed=seed)
        for label, o in (("ido", "all"), ("ido-10", 10), ("id", 0)):
            codec = make_ido(params(orientations=o))
            res[label].append(_mse(grid, codec.decode(codec.encode(grid, ctx), ctx)))
    m = {k: float(np.mean(v)) for k, v in res.items()}
    assert m["ido"] <= m["ido-10"] * 1.05
    assert m["ido-10"] <= m["id"] * 1.05
    assert np.sqrt(m["id"]) < 0.3


@pytest.mark.parametrize("shape", [(64, 64), (61, 77), (9, 9), (5, 30), (100, 100)])
@pytest.mark.parametrize("orientations", ["all", 0, 7])
def test_packet_size_equals_documented_layout(ctx, shape, orientations) -> None:
    """len(payload) = header + mask + 10 (+2) + 3·n_active + orientations (+ indices);
    for IDO on full coverage n_active = ceil(rows/9)·ceil(cols/9)."""
    grid = swath_grid(shape, seed=5, holes=0.0) if min(shape) > 9 else \
        Grid(z=smooth_surface(shape, 5).astype(np.float32), x0=0.0, y0=0.0, resolution_m=5.0)
    codec = make_ido(params(orientations=orientations))
    enc = codec.analyse(grid, ctx)
    data = codec.pack(grid, enc)
    mask_bytes = len(encode_mask(np.isfinite(grid.z)))
    n = enc.layout.n_active
    assert len(data) == packet_size(mask_bytes, n, enc.mode, enc.essential.size, enc.wide_depth)
    if enc.mode == MODE_IDO:
        assert len(data) == HEADER_BYTES + mask_bytes + 10 + 4 * n
    if enc.mode == MODE_ID:
        assert len(data) == HEADER_BYTES + mask_bytes + 10 + 3 * n
    if enc.mode == MODE_ESSENTIAL:
        assert enc.essential.size == 7
        fmt = ess_format(n, 7)
        extra = {ESS_BITMAP: -(-n // 8), ESS_U8: 7, ESS_U16: 14}[fmt]
        assert len(data) == HEADER_BYTES + mask_bytes + 12 + 3 * n + extra + 7


def test_byte_budget_sends_the_most_orientations_that_fit(ctx) -> None:
    """With ``max_bytes`` a payload never exceeds the budget while ID fits it; it carries the
    largest count of orientations that fits (one more would not), picked by Algorithm 2
    exactly as ID(O)-N picks them; within the budget it is the unbudgeted payload byte for
    byte; over even ID's size it is the ID payload."""
    grid = swath_grid((64, 64), seed=6)
    full = make_ido(params()).encode(grid, ctx)
    ident = make_ido(params(orientations=0)).encode(grid, ctx)
    assert make_ido(params(max_bytes=len(full))).encode(grid, ctx) == full
    seen = set()
    for budget in (len(full) - 1, (len(full) + len(ident)) // 2, len(ident) + 12):
        codec = make_ido(params(max_bytes=budget))
        enc = codec.analyse(grid, ctx)
        data = codec.pack(grid, enc)
        assert len(data) <= budget
        assert enc.mode == MODE_ESSENTIAL
        count = enc.essential.size
        seen.add(count)
        assert data == make_ido(params(orientations=count)).encode(grid, ctx)
        assert len(make_ido(params(orientations=count + 1)).encode(grid, ctx)) > budget
        out = codec.decode(data, ctx)
        np.testing.assert_array_equal(np.isfinite(out.z), np.isfinite(grid.z))
    assert len(seen) == 3  # the count follows the budget
    assert make_ido(params(max_bytes=len(ident) - 1)).encode(grid, ctx) == ident
    assert make_ido(params(max_bytes=len(ident))).encode(grid, ctx) == ident


def test_full_coverage_block_count(ctx) -> None:
    """The grid is padded to whole blocks: a fully covered 61×77 grid has 7·9 blocks."""
    grid = Grid(z=smooth_surface((61, 77), 6).astype(np.float32), x0=0.0, y0=0.0, resolution_m=5.0)
    enc = make_ido(params()).analyse(grid, ctx)
    assert enc.layout.n_active == 7 * 9
    assert enc.layout.nb == (7, 9)


def test_decode_from_bytes_only_in_fresh_context(ctx) -> None:
    """A fresh codec and a fresh context holding only the vocabulary decode the bytes to
    exactly what the encoder's own codec decodes (no hidden state), for every mode."""
    grid = swath_grid((70, 70), seed=7)
    for o in ("all", 0, 5):
        data = make_ido(params(orientations=o)).encode(grid, ctx)
        a = make_ido(params(orientations=o)).decode(bytes(data), make_context())
        b = IdoCodec(params(orientations=o)).decode(bytes(data), make_context())
        np.testing.assert_array_equal(a.z, b.z)
        assert a.shape == grid.shape


def test_encode_is_deterministic(ctx) -> None:
    grid = swath_grid((70, 70), seed=8)
    assert make_ido(params(orientations=4)).encode(grid, ctx) == make_ido(params(orientations=4)).encode(grid, ctx)


def test_empty_and_tiny_grids(ctx) -> None:
    """A grid without data encodes and decodes to all-NaN; a 3×4 grid works."""
    codec = make_ido(params())
    empty = Grid(z=np.full((20, 30), np.nan, np.float32), x0=0.0, y0=0.0, resolution_m=5.0)
    out = codec.decode(codec.encode(empty, ctx), ctx)
    assert out.shape == (20, 30) and np.isnan(out.z).all()
    tiny = Grid(z=np.arange(12, dtype=np.float32).reshape(3, 4) + 50, x0=0.0, y0=0.0, resolution_m=5.0)
    out = codec.decode(codec.encode(tiny, ctx), ctx)
    assert out.shape == (3, 4) and np.isfinite(out.z).all()


def test_nearest_codeword_matches_brute_force() -> None:
    """Vectorised eq. 6 search = exhaustive search over all (scale, word) codewords,
    with and without coverage weights."""
    rng = np.random.default_rng(0)
    vocab = rng.normal(size=(50, 81)).astype(np.float32)
    cb = Codebook.build(vocab, [0.25, 0.5, 1.0, 2.0, 4.0], 9)
    b = rng.normal(size=(30, 81)) * rng.uniform(0.1, 5, size=(30, 1))
    m = rng.uniform(0, 1, size=(30, 81))
    allv = cb.vectors(np.arange(cb.size))
    for weights in (None, m):
        w = np.ones_like(b) if weights is None else weights
        brute = np.argmin((w[:, None, :] * (b[:, None, :] - allv[None]) ** 2).sum(-1), axis=1)
        got = cb.nearest(b, weights)
        e_got = (w * (b - allv[got]) ** 2).sum(-1)
        e_brute = (w * (b - allv[brute]) ** 2).sum(-1)
        np.testing.assert_allclose(e_got, e_brute, rtol=1e-4, atol=1e-4)


def test_codebook_words_are_centre_zero() -> None:
    """Eq. 5 convention: every codeword's centre cell is 0 whatever the vocabulary's."""
    cb = Codebook.build(make_vocabulary() + 3.0, [1.0, 2.0], 9)
    assert np.all(cb.words[:, 40] == 0.0)


def test_depth_quantisation_offsets_from_minimum() -> None:
    """D at 500 m depth with 40 m range: errors ≤ step/2 = 40/510 m (eq. 8 as printed
    would step by ~2 m); a fixed step switches to uint16 when the range needs it."""
    d = np.random.default_rng(1).uniform(500, 540, 200)
    q, d_min, step, wide = quantise_depths(d, None)
    assert q.dtype == np.uint8 and not wide
    assert np.abs(d_min + q * step - d).max() <= 40 / 510 + 1e-5
    q, d_min, step, wide = quantise_depths(d, 0.05)
    assert wide and q.dtype == np.uint16
    assert np.abs(d_min + q * step - d).max() <= 0.025 + 1e-5
    q, _, step, _ = quantise_depths(np.full(5, 77.0), None)
    assert step == 0.0 and np.all(q == 0)


def test_angle_quantisation() -> None:
    th = np.linspace(0, 2 * np.pi, 1000, endpoint=False)
    err = orientation_errors_deg(th, dequantise_angles(quantise_angles(th)))
    assert err.max() <= 360 / 512 + 1e-9


@pytest.mark.parametrize("n_active,n_ess", [(100, 3), (100, 20), (300, 10), (300, 100), (8, 8), (1, 0)])
def test_essential_index_formats_round_trip(n_active: int, n_ess: int) -> None:
    """The smallest index format is chosen and every format round-trips (the packing
    ``cslam_sim.codecs.index_packing`` shares with PCA)."""
    idx = np.sort(np.random.default_rng(n_active).choice(n_active, n_ess, replace=False))
    fmt = ess_format(n_active, n_ess)
    sizes = {ESS_BITMAP: -(-n_active // 8), ESS_U16: 2 * n_ess, ESS_U8: n_ess if n_active <= 256 else 10**9}
    assert sizes[fmt] == min(sizes.values())
    for f in (ESS_BITMAP, ESS_U16) + ((ESS_U8,) if n_active <= 256 else ()):
        np.testing.assert_array_equal(unpack_indices(f, pack_indices(f, idx, n_active), n_active, n_ess, "x"), idx)


def _valid_payload(ctx, o="all") -> tuple[IdoCodec, bytes]:
    codec = make_ido(params(orientations=o))
    return codec, codec.encode(swath_grid((40, 40), seed=9), ctx)


def test_out_of_range_index_and_bad_lengths_raise(ctx) -> None:
    """Codebook index ≥ W·F, a wrong body length or a foreign codebook → DecodeError."""
    codec, data = _valid_payload(ctx)
    enc = codec.analyse(swath_grid((40, 40), seed=9), ctx)
    i_off = len(data) - 4 * enc.layout.n_active
    bad = bytearray(data)
    bad[i_off:i_off + 2] = (65535).to_bytes(2, "little")
    with pytest.raises(DecodeError, match="out of range"):
        codec.decode(bytes(bad), ctx)
    with pytest.raises(DecodeError):
        codec.decode(data + b"\x00", ctx)
    with pytest.raises(DecodeError):
        codec.decode(data[:-1], ctx)
    other = make_ido(IdoParams(words=TEST_WORDS, scales=[1.0, 2.0]))
    with pytest.raises(DecodeError, match="codebook tag"):
        other.decode(data, ctx)


def test_params_labels_and_registry() -> None:
    """The labels of docs/scenario.md, the `id` alias (a registry preset: orientations 0)
    and validation."""
    from cslam_sim.codecs.config import parse_codec_config

    assert IdoParams().label == "ido" and IdoParams(orientations=0).label == "id"
    assert IdoParams(orientations=20).label == "ido-20"
    as_id = parse_codec_config("id")
    assert isinstance(as_id, IdoParams) and as_id.kind == "id" and as_id.orientations == 0 and as_id.label == "id"
    assert len(IdoParams().scales) == 13 and IdoParams().scales[0] == 0.25 and IdoParams().scales[-1] == 16.0
    assert CODECS.canonical("id") == "ido" and CODECS.preset("id") == {"orientations": 0}
    assert CODECS.get("id")(as_id).label == "id"
    for bad in ({"kind": "id"}, {"kind": "id", "orientations": 3}, {"words": 8192}, {"block": 8},
                {"scales": [1.0, -1.0]}, {"orientations": -1}, {"unknown": 1}):
        with pytest.raises(ValidationError):
            IdoParams(**bad)


def test_vocabulary_shape_mismatch_is_config_error(ctx) -> None:
    from cslam_sim.errors import ConfigError

    with pytest.raises(ConfigError):
        make_ido(IdoParams(words=100)).encode(swath_grid((20, 20), seed=1), ctx)


def test_shipped_vocabulary_if_present() -> None:
    """With the shipped Shape BoW (mapping.bow), the default IDO meets the same bound."""
    from cslam_sim.mapping import bow

    if not bow.VOCAB_PATH.exists():
        pytest.skip("shipped vocabulary not built yet (cslam-sim train-bow)")
    from cslam_sim.codecs.base import CodecContext

    grid = swath_grid((80, 80), seed=11)
    codec = make_ido(IdoParams())
    c = CodecContext()
    assert np.sqrt(_mse(grid, codec.decode(codec.encode(grid, c), c))) < 0.6


def test_id_estimates_close_to_sent_orientations(ctx) -> None:
    """ID: the median estimated-orientation error (MEOE) on smooth surfaces < 8°, and
    ID(O)-N keeps the sent ones to the 1.4° quantisation."""
    errs = []
    for seed in (12, 13):
        grid = swath_grid((72, 72), seed=seed)
        codec = make_ido(params(orientations=0))
        enc = codec.analyse(grid, ctx)
        dec = codec.decode_detailed(codec.pack(grid, enc), ctx)
        assert dec.estimated.all()
        errs.append(orientation_errors_deg(enc.theta, dec.theta))
        codec5 = make_ido(params(orientations=5))
        enc5 = codec5.analyse(grid, ctx)
        dec5 = codec5.decode_detailed(codec5.pack(grid, enc5), ctx)
        sent = ~dec5.estimated
        assert sent.sum() == 5
        np.testing.assert_array_equal(np.flatnonzero(sent), enc5.essential)
        assert orientation_errors_deg(enc5.theta[sent], dec5.theta[sent]).max() < 1e-9
    assert np.median(np.concatenate(errs)) < 8.0


def test_paper_mode_centre_depth_and_no_blending(ctx) -> None:
    """The paper's variant (D = centre depth, eq. 5; no overlap blending; 1-cell pads):
    D dequantises to the centre cells' depths within step/2 and the error bound holds;
    the default (least-squares offset + blending) is at least as accurate."""
    grid = Grid(z=smooth_surface((63, 63), 14).astype(np.float32), x0=0.0, y0=0.0, resolution_m=5.0)
    paper = make_ido(params(depth_fit="centre", blend_ring_weight=0.0, search_pad_cells=1, coarse_weight=1.0))
    enc = paper.analyse(grid, ctx)
    centres = enc.layout.centres(0)
    np.testing.assert_allclose(enc.depth_m, grid.z[centres[:, 0], centres[:, 1]], atol=enc.d_step / 2 + 1e-4)
    mse_paper = _mse(grid, paper.decode(paper.pack(grid, enc), ctx))
    default = make_ido(params())
    mse_default = _mse(grid, default.decode(default.encode(grid, ctx), ctx))
    assert np.sqrt(mse_paper) < 0.15
    assert mse_default <= mse_paper * 1.05


def test_large_grid_id_decodes_in_bands(ctx, monkeypatch) -> None:
    """Orientation search in bands of block rows (large grids) gives a valid ID decode
    close to the single-band one."""
    from cslam_sim.codecs import ido

    grid = swath_grid((72, 72), seed=15)
    codec = make_ido(params(orientations=0))
    data = codec.encode(grid, ctx)
    whole = codec.decode(data, ctx)
    monkeypatch.setattr(ido, "_MAX_SEARCH_BLOCKS", 32)  # 4 block rows per band
    banded = codec.decode(data, ctx)
    assert banded.shape == grid.shape
    np.testing.assert_array_equal(np.isfinite(banded.z), np.isfinite(grid.z))
    assert _mse(grid, banded) < 3.0 * _mse(grid, whole) + 0.01


def test_essential_rounds_pick_n_distinct_blocks(ctx) -> None:
    """Algorithm 2 in rounds still sends exactly N distinct orientations, and on average
    does not restore worse than the one-shot selection."""
    mse = {1: [], 3: []}
    for seed in (16, 17):
        grid = swath_grid((64, 64), seed=seed)
        for rounds in (1, 3):
            codec = make_ido(params(orientations=6, essential_rounds=rounds))
            enc = codec.analyse(grid, ctx)
            assert enc.essential.size == 6 and np.unique(enc.essential).size == 6
            mse[rounds].append(_mse(grid, codec.decode(codec.pack(grid, enc), ctx)))
    assert np.mean(mse[3]) <= np.mean(mse[1]) * 1.1


def test_decode_in_a_separate_process(ctx, tmp_path) -> None:
    """Bytes + the vocabulary file are all another process needs: its decode equals ours."""
    import subprocess
    import sys

    grid = swath_grid((50, 60), seed=18)
    codec = make_ido(params(orientations=4))
    data = codec.encode(grid, ctx)
    (tmp_path / "payload.bin").write_bytes(data)
    np.save(tmp_path / "vocab.npy", make_vocabulary())
    script = (
        "import sys, numpy as np\n"
        "from cslam_sim.codecs.base import CodecContext\n"
        "from cslam_sim.codecs.ido import IdoParams, make_ido\n"
        "d = sys.argv[1]\n"
        "ctx = CodecContext(assets={'vocabulary': np.load(d + '/vocab.npy')})\n"
        f"codec = make_ido(IdoParams(words={TEST_WORDS}, orientations=4))\n"
        "g = codec.decode(open(d + '/payload.bin', 'rb').read(), ctx)\n"
        "np.save(d + '/out.npy', g.z)\n"
    )
    subprocess.run([sys.executable, "-c", script, str(tmp_path)], check=True, timeout=120)
    np.testing.assert_array_equal(np.load(tmp_path / "out.npy"), codec.decode(data, ctx).z)

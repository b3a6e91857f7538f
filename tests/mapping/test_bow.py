"""Shape BoW (paper §III-B): shipped vocabulary, quantisation, TF-IDF index, retrieval."""

from __future__ import annotations

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.mapping import bow
from cslam_sim.mapping.features import Features

RES_M = 5.0


def _crop(terrain, cx: float, cy: float, n: int, angle: float = 0.0, noise_m: float = 0.0,
          rng: np.random.Generator | None = None) -> Grid:
    """An n×n submap-like grid centred at (cx, cy), its lattice rotated by ``angle``."""
    lin = (np.arange(n) + 0.5 - n / 2) * RES_M
    X, Y = np.meshgrid(lin, lin)
    c, s = np.cos(angle), np.sin(angle)
    z = terrain.depth(c * X - s * Y + cx, s * X + c * Y + cy).reshape(X.shape)
    if noise_m:
        z = z + noise_m * rng.normal(size=z.shape)
    return Grid(z=z, x0=cx - n * RES_M / 2, y0=cy - n * RES_M / 2, resolution_m=RES_M)


def test_shipped_vocabulary_is_complete() -> None:
    words = bow.load_vocabulary()
    assert words.dtype == np.float32
    assert words.shape == (4096, 81)
    assert np.all(np.isfinite(words))
    full = bow.load_vocabulary_full()
    assert full.idf.shape == (4096,) and np.all(full.idf >= 0) and full.idf.max() > 0
    assert full.meta["terrains"] == "ripples,reef"
    assert full.meta["descriptor_cells"] == 9
    assert "train-bow" in full.meta["command"]
    # Words are depth-normalised shapes: centre cell ~0, and they differ from each other.
    assert np.abs(words[:, 40]).max() < 1e-3
    assert len(np.unique(np.round(words, 3), axis=0)) == 4096


def test_quantize_is_the_nearest_word() -> None:
    rng = np.random.default_rng(0)
    words = rng.normal(size=(50, 81)).astype(np.float32)
    shapes = rng.normal(size=(300, 81)).astype(np.float32)
    brute = np.argmin(((shapes[:, None, :] - words[None]) ** 2).sum(-1), axis=1)
    assert np.array_equal(bow.quantize(shapes, words, batch=64), brute)
    assert np.array_equal(bow.quantize(words, words), np.arange(50))


def _features_from_shapes(shapes: np.ndarray) -> Features:
    n = len(shapes)
    return Features(np.zeros((n, 2)), np.zeros((n, 2), np.int64), np.zeros(n),
                    shapes.astype(np.float32), np.zeros(n), np.ones(n))


def test_scores_are_tfidf_cosines_and_only_shared_words_count() -> None:
    rng = np.random.default_rng(1)
    words = rng.normal(size=(20, 81)).astype(np.float32)
    idf = rng.uniform(0.5, 2.0, 20).astype(np.float32)
    index = bow.ShapeBowIndex(bow.Vocabulary(words, idf))
    docs = {k: rng.integers(0, 10, size=rng.integers(5, 30)) for k in range(6)}  # words 0..9
    for k, labels in docs.items():
        index.add(k, _features_from_shapes(words[labels]))
    q_labels = rng.integers(0, 10, size=25)

    def tfidf(labels: np.ndarray) -> np.ndarray:
        v = np.bincount(labels, minlength=20) / len(labels) * idf
        return v / np.linalg.norm(v)

    expected = {k: float(tfidf(lab) @ tfidf(q_labels)) for k, lab in docs.items()}
    got = dict(index.query(_features_from_shapes(words[q_labels]), top_n=6))
    assert got.keys() == expected.keys()
    for k, value in expected.items():
        assert got[k] == pytest.approx(value, rel=1e-6)
    # A submap using only other words (10..19) never appears, and does not change scores.
    index.add("other", _features_from_shapes(words[rng.integers(10, 20, size=40)]))
    again = dict(index.query(_features_from_shapes(words[q_labels]), top_n=10))
    assert "other" not in again
    assert again == pytest.approx(got)
    # Exclusion by set and by predicate; duplicate ids are refused.
    best = max(expected, key=expected.get)
    assert best not in dict(index.query(_features_from_shapes(words[q_labels]), exclude={best}))
    assert all(k == best for k, _ in index.query(_features_from_shapes(words[q_labels]),
                                                 exclude=lambda k: k != best))
    with pytest.raises(ValueError):
        index.add(0, _features_from_shapes(words[:3]))


def test_query_returns_true_place_among_distractors() -> None:
    """A noisy, shifted and rotated re-crop of one of 20 submaps ranks its source first
    (fractal seabed: not a training terrain)."""
    from cslam_sim.world.terrain import build_terrain

    terrain = build_terrain({"kind": "fractal", "extent_m": [3000, 3000], "seed": 5},
                            np.random.default_rng(5))
    rng = np.random.default_rng(0)
    centres = [(250 + 600 * (k % 5) + rng.uniform(-50, 50), 300 + 700 * (k // 5) + rng.uniform(-50, 50))
               for k in range(20)]
    index = bow.ShapeBowIndex()
    for k, (cx, cy) in enumerate(centres):
        index.add_grid(k, _crop(terrain, cx, cy, 60))
    first = 0
    for k, (cx, cy) in enumerate(centres):
        query = _crop(terrain, cx + rng.uniform(-40, 40), cy + rng.uniform(-40, 40), 60,
                      angle=rng.uniform(-np.pi, np.pi), noise_m=0.1, rng=rng)
        ranked = index.query_grid(query, top_n=3)
        assert k in [sid for sid, _ in ranked]
        first += ranked[0][0] == k
    assert first >= 19


def test_training_is_deterministic_and_uses_training_terrains() -> None:
    kwargs = {"n_words": 16, "seed": 3, "terrain_seeds": (1,), "extent_m": 400.0}
    a = bow.build_vocabulary(**kwargs)
    b = bow.build_vocabulary(**kwargs)
    assert np.array_equal(a.words, b.words) and np.array_equal(a.idf, b.idf)
    assert a.words.shape == (16, 81)
    assert a.meta["terrains"] == "ripples,reef"
    c = bow.build_vocabulary(**{**kwargs, "seed": 4})
    assert not np.array_equal(a.words, c.words)


def test_vocabulary_round_trips_through_npz(tmp_path) -> None:
    rng = np.random.default_rng(2)
    v = bow.Vocabulary(rng.normal(size=(8, 81)).astype(np.float32), np.ones(8, np.float32),
                       {"terrains": "ripples,reef", "descriptor_cells": 9})
    path = tmp_path / "v.npz"
    bow.save_vocabulary(v, path)
    back = bow.read_vocabulary(path)
    assert np.array_equal(back.words, v.words)
    assert back.meta == v.meta
    assert np.array_equal(bow.load_vocabulary(path), v.words)


def test_on_disk_posting_lists_rank_exactly_as_in_memory():
    """The SQLite-backed index (a bounded server's) returns the same ids and bit-identical
    scores as the in-memory one; its file is deleted on close."""
    import os

    from cslam_sim.mapping.bow import ShapeBowIndex
    from cslam_sim.mapping.postings import SqlitePostings

    rng = np.random.default_rng(4)
    memory, disk = ShapeBowIndex(), ShapeBowIndex(postings=SqlitePostings())
    n_words = memory.vocab.n_words
    for k in range(40):
        words = rng.choice(n_words, size=300, replace=False)
        weights = rng.random(300)
        vec = {int(w): float(x) for w, x in zip(words, weights / np.linalg.norm(weights))}
        memory.add_vector(("v", k), vec)
        disk.add_vector(("v", k), vec)
    for _ in range(5):
        feats = _features_from_shapes(memory.vocab.words[rng.choice(n_words, size=500)]
                                      + 0.01 * rng.standard_normal((500, memory.vocab.words.shape[1])))
        assert memory.query(feats, top_n=10) == disk.query(feats, top_n=10)
        assert memory.query(feats, top_n=5, exclude={("v", 3)}) == disk.query(feats, top_n=5, exclude={("v", 3)})
    path = disk._postings.path
    disk.close()
    assert not os.path.exists(path)

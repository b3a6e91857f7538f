"""Single-correspondence oriented hypotheses (slam/hypotheses.py) and the TTT front-end's
fallback to them when the TEASER-style solver has too few consistent matches."""

from __future__ import annotations

import numpy as np

from cslam_sim.core.se2 import transform_points, wrap_angle
from cslam_sim.mapping.features import Features, extract_features, knn_correspondences
from cslam_sim.slam.config import FrontendConfig
from cslam_sim.slam.hypotheses import oriented_poses, rank_hypotheses
from cslam_sim.slam.loop_closure import Attempt, MapEntry, TttFrontend
from cslam_sim.testing.registration_pairs import is_correct, make_pair, terrain_of


def _features(xy: np.ndarray, theta: np.ndarray) -> Features:
    n = len(xy)
    return Features(xy, np.zeros((n, 2), np.int64), theta, np.zeros((n, 81), np.float32),
                    np.zeros(n), np.ones(n))


def test_one_oriented_match_gives_the_exact_pose() -> None:
    """dst = T(src) with orientations advanced by T's yaw: every match yields T."""
    rng = np.random.default_rng(0)
    for _ in range(20):
        pose = np.array([rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(-np.pi, np.pi)])
        xy = rng.uniform(-200, 200, (6, 2))
        theta = rng.uniform(0, 2 * np.pi, 6)
        src = _features(xy, theta)
        dst = _features(transform_points(pose, xy), np.mod(theta + pose[2], 2 * np.pi))
        poses = oriented_poses(src, dst, np.column_stack([np.arange(6), np.arange(6)]))
        assert np.allclose(poses[:, :2], pose[:2], atol=1e-9)
        assert np.allclose(wrap_angle(poses[:, 2] - pose[2]), 0.0, atol=1e-12)


def test_true_pose_ranks_first_and_duplicates_are_scored_once() -> None:
    pair = make_pair(terrain_of("fractal"), np.random.default_rng(4))
    rng = np.random.default_rng(5)
    wrong = pair.true_pose + np.column_stack([rng.uniform(-60, 60, (30, 2)), rng.uniform(-0.5, 0.5, 30)])
    poses = np.vstack([wrong, pair.true_pose, pair.true_pose])
    ranked = rank_hypotheses(pair.src, pair.dst, poses, min_overlap_fraction=0.2)
    assert np.allclose(ranked[0].pose, pair.true_pose)
    assert abs(ranked[0].dz - pair.true_dz) < 0.2
    assert ranked[0].mse_m2 < 0.5  # 0.2 m noise on both grids plus bilinear resampling of rough relief
    assert ranked[1].mse_m2 > 5 * ranked[0].mse_m2
    assert sum(np.allclose(h.pose, pair.true_pose) for h in ranked) == 1
    assert all(h.overlap_fraction >= 0.2 for h in ranked)


def _entry(key: tuple[str, int], grid) -> MapEntry:
    return MapEntry(key, 0, grid, np.zeros(3), np.eye(3), 0.0)


def _correct_matches(pair, fa: Features, fb: Features, m: np.ndarray) -> np.ndarray:
    err = np.linalg.norm(transform_points(pair.true_pose, fa.xy[m[:, 0]]) - fb.xy[m[:, 1]], axis=1)
    return err < 5.0


def test_fallback_registers_a_pair_with_a_single_correct_match() -> None:
    """Only one correct match among the putative ones (TEASER needs three): the fallback
    still recovers the transform within a cell and 2° on most pairs, never a wrong one."""
    terrain = terrain_of("fractal")
    rng = np.random.default_rng(21)
    fe = TttFrontend(FrontendConfig())
    tried = correct = wrong = 0
    for _ in range(10):
        pair = make_pair(terrain, rng)
        fa, fb = extract_features(pair.src), extract_features(pair.dst)
        m = knn_correspondences(fa, fb, 3)
        good = _correct_matches(pair, fa, fb, m)
        if not good.any():
            continue
        keep = np.concatenate([np.nonzero(good)[0][:1], np.nonzero(~good)[0][:20]])
        ea, eb = _entry(("a", 0), pair.src), _entry(("b", 0), pair.dst)
        att = fe._hypotheses(ea, eb, fa, fb, m[keep], Attempt(eb, 0.0, False, None, reason="x"))
        tried += 1
        correct += att.accepted and is_correct(pair, att.pose)
        wrong += att.accepted and not is_correct(pair, att.pose)
    assert tried >= 8
    assert correct >= 0.8 * tried, f"{correct}/{tried}"
    assert wrong == 0


def test_front_end_with_fallback_accepts_no_pair_of_different_places() -> None:
    fe = TttFrontend(FrontendConfig(hypotheses=True))
    accepted = 0
    for kind in ["fractal", "seamount", "canyon"]:
        terrain = terrain_of(kind)
        rng = np.random.default_rng(33)
        for k in range(15):
            pair = make_pair(terrain, rng, same_place=False)
            att = fe.register(_entry(("a", k), pair.src), _entry(("b", k), pair.dst), None)
            accepted += att.accepted
    assert accepted == 0


def test_fallback_can_be_switched_off() -> None:
    """With hypotheses disabled a failed TEASER registration is final."""
    pair = make_pair(terrain_of("fractal"), np.random.default_rng(8))
    fa, fb = extract_features(pair.src), extract_features(pair.dst)
    cfg = FrontendConfig(hypotheses=False, min_matches=3)
    fe = TttFrontend(cfg)
    fe.features = lambda entry: fa if entry.key == ("a", 0) else fb  # type: ignore[method-assign]
    fe.reg_cfg = fe.reg_cfg.model_copy(update={"min_inliers": 10_000})
    att = fe.register(_entry(("a", 0), pair.src), _entry(("b", 0), pair.dst), None)
    assert not att.accepted
    fe_on = TttFrontend(cfg.model_copy(update={"hypotheses": True}))
    fe_on.features = fe.features  # type: ignore[method-assign]
    fe_on.reg_cfg = fe.reg_cfg
    att_on = fe_on.register(_entry(("a", 0), pair.src), _entry(("b", 0), pair.dst), None)
    assert att_on.accepted and is_correct(pair, att_on.pose)


def test_gate_spares_verifications_of_different_places_but_keeps_true_ones(monkeypatch) -> None:
    """The MSE-ratio gate verifies far fewer hypotheses of different-place pairs than no gate,
    and still registers a single-correct-match pair."""
    import cslam_sim.slam.loop_closure as lc

    calls = {"n": 0}
    real = lc._verify

    def counting(*args, **kwargs):
        calls["n"] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(lc, "_verify", counting)
    terrain = terrain_of("fractal")
    counts = {}
    for ratio in (1.0, 0.2):
        fe = TttFrontend(FrontendConfig(hypotheses_max_mse_ratio=ratio))
        rng = np.random.default_rng(33)
        calls["n"] = 0
        for k in range(10):
            pair = make_pair(terrain, rng, same_place=False)
            fa, fb = extract_features(pair.src), extract_features(pair.dst)
            m = knn_correspondences(fa, fb, 3)
            fe._hypotheses(_entry(("a", k), pair.src), _entry(("b", k), pair.dst), fa, fb, m,
                           Attempt(None, 0.0, False, None, reason="x"))  # type: ignore[arg-type]
        counts[ratio] = calls["n"]
    assert counts[1.0] == 30  # three per pair without the gate
    assert counts[0.2] <= 0.3 * counts[1.0]

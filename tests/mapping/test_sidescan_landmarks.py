"""Side-scan landmarks (cslam_sim.mapping.landmarks, landmark_association, waterfall):
detection on rendered waterfalls, the range-invariant descriptor, association that never
merges distinct objects and keeps ambiguity, straight-pass segmentation, independence
from the truth, and landmark factors pulling a drifted loop toward the truth."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

from cslam_sim.core import se2
from cslam_sim.mapping.landmark_association import AssociationConfig, associate, fuse
from cslam_sim.mapping.landmarks import DetectorConfig, Landmark, block_median_codes, detect_landmarks
from cslam_sim.mapping.waterfall import PassConfig, segment_passes, waterfall_from_pings
from cslam_sim.metrics.landmarks import match_to_truth, precision_recall
from cslam_sim.sensors.sidescan import Sidescan, SidescanConfig
from cslam_sim.slam.backend import BackendConfig, PoseGraph
from cslam_sim.world.terrain import build_terrain

SEABED_M = 30.0
ALTITUDE_M = 10.0
SPEED_MPS = 1.5
BED = {"kind": "mix", "extent_m": [300, 300], "resolution_m": 0.5, "mean_depth_m": SEABED_M,
       "seabed_backscatter": 0.001,
       "components": [{"kind": "plane", "slope_deg": 0.3, "direction_deg": 20.0},
                      {"kind": "ripples", "relief_m": 0.0, "wavelength_m": 3.0,
                       "amplitude_m": 0.03}]}


def _box(x, y, h=1.0, length=3.0, width=2.0, bs=0.01, heading=30.0):
    return {"kind": "box", "position_m": [x, y], "length_m": length, "width_m": width,
            "height_m": h, "heading_deg": heading, "backscatter": bs}


def _world(objects):
    return build_terrain({**BED, "objects": list(objects)}, np.random.default_rng(0))


def _render(world, poses, seed=1):
    """A pass over ``world`` from the true ``poses``, placed with the same poses."""
    sonar = Sidescan(SidescanConfig(), world, np.random.default_rng(seed))
    depth = world.seabed_depth(poses[:, 0], poses[:, 1]) - ALTITUDE_M
    pings = sonar.measure_many(poses, depth)
    return waterfall_from_pings(pings, poses, np.arange(len(poses)) * 0.1)


def _line(x0, x1, y, heading=0.0):
    n = round(abs(x1 - x0) / (SPEED_MPS * 0.1)) + 1
    return np.stack([np.linspace(x0, x1, n), np.full(n, y), np.full(n, heading)], axis=1)


def test_one_known_object_gives_one_landmark_within_a_metre():
    world = _world([_box(150.0, 135.0, h=1.2)])
    lms = detect_landmarks(_render(world, _line(110.0, 190.0, 100.0)))
    assert len(lms) == 1
    lm = lms[0]
    assert lm.side == "port" and np.hypot(*(lm.xy - [150.0, 135.0])) < 1.0
    assert abs(lm.height_m - 1.2) < 0.2 and lm.shadow_m > 3.0
    assert np.all(np.linalg.eigvalsh(lm.cov_xy) > 0)
    assert match_to_truth(lms, world.scene.objects) == [0]


def test_relief_sigma_covers_the_flat_bed_error_on_sloping_ground():
    """On a bed sloping 6° across track the seabed under an object 35 m abeam is 3.7 m
    deeper than under the vehicle: the flat-bed ground range is about a metre too long, many
    times the default across-track sigma. ``relief_sigma_m`` of that height difference
    widens the across-track variance by exactly (a/g·σ)² and covers the error; the
    position and the along-track variance do not change."""
    bed = {**BED, "components": [{"kind": "plane", "slope_deg": 6.0, "direction_deg": 90.0}]}
    world = build_terrain({**bed, "objects": [_box(150.0, 135.0, h=1.2)]}, np.random.default_rng(0))
    wf = _render(world, _line(110.0, 190.0, 100.0))
    dz = float(world.seabed_depth(np.array([150.0]), np.array([135.0]))[0]
               - world.seabed_depth(np.array([150.0]), np.array([100.0]))[0])
    (flat,) = detect_landmarks(wf)
    (wide,) = detect_landmarks(wf, DetectorConfig(relief_sigma_m=dz))
    err = abs(flat.xy[1] - 135.0)  # the pass runs along x: across track is y
    assert err > 4.0 * np.sqrt(flat.body_cov[1, 1])
    assert err < 2.0 * np.sqrt(wide.body_cov[1, 1])
    np.testing.assert_array_equal(wide.xy, flat.xy)
    assert wide.body_cov[0, 0] == flat.body_cov[0, 0]
    a = wide.extra["altitude_m"]
    assert np.isclose(wide.body_cov[1, 1] - flat.body_cov[1, 1], (a / wide.ground_range_m * dz) ** 2, rtol=1e-9)


def test_block_medians_are_the_lower_median_of_the_codes_with_data():
    rng = np.random.default_rng(3)
    codes = rng.integers(0, 256, (300, 9)).astype(np.uint8)
    codes[:, 2] = 0  # no data at all
    codes[::3, 4] = 0  # a third without data
    codes[:, 6] = 200  # one code throughout
    for block in (1, 7, 128, 255, 256, 400):
        median, seen = block_median_codes(codes, block)
        for k, a in enumerate(range(0, len(codes), block)):
            for j in range(codes.shape[1]):
                data = np.sort(codes[a:a + block, j][codes[a:a + block, j] > 0])
                assert seen[k, j] == (data.size > 0)
                if data.size:
                    assert median[k, j] == data[(data.size + 1) // 2 - 1], (block, k, j)


def test_descriptor_does_not_change_with_viewing_range():
    """The same box seen at 20 m and at 55 m ground range: size, height and intensity
    agree, and the two sightings (two passes) associate with each other."""
    world = _world([_box(150.0, 150.0, h=1.0, length=3.0, width=3.0, bs=0.01)])
    near = detect_landmarks(_render(world, _line(110.0, 190.0, 130.0)), pass_id=0)
    far = detect_landmarks(_render(world, _line(110.0, 190.0, 95.0)), pass_id=1)
    assert len(near) == 1 and len(far) == 1
    a, b = near[0], far[0]
    assert abs(a.ground_range_m - 20.0) < 2.0 and abs(b.ground_range_m - 55.0) < 2.0
    assert abs(a.height_m - b.height_m) < 0.25
    assert abs(a.size_m - b.size_m) < 0.7
    assert abs(a.intensity_db - b.intensity_db) < 3.0
    hyps = associate([a, b])
    assert [(h.a, h.b, h.ambiguous) for h in hyps] == [(0, 1, False)]
    xy, cov = fuse([a, b])
    assert np.hypot(*(xy - [150.0, 150.0])) < 1.0 and np.all(np.diag(cov) < np.diag(a.cov_xy))


def test_two_objects_on_one_pass_or_unlike_objects_are_never_merged():
    world = _world([_box(140.0, 130.0, h=1.0), _box(148.0, 131.0, h=1.0)])
    one_pass = detect_landmarks(_render(world, _line(100.0, 190.0, 100.0)))
    assert len(one_pass) == 2
    assert associate(one_pass) == []  # one pass: two objects
    # the same place seen on two passes, a tall box in one world and a low one in another
    tall = detect_landmarks(_render(_world([_box(150.0, 135.0, h=1.8)]),
                                    _line(110.0, 190.0, 100.0)), pass_id=0)
    low = detect_landmarks(_render(_world([_box(150.0, 135.0, h=0.4, length=4.5)]),
                                   _line(110.0, 190.0, 100.0)), pass_id=1)
    assert len(tall) == 1 and len(low) == 1
    assert np.hypot(*(tall[0].xy - low[0].xy)) < 1.0  # where alone would merge them
    assert associate(tall + low) == []


def _synthetic(pass_id, x, y, vehicle="a"):
    return Landmark(vehicle=vehicle, pass_id=pass_id, side="port", ping=0.0, t_s=0.0,
                    pose=np.array([x, y - 30.0, 0.0]), body_xy=np.array([0.0, 30.0]),
                    body_cov=np.diag([0.04, 0.04]), ground_range_m=30.0, size_m=2.0,
                    height_m=1.0, intensity_db=-20.0, shadow_m=3.0)


def test_ambiguous_matches_are_kept_as_several_hypotheses():
    """A sighting between two alike landmarks of another pass, both inside the gate: two
    hypotheses, both marked ambiguous (for the robust back-end), none chosen."""
    lms = [_synthetic(0, 100.0, 100.0), _synthetic(0, 104.0, 100.0),
           _synthetic(1, 102.0, 100.5, vehicle="b"), _synthetic(2, 200.0, 100.0)]
    hyps = associate(lms, AssociationConfig(nav_sigma_m=3.0))
    assert {(h.a, h.b) for h in hyps} == {(0, 2), (1, 2)}
    assert all(h.ambiguous for h in hyps)
    far_off = associate(lms, AssociationConfig(nav_sigma_m=0.3))
    assert far_off == []  # out of a tight gate


def test_detection_and_association_never_read_the_truth():
    """Scrambling the object truth (the scene's records) after rendering leaves every
    landmark estimate unchanged, while the truth labels change; and no function of the
    world or the scoring code runs while detecting and associating."""
    world = _world([_box(130.0, 135.0), _box(165.0, 60.0, h=1.5)])
    wf = _render(world, _line(100.0, 195.0, 100.0))
    before = detect_landmarks(wf)
    assert len(before) == 2
    labels = match_to_truth(before, world.scene.objects)
    scene = world.scene
    rng = np.random.default_rng(9)
    scrambled = tuple(dataclasses.replace(o, x_m=float(rng.uniform(0, 300)),
                                          y_m=float(rng.uniform(0, 300)))
                      for o in scene.objects[::-1])
    object.__setattr__(scene, "objects", scrambled)
    calls: set[str] = set()
    world_dir = str(Path(sys.modules["cslam_sim.world"].__file__).parent)
    metrics_dir = str(Path(sys.modules["cslam_sim.metrics"].__file__).parent)

    def watch(frame, event, arg):
        if event == "call":
            f = frame.f_code.co_filename
            if f.startswith((world_dir, metrics_dir)):
                calls.add(f)
    sys.setprofile(watch)
    try:
        after = detect_landmarks(wf)
        associate(after + before)
    finally:
        sys.setprofile(None)
    assert not calls
    for a, b in zip(before, after, strict=True):
        np.testing.assert_array_equal(a.xy, b.xy)
        np.testing.assert_array_equal(a.cov_xy, b.cov_xy)
        np.testing.assert_array_equal(a.descriptor, b.descriptor)
    assert match_to_truth(after, scene.objects) != labels


def test_straight_passes_split_at_turns_and_keep_long_lines():
    rng = np.random.default_rng(2)
    yaw = np.concatenate([np.zeros(1200), np.linspace(0, np.pi, 100), np.full(1500, np.pi),
                          np.linspace(np.pi, 1.5 * np.pi, 60), np.full(500, 1.5 * np.pi)])
    yaw = yaw + rng.normal(0, np.deg2rad(0.5), yaw.size)
    t = np.arange(yaw.size) * 0.1
    passes = segment_passes(yaw, t)
    assert len(passes) == 2  # the 500-ping leg is too short
    (a0, a1), (b0, b1) = passes
    assert a0 == 0 and 1200 <= a1 <= 1230 and 1285 <= b0 <= 1330 and 2795 <= b1 <= 2815
    assert segment_passes(yaw, t, PassConfig(min_pings=400))[-1][1] == yaw.size


def test_landmark_factors_pull_a_drifted_two_pass_loop_toward_truth():
    """Out on one line, a U-turn, back on a parallel one, over three boxes between them.
    The navigation drifts (a gyro bias); the sonar sees from the true poses. Landmark
    observations of both passes, associated, pull the second pass back toward the truth."""
    objects = [_box(120.0, 130.0, h=1.0), _box(150.0, 128.0, h=1.4, heading=80.0),
               _box(185.0, 132.0, h=0.7, length=4.0)]
    world = _world(objects)
    out = _line(100.0, 205.0, 100.0)
    turn_n = int(np.pi * 30.0 / (SPEED_MPS * 0.1))
    ang = np.linspace(-np.pi / 2, np.pi / 2, turn_n)
    turn = np.stack([205.0 + 30.0 * np.cos(ang), 130.0 + 30.0 * np.sin(ang), ang + np.pi / 2], 1)
    back = _line(205.0, 100.0, 160.0, heading=np.pi)
    truth = np.concatenate([out, turn[1:-1], back])
    # dead reckoning: the true increments with a yaw-rate bias
    steps = [se2.between(truth[k], truth[k + 1]) for k in range(len(truth) - 1)]
    dr = [truth[0].copy()]
    for k, d in enumerate(steps):
        biased = d + np.array([0.0, 0.0, np.deg2rad(0.002)])
        dr.append(se2.compose(dr[-1], biased))
    dr = np.array(dr)
    n_out, n_back = len(out), len(back)
    passes = [(0, n_out), (len(truth) - n_back, len(truth))]
    sonar = Sidescan(SidescanConfig(), world, np.random.default_rng(3))
    pings = sonar.measure_many(truth, world.seabed_depth(truth[:, 0], truth[:, 1]) - ALTITUDE_M)
    wf_all = waterfall_from_pings(pings, dr, np.arange(len(truth)) * 0.1)
    lms: list[Landmark] = []
    for p, (a, b) in enumerate(passes):
        found = detect_landmarks(wf_all.slice(a, b), pass_id=p)
        lms += [dataclasses.replace(lm, extra={**lm.extra, "offset": a}) for lm in found]
    assert sum(lm.pass_id == 0 for lm in lms) == 3 and sum(lm.pass_id == 1 for lm in lms) == 3
    hyps = [h for h in associate(lms) if not h.ambiguous]
    assert len(hyps) == 3
    # the graph: keyframes every 20 pings with DR odometry, landmark observations
    every = 20
    keys = list(range(0, len(truth), every))
    pg = PoseGraph(BackendConfig(kind="lm"))
    pg.add_vehicle("a", "a", dr[0], np.eye(3) * 1e-6)
    for i in range(1, len(keys)):
        pg.add_node("a", i, dr[keys[i]])
        d = se2.between(dr[keys[i - 1]], dr[keys[i]])
        pg.add_odometry("a", i - 1, i, d, np.diag([1e-3, 1e-3, np.deg2rad(0.05) ** 2]))
    landmark_of = {}
    for h in hyps:
        landmark_of[h.a] = landmark_of[h.b] = len(landmark_of) // 2
    for j in set(landmark_of.values()):
        pg.add_landmark(j, lms[next(k for k, v in landmark_of.items() if v == j)].xy)
    for k, j in landmark_of.items():
        lm = lms[k]
        ping = lm.ping + lm.extra["offset"]
        node = round(ping / every)
        node = min(node, len(keys) - 1)
        rel = se2.between(dr[keys[node]], lm.pose)  # the short DR hop to the ping
        z = se2.transform_points(rel, lm.body_xy[None, :])[0]
        pg.add_landmark_observation(("a", node), j, z, lm.body_cov, known_inlier=True)
    res = pg.optimize()
    est = np.array([res.poses[("a", i)] for i in range(len(keys))])
    back_nodes = [i for i, k in enumerate(keys) if k >= passes[1][0]]
    err_dr = np.hypot(*(dr[keys][back_nodes, :2] - truth[keys][back_nodes, :2]).T)
    err_est = np.hypot(*(est[back_nodes, :2] - truth[keys][back_nodes, :2]).T)
    assert err_dr.mean() > 2.0  # a real drift
    assert err_est.mean() < 0.5 * err_dr.mean()
    # the two passes' sightings of each object: metres apart with DR, together after
    def placed(lm, poses_of_keys):
        ping = lm.ping + lm.extra["offset"]
        node = min(round(ping / every), len(keys) - 1)
        rel = se2.between(dr[keys[node]], lm.pose)
        return se2.transform_points(se2.compose(poses_of_keys[node], rel), lm.body_xy[None])[0]
    gaps_dr = [np.hypot(*(lms[h.a].xy - lms[h.b].xy)) for h in hyps]
    gaps_est = [np.hypot(*(placed(lms[h.a], est) - placed(lms[h.b], est))) for h in hyps]
    assert np.mean(gaps_dr) > 1.5 and max(gaps_est) < 0.5 and np.mean(gaps_est) < 0.3
    labels = match_to_truth(lms, world.scene.objects,
                            xy=[se2.transform_points(truth[round(lm.ping + lm.extra["offset"])],
                                                     lm.body_xy[None])[0] for lm in lms])
    assert precision_recall(labels, [0, 1, 2]) == (1.0, 1.0)

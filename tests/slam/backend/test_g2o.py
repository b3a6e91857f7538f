"""``graph.g2o`` (cslam_sim.slam.backend.g2o): the server's final graph written in g2o's format and
read back by ``gtsam.readG2o`` — same vertices, poses, edges, measurements and
information — and by our own reader for the landmark edges readG2o skips."""

from __future__ import annotations

from pathlib import Path

import gtsam
import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.slam.backend.g2o import g2o_vertex_ids, read_g2o, write_g2o
from cslam_sim.slam.backend import BackendConfig, PoseGraph, scanline_label

ODO_COV = np.array([[0.2, 0.01, 0.001], [0.01, 0.3, -0.002], [0.001, -0.002, 1e-3]])
LC_COV = np.diag([0.1, 0.15, 1e-3])
OBS_COV = np.array([[0.04, 0.01], [0.01, 0.09]])


def two_vehicle_graph() -> tuple[PoseGraph, dict]:
    """Two vehicles (b with scan-lines), a generic node, two landmarks, true and false
    closures and sightings; solved once with GNC."""
    rng = np.random.default_rng(2)
    truth = {
        "a": [np.array([10.0 * k, 0.0, 0.0]) for k in range(5)],
        "b": [np.array([40.0 - 10.0 * k, 8.0, np.pi]) for k in range(5)],
    }
    pg = PoseGraph(BackendConfig())
    for char, name in (("a", "a"), ("b", "b")):
        pg.add_vehicle(name, char, truth[name][0], np.eye(3) * 1e-4)
        for k in range(1, 5):
            delta = se2.between(truth[name][k - 1], truth[name][k]) + rng.multivariate_normal(
                np.zeros(3), ODO_COV * 0.1
            )
            pg.add_node(name, k, se2.compose(pg.initial((name, k - 1)), delta))
            pg.add_odometry(name, k - 1, k, delta, ODO_COV)
    for n in range(3):  # scan-lines of b between its anchors 1 and 2
        pose = se2.compose(truth["b"][1], np.array([2.5 * (n + 1), 0.0, 0.0]))
        pg.add_scanline("b", n, pose)
        prev = ("b", 1) if n == 0 else scanline_label("b", n - 1)
        pg.add_pose_between(prev, scanline_label("b", n), np.array([2.5, 0.0, 0.0]), ODO_COV * 0.01)
    pg.add_node_generic("g", 0, truth["a"][2] + np.array([0.0, 1.0, 0.0]))
    pg.add_pose_between(("a", 2), ("g", 0), np.array([0.0, 1.0, 0.0]), ODO_COV)
    ids = {"true": [], "false": []}
    for ka, kb in ((1, 3), (2, 2), (3, 1), (4, 0)):
        z = se2.between(truth["a"][ka], truth["b"][kb])
        ids["true"].append(pg.add_loop_closure("a", ka, "b", kb, z, LC_COV))
    ids["false"].append(pg.add_loop_closure("a", 0, "b", 4, np.array([-25.0, 30.0, 2.0]), LC_COV))
    landmarks = {0: np.array([15.0, 4.0]), 1: np.array([35.0, -3.0])}
    ids["obs_false"] = []
    for j, lm in landmarks.items():
        pg.add_landmark(j, lm + 0.5)
        for name in ("a", "b"):
            for k in range(5):
                pose = truth[name][k]
                z = se2.rot2(pose[2]).T @ (lm - pose[:2])
                pg.add_landmark_observation((name, k), j, z, OBS_COV)
    ids["obs_false"].append(pg.add_landmark_observation(("a", 2), 1, np.array([3.0, 9.0]), OBS_COV))
    pg.add_landmark_prior(0, landmarks[0], np.eye(2) * 4.0)
    res = pg.optimize()
    assert (
        all(res.lc_weights[i] > 0.9 for i in ids["true"]) and res.lc_weights[ids["false"][0]] < 0.1
    )
    assert res.obs_weights[ids["obs_false"][0]] < 0.1
    return pg, ids


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> tuple[PoseGraph, dict, Path]:
    pg, ids = two_vehicle_graph()
    path = write_g2o(
        pg, tmp_path_factory.mktemp("g2o") / "graph.g2o", notes=["anchor node n is submap n-1"]
    )
    return pg, ids, path


def test_vertex_id_scheme(written: tuple) -> None:
    pg, _, _ = written
    ids = g2o_vertex_ids(pg)
    assert ids[("a", 0)] == 0 and ids[("a", 4)] == 4
    assert ids[("b", 3)] == 1_000_003  # second vehicle registered
    assert ids[scanline_label("b", 2)] == 1_000_000_000 + 10_000_000 + 2
    assert ids[("g", 0)] == 100_000_000
    assert ids[1] == 2_000_000_001  # landmark 1
    assert len(set(ids.values())) == len(ids) and max(ids.values()) < 2**31


def test_round_trip_through_gtsam_readG2o(written: tuple) -> None:
    pg, ids_lc, path = written
    ids = g2o_vertex_ids(pg)
    graph, values = gtsam.readG2o(str(path), is3D=False)
    poses, landmarks = pg.poses(), pg.landmarks()
    assert values.size() == len(poses) + len(landmarks)
    for label, pose in poses.items():
        got = values.atPose2(ids[label])
        np.testing.assert_allclose([got.x(), got.y()], pose[:2], rtol=0, atol=1e-12)
        assert abs(se2.wrap_angle(got.theta() - pose[2])) < 1e-12
    for j, xy in landmarks.items():  # readG2o keys landmarks as symbol('l', id)
        np.testing.assert_allclose(
            values.atPoint2(gtsam.symbol("l", ids[j])), xy, rtol=0, atol=1e-12
        )
    # every odometry / known between, and the accepted closures only
    accepted = [e for e in pg.between_edges() if e.lc_id is None or e.lc_id in ids_lc["true"]]
    assert graph.size() == len(accepted) == len(pg.between_edges()) - 1
    for k, edge in enumerate(accepted):
        factor = graph.at(k)
        assert isinstance(factor, gtsam.BetweenFactorPose2)
        assert list(factor.keys()) == [ids[edge.node_a], ids[edge.node_b]]
        m = factor.measured()
        np.testing.assert_allclose([m.x(), m.y(), m.theta()], edge.delta, rtol=0, atol=1e-12)
        r = factor.noiseModel().R()
        np.testing.assert_allclose(r.T @ r, np.linalg.inv(edge.cov), rtol=1e-9)


def test_landmark_edges_priors_and_rejections_read_back(written: tuple) -> None:
    """EDGE_SE2_XY (skipped by readG2o), the prior comments and the rejected edges come
    back through read_g2o exactly."""
    pg, ids_lc, path = written
    ids = g2o_vertex_ids(pg)
    back = read_g2o(path)
    kept = [o for o in pg.observations() if o.obs_id not in ids_lc["obs_false"]]
    assert len(back.edges_se2_xy) == len(kept) == len(pg.observations()) - 1
    for obs, (i, j, xy, info) in zip(kept, back.edges_se2_xy, strict=True):
        assert (i, j) == (ids[obs.node], ids[obs.landmark])
        np.testing.assert_array_equal(xy, obs.xy)
        np.testing.assert_allclose(info, np.linalg.inv(OBS_COV), rtol=1e-12)
    assert len(back.edges_se2) == len(pg.between_edges()) - 1  # one closure rejected
    assert len(back.vertices_se2) == len(pg.poses()) and len(back.vertices_xy) == 2
    assert [p[0] for p in back.priors] == [ids[("a", 0)], ids[("b", 0)], ids[0]]
    np.testing.assert_allclose(back.priors[2][2], np.eye(2) / 4.0, rtol=1e-12)
    rejected = [c for c in back.comments if c.startswith("# REJECTED")]
    assert (
        len(rejected) == 2
        and "EDGE_SE2 0 1000004" in rejected[0]
        and "EDGE_SE2_XY 2 2000000001" in rejected[1]
    )
    assert "# VEHICLE 1 b key_char b" in back.comments
    assert back.comments[-1] == "# anchor node n is submap n-1"
    # the trailer really is last: nothing but comments after the first comment line
    lines = path.read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("#"))
    assert all(line.startswith("#") for line in lines[first:])


def test_writing_is_deterministic_and_unsolved_closures_are_written(tmp_path: Path) -> None:
    pg, _ = two_vehicle_graph()
    a = write_g2o(pg, tmp_path / "a.g2o").read_bytes()
    assert write_g2o(pg, tmp_path / "b.g2o").read_bytes() == a
    fresh = PoseGraph(BackendConfig())
    fresh.add_vehicle("a", "a", np.zeros(3), np.eye(3))
    fresh.add_node("a", 1, np.array([1.0, 0.0, 0.0]))
    fresh.add_loop_closure("a", 0, "a", 1, np.array([1.0, 0.0, 0.0]), LC_COV)  # never solved
    graph, values = gtsam.readG2o(str(write_g2o(fresh, tmp_path / "c.g2o")), False)
    assert graph.size() == 1 and values.size() == 2


def test_gtsam_readG2o_loses_edges_after_a_header_comment(tmp_path: Path) -> None:
    """Why the description is a trailer: readG2o (4.3) stops reading edges at a line it
    cannot parse, so a leading comment would silently drop every edge."""
    body = "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
    (tmp_path / "head.g2o").write_text("# header\n" + body)
    (tmp_path / "tail.g2o").write_text(body + "# trailer\n")
    assert gtsam.readG2o(str(tmp_path / "tail.g2o"), False)[0].size() == 1
    assert gtsam.readG2o(str(tmp_path / "head.g2o"), False)[0].size() == 0


def test_multi_vehicle_survey_round_trips(tmp_path: Path) -> None:
    """The synthetic 3-vehicle survey (a lost submap per vehicle, so anchor indices skip)
    with 20 % false closures: readG2o sees every anchor and exactly the accepted edges."""
    from cslam_sim.testing.outliers import replace_with_false_closures, synthetic_multi_vehicle

    spec, _ = synthetic_multi_vehicle(np.random.default_rng(1), n_vehicles=3, lc_radius_m=40.0)
    spec = replace_with_false_closures(spec, 0.2, np.random.default_rng(5))
    pg, _ = spec.build(BackendConfig())
    res = pg.optimize()
    graph, values = gtsam.readG2o(str(write_g2o(pg, tmp_path / "graph.g2o")), False)
    ids = g2o_vertex_ids(pg)
    assert values.size() == len(pg.nodes())
    assert graph.size() == len(pg.odometry()) + len(pg.loop_closures()) - len(res.rejected)
    assert len(res.rejected) >= 8
    k_of = {v: k for k, v in enumerate(pg.vehicles())}
    for label, pose in pg.poses().items():
        assert ids[label] == k_of[label[0]] * 1_000_000 + label[1]
        got = values.atPose2(ids[label])
        np.testing.assert_allclose([got.x(), got.y()], pose[:2], atol=1e-12)

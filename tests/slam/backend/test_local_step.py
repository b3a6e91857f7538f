"""``bounded.step: local``: the cheap solve of the region around the new factors
(cslam_sim/slam/backend/local_step.py; docs/backend.md, "Solve schedule")."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig
from cslam_sim.testing.outliers import ClosureSpec, position_rmse, replay_incrementally, synthetic_multi_vehicle

from .conftest import LC_COV, chain_graph, square_loop


def bounded(step: str, **extra) -> BackendConfig:  # noqa: ANN003 - bounded.* keys
    return BackendConfig(schedule="bounded", bounded={"step": step, "growth": 100.0, **extra})


@pytest.fixture(scope="module")
def survey() -> tuple:
    return synthetic_multi_vehicle(
        np.random.default_rng(5), n_vehicles=4, legs=8, lc_radius_m=40.0, max_closures=150
    )


def test_local_step_estimates_as_well_as_the_whole_graph_solve(survey: tuple) -> None:
    """Between full solves (growth 100: only the first, the escalations and the last) the
    local step's estimate is, call by call, as close to the truth as the whole-graph LM
    step's, while most calls solve a region, not the graph; the final full solve ends where
    the lm step's does, with the same closure decisions."""
    spec, truth = survey
    path_lm: list[dict] = []
    path_local: list[dict] = []
    pg_lm, ids_lm, methods_lm = replay_incrementally(spec, bounded("lm"), path_lm)
    pg_loc, ids_loc, methods_loc = replay_incrementally(spec, bounded("local"), path_local)
    assert methods_lm == methods_loc
    cheap = [i for i, m in enumerate(methods_loc) if m.endswith("-frozen")]
    assert len(cheap) > 20
    assert pg_loc.local_fallbacks < len(cheap) / 2, (pg_loc.local_fallbacks, len(cheap))
    ratio = [position_rmse(path_local[i], truth) / position_rmse(path_lm[i], truth) for i in cheap]
    # 49 cheap solves in a row here: 0.99 on the mean, 1.15 at worst; a region that never
    # grows past its two hops (local_tolerance 1e9) gives 1.22 and 1.45
    assert np.mean(ratio) < 1.05 and max(ratio) < 1.25, (np.mean(ratio), max(ratio))
    # and not by chance: the two estimates differ, the region's borders held still
    assert any(not np.array_equal(path_lm[i][n], path_local[i][n]) for i in cheap for n in path_lm[i])
    pa, pb = pg_lm.poses(), pg_loc.poses()
    assert max(np.hypot(*(pa[k][:2] - pb[k][:2])) for k in pa) < 0.05
    assert [round(pg_lm.lc_weight(i)) for i in ids_lm] == [round(pg_loc.lc_weight(i)) for i in ids_loc]


def test_a_correction_travels_back_along_a_stretch_without_closures() -> None:
    """A square loop of 40 drifting poses closed at the end by one closure: the region
    starts two factors around the new closure but grows back along the whole stretch the
    correction must bend (every node strains its neighbour), ending at the whole-graph
    solve's estimate. That takes a tolerance of 0.01: the default 1.0 stops at 23 of the 40
    poses, 1.7 m from it (docs/backend.md)."""
    truth = square_loop(10, 10.0)
    graphs = {}
    for step in ("lm", "local"):
        pg = chain_graph(bounded(step, local_tolerance=0.01, local_max_fraction=1.0), truth,
                         np.random.default_rng(2))
        # a first closure and full solve (the schedule's first robust solve is always full)
        pg.add_loop_closure("a", 0, "a", 1, se2.between(truth[0], truth[1]), LC_COV)
        pg.optimize()
        n = len(truth)
        pg.add_loop_closure("a", n - 1, "a", 0, se2.between(truth[n - 1], truth[0]), LC_COV)
        res = pg.optimize()
        assert res.method == "gnc-tls-frozen"
        graphs[step] = pg
    a, b = graphs["lm"].poses(), graphs["local"].poses()
    drift = max(np.hypot(*(graphs["lm"].initial(k)[:2] - a[k][:2])) for k in a)
    assert drift > 1.0  # the closure moves the chain by metres
    assert max(np.hypot(*(a[k][:2] - b[k][:2])) for k in a) < 0.02
    assert graphs["local"].local_fallbacks == 0
    assert graphs["local"]._local.region_nodes > 20  # grew far beyond its two hops


def test_a_region_larger_than_allowed_solves_the_whole_graph(survey: tuple) -> None:
    """``local_max_fraction`` tiny: every cheap solve gives up and solves the whole graph,
    which is exactly the lm step."""
    spec, _ = survey
    pg_lm, ids_lm, _ = replay_incrementally(spec, bounded("lm"))
    pg_loc, ids_loc, methods = replay_incrementally(spec, bounded("local", local_max_fraction=1e-6))
    cheap = sum(m.endswith("-frozen") for m in methods)
    assert pg_loc.local_fallbacks == cheap > 0
    pa, pb = pg_lm.poses(), pg_loc.poses()
    assert all(np.array_equal(pa[k], pb[k]) for k in pa)
    assert [pg_lm.lc_weight(i) for i in ids_lm] == [pg_loc.lc_weight(i) for i in ids_loc]


def test_nodes_outside_the_region_keep_their_estimate() -> None:
    """A new node at the end of a long chain: the local step moves only the nodes near it
    (none strains), every other estimate stays bit for bit."""
    truth = square_loop(10, 10.0)
    pg = chain_graph(bounded("local"), truth, np.random.default_rng(4))
    pg.add_loop_closure("a", 0, "a", 1, se2.between(truth[0], truth[1]), LC_COV)
    pg.optimize()
    before = pg.poses()
    n = len(truth)
    pg.add_loop_closure("a", n - 1, "a", n - 3, se2.between(truth[n - 1], truth[n - 3]) + np.array([0.3, -0.2, 0.0]), LC_COV)
    assert pg.optimize().method == "gnc-tls-frozen"
    after = pg.poses()
    moved = [k for k in after if not np.array_equal(after[k], before[k])]
    assert moved and all(k[1] >= n - 8 for k in moved), moved


def test_landmarks_added_between_full_solves_are_solved_as_points() -> None:
    """A landmark first seen after the local step's state was built (between two full
    solves) joins the region as a ``Point2``; its estimate lands where the whole-graph
    step puts it."""
    truth = square_loop(10, 10.0)
    n = len(truth)
    graphs = {}
    for step in ("lm", "local"):
        pg = chain_graph(bounded(step), truth, np.random.default_rng(6))
        pg.add_loop_closure("a", 0, "a", 1, se2.between(truth[0], truth[1]), LC_COV)
        pg.optimize()  # the full solve
        pg.add_loop_closure("a", n - 1, "a", n - 2, se2.between(truth[n - 1], truth[n - 2]), LC_COV)
        assert pg.optimize().method == "gnc-tls-frozen"  # builds the local step's state
        mark = np.array([[5.0, -3.0]])
        for k in (n - 3, n - 1):
            seen = se2.transform_points(se2.inverse(truth[k]), mark)[0]  # in the pose's frame
            if k == n - 3:
                pg.add_landmark(0, se2.transform_points(pg.poses()[("a", k)], seen[None])[0])
            pg.add_landmark_observation(("a", k), 0, seen, np.eye(2) * 0.05)
        assert pg.optimize().method == "gnc-tls-frozen"
        graphs[step] = pg
    a, b = graphs["lm"].landmarks()[0], graphs["local"].landmarks()[0]
    assert np.hypot(*(a - b)) < 0.05, (a, b)


def test_a_local_escalation_rejects_a_false_closure_without_a_full_solve(survey: tuple) -> None:
    """``bounded.escalation: local``: three closures replaced by false ones 3 m and 3° off
    their true relative poses. One of them ends a cheap solve outside its gate; the GNC
    over the local step's region rejects it, so that escalation needs no full GNC, and the
    mission ends with the closure decisions, and the estimate, of a full GNC after every
    closure. Without it (``escalation: full``) the same escalation costs a full solve."""
    spec, truth = survey
    closures = list(spec.closures)
    for k in (40, 80, 120):
        c = closures[k]
        wrong = se2.compose(se2.between(truth[c.node_a], truth[c.node_b]), np.array([3.0, -1.5, 0.05]))
        closures[k] = ClosureSpec(c.node_a, c.node_b, wrong, c.cov, is_false=True)
    bad = replace(spec, closures=closures)
    every_path: list[dict] = []
    pg_e, ids_e, _ = replay_incrementally(bad, BackendConfig(), every_path)
    rejected = [n for n, i in enumerate(ids_e) if pg_e.lc_weight(i) < 0.5]
    assert {80, 120} <= set(rejected)
    runs, paths = {}, {}
    for escalation in ("full", "local"):
        paths[escalation] = []
        pg, ids, methods = replay_incrementally(bad, bounded("local", growth=0.2, escalation=escalation),
                                                paths[escalation])
        assert [n for n, i in enumerate(ids) if pg.lc_weight(i) < 0.5] == rejected, escalation
        assert methods[-1] == "gnc-tls"
        ate, ate_e = position_rmse(pg.poses(), truth), position_rmse(pg_e.poses(), truth)
        assert abs(ate - ate_e) < 0.01 * ate_e, (escalation, ate, ate_e)
        runs[escalation] = pg
    full, local = runs["full"], runs["local"]
    assert full.escalations == local.escalations >= 1
    assert full.local_escalations == 0 and local.local_escalations >= 1
    assert local.full_solves == full.full_solves - local.local_escalations
    # a closure the region's GNC rejected stays out of the cheap steps after it: along the
    # way, the false closures' end nodes stay as near the every-closure path as with full
    # escalations
    ends = [n for k in (40, 80, 120) for n in (closures[k].node_a, closures[k].node_b)]

    def worst_gap(path: list[dict]) -> float:
        return max(float(np.hypot(*(a[n][:2] - b[n][:2])))
                   for a, b in zip(path, every_path, strict=True) for n in ends if n in a)
    # (0.82 m both here; with the rejected closure left at weight 1 in the frozen graph,
    # 0.94 m)
    assert worst_gap(paths["local"]) < worst_gap(paths["full"]) + 0.05, (worst_gap(paths["local"]), worst_gap(paths["full"]))


def test_a_local_escalation_needs_the_local_step() -> None:
    with pytest.raises(ValueError, match="escalation: local needs step: local"):
        BackendConfig(schedule="bounded", bounded={"step": "lm", "escalation": "local"})


@pytest.mark.parametrize("cfg", [bounded("local"), BackendConfig()], ids=["bounded-local", "every"])
def test_a_solve_reports_the_estimates_it_moved(survey: tuple, cfg: BackendConfig) -> None:
    """``moved`` holds exactly the poses whose bits this solve changed, and the nodes it
    estimated first: laid over the previous solve's poses they give this one's, so a reader
    that keeps only ``moved`` (the server) holds every estimate. Cheap solves move a
    region, not the graph."""
    spec, _ = survey
    results: list = []
    replay_incrementally(spec, cfg, results=results)
    held: dict = {}
    for res in results:
        changed = {k for k, p in res.poses.items() if k not in held or p.tobytes() != held[k].tobytes()}
        assert set(res.moved) == changed
        assert all(res.moved[k] is res.poses[k] for k in res.moved)
        held.update(res.moved)
        assert held.keys() == res.poses.keys()
    cheap = [res for res in results if res.cheap]
    assert (len(cheap) > 10) == (cfg.schedule == "bounded")
    if cheap:
        assert np.median([len(r.moved) / len(r.poses) for r in cheap]) < 0.5

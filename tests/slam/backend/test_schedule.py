"""``server.backend.schedule``: which optimize() calls run a full GNC (docs/backend.md,
"Solve schedule"). The survey is replayed as the server sees it: nodes and odometry in
time order, each closure as soon as both of its nodes exist, optimize() after every
closure, and a final solve at the end."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from cslam_sim.core import se2
from cslam_sim.slam.backend import BackendConfig
from cslam_sim.testing.outliers import (
    ClosureSpec,
    GraphSpec,
    position_rmse,
    replay_incrementally,
    synthetic_multi_vehicle,
)


@pytest.fixture(scope="module")
def survey() -> tuple:
    return synthetic_multi_vehicle(
        np.random.default_rng(3), n_vehicles=3, legs=5, lc_radius_m=40.0, max_closures=60
    )


def with_outlier(spec: GraphSpec, truth: dict) -> tuple[GraphSpec, int]:
    """The survey with one closure, in the middle of the mission, replaced by a false
    one 25 m and 20° off its true relative pose; returns it and its closure number."""
    k = len(spec.closures) // 2
    c = spec.closures[k]
    wrong = se2.compose(se2.between(truth[c.node_a], truth[c.node_b]), np.array([25.0, -15.0, 0.35]))
    closures = list(spec.closures)
    closures[k] = ClosureSpec(c.node_a, c.node_b, wrong, c.cov, is_false=True)
    return GraphSpec(spec.vehicles, spec.nodes, spec.odometry, closures), k


def test_default_schedule_is_every_and_bit_identical_to_plain_optimize(survey: tuple) -> None:
    """The default schedule is ``every``; with it ``optimize(final=True)`` and an explicit
    ``schedule: every`` give exactly the poses and weights of plain ``optimize()`` calls
    (the solve before the schedule existed), call by call."""
    spec, _ = survey
    assert BackendConfig().schedule == "every"
    pg_a, ids_a, methods_a = replay_incrementally(spec, BackendConfig())
    pg_b, ids_b, methods_b = replay_incrementally(spec, BackendConfig(schedule="every", bounded={"growth": 0.01}))
    assert methods_a == methods_b and set(methods_a) == {"gnc-tls"}
    assert pg_a.full_solves == len(methods_a) and pg_a.frozen_solves == 0
    pa, pb = pg_a.poses(), pg_b.poses()
    assert all(np.array_equal(pa[k], pb[k]) for k in pa)
    assert [pg_a.lc_weight(i) for i in ids_a] == [pg_b.lc_weight(i) for i in ids_b]
    # the same graph built at once and solved by one plain call: the every-call replay ends
    # at the same optimum (the path only changes the warm start)
    pg_c, ids_c = spec.build(BackendConfig())
    res = pg_c.optimize()
    assert max(np.hypot(*(pa[k][:2] - res.poses[k][:2])) for k in pa) < 1e-3
    assert [round(pg_a.lc_weight(i)) for i in ids_a] == [round(res.lc_weights[i]) for i in ids_c]


def test_bounded_schedule_runs_logarithmically_many_full_solves(survey: tuple) -> None:
    spec, _ = survey
    cfg = BackendConfig(schedule="bounded", bounded={"growth": 0.2})
    pg, _, methods = replay_incrementally(spec, cfg)
    solves = len(methods)
    assert methods[-1] == "gnc-tls"  # the final solve is a full GNC
    assert pg.full_solves + pg.frozen_solves == solves
    # full solves at factor counts growing by >= 20 %: at most log_1.2(final / first) + 1,
    # plus the final one and the escalations
    first = 1 + len(spec.vehicles) + 4  # priors, a few odometry edges and one closure at least
    bound = int(np.ceil(np.log(pg.factor_count() / first) / np.log(1.2))) + 2 + pg.escalations
    assert pg.full_solves <= bound
    assert pg.full_solves < solves / 2, (pg.full_solves, solves)
    # max_closures: at most one full solve per K closures (plus the final, the first and
    # the escalations)
    k = 10
    pg_k, _, methods_k = replay_incrementally(spec, BackendConfig(schedule="bounded", bounded={"growth": 100.0, "max_closures": k}))
    assert pg_k.full_solves <= len(spec.closures) // k + 2 + pg_k.escalations
    assert pg_k.frozen_solves > 0


@pytest.mark.parametrize("step", ["lm", "isam2", "local"])
def test_bounded_final_estimate_close_to_every_schedule(survey: tuple, step: str) -> None:
    spec, truth = survey
    pg_e, ids_e, _ = replay_incrementally(spec, BackendConfig())
    pg_b, ids_b, methods = replay_incrementally(spec, BackendConfig(schedule="bounded", bounded={"step": step}))
    assert "gnc-tls-frozen" in methods
    pe, pb = pg_e.poses(), pg_b.poses()
    gap = max(np.hypot(*(pe[k][:2] - pb[k][:2])) for k in pe)
    assert gap < 0.05, gap  # metres, on a 400 m survey with 1 m closure noise
    assert [round(pg_e.lc_weight(i)) for i in ids_e] == [round(pg_b.lc_weight(i)) for i in ids_b]
    ate_e, ate_b = position_rmse(pe, truth), position_rmse(pb, truth)
    assert abs(ate_b - ate_e) < 0.01 * ate_e + 1e-3, (ate_e, ate_b)


@pytest.mark.parametrize("step", ["lm", "isam2", "local"])
def test_bounded_schedule_rejects_an_injected_outlier(survey: tuple, step: str) -> None:
    spec, truth = survey
    bad, k = with_outlier(*survey)
    every_path: list[dict] = []
    pg_e, ids_e, _ = replay_incrementally(bad, BackendConfig(), every_path)
    rejected_every = [n for n, i in enumerate(ids_e) if pg_e.lc_weight(i) < 0.5]
    assert k in rejected_every
    ate_every = position_rmse(pg_e.poses(), truth)
    c = bad.closures[k]
    for escalate in (True, False):
        cfg = BackendConfig(schedule="bounded", bounded={"escalate": escalate, "step": step})
        path: list[dict] = []
        pg, ids, methods = replay_incrementally(bad, cfg, path)
        assert methods[-1] == "gnc-tls"
        assert pg.full_solves < len(methods) / 2
        # the same closure decisions as a full GNC after every closure, the outlier among them
        assert [n for n, i in enumerate(ids) if pg.lc_weight(i) < 0.5] == rejected_every, escalate
        assert abs(position_rmse(pg.poses(), truth) - ate_every) < 0.01 * ate_every
        if escalate:
            assert pg.escalations >= 1  # the false closure fails its gate in a cheap solve
            # and from then on no cheap solve lets it pull its end nodes: every estimate on
            # the way stays near the every-closure schedule's at the same step
            gaps = [
                max(float(np.hypot(*(a[n][:2] - b[n][:2]))) for n in (c.node_a, c.node_b))
                for a, b in zip(path, every_path, strict=True)
                if c.node_a in a and c.node_b in a
            ]
            # (the local step leaves the nodes beyond its region where earlier solves put
            # them, which here keeps one end node up to 0.7 m from the every-closure path;
            # the false closure's pull is about 3 m, below)
            assert gaps and max(gaps) < (1.0 if step == "local" else 0.5), gaps
    # the check can fail: plain LM keeps the false closure, whose end nodes it pulls
    # about 3 m further from the truth than the robust solves leave them

    def off(poses: dict) -> float:
        return max(float(np.hypot(*(poses[n][:2] - truth[n][:2]))) for n in (c.node_a, c.node_b))

    pg_lm, _, _ = replay_incrementally(bad, BackendConfig(kind="lm"))
    assert off(pg_lm.poses()) > off(pg.poses()) + 2.0
    assert abs(off(pg.poses()) - off(pg_e.poses())) < 0.05


def test_bounded_needs_gnc() -> None:
    with pytest.raises(ValidationError, match="bounded needs kind: gnc"):
        BackendConfig(kind="isam2", schedule="bounded")

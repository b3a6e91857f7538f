"""Inlier rate at three thresholds (``loop_closures.inlier_rate_at``; docs/metrics.md)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.metrics.loop_closures import THRESHOLDS, inlier_rates_at


def _row(err_xy: float, err_deg: float, accepted: bool = True) -> dict:
    """An accepted closure whose measurement is off the truth by (err_xy m, err_deg)."""
    true_z = np.array([40.0, -12.0, 0.3])
    z = se2.compose(true_z, np.array([err_xy, 0.0, np.deg2rad(err_deg)]))
    return {"accepted": accepted, "dx_m": z[0], "dy_m": z[1], "dyaw_rad": z[2],
            "true_dx_m": true_z[0], "true_dy_m": true_z[1], "true_dyaw_rad": true_z[2]}


def test_rates_at_each_threshold_and_monotone() -> None:
    rows = [_row(1.0, 0.5), _row(6.0, 1.0), _row(15.0, 1.0), _row(15.0, 4.0),
            _row(30.0, 0.0), _row(2.0, 3.0), _row(0.0, 0.0, accepted=False),
            {"accepted": True, "dx_m": None}]  # no measurement: not counted
    rates = inlier_rates_at(rows, resolution_m=5.0)
    assert list(rates) == list(THRESHOLDS)
    # 10 m: 1.0/0.5 and 6/1 -> 2/6; 10 m & 2°: same; 20 m & 5°: + 15/1, 15/4, 2/3 -> 5/6
    assert rates["2cell_2deg"] == pytest.approx(2 / 6)
    assert rates["10m_2deg"] == pytest.approx(2 / 6)
    assert rates["20m_5deg"] == pytest.approx(5 / 6)
    values = list(rates.values())
    assert all(b >= a for a, b in itertools.pairwise(values))
    # a finer map: two cells = 4 m rejects the 6 m near miss
    assert inlier_rates_at(rows, resolution_m=2.0)["2cell_2deg"] == pytest.approx(1 / 6)


def test_no_accepted_closure_gives_none() -> None:
    assert set(inlier_rates_at([_row(1.0, 0.0, accepted=False)], 5.0).values()) == {None}


def test_two_cell_rate_equals_the_run_true_inlier_rule() -> None:
    """The 2-cell rate is the run's ``inlier_rate`` rule: |e_xy| <= 2 cells, |e_yaw| <= 2°."""
    rng = np.random.default_rng(0)
    rows = [_row(float(e), float(a)) for e, a in zip(rng.uniform(0, 20, 200), rng.uniform(-4, 4, 200))]
    flags = []
    for r in rows:
        err = se2.between(np.array([r["true_dx_m"], r["true_dy_m"], r["true_dyaw_rad"]]),
                          np.array([r["dx_m"], r["dy_m"], r["dyaw_rad"]]))
        flags.append(bool(np.hypot(err[0], err[1]) <= 10.0 and abs(err[2]) <= np.deg2rad(2.0)))
    assert inlier_rates_at(rows, 5.0)["2cell_2deg"] == sum(flags) / len(flags)

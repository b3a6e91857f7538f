"""``EstimateLog`` (the rows of estimates.csv as columns) reads as the row dicts it stands
for, and writes the same file."""

from __future__ import annotations

import pickle

import pytest

from cslam_sim.io.tables import write_estimates_csv
from cslam_sim.slam.estimate_log import EstimateLog

ROWS = [
    {"t_s": 200.5, "vehicle": "auv1", "product": "bathy", "index": 0, "x_m": 1.25, "y_m": -3.0, "yaw_rad": 0.1},
    {"t_s": 200.5, "vehicle": "auv2", "product": "bathy", "index": 4, "x_m": 1e-17, "y_m": 2.0, "yaw_rad": -3.1},
    {"t_s": 401.0, "vehicle": "auv1", "product": "bathy", "index": 0, "x_m": 1.5, "y_m": -2.75, "yaw_rad": 0.125},
    {"t_s": 401.0, "vehicle": "auv1", "product": "landmark", "index": 0, "x_m": 7.0, "y_m": 8.0, "yaw_rad": 0.0},
]


def logged(rows: list[dict]) -> EstimateLog:
    log = EstimateLog()
    for r in rows:
        log.append(r["t_s"], (r["vehicle"], r["product"], r["index"]), r["x_m"], r["y_m"], r["yaw_rad"])
    return log


def test_rows_read_back_as_the_dicts_appended() -> None:
    log = logged(ROWS)
    assert len(log) == 4 and list(log) == ROWS and log == ROWS
    assert log[2] == ROWS[2] and log[-1] == ROWS[-1] and log[1:3] == ROWS[1:3]
    assert all(type(r["index"]) is int and type(r["x_m"]) is float for r in log)
    with pytest.raises(IndexError):
        log[4]
    assert pickle.loads(pickle.dumps(log)) == ROWS  # a sweep's worker sends it back
    assert logged(ROWS[:3]) != ROWS


def test_writes_the_file_the_dicts_write(tmp_path) -> None:  # noqa: ANN001
    write_estimates_csv(tmp_path / "dicts.csv", ROWS)
    write_estimates_csv(tmp_path / "log.csv", logged(ROWS))
    assert (tmp_path / "log.csv").read_bytes() == (tmp_path / "dicts.csv").read_bytes()
    assert (tmp_path / "log.csv").read_text().splitlines()[2] == "200.5,auv2,bathy,4,1e-17,2.0,-3.1"

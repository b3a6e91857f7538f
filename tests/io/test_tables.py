"""CSV tables (docs/outputs.md): exact headers, cell formatting, determinism."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from cslam_sim.io.tables import (
    LOOP_CLOSURE_COLUMNS,
    PACKET_COLUMNS,
    TRAJECTORY_COLUMNS,
    format_cell,
    trajectory_columns,
    write_csv,
    write_loop_closures_csv,
    write_packets_csv,
    write_trajectories_csv,
)

EXPECTED_TRAJ = ("vehicle, t_s, x_true_m, y_true_m, yaw_true_rad, x_dr_m, y_dr_m, "
                 "yaw_dr_rad, x_est_m, y_est_m, yaw_est_rad")
EXPECTED_PACKETS = ("t_tx_s, t_rx_s, src, dst, msg_id, frame_idx, kind, bytes, range_m, "
                    "delivered, cause, product, index")
EXPECTED_LC = ("t_s, vehicle_a, submap_a, vehicle_b, submap_b, kind, score, accepted, dx_m, "
               "dy_m, dyaw_rad, true_dx_m, true_dy_m, true_dyaw_rad, true_inlier, gnc_weight")


def _header(path: Path) -> str:
    return path.read_text().splitlines()[0]


@pytest.mark.parametrize("columns, contract", [
    (TRAJECTORY_COLUMNS, EXPECTED_TRAJ),
    (PACKET_COLUMNS, EXPECTED_PACKETS),
    (LOOP_CLOSURE_COLUMNS, EXPECTED_LC),
], ids=["trajectories", "packets", "loop_closures"])
def test_column_lists_match_contract(columns, contract) -> None:
    assert list(columns) == contract.split(", ")


def test_empty_tables_have_exact_headers(tmp_path: Path) -> None:
    write_packets_csv(tmp_path / "packets.csv", [])
    write_loop_closures_csv(tmp_path / "loop_closures.csv", [])
    write_trajectories_csv(tmp_path / "trajectories.csv", [])
    assert _header(tmp_path / "packets.csv") == EXPECTED_PACKETS.replace(", ", ",")
    assert _header(tmp_path / "loop_closures.csv") == EXPECTED_LC.replace(", ", ",")
    assert _header(tmp_path / "trajectories.csv") == EXPECTED_TRAJ.replace(", ", ",")
    assert (tmp_path / "packets.csv").read_text().count("\n") == 1


def test_cell_formatting() -> None:
    assert format_cell(True) == "true" and format_cell(np.bool_(False)) == "false"
    assert format_cell(None) == "" and format_cell(float("nan")) == ""
    assert format_cell(np.float32(0.1)) == repr(float(np.float32(0.1)))
    assert format_cell(0.1 + 0.2) == "0.30000000000000004"
    assert format_cell(np.int64(7)) == "7" and format_cell("ok") == "ok"


def test_trajectories_est_empty_where_no_estimate(tmp_path: Path) -> None:
    t = np.array([0.0, 1.0, 2.0])
    true = np.array([[0, 0, 0.1], [1, 0, 0.1], [2, 0, 0.1]], dtype=float)
    dr = true + 0.5
    est = true.copy()
    est[1] = np.nan
    blocks = [trajectory_columns("auv1", t, true, dr, est), trajectory_columns("auv2", t, true, dr)]
    assert write_trajectories_csv(tmp_path / "traj.csv", blocks) == 6
    rows = list(csv.DictReader((tmp_path / "traj.csv").open()))
    assert rows[0]["vehicle"] == "auv1" and float(rows[0]["x_est_m"]) == 0.0
    assert rows[1]["x_est_m"] == "" and rows[1]["yaw_est_rad"] == ""
    assert all(r["x_est_m"] == "" for r in rows[3:])
    assert float(rows[4]["x_dr_m"]) == 1.5 and float(rows[4]["t_s"]) == 1.0


def test_rows_as_dicts_or_sequences_and_validation(tmp_path: Path) -> None:
    row = dict(t_tx_s=1.5, t_rx_s=None, src="auv1", dst="auv2", msg_id=3, frame_idx=0,
               kind="data", bytes=120, range_m=812.25, delivered=False, cause="loss", product="bathy",
               index=4)
    write_packets_csv(tmp_path / "p.csv", [row, list(row.values())])
    lines = (tmp_path / "p.csv").read_text().splitlines()
    assert lines[1] == "1.5,,auv1,auv2,3,0,data,120,812.25,false,loss,bathy,4" == lines[2]
    with pytest.raises(ValueError, match="cause"):
        write_packets_csv(tmp_path / "p.csv", [{**row, "cause": "gremlins"}])
    with pytest.raises(ValueError, match="unknown columns"):
        write_csv(tmp_path / "x.csv", ["a"], [{"a": 1, "b": 2}])
    with pytest.raises(ValueError, match="expected 1"):
        write_csv(tmp_path / "x.csv", ["a"], [[1, 2]])


def test_same_rows_same_bytes(tmp_path: Path) -> None:
    rows = [{"t_s": 0.1 * i, "vehicle_a": "auv1", "kind": "intra", "accepted": i % 2 == 0,
             "score": np.float64(1 / 3)} for i in range(5)]
    write_loop_closures_csv(tmp_path / "a.csv", rows)
    write_loop_closures_csv(tmp_path / "b.csv", rows)
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()

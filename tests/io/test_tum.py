"""TUM trajectory files (docs/outputs.md): round trip, yaw ↔ quaternion, format errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cslam_sim.io.tum import quaternion_to_yaw, read_tum, write_tum, yaw_to_quaternion


def test_round_trip_is_lossless_and_yaw_survives(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    n = 200
    t = np.arange(n, dtype=float) + 0.25
    x, y = rng.normal(0, 1e3, n), rng.normal(0, 1e3, n)
    yaw = rng.uniform(-np.pi, np.pi, n)
    assert write_tum(tmp_path / "a.tum", t, x, y, yaw) == n
    tr = read_tum(tmp_path / "a.tum")
    assert np.array_equal(tr.t_s, t) and np.array_equal(tr.x, x) and np.array_equal(tr.y, y)
    assert np.all(tr.z == 0.0)
    assert np.allclose(tr.yaw, yaw, atol=1e-12)
    assert np.allclose(np.linalg.norm(tr.quat_xyzw, axis=1), 1.0)


def test_file_layout_is_eight_columns_with_z_rotation(tmp_path: Path) -> None:
    write_tum(tmp_path / "b.tum", [0.0, 1.0], [1.0, 2.0], [3.0, 4.0], [0.0, np.pi / 2],
              z=[5.0, 6.0])
    lines = (tmp_path / "b.tum").read_text().splitlines()
    assert len(lines) == 2
    fields = [float(v) for v in lines[1].split()]
    assert len(fields) == 8
    assert fields[:4] == [1.0, 2.0, 4.0, 6.0]
    qx, qy, qz, qw = fields[4:]
    assert (qx, qy) == (0.0, 0.0)
    assert qz == pytest.approx(np.sqrt(0.5)) and qw == pytest.approx(np.sqrt(0.5))


def test_nan_poses_are_skipped(tmp_path: Path) -> None:
    n = write_tum(tmp_path / "c.tum", [0, 1, 2], [0, np.nan, 2], [0, 1, 2], [0, 0, np.nan])
    assert n == 1
    assert read_tum(tmp_path / "c.tum").t_s.tolist() == [0.0]


def test_bad_rows_name_the_format(tmp_path: Path) -> None:
    p = tmp_path / "bad.tum"
    p.write_text("# comment\n0 1 2 3 0 0 0 1\n1 2 3\n")
    with pytest.raises(ValueError, match="TUM trajectory files must have 8 entries per row"):
        read_tum(p)
    p.write_text("0 1 2 3 0 0 x 1\n")
    with pytest.raises(ValueError, match="not a number"):
        read_tum(p)


def test_quaternion_yaw_helpers_agree_across_the_circle() -> None:
    yaw = np.linspace(-np.pi + 1e-9, np.pi - 1e-9, 101)
    assert np.allclose(quaternion_to_yaw(yaw_to_quaternion(yaw)), yaw)
    assert np.allclose(quaternion_to_yaw(-yaw_to_quaternion(yaw)), yaw)  # q and -q


def test_evo_ape_rmse_equals_position_rmse(tmp_path: Path) -> None:
    """Cross-check with evo itself: evo_ape (translation, no alignment) on our TUM files
    equals ``position_rmse`` with the no-estimate rows left out (docs/outputs.md)."""
    file_interface = pytest.importorskip("evo.tools.file_interface")
    from evo.core import metrics, sync

    from cslam_sim.metrics.trajectory import position_rmse

    rng = np.random.default_rng(3)
    n = 120
    t = np.arange(n, dtype=float)
    true = np.cumsum(rng.normal(0, 1.5, (n, 2)), axis=0)
    est = true + rng.normal(0, 2.0, (n, 2)) + [1.0, -0.5]
    est[:20] = np.nan  # no estimate before the first submap arrived
    yaw = rng.uniform(-np.pi, np.pi, n)
    write_tum(tmp_path / "truth.tum", t, true[:, 0], true[:, 1], yaw)
    write_tum(tmp_path / "est.tum", t, est[:, 0], est[:, 1], yaw)
    ref = file_interface.read_tum_trajectory_file(str(tmp_path / "truth.tum"))
    traj = file_interface.read_tum_trajectory_file(str(tmp_path / "est.tum"))
    ref, traj = sync.associate_trajectories(ref, traj, max_diff=0.01)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, traj))
    evo_rmse = ape.get_statistic(metrics.StatisticsType.rmse)
    assert evo_rmse == pytest.approx(position_rmse(true, est), rel=1e-9)

"""The ``mss_onboard`` product: SSF on each MSS vehicle, a compact scan message over the
modem, and a server that forms the scans again and registers them across vehicles."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cslam_sim.core import se2
from cslam_sim.errors import DecodeError
from cslam_sim.experiments.run.mission import run_scenario
from cslam_sim.experiments.run.outputs import save_run
from cslam_sim.experiments.run.products.mss_onboard import airtime_s
from cslam_sim.mapping.products import PRODUCTS, MessageContext
from cslam_sim.mapping.products.mss_onboard import (
    KIND,
    LEVELS,
    compact_scan,
    level_intensity,
    line_peaks,
)
from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES
from cslam_sim.scenario import load_scenario, read_yaml
from cslam_sim.sensors.base import sensor_products
from cslam_sim.sensors.mss import Mss, MssConfig
from cslam_sim.slam.fourier import FourierParams, register_scans
from cslam_sim.slam.mss_onboard import refine_by_returns, scan_image
from cslam_sim.world.terrain import build_terrain

ROOT = Path(__file__).resolve().parents[2]
BASIN_TWO = ROOT / "scenarios" / "mss_basin_two.yaml"
SETTING_C = {"kind": "mss", "gamma_min_deg": 0, "gamma_max_deg": 360, "step_deg": 4.5, "max_range_m": 30.0,
             "bins": 300}


def _scan(rng: np.random.Generator, n: int = 80, bins: int = 300):
    gamma = se2.wrap_angle(0.3 + 2 * np.pi / n * np.arange(n))
    inten = (rng.random((n, bins)) * 0.3).astype(np.float32)
    inten[np.arange(n), rng.integers(0, bins, n)] = 0.95
    rel = np.column_stack([np.linspace(-0.9, 0.8, n), np.linspace(0.1, -0.1, n), np.linspace(-0.01, 0.02, n)])
    ref = n // 2
    rel = se2.between(rel[ref][None, :], rel)
    return compact_scan("rov1", 5, 123.0, np.array([20.0, 10.0, 0.4]), np.diag([0.1, 0.2, 1e-4]), 800, ref, gamma,
                        inten, 0.1, rel, 3, 0.2), gamma, inten, rel


def test_the_mss_sensor_feeds_mss_onboard_only_with_onboard_ssf() -> None:
    assert sensor_products(MssConfig(**SETTING_C)) == ("mss_scan",)
    assert sensor_products(MssConfig(**SETTING_C, onboard_ssf={})) == (KIND,)
    with pytest.raises(ValueError, match="full circle"):
        MssConfig(**{**SETTING_C, "gamma_max_deg": 180}, onboard_ssf={})


def test_line_peaks_keep_the_strongest_local_maxima_above_the_threshold() -> None:
    x = np.array([0.0, 0.5, 0.1, 0.3, 0.3, 0.1, 0.9, 0.15, 0.19, 0.1, 0.6], dtype=np.float32)
    bins, level = line_peaks(x, 3, 0.2)
    assert bins.tolist() == [1, 6, 10]  # 0.3 (plateau) is the 4th; 0.19 below the threshold
    assert np.allclose(level_intensity(level, 0.2), [0.5, 0.9, 0.6], atol=0.8 / (LEVELS - 1) / 2 + 1e-6)
    assert line_peaks(x, 5, 0.2)[0].tolist() == [1, 4, 6, 10]


def test_a_compact_scan_message_round_trips_and_refuses_bad_bytes() -> None:
    kind = PRODUCTS.get(KIND)
    p, gamma, inten, rel = _scan(np.random.default_rng(2))
    msg = kind.encode(p, MessageContext(None, None, 1))
    m = int(p.counts.sum())
    assert len(msg) == NAV_HEADER_BYTES + 24 + 24 + p.n_lines + 2 * m
    assert m == 3 * p.n_lines  # noisy lines: every line has 3 peaks above 0.2
    got = kind.decode(msg, MessageContext(None, None)).content
    assert (got.index, got.first_line, got.ref_offset, got.n_lines, got.bins) == (5, 800, 40, 80, 300)
    assert np.allclose(got.ref_pose, p.ref_pose, atol=1e-5)
    assert np.allclose(se2.wrap_angle(got.gammas() - gamma), 0.0, atol=1e-4)
    assert np.array_equal(got.counts, p.counts) and np.array_equal(got.peak_bin, p.peak_bin)
    # the lines are placed piecewise linearly through the first, the reference and the last
    placed = got.line_poses()
    assert np.allclose(placed[[0, 40, 79]], rel[[0, 40, 79]], atol=1e-5)
    assert np.max(np.abs(placed - rel)) < 1e-3
    # every strong return survives, at its bin, within half a level
    full = got.intensities()
    strong = np.argmax(inten, axis=1)
    assert np.all(np.abs(full[np.arange(80), strong] - inten[np.arange(80), strong]) <= 0.8 / 15 / 2 + 1e-6)
    for bad in (msg[:-1], msg + b"\x00", msg[:NAV_HEADER_BYTES + 10]):
        with pytest.raises(DecodeError):
            kind.decode(bad, MessageContext(None, None))


def test_compact_scans_of_two_vehicles_register_to_their_true_relative_pose() -> None:
    """Two vehicles at rest 6 m apart with different headings in the basin: their compact
    scans, formed again as the server forms them, register within 0.3 m and 2 degrees."""
    data = read_yaml(BASIN_TWO)
    terrain = build_terrain(data["terrain"], np.random.default_rng(0))
    cfg = MssConfig(**SETTING_C)
    a, b = np.array([20.0, 12.0, 0.2]), np.array([24.5, 16.0, 0.9])
    images = []
    for k, pose in enumerate((a, b)):
        sensor = Mss(cfg, terrain, np.random.default_rng(10 + k))
        lines = sensor.measure_many(np.repeat(pose[None, :], 80, axis=0), np.full(80, 2.0))
        p = compact_scan("v", 0, 0.0, pose, np.eye(3), 0, 40, np.array([ln.gamma_rad for ln in lines]),
                         np.stack([ln.intensity for ln in lines]), lines[0].bin_m, np.zeros((80, 3)), 3, 0.2)
        images.append(scan_image(p))
    (img_a, grid), (img_b, _) = images
    true = se2.between(a, b)
    prior = true + np.array([0.8, -0.6, np.deg2rad(4.0)])  # the estimates are off
    reg = register_scans(img_a, img_b, grid.cell_m, FourierParams(rotation_gate_rad=np.deg2rad(10.0),
                                                                   translation_gate_m=4.5),
                         prior_yaw_rad=float(prior[2]), prior_xy_m=prior[:2])
    err = reg.delta - true
    assert np.hypot(err[0], err[1]) < 0.3 and abs(se2.wrap_angle(err[2])) < np.deg2rad(2.0)


def test_the_returns_icp_pulls_a_registration_off_by_half_a_metre_back_onto_the_walls() -> None:
    rng = np.random.default_rng(4)
    corner = np.vstack([np.column_stack([np.linspace(-15, 15, 120), np.full(120, 9.0)]),
                        np.column_stack([np.full(80, -12.0), np.linspace(-8, 9, 80)]),
                        6.0 + 0.5 * np.column_stack([np.cos(np.linspace(0, 6, 20)), np.sin(np.linspace(0, 6, 20))])])
    true = np.array([2.0, -1.0, np.deg2rad(25.0)])  # the newer scan's reference, seen from the older's
    dst = corner + rng.normal(0, 0.03, corner.shape)
    src = se2.transform_points(se2.inverse(true), corner[::2]) + rng.normal(0, 0.03, corner[::2].shape)
    pose, rms, frac = refine_by_returns(dst, src, true + np.array([0.4, -0.3, np.deg2rad(1.0)]))
    assert np.hypot(*(pose[:2] - true[:2])) < 0.05 and abs(se2.wrap_angle(pose[2] - true[2])) < np.deg2rad(0.2)
    assert rms < 0.06 and frac > 0.9
    assert refine_by_returns(dst[:5], src, true) is None  # too few returns to pair


def test_airtime_counts_each_frame_once_at_its_own_rate() -> None:
    sc = load_scenario(BASIN_TWO)
    modem = sc.comms.modem
    rows = [  # one data frame seen by two receivers, one ACK, one message never sent
        {"src": "rov1", "kind": "data", "msg_id": 0, "frame_idx": 0, "t_tx_s": 10.0, "bytes": 300, "cause": "ok"},
        {"src": "rov1", "kind": "data", "msg_id": 0, "frame_idx": 0, "t_tx_s": 10.0, "bytes": 300, "cause": "loss"},
        {"src": "dock", "kind": "control", "msg_id": 1, "frame_idx": 0, "t_tx_s": 30.0, "bytes": 20, "cause": "ok"},
        {"src": "rov2", "kind": "data", "msg_id": 0, "frame_idx": None, "t_tx_s": 40.0, "bytes": 0,
         "cause": "queue_drop"},
    ]
    want = (modem.preamble_s + 8 * 300 / modem.data_rate_bps
            + modem.control.preamble_s + 8 * 20 / modem.control.data_rate_bps)
    assert airtime_s(rows, modem) == pytest.approx(want)


@pytest.fixture(scope="module")
def two_vehicle_run():
    """The first 240 s of the two-vehicle basin, a compact scan every 60 s."""
    data = read_yaml(BASIN_TWO)
    data["duration_s"] = 240
    for v in data["vehicles"]:
        for s in v["sensors"]:
            s["onboard_ssf"]["send_every_s"] = 60
    return run_scenario(load_scenario(data))


def test_two_vehicles_send_compact_scans_that_the_server_registers_across_vehicles(two_vehicle_run) -> None:
    r = two_vehicle_run
    m = r.metrics["methods"]
    inter = m["inter_vehicle"]
    assert inter["scans_offered"] >= 6 and 1 <= inter["scans_received"] <= inter["scans_offered"]
    by_product = r.metrics["packets"]["message_bytes_mean_by_product"]
    assert set(by_product) == {KIND} and by_product[KIND] < 600  # no scan-line block crossed
    for name in ("dr", "onboard_sent", "ssf"):
        assert m[name]["poses"] == inter["scans_received"]
    assert set(m["onboard"]["per_vehicle"]) == {"rov1", "rov2"}
    # the vehicles' own SSF covers every line they measured (80 lines of 9.98 s a scan)
    for v in ("rov1", "rov2"):
        assert m["onboard"]["per_vehicle"][v]["poses"] >= 80 * 20
    assert 0 < inter["airtime_fraction"] < 0.6
    assert inter["tried"] >= inter["accepted"] >= inter["within_0.3m_2deg"]
    assert r.metrics["timing"]["methods"]["server"]["time_per_scan_cpu_s"] is not None


def test_the_run_folder_holds_the_two_vehicle_figure(two_vehicle_run, tmp_path) -> None:
    save_run(two_vehicle_run, tmp_path, figures=True, replay=False)
    png = tmp_path / "mss" / "two_vehicles.png"
    assert png.exists() and png.stat().st_size > 10_000

"""The side-scan products on the product path: the landmark message, a side-scan mission
end to end (landmarks over the modem into the server's graph, scoring, the run folder's
files), truth never feeding back, and the server's ablation switch."""

from __future__ import annotations

import copy
import csv
import json
from dataclasses import replace

import numpy as np
import pytest

from cslam_sim.errors import ConfigError, DecodeError
from cslam_sim.experiments.run import mission as run_mission
from cslam_sim.experiments.run.outputs import save_run, summary_lines
from cslam_sim.experiments.run.products import sidescan as scoring
from cslam_sim.mapping.products.base import MessageContext
from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES
from cslam_sim.mapping.products.sidescan import ITEM_BYTES, LandmarkSet, decode_landmarks, encode_landmarks
from cslam_sim.mapping.sidescan_io import read_xtf
from cslam_sim.scenario import scenario_from_dict

TINY = {
    "name": "sidescan_tiny",
    "seed": 2,
    "duration_s": 700,
    "terrain": {
        "kind": "mix", "extent_m": [360, 360], "resolution_m": 0.5, "mean_depth_m": 30,
        "seabed_backscatter": 0.001,
        "components": [{"kind": "plane", "slope_deg": 0.5, "direction_deg": 20},
                       {"kind": "ripples", "relief_m": 0, "wavelength_m": 3, "amplitude_m": 0.03}],
        "objects": [{"kind": "random_field", "count": 14, "region_m": [40, 320, 40, 320], "seed": 5},
                    {"kind": "random_field", "count": 8, "length_m": [0.2, 0.6], "height_m": [0.05, 0.2],
                     "min_separation_m": 5, "region_m": [40, 320, 40, 320], "seed": 6}],
    },
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [20, 110], "heading_deg": 0,
                               "leg_length_m": 320, "spacing_m": 140, "legs": 2},
         "speed_mps": 1.5, "altitude_m": 10, "sensors": [{"kind": "sidescan"}], "dr": {"noise_level": 0.02}},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [250, 20], "heading_deg": 90,
                               "leg_length_m": 320, "spacing_m": 140, "legs": 2},
         "speed_mps": 1.5, "altitude_m": 10, "sensors": [{"kind": "sidescan"}], "dr": {"noise_level": 0.02}},
    ],
    "comms": {"channel": {"kind": "ideal"}},
    "server": {"vehicle": "a"},
}
"""Two side-scan AUVs, two crossing 320 m lines each over 14 targets and 8 clutter boulders."""


def _tiny(**server) -> dict:
    data = copy.deepcopy(TINY)
    data["server"].update(server)
    return data


@pytest.fixture(scope="module")
def tiny_run():
    return run_mission.run_scenario(scenario_from_dict(_tiny()))


def _set(n: int, seed: int = 0) -> LandmarkSet:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-300, 300, (n, 2))
    a = rng.uniform(0.1, 2.0, (n, 2))
    rho = rng.uniform(-0.9, 0.9, n)
    cov = np.zeros((n, 2, 2))
    cov[:, 0, 0], cov[:, 1, 1] = a[:, 0] ** 2, a[:, 1] ** 2
    cov[:, 0, 1] = cov[:, 1, 0] = rho * a[:, 0] * a[:, 1]
    desc = np.column_stack([rng.uniform(0.7, 8, n), rng.uniform(0.25, 3, n), rng.uniform(-60, -10, n)])
    return LandmarkSet("a", 3, 7, 123.5, np.array([100.0, 50.0, 0.3]), np.diag([4.0, 4.0, 1e-3]),
                       xy, cov, desc, np.zeros(n), (0.0, 1.0))


def test_landmark_message_round_trip_and_size():
    p = _set(9)
    msg = encode_landmarks(p, MessageContext(None, None, 1))
    assert len(msg) == NAV_HEADER_BYTES + 3 + ITEM_BYTES * 9
    rx = decode_landmarks(msg, MessageContext(None, None))
    assert rx.nav.index == 3 and rx.nav.vehicle_index == 1 and rx.content["pass_id"] == 7
    np.testing.assert_allclose(rx.content["xy"], p.xy, atol=0.0101)  # 2 cm steps
    sig, sig_rx = np.sqrt(p.cov[:, [0, 1], [0, 1]]), np.sqrt(rx.content["cov"][:, [0, 1], [0, 1]])
    np.testing.assert_allclose(sig_rx, sig, rtol=0.016)  # 3 % steps
    rho, rho_rx = p.cov[:, 0, 1] / np.prod(sig, 1), rx.content["cov"][:, 0, 1] / np.prod(sig_rx, 1)
    np.testing.assert_allclose(rho_rx, rho, atol=0.5 / 127 + 1e-9)
    assert np.all(np.abs(rx.content["descriptor"] - p.descriptor) <= [0.02 + 1e-9, 0.01 + 1e-9, 0.15 + 1e-9])
    assert all(np.all(np.linalg.eigvalsh(c) > 0) for c in rx.content["cov"])
    with pytest.raises(DecodeError):
        decode_landmarks(msg[:-1], MessageContext(None, None))
    with pytest.raises(ValueError, match="beyond"):
        encode_landmarks(replace(p, xy=p.xy + 700.0), MessageContext(None, None))


def test_sidescan_mission_end_to_end(tiny_run, tmp_path):
    """Landmarks detected on the vehicles cross to the server, associate across the two
    vehicles, pull the estimate toward the truth, and the run writes every side-scan file."""
    m = tiny_run.metrics
    lm = m["landmarks"]
    assert lm["detections"] > 10 and lm["precision"] >= 0.8 and lm["recall"] >= 0.6
    assert lm["inter_vehicle_associations"] >= 3 and lm["association_precision"] >= 0.8
    assert lm["constraints"] >= 3
    assert m["ate_m"] < 0.9 * m["dr_ate_m"]  # 1.72 vs 2.25 m when written
    assert [c[0] for c in lm["pr_curve"]] == sorted(c[0] for c in lm["pr_curve"])
    save_run(tiny_run, tmp_path, figures=True)
    with (tmp_path / "landmarks.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == scoring.LANDMARK_COLUMNS and len(rows) == lm["detections"]
    assert sum(r["object_id"] != "" for r in rows) == lm["true_positives"]
    assert sum(r["associated_to"] != "" for r in rows) >= lm["inter_vehicle_associations"]
    for name in ("a", "b"):
        xtf = read_xtf(tmp_path / "sidescan" / f"{name}.xtf")
        waterfalls = [p["waterfall"] for p in tiny_run.products["waterfall"]["passes"] if p["vehicle"] == name]
        assert xtf.waterfall.port.shape[0] == sum(len(w) for w in waterfalls)
        np.testing.assert_array_equal(xtf.waterfall.starboard, np.concatenate([w.starboard for w in waterfalls]))
        assert list((tmp_path / "sidescan").glob(f"{name}_pass*.png"))
    for name in ("mosaic.tif", "mosaic.png"):
        assert (tmp_path / "sidescan" / name).stat().st_size > 1000
    assert (tmp_path / "landmarks_pr.png").exists()
    assert any(line.startswith("landmarks") for line in summary_lines(tiny_run))  # no submap scores to print
    listed = json.loads((tmp_path / "run.json").read_text())["files"]
    assert "landmarks.csv" in listed and "sidescan/mosaic.tif" in listed


def test_scrambled_scoring_truth_leaves_every_landmark_estimate_unchanged(tiny_run, monkeypatch):
    """Only scoring reads the objects: a run whose scoring sees them moved far away has
    the same landmarks, estimates and trajectories; only the labels change."""
    true = scoring.scoring_objects

    def scrambled(mission):  # noqa: ANN001, ANN202
        return tuple(replace(o, x_m=o.x_m + 97.0, y_m=360.0 - o.y_m) for o in true(mission))

    monkeypatch.setattr(scoring, "scoring_objects", scrambled)
    other = run_mission.run_scenario(scenario_from_dict(_tiny()))
    a, b = tiny_run.products["landmarks"]["rows"], other.products["landmarks"]["rows"]
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert (ra["x_est_m"], ra["y_est_m"], ra["size_m"], ra["associated_to"]) == (
            rb["x_est_m"], rb["y_est_m"], rb["size_m"], rb["associated_to"])
    np.testing.assert_array_equal(tiny_run.trajectories["b"].est, other.trajectories["b"].est)
    assert other.metrics["landmarks"]["true_positives"] < tiny_run.metrics["landmarks"]["true_positives"]


def test_discarding_landmarks_on_receipt_keeps_the_traffic_and_loses_the_gain(tiny_run):
    off = run_mission.run_scenario(scenario_from_dict(_tiny(discard_products=["landmarks"])))
    assert off.metrics["packets"]["bytes_delivered"] == tiny_run.metrics["packets"]["bytes_delivered"]
    assert off.metrics["packets"]["discarded_by_product"]["landmarks"] > 0
    assert off.metrics["landmarks"]["constraints"] == 0
    assert off.metrics["ate_m"] == pytest.approx(off.metrics["dr_ate_m"], rel=1e-6)
    assert tiny_run.metrics["ate_m"] < off.metrics["ate_m"]
    with pytest.raises(ConfigError, match="server.discard_products"):
        scenario_from_dict(_tiny(discard_products=["sonar"]))


class _View:
    """The narrow server view a landmark ingest works through, over a plain dict graph."""

    mission, codec_label, t_s = "m", "ido", 0.0

    def __init__(self) -> None:
        self.anchors, self.marks, self.obs, self.rows, self._state, self.optimised = {}, [], [], [], {}, 0

    def add_anchor(self, vehicle, product, index, nav):  # noqa: ANN001, ANN201
        key = (vehicle, product, index)
        if key in self.anchors:
            return None
        self.anchors[key] = np.asarray(nav.anchor_dr, dtype=float)
        return len(self.anchors)

    def estimate(self, vehicle, product, index):  # noqa: ANN001, ANN201
        return self.anchors[(vehicle, product, index)]

    def node(self, vehicle, index):  # noqa: ANN001, ANN201
        return (vehicle, index)

    def add_landmark(self, xy):  # noqa: ANN001, ANN201
        self.marks.append(np.asarray(xy, dtype=float))
        return len(self.marks) - 1

    def landmark(self, i):  # noqa: ANN001, ANN201
        return self.marks[i]

    def add_landmark_observation(self, node, lm, xy, cov, known_inlier=False):  # noqa: ANN001, ANN201
        self.obs.append((node, lm, known_inlier))
        return len(self.obs) - 1

    def optimize(self) -> None:
        self.optimised += 1

    def put_product(self, sm) -> None:  # noqa: ANN001
        self.rows.append(sm)

    def state(self, product):  # noqa: ANN001, ANN201
        return self._state.setdefault(product, {})


def _received(index: int, pass_id: int, xy: list, desc: list, anchor=(100.0, 100.0, 0.0)):  # noqa: ANN001, ANN202
    n = len(xy)
    p = LandmarkSet("a", index, pass_id, float(index), np.array(anchor), np.diag([1.0, 1.0, 1e-4]),
                    np.array(xy, dtype=float), np.tile(np.diag([0.04, 0.04]), (n, 1, 1)),
                    np.array(desc, dtype=float), np.zeros(n), (0.0, 1.0))
    return decode_landmarks(encode_landmarks(p, MessageContext(None, None)), MessageContext(None, None))


def test_the_server_never_merges_within_a_pass_nor_unlike_descriptors():
    from cslam_sim.mapping.products.sidescan import ingest_landmarks

    view = _View()
    box = [3.0, 1.0, -20.0]
    # two detections 0.5 m apart on one pass: two landmarks, nothing associated
    ingest_landmarks(_received(0, 4, [[10.0, 30.0], [10.5, 30.0]], [box, box]), "a", view)
    assert len(view.marks) == 2 and all(inlier for _, _, inlier in view.obs) and view.optimised == 0
    # the same spot on another pass, unlike in size and height: a third landmark
    ingest_landmarks(_received(1, 5, [[10.2, 30.0]], [[0.8, 0.3, -35.0]]), "a", view)
    assert len(view.marks) == 3 and view.optimised == 0
    # alike, on a third pass: one robust observation of each landmark within the gate (GNC decides)
    ingest_landmarks(_received(2, 6, [[10.25, 30.0]], [box]), "a", view)
    robust = [(node, lm) for node, lm, inlier in view.obs if not inlier]
    assert sorted(lm for _, lm in robust) == [0, 1] and view.optimised == 1
    link = view.state("landmarks")["links"][("a", 2, 0)]
    assert link.ambiguous and sorted(link.merged_with) == [("a", 0, 0), ("a", 0, 1)]
    # far away (beyond the gate): new
    ingest_landmarks(_received(3, 7, [[60.0, 30.0]], [box]), "a", view)
    assert len(view.marks) == 4

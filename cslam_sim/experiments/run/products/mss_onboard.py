"""Scoring of the compact MSS scans (``mss_onboard``; docs/mss.md, "Two vehicles").

Per vehicle, at the reference line of every compact scan the server received: the error
of DR, of the vehicle's on-board SSF estimate as it was sent, and of the server's final
estimate (``methods.dr``, ``methods.onboard_sent``, ``methods.ssf``: mean and standard
deviation over those poses, per vehicle); and over all of a vehicle's scan-lines, its
own on-board SSF at the end of the mission against DR (``methods.onboard``). The
registrations across vehicles: tried, accepted, and accepted within 0.3 m and 2° of the
truth. The channel's airtime: the time on air of every distinct frame (data and control)
over the mission. Compute: the vehicles' on-board seconds per scan and the server's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cslam_sim.comms.modem import frame_airtime_s
from cslam_sim.core import se2
from cslam_sim.experiments.run.products.base import (
    PRODUCT_RUNS,
    ProductRun,
    ProductScore,
    ScoringInput,
    sensor_feeding,
)
from cslam_sim.mapping.products.mss_onboard import KIND
from cslam_sim.sensors.mss import scan_time_s
from cslam_sim.slam.mss_onboard import SUMMARY

INTER_OK_M = 0.3
"""An inter-vehicle registration is right within this distance of the truth (m) ..."""
INTER_OK_DEG = 2.0
"""... and this rotation (deg)."""
NOT_ON_AIR = ("queue_drop", "map_loss", "pending")
"""Rows of ``packets.csv`` that never occupied the channel."""


def _stats(e: np.ndarray) -> dict:
    return {"mean_error_m": float(np.mean(e)) if len(e) else None,
            "error_std_m": float(np.std(e)) if len(e) else None, "poses": len(e)}


def _err(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.asarray(a)[:, :2] - np.asarray(b)[:, :2], axis=1)


def airtime_s(rows: list[dict], modem) -> float:
    """Seconds the channel carried a frame: every distinct frame on air, once (a broadcast
    has one row per receiver), data and control frames at their own rates."""
    seen: dict[tuple, float] = {}
    ctrl = modem.control
    for r in rows:
        if r.get("cause") in NOT_ON_AIR or r.get("frame_idx") in (None, ""):
            continue
        cfg = ctrl if r.get("kind") == "control" else modem
        # a row's bytes are the whole frame on air, its header included
        seen.setdefault((r["src"], r["kind"], r["msg_id"], r["frame_idx"], r["t_tx_s"]),
                        frame_airtime_s(int(r["bytes"]) - cfg.header_bytes, cfg))
    return float(sum(seen.values()))


def score_onboard(si: ScoringInput) -> ProductScore:
    scenario, mission = si.scenario, si.mission
    server = si.pipeline.servers[scenario.server_vehicle]
    state = server.state(KIND)
    final = server.product_estimates()
    keys = [k for k in server.anchors if k[1] == KIND]
    # the vehicles' on-board summaries are no product: they stay in the sensing's truth
    summaries = {key[0]: t.extra for key, t in mission.sensing_truth.of_product(SUMMARY)}
    vehicles = sorted(summaries)
    per: dict[str, dict] = {m: {} for m in ("dr", "onboard_sent", "ssf", "onboard")}
    figure: dict = {"vehicles": {}, "links": []}
    pooled: dict[str, list] = {m: [] for m in per}
    for v in vehicles:
        mine = sorted((k for k in keys if k[0] == v), key=lambda k: k[2])
        true = np.array([mission.truth[k].anchor_true for k in mine]).reshape(-1, 3)
        dr = np.array([mission.truth[k].extra["ref_dr"] for k in mine]).reshape(-1, 3)
        sent = np.array([server.anchors[k].anchor_dr for k in mine]).reshape(-1, 3)
        est = np.array([final[k] for k in mine]).reshape(-1, 3)
        summary = summaries[v]
        held = state.get("scans", {})
        pts = [se2.transform_points(est[j], held[k[0], k[2]].returns) for j, k in enumerate(mine)
               if (k[0], k[2]) in held]
        figure["vehicles"][v] = {"true": true, "dr": dr, "est": est, "line_true": summary["line_true"],
                                 "line_dr": summary["line_dr"],
                                 "returns": np.vstack(pts) if pts else np.zeros((0, 2))}
        for name, e in (("dr", _err(dr, true)), ("onboard_sent", _err(sent, true)), ("ssf", _err(est, true)),
                        ("onboard", _err(summary["line_est"], summary["line_true"]))):
            per[name][v] = _stats(e)
            pooled[name].append(e)
        per["onboard"][v]["dr_mean_error_m"] = float(np.mean(_err(summary["line_dr"], summary["line_true"])))
    methods: dict = {}
    for name, by_vehicle in per.items():
        e = np.concatenate(pooled[name]) if pooled[name] else np.zeros(0)
        methods[name] = {**_stats(e), "per_vehicle": by_vehicle}
    pairs = state.get("pairs", [])
    ok = 0
    for p in pairs:
        if not p.accepted:
            continue
        t = se2.between(mission.truth[(p.vehicle_a, KIND, p.index_a)].anchor_true,
                        mission.truth[(p.vehicle_b, KIND, p.index_b)].anchor_true)
        d = p.delta - t
        good = bool(np.hypot(d[0], d[1]) <= INTER_OK_M and abs(float(se2.wrap_angle(d[2]))) <= np.deg2rad(INTER_OK_DEG))
        ok += int(good)
        a, b = final[(p.vehicle_a, KIND, p.index_a)], final[(p.vehicle_b, KIND, p.index_b)]
        figure["links"].append([float(a[0]), float(a[1]), float(b[0]), float(b[1]), good])
    sensor = sensor_feeding(scenario, KIND)
    scan_s = scan_time_s(sensor)
    end = float(mission.end_time_s)
    ideal = scenario.comms.channel.kind == "ideal"
    air = 0.0 if ideal else airtime_s(si.pipeline.packet_rows(), scenario.comms.modem)
    offered = sum(int(summaries[v]["sent"]) for v in vehicles)
    inter = {"tried": len(pairs), "accepted": sum(1 for p in pairs if p.accepted), "within_0.3m_2deg": ok,
             "scans_offered": offered, "scans_received": len(keys),
             "airtime_s": air, "airtime_fraction": air / end if end > 0 else None}
    timing: dict = {}
    for v in vehicles:
        s = summaries[v]
        n = s["line_true"].shape[0] / max(int(s["lines_per_scan"]), 1)
        timing[f"onboard/{v}"] = {"time_per_scan_wall_s": s["wall_s"] / n if n else None,
                                  "time_per_scan_cpu_s": s["cpu_s"] / n if n else None,
                                  "wall_s": s["wall_s"], "cpu_s": s["cpu_s"]}
    timing["server"] = {"time_per_scan_wall_s": state.get("wall_s", 0.0) / len(keys) if keys else None,
                        "time_per_scan_cpu_s": state.get("cpu_s", 0.0) / len(keys) if keys else None,
                        "wall_s": state.get("wall_s", 0.0), "cpu_s": state.get("cpu_s", 0.0)}
    metrics = {"methods": {**methods, "inter_vehicle": inter, "scan_time_s": scan_s},
               "timing": {"methods": timing}}
    figure["walls"] = [np.asarray(w.vertices_m, dtype=float) for w in (getattr(scenario.terrain, "walls", None) or [])]
    return ProductScore(metrics, figure)


def write_onboard(result, data: dict, out: Path, figures: bool) -> list[Path]:
    """With ``figures``: ``mss/two_vehicles.png``."""
    if not figures:
        return []
    from cslam_sim.plots.mss import save_two_vehicle_figure

    return [save_two_vehicle_figure(out, data)]


PRODUCT_RUNS.register(KIND)(ProductRun(name=KIND, score=score_onboard, write=write_onboard))

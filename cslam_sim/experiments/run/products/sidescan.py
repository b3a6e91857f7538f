"""Scoring and run-folder files of the side-scan products (docs/sidescan.md, "Scoring"):
``landmarks`` (detections against the true objects, their association, the bytes they
cost) and ``waterfall`` (per-pass PNGs, one XTF per vehicle, the ground-range mosaic).

A detection is **true** when its true position (its body-frame position placed with the
vehicle's true pose at its ping: the truth table's copy) lies within ``TRUE_RADIUS_M`` of
a target's footprint, one per target per pass (extra ones are false); a detection on
clutter or on nothing is false. A target is an object at least ``TARGET_MIN_HEIGHT_M``
high; smaller ones are clutter. **Recall** counts, for each straight pass, the targets it
passed abeam at a ground range between the vehicle's altitude (the nadir gap) and the
sonar's reach. Association is scored on what the server received: a merge (a received
landmark observing a landmark another detection made) is true when both detections are
true on the same target; its recall counts the received true detections of a target
after its first.
"""

from __future__ import annotations

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np

from cslam_sim.core import se2
from cslam_sim.experiments.run.products.base import (
    PRODUCT_RUNS,
    ProductRun,
    ProductScore,
    ScoringInput,
)
from cslam_sim.experiments.run.result import RunResult, VehicleTrajectory
from cslam_sim.mapping.landmarks import DetectorConfig, detect_landmarks_at
from cslam_sim.mapping.products.sidescan import MARGIN_PINGS, Link, PassWaterfall, detector_config
from cslam_sim.mapping.waterfall import Waterfall
from cslam_sim.metrics.landmarks import footprint_distance
from cslam_sim.slam.trajectory import anchor_corrections

TRUE_RADIUS_M = 2.0
"""A detection is true within this distance of a target's footprint (m)."""
TARGET_MIN_HEIGHT_M = 0.25
"""Objects at least this high are targets (the scene's targets are 0.3-2 m high, its
clutter at most 0.2 m); lower ones are clutter."""
PR_SCALES = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0)
"""The precision-recall curve: the detector's Canny thresholds (low and high) times these."""
LANDMARK_COLUMNS = ("t_s", "vehicle", "landmark_id", "pass", "x_est_m", "y_est_m", "sigma_m", "size_m",
                    "height_m", "intensity_db", "x_true_m", "y_true_m", "object_id", "associated_to")


def scoring_objects(mission) -> tuple:  # noqa: ANN001 - a Mission
    """The true objects scoring compares against (the scene's; nothing else reads them)."""
    scene = getattr(mission.terrain, "scene", None)
    return tuple(scene.objects) if scene is not None else ()


def _targets(objects: tuple) -> list:
    return [o for o in objects if o.base_depth_m - o.top_depth_m >= TARGET_MIN_HEIGHT_M]


def _label(xy_true: np.ndarray, objects: tuple) -> list[int | None]:
    """The target each true position lies on (within ``TRUE_RADIUS_M``), else ``None``."""
    targets = _targets(objects)
    if not len(xy_true) or not targets:
        return [None] * len(xy_true)
    d = footprint_distance(targets, xy_true)
    k = np.argmin(d, axis=1)
    return [int(targets[j].index) if d[i, j] <= TRUE_RADIUS_M else None for i, j in enumerate(k)]


def corrections(tr: VehicleTrajectory) -> np.ndarray:
    """(P, 3) the estimate's SE(2) correction ``est ⊕ DR⁻¹`` at each DR step (yaw unwrapped)."""
    c = anchor_corrections(tr.dr, tr.est if tr.est is not None else tr.dr)
    c[:, 2] = np.unwrap(c[:, 2])
    return c


def place(poses_dr: np.ndarray, t_s: np.ndarray, tr: VehicleTrajectory, corr: np.ndarray) -> np.ndarray:
    """DR poses at times ``t_s`` moved by the estimate's correction there (interpolated)."""
    c = np.column_stack([np.interp(t_s, tr.t_s, corr[:, j]) for j in range(3)])
    return se2.compose(c, np.asarray(poses_dr, dtype=float).reshape(-1, 3))


def _visible(waterfalls: list[PassWaterfall], truth, targets: list, range_m: float) -> set[tuple]:  # noqa: ANN001
    """``(vehicle, pass, object)`` of every target a straight pass saw abeam within its
    swath and outside its nadir gap."""
    out: set[tuple] = set()
    if not targets:
        return out
    c = np.array([[o.x_m, o.y_m] for o in targets])
    for p in waterfalls:
        if p.pass_id < 0:
            continue
        poses = truth[(p.vehicle, "waterfall", p.index)].extra["poses_true"]
        alt = np.asarray(p.waterfall.altitude_m, dtype=float)
        a = float(np.nanmedian(alt)) if np.isfinite(alt).any() else 0.0
        reach = np.sqrt(max(range_m ** 2 - a ** 2, 0.0))
        step = float(np.median(np.hypot(*np.diff(poses[:, :2], axis=0).T))) if len(poses) > 1 else 0.15
        fwd = np.column_stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])])
        d = c[None, :, :] - poses[:, None, :2]
        along = np.einsum("pk,pok->po", fwd, d)
        across = np.abs(fwd[:, None, 0] * d[..., 1] - fwd[:, None, 1] * d[..., 0])
        abeam = (np.abs(along) <= max(step, 0.05)) & (across >= a) & (across <= reach)
        inner = np.zeros(len(poses), dtype=bool)
        inner[MARGIN_PINGS // 4:len(poses) - MARGIN_PINGS // 4] = True
        for j in np.flatnonzero((abeam & inner[:, None]).any(axis=0)):
            out.add((p.vehicle, p.pass_id, int(targets[j].index)))
    return out


def _one_per_pass(rows: list[dict]) -> None:
    """Keep one true detection per target per pass (the first); the others become false."""
    seen: set[tuple] = set()
    for r in sorted(rows, key=lambda r: (r["t_s"], r["landmark_id"])):
        if r["object_id"] is None:
            continue
        key = (r["vehicle"], r["pass"], r["object_id"])
        if key in seen:
            r["object_id"] = None
            r["duplicate"] = True
        seen.add(key)


def _pr(rows: list[dict], visible: set[tuple]) -> tuple[float, float, int]:
    true = [r for r in rows if r["object_id"] is not None]
    found = {(r["vehicle"], r["pass"], r["object_id"]) for r in true} & visible
    precision = len(true) / len(rows) if rows else 1.0
    recall = len(found) / len(visible) if visible else 1.0
    return float(precision), float(recall), len(found)


def _landmark_bytes(si: ScoringInput) -> tuple[int, int]:
    """Bytes on air of the landmark messages, once per distinct frame, and the messages."""
    frames: dict[tuple, int] = {}
    messages: set = set()
    for row in si.pipeline.packet_rows():
        if row.get("product") != "landmarks" or row.get("kind") != "data" or row.get("frame_idx") in (None, ""):
            continue  # (a message that never became a frame has no bytes on air)
        frames.setdefault((row["src"], row["msg_id"], row["frame_idx"]), int(row["bytes"]))
        messages.add((row["src"], row["msg_id"]))
    return sum(frames.values()), len(messages)


def _pr_curve(waterfalls: list[PassWaterfall], truth, objects: tuple, visible: set[tuple],  # noqa: ANN001
              cfgs: dict[str, DetectorConfig]) -> list[list[float]]:
    """``[[canny_high, precision, recall], ...]`` over ``PR_SCALES`` of the shipped
    thresholds, on every straight pass's waterfall (navigation: DR; truth: the true poses),
    each with its vehicle's detector (``cfgs``)."""
    shipped = DetectorConfig()
    pairs = [(shipped.canny_low * s, shipped.canny_high * s) for s in PR_SCALES]
    rows: list[list[dict]] = [[] for _ in pairs]
    n = 0
    for p in waterfalls:
        if p.pass_id < 0:
            continue
        true_wf = replace(p.waterfall, poses=truth[(p.vehicle, "waterfall", p.index)].extra["poses_true"])
        for k, found in enumerate(detect_landmarks_at(p.waterfall, pairs, cfgs[p.vehicle], vehicle=p.vehicle,
                                                      pass_id=p.pass_id)):
            xy_true = np.array([se2.transform_points(true_wf.pose_at(lm.ping), lm.body_xy[None, :])[0]
                                for lm in found]).reshape(-1, 2)
            for lm, label in zip(found, _label(xy_true, objects)):
                rows[k].append({"t_s": lm.t_s, "landmark_id": n, "vehicle": p.vehicle, "pass": p.pass_id,
                                "object_id": label})
                n += 1
    curve = []
    for (low, high), r in zip(pairs, rows):
        _one_per_pass(r)
        precision, recall, _ = _pr(r, visible)
        curve.append([float(high), precision, recall])
    return curve


def score_landmarks(si: ScoringInput) -> ProductScore:
    """``metrics.json`` ``landmarks`` and the rows of ``landmarks.csv``."""
    mission, scenario = si.mission, si.scenario
    server = si.pipeline.servers.get(scenario.server_vehicle)
    objects = scoring_objects(mission)
    targets = _targets(objects)
    sets = mission.products_of("landmarks")
    waterfalls = mission.products_of("waterfall")
    est = server.product_estimates() if server is not None else {}
    links: dict = server.state("landmarks").get("links", {}) if server is not None else {}
    corr = {n: corrections(tr) for n, tr in si.trajectories.items()}
    rows: list[dict] = []
    ids: dict[tuple, int] = {}
    for p in sets:
        key = (p.vehicle, "landmarks", p.index)
        truth = mission.truth[key]
        anchor = est.get(key)
        if anchor is None:
            anchor = place(p.anchor_dr[None, :], np.array([p.t_anchor_s]), si.trajectories[p.vehicle],
                           corr[p.vehicle])[0]
        xy_est = se2.transform_points(anchor, p.xy)
        labels = _label(truth.extra["xy_true"], objects)
        for k in range(len(p.xy)):
            ids[(p.vehicle, p.index, k)] = len(rows)
            rot = se2.rot2(float(anchor[2]))
            cov = rot @ p.cov[k] @ rot.T
            rows.append({"t_s": float(p.t_s[k]), "vehicle": p.vehicle, "landmark_id": len(rows),
                         "pass": int(p.pass_id), "x_est_m": float(xy_est[k, 0]), "y_est_m": float(xy_est[k, 1]),
                         "sigma_m": float(np.sqrt(np.linalg.eigvalsh(cov)[-1])),
                         "size_m": float(p.descriptor[k, 0]), "height_m": float(p.descriptor[k, 1]),
                         "intensity_db": float(p.descriptor[k, 2]),
                         "x_true_m": float(truth.extra["xy_true"][k, 0]),
                         "y_true_m": float(truth.extra["xy_true"][k, 1]),
                         "object_id": labels[k], "associated_to": None, "_key": (p.vehicle, p.index, k)})
    _one_per_pass(rows)
    range_m = _sensor_range(scenario)
    visible = _visible(waterfalls, mission.truth, targets, range_m)
    precision, recall, found = _pr(rows, visible)
    # the association, on what the server received
    merges = []
    weights = server.graph.obs_weight if server is not None else (lambda _: None)
    accepted = 0
    for key, link in links.items():
        link: Link
        r = rows[ids[key]] if key in ids else None
        kept = [(w := weights(obs)) is None or w >= 0.5 for obs in link.observations]
        accepted += sum(kept)
        for first, ok in zip(link.merged_with, kept):
            if r is not None and first in ids:
                merges.append((r, rows[ids[first]], ok))
        if r is not None and link.merged_with:
            best = next((rows[ids[f]] for f, ok in zip(link.merged_with, kept) if ok and f in ids), None)
            r["associated_to"] = best["landmark_id"] if best is not None else None
    received = [r for r in rows if r["_key"] in links]
    true_merges = [m for m in merges if m[0]["object_id"] is not None and m[0]["object_id"] == m[1]["object_id"]]
    firsts: set = set()
    wanted = 0
    for r in sorted(received, key=lambda r: r["t_s"]):
        if r["object_id"] is None:
            continue
        if r["object_id"] in firsts:
            wanted += 1
        firsts.add(r["object_id"])
    merged_true = {id(m[0]) for m in true_merges}
    bytes_on_air, messages = _landmark_bytes(si)
    km = sum(_track_km(si.trajectories[v]) for v in _sidescan_vehicles(scenario))
    detections = len(rows)
    cfgs = {vc.name: detector_config(c) for vc in scenario.vehicles for c in vc.sensors if c.kind == "sidescan"}
    metrics = {
        "objects": len(targets),
        "clutter": len(objects) - len(targets),
        "detections": detections,
        "true_positives": sum(1 for r in rows if r["object_id"] is not None),
        "precision": precision,
        "recall": recall,
        "visible": len(visible),
        "found": found,
        "received": len(received),
        "associations": len(merges),
        "inter_vehicle_associations": sum(1 for a, b, _ in merges if a["vehicle"] != b["vehicle"]),
        "association_precision": len(true_merges) / len(merges) if merges else None,
        "association_recall": len(merged_true) / wanted if wanted else None,
        "constraints": accepted,
        "messages": messages,
        "bytes_on_air": bytes_on_air,
        "bytes_per_km": bytes_on_air / km if km > 0 else None,
        "bytes_per_landmark": bytes_on_air / len(received) if received else None,
        "bytes_per_constraint": bytes_on_air / accepted if accepted else None,
        "pr_curve": _pr_curve(waterfalls, mission.truth, objects, visible, cfgs),
    }
    for r in rows:
        r.pop("_key")
        r.pop("duplicate", None)
    return ProductScore({"landmarks": metrics}, {"rows": rows, "targets": [(o.x_m, o.y_m) for o in targets]})


def _sensor_range(scenario) -> float:  # noqa: ANN001
    for vc in scenario.vehicles:
        for cfg in vc.sensors:
            if cfg.kind == "sidescan":
                return float(cfg.range_m)
    return 75.0


def _sidescan_vehicles(scenario) -> list[str]:  # noqa: ANN001
    return [vc.name for vc in scenario.vehicles if any(c.kind == "sidescan" for c in vc.sensors)]


def _track_km(tr: VehicleTrajectory) -> float:
    return float(np.sum(np.hypot(*np.diff(tr.true[:, :2], axis=0).T))) / 1000.0


def write_landmarks(result: RunResult, data: dict, out: Path, figures: bool) -> list[Path]:
    """``landmarks.csv``; with ``figures``, ``landmarks_pr.png``."""
    path = out / "landmarks.csv"
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(LANDMARK_COLUMNS))
        w.writeheader()
        for r in data["rows"]:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in LANDMARK_COLUMNS})
    written = [path]
    if figures:
        from cslam_sim.plots.sidescan import save_pr_figure

        lm = result.metrics.get("landmarks", {})
        written.append(save_pr_figure(out / "landmarks_pr.png", lm.get("pr_curve", []),
                                      (lm.get("precision"), lm.get("recall"))))
    return written


# -- waterfalls ------------------------------------------------------------------------------
def score_waterfalls(si: ScoringInput) -> ProductScore:
    """No metrics; the waterfalls placed with the final estimate (for the mosaic), with the
    vehicle's depth at each ping, and the sensor's slant correction."""
    placed = []
    corr: dict[str, np.ndarray] = {}
    for p in si.mission.products_of("waterfall"):
        tr = si.trajectories[p.vehicle]
        wf = p.waterfall
        if p.vehicle not in corr:  # once per vehicle, not once per pass
            corr[p.vehicle] = corrections(tr)
        poses = place(wf.poses, wf.t_s, tr, corr[p.vehicle])
        depth = np.interp(wf.t_s, tr.t_s, tr.depth_m)
        placed.append({"vehicle": p.vehicle, "pass_id": p.pass_id, "waterfall": wf, "est_poses": poses,
                       "depth_m": depth})
    corr = "flat"
    for vc in si.scenario.vehicles:
        for cfg in vc.sensors:
            if cfg.kind == "sidescan" and getattr(cfg, "slant_correction", "flat") == "bathymetry":
                corr = "bathymetry"
    return ProductScore({}, {"passes": placed, "slant_correction": corr})


def write_waterfalls(result: RunResult, data: dict, out: Path, figures: bool) -> list[Path]:
    """``sidescan/<vehicle>_pass<NNN>.png`` per straight pass, ``sidescan/<vehicle>.xtf``,
    ``sidescan/mosaic.tif`` and, with ``figures``, ``sidescan/mosaic.png`` with the
    landmarks marked true and false."""
    from cslam_sim.mapping.sidescan_io import (
        build_mosaic,
        write_mosaic_geotiff,
        write_waterfall_png,
        write_xtf,
    )

    folder = out / "sidescan"
    folder.mkdir(exist_ok=True)
    written: list[Path] = []
    by_vehicle: dict[str, list[dict]] = {}
    for p in data["passes"]:
        by_vehicle.setdefault(p["vehicle"], []).append(p)
        if p["pass_id"] >= 0:
            path = folder / f"{p['vehicle']}_pass{p['pass_id']:03d}.png"
            write_waterfall_png(path, p["waterfall"])
            written.append(path)
    for vehicle, passes in by_vehicle.items():
        whole = _concat([p["waterfall"] for p in passes])
        path = folder / f"{vehicle}.xtf"
        write_xtf(path, whole, vehicle_depth_m=np.concatenate([p["depth_m"] for p in passes]))
        written.append(path)
    if not data["passes"]:
        return written
    depth_fn, correction = None, data["slant_correction"]
    if correction == "bathymetry":
        dem = (result.products.get("bathy") or {}).get("dems", {}).get("est")
        if dem is None:
            correction = "flat"  # no bathymetric map in this run: the flat bed it is (docs/sidescan.md)
        else:
            depth_fn = dem.sample
    placed = [replace(p["waterfall"], poses=p["est_poses"]) for p in data["passes"]]
    mosaic = build_mosaic(placed, 0.25, correction, depth_fn,
                          [p["depth_m"] for p in data["passes"]] if correction == "bathymetry" else None)
    path = folder / "mosaic.tif"
    write_mosaic_geotiff(path, mosaic, result.terrain_geo or None)
    written.append(path)
    if figures:
        from cslam_sim.plots.sidescan import save_mosaic_figure

        rows = (result.products.get("landmarks") or {}).get("rows", [])
        written.append(save_mosaic_figure(folder / "mosaic.png", mosaic.grid, rows))
    return written


def _concat(waterfalls: list[Waterfall]) -> Waterfall:
    first = waterfalls[0]
    return Waterfall(port=np.concatenate([w.port for w in waterfalls]),
                     starboard=np.concatenate([w.starboard for w in waterfalls]),
                     poses=np.concatenate([w.poses for w in waterfalls]),
                     t_s=np.concatenate([w.t_s for w in waterfalls]),
                     altitude_m=np.concatenate([w.altitude_m for w in waterfalls]),
                     bin_m=first.bin_m, db_min=first.db_min, db_max=first.db_max)


PRODUCT_RUNS.register("landmarks")(ProductRun("landmarks", score_landmarks, write_landmarks))
PRODUCT_RUNS.register("waterfall")(ProductRun("waterfall", score_waterfalls, write_waterfalls))

"""Truth-scored reports of the server's loop closures (loop_closures.csv, metrics.json
``loop_closures``; docs/outputs.md).

The server records every candidate pair it tried with its estimated relative pose; here
each is laid beside the true relative pose from the mission's truth side table. A closure
is a true inlier when its estimate is within 2 grid cells and 2° of the truth.
"""

from __future__ import annotations

import numpy as np

from cslam_sim.core import se2
from cslam_sim.core.truth import ProductTruth, TruthTable
from cslam_sim.slam.server import Server

NO_LOOP_CLOSURES = {"candidates": 0, "intra": 0, "inter": 0, "inliers": 0, "inlier_rate": None,
                    "gnc_rejected": 0}


def _truth_of(server: Server, truth: TruthTable, key: tuple[str, int]) -> ProductTruth | None:
    """The truth of one of the server's grid entries (``None`` for a prior map's)."""
    entry = server.entries.get(key)
    return None if entry is None else truth.get((key[0], entry.product, key[1]))


def loop_closure_rows(server: Server | None, truth: TruthTable, resolution_m: float) -> list[dict]:
    """One row per candidate tried (loop_closures.csv), with final GNC weights."""
    if server is None:
        return []
    weights = server.lc_weights()
    rows = []
    for r in server.records:
        ta, tb = _truth_of(server, truth, r.a), _truth_of(server, truth, r.b)
        # a prior map's submaps have no truth in this mission's table
        true_z = se2.between(ta.anchor_true, tb.anchor_true) if ta and tb else np.full(3, np.nan)
        inlier = None
        if r.z is not None and ta and tb:
            err = se2.between(true_z, r.z)
            inlier = bool(np.hypot(err[0], err[1]) <= 2 * resolution_m and abs(err[2]) <= np.deg2rad(2.0))
        rows.append({
            "t_s": r.t_s, "vehicle_a": r.a[0], "submap_a": r.a[1], "vehicle_b": r.b[0],
            "submap_b": r.b[1], "kind": "intra" if r.a[0] == r.b[0] else "inter",
            "score": r.score, "accepted": r.accepted,
            "dx_m": None if r.z is None else r.z[0], "dy_m": None if r.z is None else r.z[1],
            "dyaw_rad": None if r.z is None else r.z[2],
            "true_dx_m": _num(true_z[0]), "true_dy_m": _num(true_z[1]), "true_dyaw_rad": _num(true_z[2]),
            "true_inlier": inlier, "gnc_weight": weights.get(r.lc_id) if r.lc_id is not None else None,
        })
    return rows


def _num(v: float) -> float | None:
    return None if not np.isfinite(v) else float(v)


def loop_closure_segments(rows: list[dict], server: Server | None, truth: TruthTable) -> list[dict]:
    """Accepted closures as segments between the true anchors (for the trajectory figure)."""
    segs = []
    for row in rows:
        if not row["accepted"] or row["true_inlier"] is None or server is None:
            continue
        a = _truth_of(server, truth, (row["vehicle_a"], row["submap_a"])).anchor_true
        b = _truth_of(server, truth, (row["vehicle_b"], row["submap_b"])).anchor_true
        segs.append({"xa": a[0], "ya": a[1], "xb": b[0], "yb": b[1], "accepted": True,
                     "true_inlier": bool(row["true_inlier"])})
    return segs


def loop_closure_metrics(rows: list[dict], server: Server | None, injected_false: int = 0,
                         own_solution_ate_m: dict[str, float] | None = None) -> dict:
    """metrics.json ``loop_closures``."""
    if server is None:
        return dict(NO_LOOP_CLOSURES)
    acc = [r for r in rows if r["accepted"]]
    inliers = sum(1 for r in acc if r["true_inlier"])
    weights = [r["gnc_weight"] for r in acc if r["gnc_weight"] is not None]
    return {
        "candidates": len(rows),
        "intra": sum(1 for r in acc if r["kind"] == "intra"),
        "inter": sum(1 for r in acc if r["kind"] == "inter"),
        "inliers": inliers,
        "inlier_rate": inliers / len(acc) if acc else None,
        "gnc_rejected": sum(1 for w in weights if w < 0.5),
        "decode_failures": server.decode_failures,
        "injected_false": injected_false,
        "optimizations": server.optimizations,
        "full_solves": server.graph.full_solves,
        "escalations": server.graph.escalations,
        **({"local_fallbacks": server.graph.local_fallbacks}
           if server.graph.cfg.schedule == "bounded" and server.graph.cfg.bounded.step == "local" else {}),
        **({"local_escalations": server.graph.local_escalations}
           if server.graph.cfg.schedule == "bounded" and server.graph.cfg.bounded.escalation == "local" else {}),
        **({"own_solution_ate_m": own_solution_ate_m} if own_solution_ate_m is not None else {}),
    }

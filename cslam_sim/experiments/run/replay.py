"""``replay.html``: one self-contained page that replays a run over simulated time
(docs/outputs.md#replayhtml).

Everything the page shows is read back from the run folder's own files, so
``cslam-sim replay RUN_DIR`` remakes it from a finished run exactly as the run made it:

- ``trajectories.csv``: the true and DR tracks (decimated for drawing), and the running
  ATE of the (final) estimate and of DR over the poses up to t, as cumulative sums of
  squared errors at every DR step (every ``k``-th step past ``ATE_MAX_STEPS`` steps);
- ``estimates.csv`` and ``map.sqlite``: the online estimate — each anchor's estimate as
  the server knew it at t, the anchors' DR poses and times from the store — and the server
  map's grids as small PNG tiles, shown from the moment the server holds them;
- ``packets.csv``: the frames on the air and their fate, each modem's half-duplex timeline,
  and the message counters (``message_events``);
- ``loop_closures.csv``: the accepted closures, drawn from their time on;
- ``landmarks.csv`` (side-scan runs): the landmarks as they are detected.

The data go into the page as one inline JSON object; the page's script and style are
inline too (``replay_page.PAGE``), so the file makes no request to any host.
"""

from __future__ import annotations

import base64
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from cslam_sim.errors import ConfigError

REPLAY_FILE = "replay.html"
TRACK_POINTS = 1500
"""Points per vehicle and track drawn (the DR steps are decimated to at most this).

The limits below keep any run's page under 20 MB: tracks (~0.1 MB per vehicle), running
ATE (~0.4 MB per vehicle), tiles (~4 KB each), frame rows (~120 B each) and estimate rows
(~50 B each)."""
ATE_MAX_STEPS = 5000
"""Per vehicle, the running ATE is kept at every DR step up to this many steps (beyond,
at every k-th step so that at most this many remain)."""
MAX_TILES = 1000
"""Server-map tiles embedded at most (the latest held submaps beyond it are outlined only)."""
FRAME_ROWS_MAX = 40000
"""Frame rows embedded at most (a longer trace keeps every data row and thins control rows)."""
ESTIMATE_ROWS_MAX = 60000
"""``estimates.csv`` rows embedded at most: beyond, the rows of every k-th optimisation (and
of the last) are kept, so the drawn online estimate updates less often."""
LINK_HEADER_BYTES = 8
"""The link layer's header inside each frame's payload (``comms.link``)."""
_LUT = np.array([[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], dtype=float)
"""Depth colour stops (shallow to deep), interpolated linearly."""


def _read_csv(path: Path, required: bool = True) -> pd.DataFrame | None:
    if not path.is_file():
        if required:
            raise ConfigError(str(path), "missing: not a finished run folder")
        return None
    try:
        return pd.read_csv(path)
    except (ValueError, OSError) as exc:
        raise ConfigError(str(path), f"cannot be read as a CSV table ({exc})") from None


def read_run_scenario(run_dir: Path) -> dict:
    """The resolved scenario stored in ``run.json`` (``ConfigError`` when it is not a run)."""
    try:
        info = json.loads((run_dir / "run.json").read_text())
        return dict(info["scenario"])
    except (OSError, ValueError, KeyError, TypeError):
        raise ConfigError(str(run_dir), "is not a run folder (no readable run.json)") from None


# -- messages from packets.csv --------------------------------------------------------

def message_events(packets: pd.DataFrame, scenario: dict,
                   payload_sizes: dict[tuple[str, str, int], int] | None = None) -> pd.DataFrame:
    """One row per message and intended receiver (``src, dst, msg_id, product, index,
    t_offered_s, delivered, t_delivered_s, payload_bytes``) rebuilt from ``packets.csv``.

    A message counts as offered from its first row (its first frame on the air, its queue
    drop, or its ``map_loss`` / ``pending`` row); it is delivered when every fragment it
    needs has an ``ok`` row at the receiver (all of them; with ``link.mode: erasure`` any
    ``k`` of them), at the latest of those fragments' first receptions. Its payload is
    the frames' bytes less the modem and link headers (the ``bytes`` of a message row);
    erasure coding pads the last data fragment, so there a product message's size comes
    from ``payload_sizes`` (``(sender, product, index) -> bytes``: the navigation header
    plus the payload the store keeps)."""
    comms = scenario.get("comms", {})
    link = comms.get("link", {})
    modem = comms.get("modem", {})
    head = {"data": int(modem.get("header_bytes", 8)),
            "control": int(modem.get("control", {}).get("header_bytes", 8))}
    erasure = link.get("mode") == "erasure"
    extra = float(link.get("extra", 0.5))
    cols = ["src", "dst", "msg_id", "product", "index", "t_offered_s", "delivered", "t_delivered_s",
            "payload_bytes"]
    if packets is None or packets.empty:
        return pd.DataFrame(columns=cols)
    p = packets
    # the message's sender is the source of its first row that is not an acknowledgement
    first_src = p[p["kind"] == "data"].groupby("msg_id")["src"].first()
    ctrl_src = p[p["kind"] == "control"].groupby("msg_id")["src"].first()
    owner = {**ctrl_src.to_dict(), **first_src.to_dict()}
    own = p[p["src"].to_numpy() == p["msg_id"].map(owner).to_numpy()]
    out = []
    for (msg_id, dst), g in own.groupby(["msg_id", "dst"], sort=True):
        msg_rows = g[g["cause"].isin(["map_loss", "pending"])]
        frames = g[~g["cause"].isin(["map_loss", "pending"])]
        t_off = float(g["t_tx_s"].min())
        src = g["src"].iloc[0]
        product = g["product"].iloc[0]
        index = g["index"].iloc[0]
        if len(frames) == 0:
            payload = int(msg_rows["bytes"].iloc[0])
            out.append((src, dst, msg_id, product, index, t_off, False, math.nan, payload))
            continue
        kind = frames["kind"].iloc[0]
        per_frame = frames.groupby("frame_idx")
        body = per_frame["bytes"].first() - head[kind] - LINK_HEADER_BYTES
        ok = frames[frames["cause"] == "ok"].groupby("frame_idx")["t_rx_s"].min()
        n = len(body)
        if erasure:
            k = _erasure_data_fragments(n, extra)
            payload = int(body.sort_index().iloc[:k].sum())  # padded: an upper bound
            if isinstance(product, str) and pd.notna(index):
                payload = (payload_sizes or {}).get((src, product, int(index)), payload)
            delivered = len(ok) >= k
            t_del = float(np.sort(ok.to_numpy())[k - 1]) if delivered else math.nan
        else:
            payload = int(body.sum())
            delivered = len(ok) == n
            t_del = float(ok.max()) if delivered else math.nan
        out.append((src, dst, msg_id, product, index, t_off, delivered, t_del, payload))
    return pd.DataFrame(out, columns=cols)


def _erasure_data_fragments(n: int, extra: float) -> int:
    """The ``k`` data fragments of an erasure-coded message sent as ``n`` frames."""
    from cslam_sim.comms.link import parity_count

    for k in range(1, n + 1):
        if k + parity_count(k, extra) == n:
            return k
    return n


def counters_at(t_s: float, messages: pd.DataFrame, closures: pd.DataFrame) -> dict:
    """The page's counters at ``t_s`` (the reference a test compares the page to)."""
    offered = int((messages["t_offered_s"] <= t_s).sum())
    got = messages["delivered"].astype(bool) & (messages["t_delivered_s"] <= t_s)
    acc = closures[closures["accepted"].astype(bool) & (closures["t_s"] <= t_s)]
    return {"offered": offered, "delivered": int(got.sum()), "lost": offered - int(got.sum()),
            "bytes_delivered": int(messages.loc[got, "payload_bytes"].sum()),
            "intra": int((acc["kind"] == "intra").sum()), "inter": int((acc["kind"] == "inter").sum())}


# -- the page's data ------------------------------------------------------------------

def _r(a: np.ndarray, nd: int = 1) -> list:
    """A rounded list (NaN -> None) for compact JSON."""
    a = np.round(np.asarray(a, dtype=float), nd)
    return [None if not np.isfinite(v) else (int(v) if nd == 0 else float(v)) for v in a]


def _decimate(n: int, limit: int) -> np.ndarray:
    """Indices of ``n`` samples, at most ``limit`` of them, first and last kept."""
    if n <= limit:
        return np.arange(n)
    idx = np.unique(np.linspace(0, n - 1, limit).round().astype(int))
    return idx


def _tracks(traj: pd.DataFrame) -> tuple[dict, dict]:
    """Per vehicle: decimated tracks; and the running ATE's cumulative sums."""
    tracks, ate = {}, {}
    for name, g in traj.groupby("vehicle", sort=False):
        t = g["t_s"].to_numpy(float)
        true = g[["x_true_m", "y_true_m"]].to_numpy(float)
        dr = g[["x_dr_m", "y_dr_m"]].to_numpy(float)
        est = g[["x_est_m", "y_est_m"]].to_numpy(float)
        est = np.where(np.isfinite(est), est, dr)  # as the metric: a pose without an estimate counts with DR
        keep = _decimate(len(t), TRACK_POINTS)
        tracks[name] = {"t": _r(t[keep], 2), "true": [_r(true[keep, 0]), _r(true[keep, 1])],
                        "dr": [_r(dr[keep, 0]), _r(dr[keep, 1])],
                        "dr_yaw": _r(g["yaw_dr_rad"].to_numpy(float)[keep], 4),
                        "est": [_r(est[keep, 0]), _r(est[keep, 1])]}
        e_est = np.sum((true - est) ** 2, axis=1)
        e_dr = np.sum((true - dr) ** 2, axis=1)
        ok_est = np.isfinite(e_est)
        ok_dr = np.isfinite(e_dr)
        c_est = np.cumsum(np.where(ok_est, e_est, 0.0))
        c_dr = np.cumsum(np.where(ok_dr, e_dr, 0.0))
        n_est, n_dr = np.cumsum(ok_est), np.cumsum(ok_dr)
        step = max(1, math.ceil(len(t) / ATE_MAX_STEPS))
        sel = np.arange(len(t) - 1, -1, -step)[::-1]  # the last step is always kept
        ate[name] = {"t": [float(v) for v in t[sel]], "sq_est": [float(v) for v in c_est[sel]],
                     "n_est": [int(v) for v in n_est[sel]], "sq_dr": [float(v) for v in c_dr[sel]],
                     "n_dr": [int(v) for v in n_dr[sel]]}
    return tracks, ate


def _png_tile(z: np.ndarray, lo: float, hi: float) -> str:
    """A grid (rows northwards) as an RGBA PNG, north up, NaN transparent; base64."""
    import cv2

    zz = np.asarray(z, dtype=float)[::-1]
    ok = np.isfinite(zz)
    u = np.clip((np.where(ok, zz, lo) - lo) / max(hi - lo, 1e-9), 0.0, 1.0) * (len(_LUT) - 1)
    i0 = np.minimum(np.floor(u).astype(int), len(_LUT) - 2)
    f = (u - i0)[..., None]
    rgb = _LUT[i0] * (1 - f) + _LUT[i0 + 1] * f
    bgra = np.dstack([rgb[..., 2], rgb[..., 1], rgb[..., 0], np.where(ok, 255, 0)]).astype(np.uint8)
    good, buf = cv2.imencode(".png", bgra, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    return base64.b64encode(buf.tobytes()).decode("ascii") if good else ""


def stored_products(run_dir: Path) -> list:
    """Every row of the run's ``map.sqlite`` (none without one)."""
    path = run_dir / "map.sqlite"
    if not path.is_file():
        return []
    from cslam_sim.mapping.store import open_store

    store = open_store(path, "r")
    try:
        return [store.get(k) for k in store.keys()]
    finally:
        store.close()


def _anchors_and_tiles(rows: list, scenario: dict, messages: pd.DataFrame) -> tuple[list, list]:
    """The stored products' anchors (DR pose, time, when the server got it) and the
    bathymetric grids as tiles."""
    if not rows:
        return [], []
    server = scenario.get("server", {}).get("vehicle")
    got = messages[messages["delivered"].astype(bool) & (messages["dst"] == server)]
    t_got = {(r.src, str(r.product), int(r.index)): float(r.t_delivered_s)
             for r in got.itertuples() if isinstance(r.product, str) and pd.notna(r.index)}
    span_s = float(scenario.get("submaps", {}).get("pings", 300)) / 2.0
    anchors, tiles = [], []
    grids = [sm for sm in rows if sm.grid is not None and sm.has_depth_grid]
    depths = np.concatenate([np.asarray(sm.grid.z, float).ravel() for sm in grids]) if grids else np.array([])
    depths = depths[np.isfinite(depths)]
    lo, hi = (np.percentile(depths, [1, 99]) if len(depths) else (0.0, 1.0))
    for sm in sorted(rows, key=lambda s: (s.vehicle, s.product, s.idx)):
        key = (sm.vehicle, sm.product, int(sm.idx))
        # a received product: when its message was delivered; the server's own: at its close
        t_held = t_got.get(key, float(sm.t_anchor_s) + span_s)
        a = {"vehicle": sm.vehicle, "product": sm.product, "index": int(sm.idx),
             "t_anchor": round(float(sm.t_anchor_s), 3), "t_held": round(t_held, 3),
             "dr": [round(float(v), 4) for v in sm.anchor_dr], "own": sm.payload is None,
             "bytes": None if sm.payload is None else len(sm.payload), "codec": sm.codec}
        anchors.append(a)
        if sm in grids and len(tiles) < MAX_TILES:
            g = sm.grid
            tiles.append({"vehicle": sm.vehicle, "index": int(sm.idx), "x0": float(g.x0), "y0": float(g.y0),
                          "w": float(g.z.shape[1] * g.resolution_m), "h": float(g.z.shape[0] * g.resolution_m),
                          "png": _png_tile(g.z, float(lo), float(hi))})
    return anchors, tiles


def _estimates(est: pd.DataFrame | None) -> dict:
    """``{vehicle|product|index: [[t, x, y, yaw], ...]}`` in time order."""
    out: dict[str, list] = {}
    if est is None or est.empty:
        return out
    if len(est) > ESTIMATE_ROWS_MAX:
        # every k-th optimisation (and the last): each anchor's latest row since the previous
        # kept one, moved to the kept time — nothing is lost, updates come less often
        times = np.unique(est["t_s"].to_numpy(float))
        kept = np.sort(times[::-1][::math.ceil(len(est) / ESTIMATE_ROWS_MAX)])
        est = est.assign(t_s=kept[np.searchsorted(kept, est["t_s"].to_numpy(float))])
        est = est.groupby(["t_s", "vehicle", "product", "index"], sort=True, as_index=False).last()
    for r in est.itertuples(index=False):
        out.setdefault(f"{r.vehicle}|{r.product}|{int(r.index)}", []).append(
            [float(r.t_s), round(float(r.x_m), 3), round(float(r.y_m), 3), round(float(r.yaw_rad), 5)])
    return out


def _frames(packets: pd.DataFrame, scenario: dict) -> dict:
    """The frame rows (columns as lists) plus each row's end on the air (``t_end``: its
    reception, else transmission end plus propagation at the nominal sound speed)."""
    modem = scenario.get("comms", {}).get("modem", {})
    ctrl = modem.get("control", {})
    speed = scenario.get("comms", {}).get("channel", {}).get("sound_speed", {})
    c = float(speed.get("speed_mps", 1500.0)) if isinstance(speed, dict) else float(speed or 1500.0)
    p = packets
    if len(p) > FRAME_ROWS_MAX:
        data = p[p["kind"] != "control"]
        ctrl_rows = p[p["kind"] == "control"]
        keep = max(FRAME_ROWS_MAX - len(data), 0)
        p = pd.concat([data, ctrl_rows.iloc[_decimate(len(ctrl_rows), keep)] if keep else ctrl_rows.iloc[:0]])
        p = p.sort_values("t_tx_s", kind="stable")
    is_ctrl = (p["kind"] == "control").to_numpy()
    rate = np.where(is_ctrl, float(ctrl.get("data_rate_bps", 200.0)), float(modem.get("data_rate_bps", 200.0)))
    pre = np.where(is_ctrl, float(ctrl.get("preamble_s", 0.2)), float(modem.get("preamble_s", 0.2)))
    air = pre + 8.0 * p["bytes"].to_numpy(float) / rate
    if scenario.get("comms", {}).get("channel", {}).get("kind") == "ideal":
        air = np.zeros(len(p))
    t_rx = p["t_rx_s"].to_numpy(float)
    t_tx = p["t_tx_s"].to_numpy(float)
    t_end = np.where(np.isfinite(t_rx), t_rx, t_tx + air + p["range_m"].to_numpy(float) / c)
    on_air = ~p["cause"].isin(["queue_drop", "map_loss", "pending"]).to_numpy()
    t_end = np.where(on_air, t_end, t_tx)
    return {"t_tx": _r(t_tx, 3), "t_end": _r(t_end, 3), "air": _r(np.where(on_air, air, 0.0), 3),
            "src": p["src"].tolist(), "dst": p["dst"].tolist(), "msg_id": [int(v) for v in p["msg_id"]],
            "frame_idx": [None if pd.isna(v) else int(v) for v in p["frame_idx"]], "kind": p["kind"].tolist(),
            "bytes": [int(v) for v in p["bytes"]], "range": _r(p["range_m"].to_numpy(float), 1),
            "cause": p["cause"].tolist(),
            "product": [v if isinstance(v, str) else None for v in p["product"]],
            "index": [None if pd.isna(v) else int(v) for v in p["index"]]}


def _closures(lc: pd.DataFrame) -> list:
    acc = lc[lc["accepted"].astype(bool)].sort_values("t_s", kind="stable")
    out = []
    for r in acc.itertuples(index=False):
        w = r.gnc_weight if pd.notna(r.gnc_weight) else None
        out.append({"t": float(r.t_s), "va": r.vehicle_a, "a": int(r.submap_a), "vb": r.vehicle_b,
                    "b": int(r.submap_b), "kind": r.kind, "score": None if pd.isna(r.score) else round(r.score, 4),
                    "true_inlier": bool(r.true_inlier), "gnc_weight": w,
                    "dx": round(float(r.dx_m), 2), "dy": round(float(r.dy_m), 2),
                    "true_dx": round(float(r.true_dx_m), 2), "true_dy": round(float(r.true_dy_m), 2)})
    return out


def _landmarks(lm: pd.DataFrame | None) -> list:
    if lm is None or lm.empty:
        return []
    return [{"t": float(r.t_s), "vehicle": r.vehicle, "id": r.landmark_id, "x": round(float(r.x_est_m), 2),
             "y": round(float(r.y_est_m), 2), "true": isinstance(r.object_id, str) or pd.notna(r.object_id)}
            for r in lm.itertuples(index=False)]


def _t_end(metrics: dict, *tables: pd.DataFrame) -> float:
    """The slider's end: the mission's end, or the latest time of any row if later (the
    ``pending`` rows are stamped when the simulation stopped, a microsecond after it)."""
    times = [float(metrics.get("sim_time_s") or 0.0)]
    for tab, col in zip(tables, ("t_s", "t_tx_s", "t_s")):
        if tab is not None and len(tab):
            times.append(float(tab[col].max()))
    return max(times)


def replay_data(run_dir: str | Path, metrics: dict | None = None, scenario: dict | None = None) -> dict:
    """Everything the page shows, as plain JSON-able data (``metrics`` and ``scenario``
    default to the folder's ``metrics.json`` and ``run.json``)."""
    run_dir = Path(run_dir)
    scenario = scenario if scenario is not None else read_run_scenario(run_dir)
    if metrics is None:
        try:
            metrics = json.loads((run_dir / "metrics.json").read_text())
        except (OSError, ValueError):
            raise ConfigError(str(run_dir / "metrics.json"), "missing or unreadable: not a finished run") from None
    traj = _read_csv(run_dir / "trajectories.csv")
    packets = _read_csv(run_dir / "packets.csv")
    lc = _read_csv(run_dir / "loop_closures.csv")
    est = _read_csv(run_dir / "estimates.csv", required=False)
    lm = _read_csv(run_dir / "landmarks.csv", required=False)
    stored = stored_products(run_dir)
    from cslam_sim.mapping.products.navheader import NAV_HEADER_BYTES

    # a product message is its navigation header followed by the payload the store keeps
    sizes = {(sm.vehicle, sm.product, int(sm.idx)): NAV_HEADER_BYTES + len(sm.payload)
             for sm in stored if sm.payload is not None}
    messages = message_events(packets, scenario, sizes)
    tracks, ate = _tracks(traj)
    anchors, tiles = _anchors_and_tiles(stored, scenario, messages)
    xs = [v for tr in tracks.values() for k in ("true", "dr") for v in tr[k][0] if v is not None]
    ys = [v for tr in tracks.values() for k in ("true", "dr") for v in tr[k][1] if v is not None]
    bounds = [min(xs), min(ys), max(xs), max(ys)] if xs else [0.0, 0.0, 1.0, 1.0]
    pk, lcm = metrics.get("packets", {}), metrics.get("loop_closures", {})
    return {
        "meta": {"scenario": metrics.get("scenario"), "seed": metrics.get("seed"), "codec": metrics.get("codec"),
                 "t_end": _t_end(metrics, traj, packets, lc), "bounds": bounds,
                 "vehicles": list(tracks), "server": scenario.get("server", {}).get("vehicle"),
                 "channel": scenario.get("comms", {}).get("channel", {}).get("kind")},
        "metrics": {"offered": pk.get("offered"), "delivered": pk.get("delivered"), "lost": pk.get("lost"),
                    "bytes_delivered": pk.get("bytes_delivered"), "intra": lcm.get("intra"),
                    "inter": lcm.get("inter"), "ate_m": metrics.get("ate_m"), "dr_ate_m": metrics.get("dr_ate_m")},
        "tracks": tracks, "ate": ate, "anchors": anchors, "estimates": _estimates(est), "tiles": tiles,
        "frames": _frames(packets, scenario),
        "messages": {"t_offered": [float(v) for v in messages["t_offered_s"]],
                     "t_delivered": [None if pd.isna(v) else float(v) for v in messages["t_delivered_s"]],
                     "bytes": [int(v) for v in messages["payload_bytes"]]},
        "closures": _closures(lc), "landmarks": _landmarks(lm),
    }


def write_replay(run_dir: str | Path, metrics: dict | None = None, scenario: dict | None = None,
                 out: str | Path | None = None) -> Path:
    """Write ``replay.html`` into ``run_dir`` (or to ``out``) and return its path.
    ``metrics``/``scenario`` default to the folder's ``metrics.json`` and ``run.json``
    (``save_run`` passes them: it writes both after the page)."""
    from cslam_sim.experiments.run.replay_page import render_page

    run_dir = Path(run_dir)
    data = replay_data(run_dir, metrics, scenario)
    path = Path(out) if out is not None else run_dir / REPLAY_FILE
    path.write_text(render_page(data), encoding="utf-8")
    return path

"""replay.html in a real browser: it loads with no console error and no request, its
counters at three times equal values computed here from the run's CSV files (and at the
end metrics.json), the closures it draws at t are exactly the accepted rows up to t, and
just after an accepted inter-vehicle closure the drawn online estimate moves toward the
true track. Plus the page's offline text, ``cslam-sim replay`` and ``outputs.replay``."""

from __future__ import annotations

import csv
import json
import math
import re
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
import yaml

from cslam_sim.cli import main

ROOT = Path(__file__).resolve().parents[3]


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _reference_counters(run: Path, t: float) -> dict:
    """Counters at t from the CSV files alone (link mode none: a message is delivered when
    each of its fragments has an ``ok`` row, at the last of them; its payload is the
    frames' bytes less the 8-byte modem and 8-byte link headers)."""
    frames: dict[tuple, dict] = defaultdict(dict)
    first: dict[tuple, float] = {}
    payload_rows: dict[tuple, int] = {}
    for r in _rows(run / "packets.csv"):
        key = (r["msg_id"], r["dst"])
        first[key] = min(first.get(key, math.inf), float(r["t_tx_s"]))
        if r["cause"] in ("map_loss", "pending"):
            payload_rows[key] = int(r["bytes"])
            continue
        f = frames[key].setdefault(r["frame_idx"], {"bytes": int(r["bytes"]), "t_ok": math.inf})
        if r["cause"] == "ok":
            f["t_ok"] = min(f["t_ok"], float(r["t_rx_s"]))
    offered = sum(1 for v in first.values() if v <= t)
    delivered = nbytes = 0
    for fr in frames.values():
        t_done = max(f["t_ok"] for f in fr.values())
        if t_done <= t:
            delivered += 1
            nbytes += sum(f["bytes"] - 16 for f in fr.values())
    acc = [r for r in _rows(run / "loop_closures.csv") if r["accepted"] == "true" and float(r["t_s"]) <= t]
    per: dict[str, list] = defaultdict(list)
    for r in _rows(run / "trajectories.csv"):
        if float(r["t_s"]) > t:
            continue
        tx, ty = float(r["x_true_m"]), float(r["y_true_m"])
        ex, ey = (r["x_est_m"], r["y_est_m"]) if r["x_est_m"] else (r["x_dr_m"], r["y_dr_m"])
        per[r["vehicle"]].append(((tx - float(ex)) ** 2 + (ty - float(ey)) ** 2,
                                  (tx - float(r["x_dr_m"])) ** 2 + (ty - float(r["y_dr_m"])) ** 2))
    ate = [math.sqrt(np.mean([e for e, _ in v])) for v in per.values()]
    dr = [math.sqrt(np.mean([d for _, d in v])) for v in per.values()]
    return {"offered": offered, "delivered": delivered, "lost": offered - delivered, "bytes_delivered": nbytes,
            "intra": sum(r["kind"] == "intra" for r in acc), "inter": sum(r["kind"] == "inter" for r in acc),
            "ate_m": float(np.mean(ate)) if ate else None, "dr_ate_m": float(np.mean(dr)) if dr else None}


@pytest.fixture(scope="module")
def page(protocol_run, chromium):
    chromium.get((protocol_run / "replay.html").as_uri())
    chromium.execute_script("return replay.time()")
    return chromium


def _set(driver, t: float) -> dict:
    driver.execute_script(f"replay.setTime({t!r})")
    return driver.execute_script("return replay.state()")


def test_page_loads_without_errors_or_requests(protocol_run, page):
    """No console message of level SEVERE, and the only request the browser makes is the
    page's own file (tiles are data: URLs inside it)."""
    severe = [e for e in page.get_log("browser") if e["level"] == "SEVERE"]
    assert severe == []
    urls = []
    for entry in page.get_log("performance"):
        msg = json.loads(entry["message"])["message"]
        if msg["method"] == "Network.requestWillBeSent":
            urls.append(msg["params"]["request"]["url"])
    assert urls and all(u.startswith(("file://", "data:")) for u in urls), urls
    assert not [u for u in urls if u.startswith("file://") and not u.endswith("replay.html")]
    end = page.execute_script("return replay.meta.t_end")
    assert _set(page, 0.0)["tiles"] == [] and len(_set(page, end)["tiles"]) > 0  # the server's map grows


def test_counters_equal_the_csv_files_at_three_times_and_metrics_at_the_end(protocol_run, page):
    metrics = json.loads((protocol_run / "metrics.json").read_text())
    t_end = page.execute_script("return replay.meta.t_end")
    assert metrics["sim_time_s"] <= t_end < metrics["sim_time_s"] + 1e-3
    for t in (0.3 * t_end, 0.6 * t_end, 0.9 * t_end):
        got = _set(page, t)["counters"]
        want = _reference_counters(protocol_run, t)
        for key in ("offered", "delivered", "lost", "bytes_delivered", "intra", "inter"):
            assert got[key] == want[key], (t, key)
        assert got["ate_m"] == pytest.approx(want["ate_m"], rel=1e-9)
        assert got["dr_ate_m"] == pytest.approx(want["dr_ate_m"], rel=1e-9)
    assert 0 < _reference_counters(protocol_run, 0.6 * t_end)["offered"] < metrics["packets"]["offered"]
    end = _set(page, t_end)["counters"]
    pk, lc = metrics["packets"], metrics["loop_closures"]
    assert [end[k] for k in ("offered", "delivered", "lost", "bytes_delivered")] == \
        [pk[k] for k in ("offered", "delivered", "lost", "bytes_delivered")]
    assert (end["intra"], end["inter"]) == (lc["intra"], lc["inter"])
    assert end["ate_m"] == pytest.approx(metrics["ate_m"], rel=1e-9)
    assert end["dr_ate_m"] == pytest.approx(metrics["dr_ate_m"], rel=1e-9)


def test_closures_drawn_are_exactly_the_accepted_rows_up_to_t(protocol_run, page):
    accepted = [r for r in _rows(protocol_run / "loop_closures.csv") if r["accepted"] == "true"]
    assert any(r["kind"] == "inter" for r in accepted)
    times = sorted({float(r["t_s"]) for r in accepted})
    for t in [0.0, times[0] - 1e-3, times[0], (times[0] + times[-1]) / 2, times[-1] + 1.0]:
        drawn = _set(page, t)["closures"]
        got = sorted((c["va"], c["a"], c["vb"], c["b"], c["t"]) for c in
                     (page.execute_script(f"return replay.rowOf('closure', {i})") for i in drawn))
        want = sorted((r["vehicle_a"], int(r["submap_a"]), r["vehicle_b"], int(r["submap_b"]), float(r["t_s"]))
                      for r in accepted if float(r["t_s"]) <= t)
        assert got == want, t


def test_hovering_a_closure_shows_its_row(protocol_run, page):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    end = page.execute_script("return replay.meta.t_end")
    segments = [s for s in _set(page, end)["segments"] if s[0] == "closure"]
    assert segments
    _kind, i, x0, y0, x1, y1 = segments[0]
    canvas = page.find_element(By.ID, "map")
    w, h = canvas.size["width"], canvas.size["height"]
    ActionChains(page).move_to_element_with_offset(canvas, int((x0 + x1) / 2 - w / 2),
                                                   int((y0 + y1) / 2 - h / 2)).perform()
    tip = page.find_element(By.ID, "tip")
    row = page.execute_script(f"return replay.rowOf('closure', {i})")
    assert tip.is_displayed()
    text = tip.text
    assert text.startswith("closure") and f"va           {row['va']}" in text and f"a            {row['a']}" in text


def _true_xy(run: Path, vehicle: str) -> tuple[np.ndarray, np.ndarray]:
    rows = [r for r in _rows(run / "trajectories.csv") if r["vehicle"] == vehicle]
    t = np.array([float(r["t_s"]) for r in rows])
    return t, np.array([[float(r["x_true_m"]), float(r["y_true_m"])] for r in rows])


def test_online_estimate_moves_toward_truth_just_after_an_inter_closure(protocol_run, page):
    """The first accepted inter-vehicle closure: the new submap's vehicle's drawn estimate,
    over the stretch drawn just before, is closer to its true track just after."""
    first = next(r for r in _rows(protocol_run / "loop_closures.csv")
                 if r["accepted"] == "true" and r["kind"] == "inter" and r["true_inlier"] == "true")
    t_c, vehicle = float(first["t_s"]), first["vehicle_b"]
    t_true, xy_true = _true_xy(protocol_run, vehicle)

    def track(t: float) -> dict[float, np.ndarray]:
        page.execute_script(f"replay.setTime({t!r})")
        return {p[0]: np.array(p[1:]) for p in page.execute_script(f"return replay.onlineTrack({vehicle!r})")}

    before, after = track(t_c - 1e-3), track(t_c)
    common = sorted(set(before) & set(after))
    assert len(common) > 10

    def error(tr: dict) -> float:
        truth = np.column_stack([np.interp(common, t_true, xy_true[:, k]) for k in (0, 1)])
        return float(np.mean(np.linalg.norm(np.array([tr[t] for t in common]) - truth, axis=1)))

    assert error(after) < 0.8 * error(before)


def test_the_page_names_no_other_host(protocol_run):
    html = (protocol_run / "replay.html").read_text()
    assert not re.search(r"\b(?:https?|wss?|ftp):", html)
    assert not re.search(r"""(?:src|href)\s*=\s*["']?(?!data:|#)[^"'\s>]""", html)
    assert "default-src 'none'" in html  # the page forbids loading anything but data: images


def test_replay_command_remakes_the_page_and_refuses_a_non_run(protocol_run, tmp_path, capsys):
    out = tmp_path / "again.html"
    assert main(["replay", str(protocol_run), "--out", str(out)]) == 0
    # the same files give the same page
    assert out.read_bytes() == (protocol_run / "replay.html").read_bytes()
    (tmp_path / "junk").mkdir()
    assert main(["replay", str(tmp_path / "junk")]) == 2
    assert str(tmp_path / "junk") in capsys.readouterr().err


def test_outputs_replay_false_writes_no_page_and_run_timing_counts_it(tmp_path):
    from tests.scenarios.conftest import TINY

    (tmp_path / "s.yaml").write_text(yaml.safe_dump(TINY))
    assert main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "on"), "--quiet", "--no-figures"]) == 0
    assert main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "off"), "--quiet", "--no-figures",
                 "--set", "outputs.replay=false"]) == 0
    assert (tmp_path / "on" / "replay.html").is_file() and not (tmp_path / "off" / "replay.html").exists()
    on = json.loads((tmp_path / "on" / "metrics.json").read_text())
    off = json.loads((tmp_path / "off" / "metrics.json").read_text())
    assert on["timing"]["stages_s"]["replay"] > 0 and "replay" not in off["timing"]["stages_s"]
    assert "replay.html" in json.loads((tmp_path / "on" / "run.json").read_text())["files"]
    on.pop("timing"), off.pop("timing")
    assert on == off


@pytest.mark.slow
def test_default_run_page_is_at_most_5_mb(tmp_path):
    assert main(["run", str(ROOT / "scenarios" / "default.yaml"), "--out", str(tmp_path / "d"), "--quiet",
                 "--no-figures"]) == 0
    size = (tmp_path / "d" / "replay.html").stat().st_size
    metrics = json.loads((tmp_path / "d" / "metrics.json").read_text())
    assert size <= 5e6
    assert metrics["timing"]["stages_s"]["replay"] <= 0.1 * metrics["timing"]["wall_time_s"]


def test_caps_thin_what_grows_with_the_mission_and_keep_its_end(protocol_run, monkeypatch):
    """With tiny caps the page's data shrink — tracks to the cap, estimate rows to fewer
    optimisations — while each anchor's last estimate and the counters' end stay exact."""
    from cslam_sim.experiments.run import replay

    full = replay.replay_data(protocol_run)
    monkeypatch.setattr(replay, "TRACK_POINTS", 50)
    monkeypatch.setattr(replay, "ESTIMATE_ROWS_MAX", 10)
    monkeypatch.setattr(replay, "ATE_MAX_STEPS", 100)
    thin = replay.replay_data(protocol_run)
    assert all(len(tr["t"]) <= 50 for tr in thin["tracks"].values())
    assert all(tr["t"][-1] == full["tracks"][v]["t"][-1] for v, tr in thin["tracks"].items())
    assert sum(map(len, thin["estimates"].values())) < sum(map(len, full["estimates"].values()))
    assert {k: v[-1][1:] for k, v in thin["estimates"].items()} == {k: v[-1][1:] for k, v in full["estimates"].items()}
    for v, a in thin["ate"].items():
        assert len(a["t"]) <= 100 and a["sq_est"][-1] == full["ate"][v]["sq_est"][-1]


@pytest.mark.slow
@pytest.mark.parametrize("override", ["comms.link.mode=arq", "comms.link.mode=erasure", "comms.map_loss=0.3",
                                      "comms.channel.kind=ideal"])
def test_message_counters_end_at_metrics_for_every_link_mode(override, tmp_path):
    """ARQ (acknowledgements, retransmissions), erasure coding (any k of n fragments,
    padded), map_loss rows and the ideal channel: the counters rebuilt from packets.csv end
    at metrics.json's."""
    from cslam_sim.experiments.run.replay import replay_data

    scenario = yaml.safe_load((ROOT / "tests" / "scenarios" / "two_auv_protocol_ido.yaml").read_text())
    scenario.pop("expect")
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(scenario))
    out = tmp_path / "run"
    assert main(["run", str(tmp_path / "s.yaml"), "--out", str(out), "--quiet", "--no-figures",
                 "--set", override]) == 0
    data = replay_data(out)
    pk = json.loads((out / "metrics.json").read_text())["packets"]
    got = [(t, b) for t, b in zip(data["messages"]["t_delivered"], data["messages"]["bytes"]) if t is not None]
    assert len(data["messages"]["t_offered"]) == pk["offered"]
    assert (len(got), sum(b for _, b in got)) == (pk["delivered"], pk["bytes_delivered"])

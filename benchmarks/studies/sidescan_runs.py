"""The side-scan scenarios over seeds: detection, association, navigation, bytes, speed and
memory (docs/sidescan.md, "Results"; writes results/sidescan/runs.md and runs.json).

    python benchmarks/studies/sidescan_runs.py [--seeds 1 2 3 4 5] [--jobs 2]

Each run is a ``cslam-sim run`` in its own process (its peak RSS and CPU time are the
process's own, from ``os.wait4``). ``sidescan_targets`` runs once per seed; ``mixed``
runs twice per seed, the second with ``server.discard_products=[landmarks]`` (the same
traffic; the server drops the landmark messages on receipt), so the side-scan vehicle's
ATE with and without its landmark factors compare on the same data. Bytes are counted
once per distinct frame from ``packets.csv`` by its ``product`` column; kilometres from
the vehicle's true track in ``trajectories.csv``.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "results" / "sidescan"
SIDESCAN_VEHICLE = "auv3"
"""The mixed scenario's MBES + side-scan vehicle."""


def run(scenario: str, seed: int, out: Path, extra: list[str]) -> dict:
    """One run in a child process: its metrics, per-vehicle ATE, bytes and resources (a
    complete run folder already at ``out`` is read instead, with the resources it
    recorded)."""
    if (out / "run.json").exists() and (out / "resources.json").exists():
        return _read(out, json.loads((out / "resources.json").read_text()))
    cmd = [sys.executable, "-m", "cslam_sim.cli", "run", str(ROOT / "scenarios" / f"{scenario}.yaml"),
           "--seed", str(seed), "--out", str(out), "--overwrite", "--quiet", *extra]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read().decode() if proc.stderr else ""
    if status != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {err.strip().splitlines()[-1:]}")
    resources = {"rss_gb": usage.ru_maxrss / 1024 ** 2, "cpu_s": usage.ru_utime + usage.ru_stime}
    (out / "resources.json").write_text(json.dumps(resources))
    return _read(out, resources)


def _read(out: Path, resources: dict) -> dict:
    """What the report needs of one complete run folder."""
    m = json.loads((out / "metrics.json").read_text())
    tracks = _tracks(out)
    return {"metrics": m, "ate": vehicle_ate(tracks), "km": vehicle_km(tracks), "bytes": product_bytes(out),
            "offered": landmarks_offered(out, m), **resources}


def _tracks(out: Path) -> dict[str, list[dict]]:
    """``trajectories.csv``'s rows per vehicle (read once per run)."""
    rows: dict[str, list] = {}
    with (out / "trajectories.csv").open() as fh:
        for r in csv.DictReader(fh):
            rows.setdefault(r["vehicle"], []).append(r)
    return rows


def vehicle_ate(tracks: dict[str, list[dict]]) -> dict[str, float]:
    ate = {}
    for v, rs in tracks.items():
        e = [(float(r["x_est_m"]) - float(r["x_true_m"])) ** 2 + (float(r["y_est_m"]) - float(r["y_true_m"])) ** 2
             for r in rs if r["x_est_m"] not in ("", "nan")]
        d = [(float(r["x_dr_m"]) - float(r["x_true_m"])) ** 2 + (float(r["y_dr_m"]) - float(r["y_true_m"])) ** 2
             for r in rs]
        ate[v] = float(np.sqrt(np.mean(e))) if e else float("nan")
        ate[f"{v}_dr"] = float(np.sqrt(np.mean(d)))
    return ate


def landmarks_offered(out: Path, metrics: dict) -> int:
    """Landmarks the vehicles other than the server detected: what they offer the modem
    (the server's own cross no channel)."""
    server = json.loads((out / "run.json").read_text())["scenario"]["server"]["vehicle"]
    with (out / "landmarks.csv").open() as fh:
        return sum(1 for r in csv.DictReader(fh) if r["vehicle"] != server)


def vehicle_km(tracks: dict[str, list[dict]]) -> dict[str, float]:
    return {v: float(np.sum(np.hypot(*np.diff(np.array([(float(r["x_true_m"]), float(r["y_true_m"])) for r in rs]),
                                                axis=0).T))) / 1000.0 for v, rs in tracks.items()}


def product_bytes(out: Path) -> dict[str, dict[str, int]]:
    """Bytes on air per sending vehicle and product, once per distinct frame."""
    frames: dict[tuple, int] = {}
    with (out / "packets.csv").open() as fh:
        for r in csv.DictReader(fh):
            if r["kind"] == "data" and r["product"] and r["frame_idx"] != "":
                frames.setdefault((r["src"], r["product"], r["msg_id"], r["frame_idx"]), int(r["bytes"]))
    total: dict[str, dict[str, int]] = {}
    for (src, product, _, _), n in frames.items():
        total.setdefault(src, {}).setdefault(product, 0)
        total[src][product] += n
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--keep", type=Path, default=None,
                    help="keep the run folders here and reuse those already complete (default: a temporary folder)")
    ap.add_argument("--mixed-set", action="append", default=[], metavar="KEY=VALUE",
                    help="a scenario override for both mixed runs of each seed (repeatable), e.g. a link setting")
    ap.add_argument("--mixed-only", action="store_true", help="run the mixed scenario only")
    ap.add_argument("--report", default="runs", help="name of the report files under results/sidescan (runs)")
    args = ap.parse_args()
    sets = [a for kv in args.mixed_set for a in ("--set", kv)]
    jobs = []
    for s in args.seeds:
        # (scenario, seed, landmarks discarded, overrides)
        jobs += ([] if args.mixed_only else [("sidescan_targets", s, False, [])]) + [
            ("mixed", s, False, sets), ("mixed", s, True, [*sets, "--set", "server.discard_products=[landmarks]"])]
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(args.jobs) as pool:
        where = args.keep if args.keep is not None else Path(tmp)
        futures = {(sc, s, d): pool.submit(run, sc, s, where / f"{sc}-{s}-{int(d)}", x) for sc, s, d, x in jobs}
        res = {k: f.result() for k, f in futures.items()}
    OUT.mkdir(parents=True, exist_ok=True)
    plain = {f"{k[0]}/{k[1]}/{'discard' if k[2] else 'landmarks'}": {**v, "metrics": {
        kk: vv for kk, vv in v["metrics"].items() if kk in ("ate_m", "dr_ate_m", "landmarks", "sim_time_s",
                                                             "timing", "loop_closures")}} for k, v in res.items()}
    (OUT / f"{args.report}.json").write_text(json.dumps(plain, indent=1, default=float) + "\n")
    (OUT / f"{args.report}.md").write_text(report(res, args.seeds, args.mixed_set, args.report))
    print((OUT / f"{args.report}.md").read_text())


def _realtime(sim_s: float, cpu_s: float | None) -> str:
    return "–" if cpu_s is None else f"{sim_s / cpu_s:.0f}x"


def _f(x: float | None, nd: int = 2) -> str:
    return "–" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{nd}f}"


def report(res: dict, seeds: list[int], mixed_set: list[str] | None = None, name: str = "runs") -> str:
    mixed_set = mixed_set or []
    targets = all(("sidescan_targets", s, False) in res for s in seeds)
    command = ("`python benchmarks/studies/sidescan_runs.py --seeds " + " ".join(map(str, seeds))
               + "".join(f" --mixed-set {kv}" for kv in mixed_set) + ("" if targets else " --mixed-only")
               + ("" if name == "runs" else f" --report {name}") + "`")
    lines = ["# Side-scan runs: detection, navigation, bytes, speed", "",
             command + " (docs/sidescan.md, \"Results\"). Each run in its own process; CPU and peak RSS are the "
             "process's own. Shipped defaults throughout (detector and association fixed before these seeds "
             "were scored)" + (", mixed with the overrides named" if mixed_set else "") + ".", ""]
    if targets:
        lines += _targets_section(res, seeds)
    return "\n".join(lines + _mixed_section(res, seeds)) + "\n"


def _targets_section(res: dict, seeds: list[int]) -> list[str]:
    lines = ["## sidescan_targets", "",
             "| seed | detections | precision | recall | targets seen / found (pass pairs) | associations "
             "(inter-vehicle) | assoc. precision | assoc. recall | ATE (m) | DR ATE (m) | ATE / DR | "
             "landmark bytes on air | bytes / landmark received | bytes / landmark offered | bytes / factor | "
             "real time (sim s / CPU s) | "
             "real time (metrics) | peak RSS (GB) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    ratios, prec, rec = [], [], []
    for s in seeds:
        r = res[("sidescan_targets", s, False)]
        m, lm = r["metrics"], r["metrics"]["landmarks"]
        ratio = m["ate_m"] / m["dr_ate_m"]
        ratios.append(ratio)
        prec.append(lm["precision"])
        rec.append(lm["recall"])
        lines.append(f"| {s} | {lm['detections']} | {_f(lm['precision'])} | {_f(lm['recall'])} | "
                     f"{lm['visible']} / {lm['found']} | {lm['associations']} ({lm['inter_vehicle_associations']}) | "
                     f"{_f(lm['association_precision'])} | {_f(lm['association_recall'])} | {_f(m['ate_m'])} | "
                     f"{_f(m['dr_ate_m'])} | {_f(ratio)} | {lm['bytes_on_air']} | {_f(lm['bytes_per_landmark'], 1)} | "
                     f"{_f(lm['bytes_on_air'] / r['offered'] if r['offered'] else None, 1)} | "
                     f"{_f(lm['bytes_per_constraint'], 1)} | "
                     f"{_realtime(m['sim_time_s'], r['cpu_s'])} | "
                     f"{m['timing']['realtime_factor']:.0f}x | {_f(r['rss_gb'])} |")
    lines += ["", f"Mean over seeds: precision {np.mean(prec):.2f}, recall {np.mean(rec):.2f}, "
              f"ATE / DR {np.mean(ratios):.2f} (per seed {', '.join(f'{x:.2f}' for x in ratios)}).", "",
              "Precision-recall over the Canny high threshold (low = high / 2.25), per seed "
              "`[threshold, precision, recall]`:", ""]
    for s in seeds:
        curve = res[("sidescan_targets", s, False)]["metrics"]["landmarks"]["pr_curve"]
        lines.append(f"- seed {s}: " + ", ".join(f"[{t:g}, {p:.2f}, {q:.2f}]" for t, p, q in curve))
    return lines + [""]


def _mixed_section(res: dict, seeds: list[int]) -> list[str]:
    lines = ["## mixed: the MBES + side-scan vehicle with and without its landmark factors", "",
              f"`{SIDESCAN_VEHICLE}` carries both sonars; the paired run discards landmark messages on receipt "
              "(`server.discard_products=[landmarks]`), so both runs have the same traffic.", "",
              f"| seed | {SIDESCAN_VEHICLE} ATE with / without landmarks (m) | ratio | MBES vehicles' ATE ratio | "
              "landmark detections / precision / associations | landmark B/km | IDO B/km | ratio | "
              "bytes / landmark received | bytes / landmark offered | bytes / landmark factor | "
              "bytes / accepted submap closure |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in seeds:
        a, b = res[("mixed", s, False)], res[("mixed", s, True)]
        lm = a["metrics"]["landmarks"]
        v = SIDESCAN_VEHICLE
        others = sorted(k for k in a["ate"] if not k.endswith("_dr") and k != v)
        mbes = ", ".join(f"{k} {a['ate'][k] / b['ate'][k]:.2f}" for k in others)
        by = a["bytes"].get(v, {})
        km = a["km"][v]
        lmk, ido = by.get("landmarks", 0) / km, by.get("bathy", 0) / km
        lc = a["metrics"]["loop_closures"]
        closures = lc["inter"] + lc["intra"]
        bathy_all = sum(x.get("bathy", 0) for x in a["bytes"].values())
        lines.append(f"| {s} | {_f(a['ate'][v])} / {_f(b['ate'][v])} | {_f(a['ate'][v] / b['ate'][v])} | {mbes} | "
                     f"{lm['detections']} / {_f(lm['precision'])} / {lm['associations']} | {lmk:.0f} | {ido:.0f} | "
                     f"{_f(lmk / ido if ido else None)} | {_f(lm['bytes_per_landmark'], 1)} | "
                     f"{_f(lm['bytes_on_air'] / a['offered'] if a['offered'] else None, 1)} | "
                     f"{_f(lm['bytes_per_constraint'], 1)} | {_f(bathy_all / closures if closures else None, 0)} |")
    return lines


if __name__ == "__main__":
    main()

"""A MAC for ten clients: the fleet scenario's TDMA cycle and what each MAC delivers.

Two parts, both on ``scenarios/fleet.yaml`` (ten AUV clients, a hub vehicle running the
server, one IDO submap per client every 200 s over the 200 bps protocol channel):

1. The airtime budget of the TDMA cycle the scenario resolves to (``slots: auto``,
   ``max_range_m: auto``): per slot the longest frame and the guard, and the whole cycle
   against the 200 s between a client's submaps; beside it the cycle of one 512-byte slot
   per node with a 10 km guard (the ``tdma`` defaults) and the cycle under link ``arq``
   (a control slot for the hub's acknowledgements). Pure arithmetic from the schedule.
2. Missions of ``--hours`` (default 2) with the shipped TDMA, with CSMA (the random initial
   wait of the default scenario) and with the TDMA on a lossless channel, per seed:
   submaps offered and delivered against 0.9 x p_detection x p_decoding, frame outcomes,
   latency, the largest frame sent. Each mission is a ``cslam-sim run`` (command printed).

    python benchmarks/studies/fleet_mac.py --hours 2 --seeds 1

writes results/comms/fleet_mac.md.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cslam_sim.comms.mac import tdma_schedule
from cslam_sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = "scenarios/fleet.yaml"
SUBMAP_PERIOD_S = 200.0
BUDGET_SHARE = 0.9

VARIANTS = {
    "tdma (shipped)": [],
    "csma (initial wait 60 s)": ["comms.mac.kind=csma", "comms.mac.initial_backoff_max_s=60"],
    "tdma, lossless channel": ["comms.channel.p_detection=1", "comms.channel.p_decoding=1"],
    # 5 m cells: IDO submaps up to ~410 bytes; 389-byte frames are the largest whose cycle
    # fits 180 s, so the larger submaps take two frames (two cycles)
    "tdma, 5 m cells, 389-byte frames": ["submaps.resolution_m=5", "comms.modem.max_frame_bytes=389"],
}
DEFAULT_VARIANTS = ["tdma (shipped)", "csma (initial wait 60 s)", "tdma, lossless channel"]


def cycle_rows(overrides: list[str]) -> tuple[list[tuple[str, str, float, float]], object]:
    sc = load_scenario(ROOT / SCENARIO, overrides)
    names = [v.name for v in sc.vehicles]
    return tdma_schedule(sc.comms.mac, names, sc.comms.modem, 1500.0), sc


def budget_section() -> list[str]:
    out = ["## 1. The TDMA cycle's airtime budget", ""]
    schedule, sc = cycle_rows([])
    mac = sc.comms.mac
    out += [(f"Resolved from `{SCENARIO}`: slots for {', '.join(s.node for s in mac.slots)} "
            f"(the hub `{sc.server_vehicle}` only receives, so it has none); largest frame "
            f"{sc.comms.modem.max_frame_bytes} bytes on air; guard range {mac.max_range_m:.0f} m "
            f"(the farthest client-to-hub distance the plans allow, grown by two turning radii, "
            f"+ {mac.range_margin_m:.0f} m)."), ""]
    out += ["| cycle | slots | frames (s) | guards (s) | control frames (s) | cycle (s) | share of 200 s |",
            "|---|---:|---:|---:|---:|---:|---:|"]
    cases = [("shipped: tdma, slots auto, range auto", []),
             ("the same under link arq (hub's ACK slot)", ["comms.link.mode=arq"]),
             ("tdma defaults: a 512-byte slot per node, 10 km guard",
              ["comms.mac.kind=tdma", "comms.modem.max_frame_bytes=512"])]
    for label, ov in cases:
        rows, _ = cycle_rows(ov)
        data = sum(f for _, kind, f, _ in rows if kind == "data")
        control = sum(f for _, kind, f, _ in rows if kind == "control")
        guards = sum(g for *_, g in rows)
        total = data + control + guards
        out.append(f"| {label} | {len(rows)} | {data:.2f} | {guards:.2f} | {control:.2f} | {total:.2f} | "
                   f"{total / SUBMAP_PERIOD_S:.3f} |")
    total = sum(f + g for *_, f, g in schedule)
    verdict = "within" if total <= BUDGET_SHARE * SUBMAP_PERIOD_S else "OVER"
    out += ["", (f"Shipped cycle: {total:.2f} s, {verdict} the {BUDGET_SHARE} x {SUBMAP_PERIOD_S:.0f} s = "
            f"{BUDGET_SHARE * SUBMAP_PERIOD_S:.0f} s budget. (A data slot holds the longest data or control "
            "frame; under link none no control frame is sent.)"), ""]
    return out


def run_variant(overrides: list[str], seed: int, hours: float, out: Path) -> dict:
    sets = [f"duration_s={hours * 3600:g}", "outputs.figures=false", "outputs.replay=false", *overrides]
    cmd = ["cslam-sim", "run", SCENARIO, "--seed", str(seed), "--out", "OUT", "--overwrite", "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    argv = [sys.executable, "-m", "cslam_sim.cli", *cmd[1:]]
    argv[argv.index("OUT")] = str(out)
    t0 = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, check=True)
    wall = time.perf_counter() - t0
    metrics = json.loads((out / "metrics.json").read_text())
    with open(out / "packets.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    frames = [int(r["bytes"]) for r in rows if r["frame_idx"] != ""]  # not the never-sent messages
    multi = {(r["src"], r["msg_id"]) for r in rows if r["frame_idx"] not in ("", "0")}
    return {"cmd": " ".join(cmd), "wall_s": wall, "packets": metrics["packets"],
            "max_frame": max(frames) if frames else 0, "multi_frame_messages": len(multi)}


def runs_section(hours: float, seeds: list[int], variants: list[str]) -> list[str]:
    sc = load_scenario(ROOT / SCENARIO)
    ch = sc.comms.channel
    p = ch.p_detection * ch.p_decoding
    out = ["## 2. Delivery over the 200 bps channel", "",
           (f"Channel: protocol, p_detection = {ch.p_detection:g}, p_decoding = {ch.p_decoding:g}: a frame "
           f"in range decodes with p = {p:.2f}; target delivered >= 0.9 p = {0.9 * p:.3f} of offered "
           "(the lossless rows: every frame). Offered = submap messages the clients queued; messages "
           "still queued or in flight at the end count as lost."), "",
           ("| MAC | seed | offered | delivered | delivered / offered | target | ok frames | collisions | "
           "half-duplex | loss | two-frame messages | largest frame (B) | latency mean (s) | wall (s) |"),
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    commands = []
    with tempfile.TemporaryDirectory() as tmp:
        for label in variants:
            ov = VARIANTS[label]
            for seed in seeds:
                r = run_variant(ov, seed, hours, Path(tmp) / f"{len(commands)}")
                commands.append(r["cmd"])
                pk, c = r["packets"], r["packets"]["frame_causes"]
                ratio = pk["delivered"] / pk["offered"] if pk["offered"] else float("nan")
                target = 1.0 if "lossless" in label else 0.9 * p
                lat = pk["latency_s"]
                out.append(f"| {label} | {seed} | {pk['offered']} | {pk['delivered']} | {ratio:.3f} | "
                           f"{target:.3f} | {c.get('ok', 0)} | {c.get('collision', 0)} | "
                           f"{c.get('half_duplex', 0)} | {c.get('loss', 0)} | {r['multi_frame_messages']} | "
                           f"{r['max_frame']} | {lat if lat is None else f'{lat:.1f}'} | {r['wall_s']:.0f} |")
                print(out[-1], flush=True)
    out += ["", "Commands (OUT: any empty folder):", "", "```"] + commands + ["```", ""]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hours", type=float, default=2.0, help="mission length of the runs (h)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=DEFAULT_VARIANTS,
                    help="the MAC / scenario variants to run")
    ap.add_argument("--budget-only", action="store_true", help="only the airtime budget (no runs)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "comms" / "fleet_mac.md")
    a = ap.parse_args(argv)
    lines = ["# A MAC for ten clients (fleet scenario)", "",
             f"`python benchmarks/studies/fleet_mac.py --hours {a.hours:g} --seeds "
             f"{' '.join(map(str, a.seeds))}{' --budget-only' if a.budget_only else ''}"
             + ("" if a.variants == DEFAULT_VARIANTS else " --variants " + " ".join(f"'{v}'" for v in a.variants))
             + "`", ""]
    lines += budget_section()
    print("\n".join(lines), flush=True)
    if not a.budget_only:
        lines += runs_section(a.hours, a.seeds, a.variants)
    a.out.write_text("\n".join(lines) + "\n")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

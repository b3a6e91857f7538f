"""SIGKILL ``cslam-sim run`` at random moments and check the run folder is never half-made.

Each trial starts ``cslam-sim run`` on a small two-vehicle scenario (600 s mission, TTT
front-end, figures on) and SIGKILLs it after a uniformly random delay within one full
run's wall time (the shorter of two). Odd trials write into a fresh folder (allowed
outcome: no folder, or the new complete run); even trials ``--overwrite`` an existing
complete run made with another seed (allowed: the old complete run, or the new one). A
folder is complete when its ``run.json`` says ``complete`` and every file it lists exists
(``cslam_sim.experiments.run.outputs.is_complete_run``). The phase at the kill is read off
the run's progress output (mission, scoring, saving). Finally one more run into each
folder must succeed and leave no temporary siblings behind. See
docs/outputs.md#run-folder-lifecycle.

    python benchmarks/faults/run_kill.py [--kills 20] [--seed 0] [--out results/outputs/kill_test.md]
"""

from __future__ import annotations

import argparse
import platform
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

from cslam_sim.experiments.run.outputs import is_complete_run, read_run_json

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = {
    "name": "kill-test", "seed": 3, "duration_s": 600,
    "terrain": {"kind": "fractal", "extent_m": [1600, 1600], "mean_depth_m": 120, "relief_m": 60},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [250, 300], "heading_deg": 0,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4}, "altitude_m": 60},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [350, 1350], "heading_deg": -90,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4}, "altitude_m": 60},
    ],
    "submaps": {"pings": 150, "resolution_m": 5, "min_final_pings": 100},
}


def command(scenario: Path, out: Path, seed: int, overwrite: bool) -> list[str]:
    cmd = [sys.executable, "-m", "cslam_sim", "run", str(scenario), "--out", str(out), "--seed", str(seed)]
    return cmd + (["--overwrite"] if overwrite else [])


def phase_of(stderr_text: str) -> str:
    if "saving" in stderr_text:
        return "saving"
    if "mission over" in stderr_text:
        return "scoring"
    if "mission" in stderr_text:
        return "mission"
    return "start-up"


def state_of(out: Path, old_seed: int | None, new_seed: int) -> tuple[str, bool]:
    """(description, allowed)"""
    if not out.exists():
        return "absent", old_seed is None
    if not is_complete_run(out):
        return "INCOMPLETE", False
    seed = (read_run_json(out) or {}).get("seed")
    if seed == new_seed:
        return "new run, complete", True
    if seed == old_seed:
        return "old run, complete", True
    return f"complete, unexpected seed {seed}", False


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "results" / "outputs" / "kill_test.md"))
    args = ap.parse_args()
    rng = random.Random(args.seed)
    work = Path(tempfile.mkdtemp(prefix="cslam-kill-"))
    scenario = work / "kill.yaml"
    scenario.write_text(yaml.safe_dump(SCENARIO))
    try:
        fresh, existing = work / "fresh", work / "existing"
        times = []
        for k in range(2):  # the shorter of two full runs: kills land inside a run, not after it
            t0 = time.monotonic()
            subprocess.run(command(scenario, existing, 100, k == 1), check=True, capture_output=True, cwd=ROOT)
            times.append(time.monotonic() - t0)
        full_s = min(times)
        rows, bad = [], 0
        for k in range(args.kills):
            overwrite = k % 2 == 1
            out = existing if overwrite else fresh
            if not overwrite and fresh.exists():
                shutil.rmtree(fresh)
            old_seed = (read_run_json(existing) or {}).get("seed") if overwrite else None
            new_seed = 200 + k
            delay = rng.uniform(0.0, full_s)
            log = work / f"stderr-{k}.txt"
            with open(log, "w") as err:
                proc = subprocess.Popen(command(scenario, out, new_seed, overwrite), stdout=subprocess.DEVNULL,
                                        stderr=err, cwd=ROOT)
                time.sleep(delay)
                finished = proc.poll() is not None
                proc.send_signal(signal.SIGKILL)
                proc.wait()
            state, ok = state_of(out, old_seed, new_seed)
            left = sorted(p.name for p in work.iterdir() if p.name.startswith(out.name + "."))
            bad += not ok
            rows.append((k + 1, "overwrite" if overwrite else "fresh", f"{delay:.2f}",
                         "finished" if finished else phase_of(log.read_text()), state,
                         ", ".join(left) or "-", "ok" if ok else "FAIL"))
            print(" | ".join(map(str, rows[-1])), flush=True)
        # the next run into each folder cleans up and completes
        clean = True
        for out, overwrite in ((fresh, True), (existing, True)):
            res = subprocess.run(command(scenario, out, 999, overwrite), capture_output=True, text=True, cwd=ROOT,
                                 check=False)
            left = [p.name for p in work.iterdir() if p.name.startswith(out.name + ".")]
            clean &= res.returncode == 0 and is_complete_run(out) and not left
    finally:
        shutil.rmtree(work, ignore_errors=True)
    lines = [
        "# SIGKILL during `cslam-sim run`: the run folder is absent or complete",
        "",
        f"Produced by `python benchmarks/faults/run_kill.py --kills {args.kills} --seed {args.seed}` on "
        f"{platform.node() or 'this machine'} (Python {platform.python_version()}). The shorter of two "
        f"full runs took {full_s:.1f} s wall; each kill comes after a uniform random delay within "
        "that time (on a loaded machine a run can finish first: phase `finished`).",
        "",
        f"**{args.kills - bad} of {args.kills} kills left an allowed state** (no folder or a complete run; "
        "with `--overwrite` the old or the new complete run). Leftover temporary siblings "
        "(`DIR.partial-<pid>`) are listed; the next run removed them and completed: "
        f"**{'yes' if clean else 'NO'}**.",
        "",
        "| kill | into | delay (s) | phase at kill | run folder after | siblings left | check |",
        "|---|---|---|---|---|---|---|",
        *("| " + " | ".join(map(str, r)) + " |" for r in rows),
        "",
    ]
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text("\n".join(lines))
    print(f"{args.kills - bad}/{args.kills} allowed; clean-up {'ok' if clean else 'FAILED'} -> {args.out}")
    return 0 if bad == 0 and clean else 1


if __name__ == "__main__":
    sys.exit(main())

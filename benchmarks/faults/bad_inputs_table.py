"""Run every known bad-input case through the real command line and tabulate exit code and
message (docs/scenario.md#validation). Each must exit 2 with one line and no traceback.

    python benchmarks/faults/bad_inputs_table.py [--out results/outputs/bad_inputs.md]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
SMALL = {
    "name": "small", "seed": 3, "duration_s": 1500,
    "terrain": {"kind": "fractal", "extent_m": [1600, 1600], "mean_depth_m": 120, "relief_m": 60},
    "vehicles": [
        {"name": "a", "plan": {"kind": "lawnmower", "origin": [250, 300], "leg_length_m": 1000,
                               "spacing_m": 180, "legs": 4}, "altitude_m": 60},
        {"name": "b", "plan": {"kind": "lawnmower", "origin": [350, 1350], "heading_deg": -90,
                               "leg_length_m": 1000, "spacing_m": 180, "legs": 4}, "altitude_m": 60},
    ],
    "submaps": {"pings": 150, "resolution_m": 5, "min_final_pings": 100},
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "outputs" / "bad_inputs.md"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="cslam-bad-") as tmp:
        t = Path(tmp)
        s = t / "s.yaml"
        s.write_text(yaml.safe_dump(SMALL))
        (t / "empty.yaml").write_text("")
        (t / "binary.yaml").write_bytes(Path(sys.executable).resolve().read_bytes()[:4096])
        (t / "afolder").mkdir()
        (t / "afile").write_text("x")
        done = t / "done"
        done.mkdir()
        (done / "run.json").write_text("{}")
        sweep = ROOT / "benchmarks" / "cslam" / "ideal.sweep.yaml"
        cases = [
            ("`vehicles.0.start_time_s=1e6`", ["run", s, "--out", t / "o", "--set", "vehicles.0.start_time_s=1e6"]),
            ("`submaps.resolution_m=1000`", ["run", s, "--out", t / "o", "--set", "submaps.resolution_m=1000"]),
            ("`submaps.resolution_m=0.01`", ["run", s, "--out", t / "o", "--set", "submaps.resolution_m=0.01"]),
            ("`duration_s=inf`", ["run", s, "--out", t / "o", "--set", "duration_s=inf"]),
            ("`duration_s=.nan`", ["validate", s, "--set", "duration_s=.nan"]),
            ("a binary file as the scenario", ["run", t / "binary.yaml", "--out", t / "o"]),
            ("a folder as the scenario", ["run", t / "afolder", "--out", t / "o"]),
            ("an empty scenario file", ["run", t / "empty.yaml", "--out", t / "o"]),
            ("`run --out \"\"`", ["run", s, "--out", ""]),
            ("`run --out` an existing run", ["run", s, "--out", done]),
            ("`run --out` an existing file", ["run", s, "--out", t / "afile"]),
            ("`sweep --out` an existing file", ["sweep", sweep, "--out", t / "afile", "--dry-run"]),
            ("`codecs --submaps 0`", ["codecs", "--submaps", "0", "--out", t / "c"]),
        ]
        rows, ok_all = [], True
        for name, cmd in cases:
            res = subprocess.run([sys.executable, "-m", "cslam_sim", *map(str, cmd)], capture_output=True,
                                 text=True, cwd=ROOT, timeout=600, check=False)
            lines = res.stderr.strip().splitlines()
            ok = res.returncode == 2 and len(lines) == 1 and "Traceback" not in res.stderr
            ok_all &= ok
            msg = (lines[0] if lines else "").replace(tmp, "TMP").replace("|", "\\|")
            rows.append(f"| {name} | {res.returncode} | `{msg}` | {'ok' if ok else 'FAIL'} |")
        big = t / "big.yaml"
        big.write_text(yaml.safe_dump({**SMALL, "duration_s": 1e9, "server": {"frontend": {"kind": "none"}}}))
        res = subprocess.run([sys.executable, "-m", "cslam_sim", "validate", str(big)], capture_output=True,
                             text=True, cwd=ROOT, timeout=600, check=False)
        rows.append(f"| `duration_s: 1e9` (valid) | {res.returncode} | `{res.stdout.strip().replace(tmp, 'TMP')}` "
                    f"| {'ok' if res.returncode == 0 else 'FAIL'} |")
    text = "\n".join([
        "# Bad input: exit code and message of every known case",
        "",
        "Produced by `python benchmarks/faults/bad_inputs_table.py` (each case run through the real "
        "command line; `TMP` = a temporary folder). Every refusal exits 2 with one line on "
        "stderr and no traceback; `duration_s: 1e9` is valid and the mission ends when the "
        "plans end.",
        "",
        "| case | exit | message | check |",
        "|---|---|---|---|",
        *rows,
        "",
    ])
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    print(text)
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(main())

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

from cslam_sim.testing.edge_cases import SMALL, bad_input_commands

ROOT = Path(__file__).resolve().parents[2]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "outputs" / "bad_inputs.md"))
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="cslam-bad-") as tmp:
        t = Path(tmp)
        cases = bad_input_commands(t, ROOT / "benchmarks" / "papers" / "cslam" / "ideal.sweep.yaml")
        rows, ok_all = [], True
        for name, cmd in cases:
            res = subprocess.run([sys.executable, "-m", "cslam_sim", *cmd], capture_output=True,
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

"""Whole-run CPU time of a mission, this checkout against an earlier commit.

    python benchmarks/speed/run_cpu.py --before 1525a08 [--seeds 1 2] [--repeats 1] [--out FILE]
        [--scenario scenarios/NAME.yaml] [--set KEY=VALUE ...] [--figures]

Each run is ``cslam-sim run scenarios/default.yaml --seed S --no-figures --quiet`` (or the
``--scenario`` named, with its ``--set`` overrides and, with ``--figures``, its figures) in its
own process, pinned to one thread (OMP/OpenBLAS/MKL = 1), from the earlier commit's tree
(a temporary ``git worktree``) and from this checkout, alternating, so both see the same
machine load. CPU time is the child's user + system time (``resource.getrusage``).
Every pair's ``metrics.json`` is compared with the wall-clock timing removed: the table
says whether they are identical. The report gives the ratio of the totals and the median
of the pairs' ratios. Writes results/speed/run_cpu.md (or ``--out``).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


def run_once(tree: Path, seed: int, out: Path, scenario: str = "scenarios/default.yaml",
             sets: tuple[str, ...] = (), figures: bool = False) -> tuple[float, float]:
    """(CPU s, wall s) of one run of ``scenario`` (relative to the tree) from the code in ``tree``."""
    env = {**os.environ, **ONE_THREAD, "PYTHONPATH": str(tree)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    extra = [a for kv in sets for a in ("--set", kv)] + ([] if figures else ["--no-figures"])
    subprocess.run([sys.executable, "-m", "cslam_sim", "run", str(tree / scenario),
                    "--seed", str(seed), "--out", str(out), "--quiet", *extra],
                   env=env, check=True, cwd=tempfile.gettempdir())
    wall = time.perf_counter() - w0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def untimed(path: Path) -> dict:
    """metrics.json without its wall-clock section."""
    data = json.loads((path / "metrics.json").read_text())
    data.pop("timing", None)
    return data


def same_metrics(a: Path, b: Path) -> bool:
    """Equal on every key both have (keys new in ``b`` are allowed)."""
    old, new = untimed(a), untimed(b)

    def sub(o: object, n: object) -> bool:
        if isinstance(o, dict) and isinstance(n, dict):
            return all(k in n and sub(v, n[k]) for k, v in o.items())
        return o == n or (o != o and n != n)  # NaN equals NaN here

    return sub(old, new)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--before", required=True, help="git revision to compare against")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--out", type=Path, default=ROOT / "results/speed/run_cpu.md")
    ap.add_argument("--scenario", default="scenarios/default.yaml",
                    help="scenario file, relative to each tree (default: scenarios/default.yaml)")
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario override for both trees (repeatable)")
    ap.add_argument("--figures", action="store_true", help="write the figures too (a whole run)")
    args = ap.parse_args(argv)
    how = {"scenario": args.scenario, "sets": tuple(args.sets), "figures": args.figures}
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True, check=True).stdout.strip()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        old_tree = Path(tmp) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old_tree), args.before],
                       check=True, capture_output=True)
        try:
            for seed in args.seeds:
                for rep in range(args.repeats):
                    out_b, out_a = Path(tmp) / f"b{seed}_{rep}", Path(tmp) / f"a{seed}_{rep}"
                    cpu_b, wall_b = run_once(old_tree, seed, out_b, **how)
                    cpu_a, wall_a = run_once(ROOT, seed, out_a, **how)
                    rows.append((seed, rep, cpu_b, cpu_a, wall_b, wall_a, same_metrics(out_b, out_a)))
                    sim_s = json.loads((out_a / "metrics.json").read_text()).get("sim_time_s")
                    print(f"seed {seed}: before {cpu_b:.1f} s CPU, after {cpu_a:.1f} s "
                          f"({cpu_a / cpu_b:.2f}x); metrics identical: {rows[-1][-1]}", flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old_tree)],
                           check=False, capture_output=True)
    total_b = sum(r[2] for r in rows)
    total_a = sum(r[3] for r in rows)
    options = "".join(f" --set {kv}" for kv in args.sets) + (" --figures" if args.figures else "")
    if args.scenario != "scenarios/default.yaml":
        options = f" --scenario {args.scenario}" + options
    lines = [
        f"# Whole-run CPU time of {Path(args.scenario).stem}",
        "",
        f"`python benchmarks/speed/run_cpu.py --before {args.before} --seeds {' '.join(map(str, args.seeds))}"
        f" --repeats {args.repeats}{options}` (after = {head}); one thread, runs alternating before/after.",
        "",
        "| seed | repeat | CPU before (s) | CPU after (s) | after / before | wall before (s) | wall after (s) | metrics.json identical |",
        "|---:|---:|---:|---:|---:|---:|---:|:---|",
    ]
    lines += [f"| {s} | {r} | {cb:.1f} | {ca:.1f} | {ca / cb:.2f} | {wb:.1f} | {wa:.1f} | {'yes' if ok else 'NO'} |"
              for s, r, cb, ca, wb, wa, ok in rows]
    ratios = sorted(r[3] / r[2] for r in rows)
    median = statistics.median(ratios)
    lines += ["", f"All runs: {total_b:.1f} s before, {total_a:.1f} s after: **{total_a / total_b:.2f}x**; "
              f"median of the {len(rows)} pairs' ratios **{median:.3f}x** (range {ratios[0]:.3f}–{ratios[-1]:.3f}).",
              ""]
    if sim_s:
        wall_a = sum(r[5] for r in rows)
        lines += [(f"Simulated {sim_s:.0f} s per run: after, {sim_s * len(rows) / total_a:.1f}x real time per CPU "
                   f"second ({sim_s * len(rows) / wall_a:.1f}x by the wall clock); before, "
                   f"{sim_s * len(rows) / total_b:.1f}x."), ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print(f"wrote {args.out}")
    return 0 if all(r[-1] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

"""``cslam-sim sweep SWEEP.yaml --out DIR [--workers N] [--scheduler local|ADDRESS]
[--set KEY.PATH=VALUE ...]``: a Monte Carlo sweep (docs/sweeps.md).

Exit 0 when every run is ``ok``, 1 when some failed (the others are recorded), 2 on a bad
sweep file, 128 + the signal number when stopped by SIGTERM or SIGINT (re-running the same
command resumes).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cslam_sim.errors import ConfigError, OutputError, write_failure


def register(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="Monte Carlo sweep over seeds, variants and a grid of overrides")
    p.add_argument("sweep", help="sweep YAML (docs/sweeps.md)")
    p.add_argument("--out", required=True, help="output folder (re-running the command resumes it)")
    p.add_argument("--workers", type=int, default=1,
                   help="local worker processes, or the LocalCluster's workers with --scheduler local")
    p.add_argument("--scheduler", default=None, metavar="local|ADDRESS",
                   help="run on Dask: 'local' starts a LocalCluster, tcp://host:port uses a running "
                        "scheduler (needs the [distributed] extra)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override a scenario leaf in every run, after the sweep file's own "
                        "overrides (repeatable; '*' matches every list item)")
    p.add_argument("--retry-failed", action="store_true", help="run again the runs recorded as failed")
    p.add_argument("--no-score-cache", dest="score_cache", action="store_false",
                   help="score every run afresh instead of reusing the scores of clouds another "
                        "run of the sweep already scored (OUT/score_cache/; same metrics either way)")
    p.add_argument("--dry-run", action="store_true", help="only validate and write plan.yaml")
    p.add_argument("--quiet", action="store_true", help="no progress bar or summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cslam_sim.experiments.sweep.executors import SweepInterrupted, check_scheduler, early_workers, stop_on_signals

    out = Path(args.out)
    if args.scheduler:
        check_scheduler(args.scheduler)
    if str(args.out).strip() == "":
        raise ConfigError("--out", "empty path; give the sweep folder")
    if out.exists() and not out.is_dir():
        raise ConfigError(str(out), "exists and is not a folder")
    # local workers start first, forked (Linux) from this process while it is single-threaded
    ahead = 0 if (args.dry_run or args.scheduler) else args.workers
    try:
        with stop_on_signals(), early_workers(ahead) as started:
            from cslam_sim.experiments.sweep.runner import run_sweep
            from cslam_sim.experiments.sweep.plan import plan_sweep, write_plan

            if args.dry_run:
                runs = plan_sweep(args.sweep, args.overrides)
                path = write_plan(runs, out)
                print(f"{len(runs)} runs planned -> {path}")
                return 0
            runs, records = run_sweep(args.sweep, out, args.overrides, workers=args.workers,
                                      scheduler=args.scheduler, progress=not args.quiet,
                                      retry_failed=args.retry_failed, score_cache=args.score_cache,
                                      started=started)
    except OSError as exc:
        reason = write_failure(exc)
        if reason is None:
            raise
        where = exc.filename if isinstance(exc.filename, str) else str(out)
        raise OutputError(where, f"cannot be written: {reason}; the runs recorded in runs.jsonl "
                                 "are kept and the same command resumes") from None
    except SweepInterrupted as exc:
        journal = out / "runs.jsonl"
        kept = (f"finished runs are kept in {journal}" if journal.is_file() and journal.stat().st_size
                else "no run had finished")
        print(f"interrupted by {exc}: {kept}; run the same command again to resume", file=sys.stderr)
        return 128 + exc.signum
    failed = [r for r in records if r.get("status") != "ok"]
    if not args.quiet:
        print((out / "summary.md").read_text())
    if failed:
        print(f"{len(failed)} of {len(runs)} runs failed (tracebacks in {out / 'failed'}/); "
              "--retry-failed runs them again", file=sys.stderr)
        return 1
    return 0

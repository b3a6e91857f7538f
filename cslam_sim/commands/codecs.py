"""``cslam-sim codecs``: the compression benchmark (ID(O) paper §VIII-A, Fig. 10 and
Table III; docs/codecs_benchmark.md).

Generates the submaps of a mission over a seabed not used for training (default: the
``scenarios/default.yaml`` fractal seabed with 140-ping submaps, ≥ 100 submaps), runs
every codec over Table I's parameter ranges and writes into ``--out``:
``codecs.csv`` (docs/codecs_benchmark.md columns + ``setting``), ``fig10_*.png``,
``summary.md`` (Table III-style rows, target checks) and ``summary.json`` (the aggregated
rows). ``--features legacy`` scores features with the earlier definitions (dense TSD
keypoints, shape-only descriptors), so earlier results stay reproducible.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path

from cslam_sim.errors import ConfigError

DEFAULT_SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "default.yaml"
DEFAULT_OVERRIDES = ("submaps.pings=140",)
"""140-ping submaps give 102 submaps over the default 80-minute, three-vehicle mission."""
QUICK_OVERRIDES = ("submaps.pings=140", "duration_s=1500")
QUICK_SUBMAPS = 12


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "codecs", help="compression benchmark: every codec x setting x submap (Fig. 10, Table III)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", type=Path, default=Path("results/codecs"), help="output folder")
    p.add_argument("--quick", action="store_true",
                   help=f"a short mission, {QUICK_SUBMAPS} submaps and a subset of the sweep (< 2 min)")
    p.add_argument("--scenario", type=Path, default=None,
                   help="scenario YAML whose submaps are the test set (default: scenarios/default.yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="scenario override (repeatable); replaces the built-in submap override")
    p.add_argument("--methods", nargs="+", default=None,
                   help="subset of png jpeg jpeg2000 sgp quadtree pca pca-smooth pca-plus1 ido")
    p.add_argument("--seed", type=int, default=None, help="scenario seed override")
    p.add_argument("--submaps", type=int, default=None, help="use at most this many submaps")
    p.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--features", choices=("paper", "legacy"), default="paper",
                   help="feature mode of NMF/FPR/FMR: paper (selective TSD keypoints, depth-carrying "
                        "descriptors; default) or legacy (the earlier dense, shape-only definitions)")
    p.set_defaults(func=run)


_METHODS = ("png", "jpeg", "jpeg2000", "sgp", "quadtree", "pca", "pca-smooth", "pca-plus1", "ido")


def _json_safe(v: object) -> object:
    return None if isinstance(v, float) and not math.isfinite(v) else v


def run(args: argparse.Namespace) -> int:
    from cslam_sim.core.progress import progress_bar
    from cslam_sim.experiments.codec_bench.aggregate import aggregate
    from cslam_sim.experiments.codec_bench.pool import available_items, default_sweep, run_benchmark, submap_grids
    from cslam_sim.experiments.codec_bench.table import write_csv
    from cslam_sim.experiments.codec_bench.verdicts import summary_markdown, target_rows
    from cslam_sim.plots.codecs import write_plots

    if args.methods:
        bad = [m for m in args.methods if m not in _METHODS]
        if bad:
            raise ConfigError("--methods", f"unknown method(s) {', '.join(bad)}; known: {', '.join(_METHODS)}")
    if args.workers < 1:
        raise ConfigError("--workers", "must be >= 1")
    if args.submaps is not None and args.submaps < 1:
        raise ConfigError("--submaps", "must be >= 1")
    scenario = args.scenario or DEFAULT_SCENARIO
    if not Path(scenario).is_file():
        raise ConfigError(str(scenario), "scenario file not found")
    overrides = list(args.overrides) or list(QUICK_OVERRIDES if args.quick else DEFAULT_OVERRIDES)
    limit = args.submaps if args.submaps is not None else (QUICK_SUBMAPS if args.quick else None)
    try:
        args.out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(str(args.out), f"cannot create the output folder ({exc.strerror})") from None

    start = time.perf_counter()
    items, skipped = available_items(default_sweep(args.quick, args.methods))
    notes = [f"skipped {m}: {why}" for m, why in skipped.items()]
    for n in notes:
        print(n, file=sys.stderr)
    print(f"generating submaps of {scenario} ({' '.join(overrides)}) ...", file=sys.stderr, flush=True)
    grids = submap_grids(scenario, overrides, seed=args.seed, limit=limit)
    if not grids:
        raise ConfigError(str(scenario), "the scenario produced no usable submaps")
    t_gen = time.perf_counter() - start
    with progress_bar(len(grids), f"{len(items)} settings x {len(grids)} submaps", unit="submap") as bar:
        rows = run_benchmark(grids, items, workers=args.workers, progress=bar.update,
                                features=args.features)
    failed = [r for r in rows if r.get("error")]
    if failed:
        kinds = sorted({(r["method"], r["error"][:120]) for r in failed})
        notes += [f"{len(failed)} evaluations failed, e.g. " + "; ".join(f"{m}: {e}" for m, e in kinds[:3])]
    n_rows = write_csv(rows, args.out / "codecs.csv")
    agg = aggregate(rows)
    if not args.no_plots:
        write_plots(agg, args.out)
    elapsed = time.perf_counter() - start
    command = "cslam-sim codecs " + " ".join(sys.argv[2:]) if sys.argv[1:2] == ["codecs"] else "cslam-sim codecs"
    cells = [g.z.size for _, g in grids]
    header = (f"# Codec benchmark\n\nProduced by `{command}` on {platform.node() or 'this machine'} "
              f"({args.workers} workers) in {elapsed:.0f} s (submap generation {t_gen:.0f} s).\n"
              f"Scenario `{Path(scenario).name}` with `{' '.join(overrides)}`; {len(grids)} submaps "
              f"(median {sorted(cells)[len(cells) // 2]} cells); {len(items)} settings; {n_rows} rows "
              f"in `codecs.csv`; feature mode `{args.features}`."
              f"{' QUICK run (subset of the sweep).' if args.quick else ''}")
    (args.out / "summary.md").write_text(summary_markdown(agg, header, notes))
    # the default is named as it stands in the repository, not by this machine's path to it
    shown = str(args.scenario) if args.scenario else "scenarios/default.yaml"
    summary = {"command": command, "scenario": shown, "overrides": overrides, "quick": bool(args.quick),
               "features": args.features,
               "submaps": len(grids), "elapsed_s": elapsed, "notes": notes,
               "settings": [{k: _json_safe(v) for k, v in a.items()} for a in agg.values()],
               "targets": [{k: _json_safe(v) for k, v in t.items()} for t in target_rows(agg)]}
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(f"wrote {n_rows} rows to {args.out / 'codecs.csv'} and the summary in {elapsed:.0f} s")
    return 0

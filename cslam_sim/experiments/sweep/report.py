"""``cslam-sim report DIR``: the statistics of a finished sweep, from its ``runs.csv``.

Writes ``DIR/report.md`` and ``DIR/figures/*.png`` in the form of the ID(O) paper's Monte
Carlo figures (Section VIII-D/E, Figs. 13, 17, 18): each reported metric against each
grid axis (packet loss, DR noise, ...), one line per variant (codec) with ±1 std error bars
over seeds, one panel per value of the other axes.

``report.md`` holds, per metric, mean ± std and the run count per cell (variant × grid
point), and the paired per-seed ratios of each variant to a reference variant (``png``,
the lossless codec, when present): in each grid point, the ratio ``variant / reference``
of every seed both ran, their mean and a bootstrap 95 % percentile interval (2000
resamples of the seeds, ``numpy.random.default_rng(0)`` per cell, so the report is
reproducible). Seeds pair runs exactly: the same seed draws the same DR noise, sensing
noise and lost submaps under every codec.

``runs.csv`` columns are ``run_id, variant, seed, <grid axes>, status`` then the metrics
under dotted names; only ``ok`` runs enter the statistics. Metrics absent from the table
are listed as missing, not invented.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from cslam_sim.errors import ConfigError

BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0

SERVER_TIME = "derived.server_wall_s_per_submap"
"""Derived column: server SLAM seconds per submap it fused (see :func:`add_derived`)."""
SERVER_CPU = "derived.server_cpu_s_per_submap"
"""Derived column: server CPU seconds per submap it fused (see :func:`add_derived`)."""


@dataclass(frozen=True)
class ReportMetric:
    column: str
    label: str
    note: str = ""


REPORT_METRICS = (
    ReportMetric("server_map.consistency_cbee_m", "server map consistency error, CBEE (m)",
                 "Consistency-based error (Roman & Singh 2006, the paper's consistency error) "
                 "of the maps the server holds (its own and the codec-restored ones, at its "
                 "optimised anchors): the paper's population (Fig. 13a); docs/sweeps.md."),
    ReportMetric("consistency_cbee_m", "re-navigated consistency error, CBEE (m)",
                 "The same error over every vehicle's raw soundings placed with the estimate "
                 "(lost submaps included, no codec error)."),
    ReportMetric("consistency_error_m", "plane-fit consistency (m)",
                 "Roman & Singh (2005) surface variance of the estimate's map: the project's "
                 "earlier consistency score, not the paper's (docs/metrics.md)."),
    ReportMetric("server_map.map_error_m", "server map error (m)",
                 "Mean |depth error| of the server's map vs the true seabed (Fig. 17a)."),
    ReportMetric("map_error_m", "fused map error (m)",
                 "Mean |depth error| of all vehicles' submaps placed with the estimate."),
    ReportMetric("loop_closures.inliers", "inlier loop closures",
                 "Accepted loop closures that are true (Fig. 17b)."),
    ReportMetric("loop_closures.inlier_rate", "inlier rate",
                 "Inliers / accepted loop closures (Fig. 18a)."),
    ReportMetric(SERVER_CPU, "server CPU per fused submap (s)",
                 "Server process CPU seconds receiving submaps (decode, front-end, back-end, "
                 "store; `timing.server_cpu_s`) per submap it fused (its own and those "
                 "delivered, `packets.submaps_fused`): the compute cost, not inflated by "
                 "other processes on the machine (Figs. 13b, 18b)."),
    ReportMetric(SERVER_TIME, "server time per fused submap (s)",
                 "Server SLAM wall seconds (decode + front-end + back-end, `timing.stages_s.server`) "
                 "per submap it fused (its own and those delivered, `packets.submaps_fused`); "
                 "wall-clock, measured in a worker pinned to one thread, so close to CPU time "
                 "on an unloaded machine (Figs. 13b, 18b)."),
)
"""The metrics the report shows, in order."""

AXIS_LABELS = {
    "comms.map_loss": "packet loss (share of submaps lost)",
    "dr_noise": "DR noise level (eq. 22)",
    "p_frame": "p_detection = p_decoding",
}

LEAD = ("run_id", "variant", "seed")


# -- reading ---------------------------------------------------------------------------

def read_runs(path: Path) -> tuple[pd.DataFrame, list[str]]:
    """``runs.csv`` and its grid axes (the columns between ``seed`` and ``status``); lines
    that cannot be read are left out (:func:`read_runs_checked` says which)."""
    df, axes, _problems = read_runs_checked(path)
    return df, axes


def read_runs_checked(path: Path) -> tuple[pd.DataFrame, list[str], list[str]]:
    """``runs.csv`` read defensively: the table of its readable rows, its grid axes and one
    line per row left out (``runs.csv:LINE: what is wrong``). A row is left out when its
    number of cells differs from the header's, its ``seed`` is not an integer, its
    ``status`` is neither ``ok`` nor ``failed``, or it is a last line without its line end
    (cut short by a kill). A missing, empty or headerless file is a ``ConfigError``."""
    import csv
    import io

    if not path.exists():
        raise ConfigError(str(path), "file not found (run the sweep first)")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(str(path), "not a text file, so not a runs table") from None
    except OSError as exc:
        raise ConfigError(str(path), f"cannot be read ({exc.strerror or exc})") from None
    if not text.strip():
        raise ConfigError(str(path), "is empty: not a sweep's runs table (it needs at least its header)")
    lines = text.splitlines(keepends=True)
    try:
        head = next(csv.reader([lines[0]]))
    except csv.Error as exc:
        raise ConfigError(f"{path}:1", f"unreadable header ({exc})") from None
    if head[:3] != list(LEAD) or "status" not in head:
        raise ConfigError(str(path), "not a sweep's runs.csv (needs run_id, variant, seed, ..., status)")
    status_at = head.index("status")
    good, problems = [lines[0] if lines[0].endswith("\n") else lines[0] + "\n"], []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        where = f"{path}:{number}"
        if number == len(lines) and not line.endswith(("\n", "\r")):
            problems.append(f"{where}: the last line has no line end (cut short by a kill?); left out")
            continue
        try:
            cells = next(csv.reader([line]))
        except csv.Error as exc:
            problems.append(f"{where}: unreadable CSV ({exc}); left out")
            continue
        if len(cells) != len(head):
            problems.append(f"{where}: {len(cells)} cells where the header has {len(head)}; left out")
            continue
        if not cells[2].strip().lstrip("-").isdigit():
            problems.append(f"{where}: seed {cells[2]!r} is not an integer; left out")
            continue
        if cells[status_at] not in ("ok", "failed"):
            problems.append(f"{where}: status {cells[status_at]!r} is neither ok nor failed; left out")
            continue
        good.append(line)
    try:
        df = pd.read_csv(io.StringIO("".join(good)))
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise ConfigError(str(path), f"not a readable runs table ({exc})") from None
    cols = list(df.columns)
    axes = cols[3:cols.index("status")]
    return df, axes, problems


def add_derived(df: pd.DataFrame) -> pd.DataFrame:
    """Add :data:`SERVER_TIME` and :data:`SERVER_CPU` where their inputs exist."""
    out = df.copy()
    if "packets.submaps_fused" not in out.columns:
        return out
    fused = pd.to_numeric(out["packets.submaps_fused"], errors="coerce").where(lambda f: f > 0)
    if "timing.server_cpu_s" in out.columns:
        out[SERVER_CPU] = pd.to_numeric(out["timing.server_cpu_s"], errors="coerce") / fused
    stage = "timing.stages_s.server"
    parts = ["timing.stages_s.server_decode", "timing.stages_s.server_frontend",
             "timing.stages_s.server_backend"]
    if stage in out.columns:
        server = pd.to_numeric(out[stage], errors="coerce")
    elif all(p in out.columns for p in parts):
        server = sum(pd.to_numeric(out[p], errors="coerce") for p in parts)
    else:
        return out
    out[SERVER_TIME] = server / fused
    return out


# -- statistics ------------------------------------------------------------------------

def bootstrap_mean_ci(values: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES,
                      seed: int = BOOTSTRAP_SEED) -> tuple[float, float, float]:
    """Mean of ``values`` and its bootstrap 95 % percentile interval."""
    v = np.asarray(values, float)
    if v.size == 0:
        return math.nan, math.nan, math.nan
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(v.mean()), float(lo), float(hi)


def cell_points(df: pd.DataFrame, axes: list[str]) -> list[tuple]:
    """The grid points present, in the order they first appear."""
    if not axes:
        return [()]
    return [tuple(r) for r in df[axes].drop_duplicates().itertuples(index=False)]


def _in_point(df: pd.DataFrame, axes: list[str], point: tuple) -> pd.DataFrame:
    mask = np.ones(len(df), bool)
    for a, v in zip(axes, point):
        mask &= (df[a] == v).to_numpy()
    return df[mask]


def cell_stats(ok: pd.DataFrame, axes: list[str], column: str) -> pd.DataFrame:
    """Mean, std (ddof 1) and count of ``column`` per variant × grid point."""
    rows = []
    for variant in ok["variant"].drop_duplicates():
        sub = ok[ok["variant"] == variant]
        for point in cell_points(ok, axes):
            vals = pd.to_numeric(_in_point(sub, axes, point)[column], errors="coerce").dropna()
            rows.append({"variant": variant, **dict(zip(axes, point)), "mean": vals.mean() if len(vals) else math.nan,
                         "std": vals.std(ddof=1) if len(vals) > 1 else math.nan, "n": len(vals)})
    return pd.DataFrame(rows)


def paired_ratios(ok: pd.DataFrame, axes: list[str], column: str, variant: str,
                  reference: str, point: tuple) -> np.ndarray:
    """Per-seed ``variant / reference`` ratios of ``column`` at one grid point (seeds both
    ran, finite values, non-zero reference)."""
    here = _in_point(ok, axes, point)

    def by_seed(v: str) -> pd.Series:
        sel = here[here["variant"] == v]
        return pd.Series(pd.to_numeric(sel[column], errors="coerce").to_numpy(), index=sel["seed"].to_numpy())

    a, b = by_seed(variant), by_seed(reference)
    seeds = sorted(set(a.index) & set(b.index))
    r = np.array([a[s] / b[s] if np.isfinite(a[s]) and np.isfinite(b[s]) and b[s] != 0 else np.nan
                  for s in seeds], float)
    return r[np.isfinite(r)]


# -- the report ------------------------------------------------------------------------

def _fmt(x: float, digits: int = 3) -> str:
    return "n/a" if x is None or not np.isfinite(x) else f"{x:.{digits}g}"


def _point_label(axes: list[str], point: tuple) -> str:
    return ", ".join(f"{a}={v}" for a, v in zip(axes, point)) if axes else "all runs"


def write_report(run_dir: str | Path, reference: str | None = None, figures: bool = True,
                 problems: list[str] | None = None) -> Path:
    """Write ``report.md`` (and the figures) for the sweep in ``run_dir``; returns its path.
    Rows of ``runs.csv`` that cannot be read are left out and named in ``report.md`` and
    in ``problems`` (when given, it is extended)."""
    run_dir = Path(run_dir)
    df, axes, skipped = read_runs_checked(run_dir / "runs.csv")
    if problems is not None:
        problems.extend(skipped)
    df = add_derived(df)
    ok = df[df["status"] == "ok"]
    variants = list(df["variant"].drop_duplicates())
    if reference is not None and reference not in variants:
        raise ConfigError("--reference", f"{reference!r} is not a variant of this sweep ({', '.join(variants)})")
    if reference is None and len(variants) > 1:
        reference = "png" if "png" in variants else variants[0]
    present = [m for m in REPORT_METRICS if m.column in df.columns]
    missing = [m for m in REPORT_METRICS if m.column not in df.columns]

    written: list[Path] = []
    if figures:
        from cslam_sim.plots.sweep import save_sweep_figures

        written = save_sweep_figures(run_dir / "figures", ok, axes, present, AXIS_LABELS)

    n_failed = int((df["status"] != "ok").sum())
    lines = [f"# Sweep report: {run_dir.name}", "",
             f"{len(df)} runs in `runs.csv`: {len(ok)} ok, {n_failed} failed. "
             f"Variants: {', '.join(variants)}. "
             + (f"Grid: {'; '.join(f'`{a}` = {sorted(df[a].unique().tolist())}' for a in axes)}. "
                if axes else "No grid axes. ")
             + f"Seeds per cell: {_seeds_per_cell(df, axes)}.", ""]
    if skipped:
        lines += [f"Lines of `runs.csv` left out ({len(skipped)}; the report holds the readable rows):", ""]
        lines += [f"- {p}" for p in skipped] + [""]
    if df.empty:
        lines += ["No run in `runs.csv` yet: nothing to report.", ""]
    if n_failed:
        lines += ["Failed runs (not in the statistics; tracebacks in `failed/`):", ""]
        for _, r in df[df["status"] != "ok"].iterrows():
            lines.append(f"- `{r['run_id']}` {r['variant']}, seed {r['seed']}, {_point_label(axes, tuple(r[a] for a in axes))}")
        lines.append("")
    if missing:
        lines += ["Not in `runs.csv`, so not reported: "
                  + ", ".join(f"`{m.column}`" for m in missing) + ".", ""]
    if written:
        lines += ["## Figures", ""] + [f"![{p.stem}](figures/{p.name})" for p in written] + [""]

    for m in present:
        lines += [f"## {m.label} — `{m.column}`", "", m.note, "",
                  "Mean ± std over seeds (runs):", ""]
        stats = cell_stats(ok, axes, m.column)
        points = cell_points(df, axes)
        head = ["grid point", *variants]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for point in points:
            cells = [_point_label(axes, point)]
            for v in variants:
                s = _in_point(stats[stats["variant"] == v], axes, point) if len(stats) else stats
                if len(s) == 0 or s["n"].iloc[0] == 0:
                    cells.append("— (0)")
                else:
                    r = s.iloc[0]
                    sd = f" ± {_fmt(r['std'], 2)}" if np.isfinite(r["std"]) else ""
                    cells.append(f"{_fmt(r['mean'])}{sd} ({int(r['n'])})")
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
        if reference is not None:
            others = [v for v in variants if v != reference]
            lines += [f"Paired per-seed ratio to `{reference}`: mean [bootstrap 95 % interval] (pairs):", ""]
            head = ["grid point", *[f"{v} / {reference}" for v in others]]
            lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
            for point in points:
                cells = [_point_label(axes, point)]
                for v in others:
                    r = paired_ratios(ok, axes, m.column, v, reference, point)
                    mean, lo, hi = bootstrap_mean_ci(r)
                    cells.append(f"{_fmt(mean)} [{_fmt(lo)}, {_fmt(hi)}] ({r.size})" if r.size else "— (0)")
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
    lines += ["Regenerate: `cslam-sim report " + str(run_dir) + "`"
              + (f" (reference `{reference}`)" if reference else "") + ".", ""]
    path = run_dir / "report.md"
    path.write_text("\n".join(lines))
    return path


def _seeds_per_cell(df: pd.DataFrame, axes: list[str]) -> str:
    if df.empty:
        return "0"
    counts = df.groupby(["variant", *axes], sort=False)["seed"].nunique()
    lo, hi = int(counts.min()), int(counts.max())
    return str(lo) if lo == hi else f"{lo}-{hi}"


"""Figures of a sweep report in the form of the ID(O) paper's Figs. 13, 17 and 18: a
metric against one grid axis, one line per variant (codec) with ±1 std error bars over
seeds; one panel per value of the other grid axes (e.g. map error vs DR noise at 0 % and
at 40 % packet loss). Without a grid axis, one bar per variant.

Two layers, as in :mod:`cslam_sim.plots.run`: ``plot_metric_vs_axis(ax, ...)`` draws on an
axes; ``save_sweep_figures`` makes, writes and closes the figures (Agg, no display).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def _numeric(values: Sequence[Any]) -> bool:
    try:
        [float(v) for v in values]
    except (TypeError, ValueError):
        return False
    return True


def plot_metric_vs_axis(ax: Axes, ok: pd.DataFrame, axis: str, column: str,
                        variants: Sequence[str]) -> None:
    """Mean ± std of ``column`` against ``axis`` for each variant (rows of ``ok`` already
    restricted to one value of every other axis). Variants are offset slightly along x so
    their error bars do not hide each other."""
    xs_all = list(pd.unique(ok[axis]))
    numeric = _numeric(xs_all)
    if numeric:
        xs_all = sorted(xs_all, key=float)
        span = (float(xs_all[-1]) - float(xs_all[0])) or 1.0
    else:
        span = float(len(xs_all))
    offset = 0.012 * span
    for k, v in enumerate(variants):
        sub = ok[ok["variant"] == v]
        xs, means, stds = [], [], []
        for j, x in enumerate(xs_all):
            vals = pd.to_numeric(sub.loc[sub[axis] == x, column], errors="coerce").dropna()
            if len(vals) == 0:
                continue
            xs.append((float(x) if numeric else float(j)) + (k - (len(variants) - 1) / 2) * offset)
            means.append(vals.mean())
            stds.append(vals.std(ddof=1) if len(vals) > 1 else 0.0)
        if xs:
            ax.errorbar(xs, means, yerr=stds, marker=_MARKERS[k % len(_MARKERS)], capsize=3,
                        markersize=4, linewidth=1.2, label=str(v))
    if not numeric:
        ax.set_xticks(range(len(xs_all)), [str(x) for x in xs_all])
    ax.grid(alpha=0.3)


def plot_metric_bars(ax: Axes, ok: pd.DataFrame, column: str, variants: Sequence[str]) -> None:
    """Mean ± std of ``column`` per variant, as bars (a sweep without grid axes)."""
    means, stds = [], []
    for v in variants:
        vals = pd.to_numeric(ok.loc[ok["variant"] == v, column], errors="coerce").dropna()
        means.append(vals.mean() if len(vals) else np.nan)
        stds.append(vals.std(ddof=1) if len(vals) > 1 else 0.0)
    ax.bar(range(len(variants)), means, yerr=stds, capsize=4, color="tab:blue", alpha=0.8)
    ax.set_xticks(range(len(variants)), [str(v) for v in variants])
    ax.grid(alpha=0.3, axis="y")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


def save_sweep_figures(out_dir: Path, ok: pd.DataFrame, axes: Sequence[str], metrics: Sequence[Any],
                       axis_labels: Mapping[str, str]) -> list[Path]:
    """One PNG per metric and grid axis (``<metric>_vs_<axis>.png``), or per metric when
    the sweep has no grid; returns the written paths. ``metrics`` have ``column`` and
    ``label``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    variants = list(pd.unique(ok["variant"]))
    written: list[Path] = []
    if ok.empty:
        return written
    for m in metrics:
        if pd.to_numeric(ok[m.column], errors="coerce").notna().sum() == 0:
            continue  # nothing to draw (e.g. no loop closure in any run: no inlier rate)
        if not axes:
            fig = Figure(figsize=(5.5, 4.0), dpi=100, layout="constrained")
            FigureCanvasAgg(fig)
            ax = fig.add_subplot()
            plot_metric_bars(ax, ok, m.column, variants)
            ax.set_ylabel(m.label)
            path = out_dir / f"{_slug(m.column)}.png"
            fig.savefig(path)
            written.append(path)
            continue
        # an axis with one value is a setting, not a curve: it only titles the panels
        for axis in [a for a in axes if ok[a].nunique() > 1] or list(axes[:1]):
            others = [a for a in axes if a != axis]
            combos = list(itertools.product(*[sorted(pd.unique(ok[a]), key=str) for a in others])) or [()]
            cols = min(len(combos), 3)
            rows = int(np.ceil(len(combos) / cols))
            fig = Figure(figsize=(4.6 * cols + 1.4, 3.6 * rows), dpi=100, layout="constrained")
            FigureCanvasAgg(fig)
            panels = fig.subplots(rows, cols, squeeze=False, sharey=True)
            for k, combo in enumerate(combos):
                ax = panels[k // cols][k % cols]
                sel = ok
                for a, v in zip(others, combo):
                    sel = sel[sel[a] == v]
                plot_metric_vs_axis(ax, sel, axis, m.column, variants)
                ax.set_xlabel(axis_labels.get(axis, axis))
                if k % cols == 0:
                    ax.set_ylabel(m.label)
                if others:
                    ax.set_title(", ".join(f"{axis_labels.get(a, a)} = {v}" for a, v in zip(others, combo)),
                                 fontsize="small")
            for k in range(len(combos), rows * cols):
                panels[k // cols][k % cols].set_visible(False)
            handles, labels = panels[0][0].get_legend_handles_labels()
            fig.legend(handles, labels, loc="outside right upper", fontsize="small", title="variant")
            path = out_dir / f"{_slug(m.column)}_vs_{_slug(axis)}.png"
            fig.savefig(path)
            written.append(path)
    return written

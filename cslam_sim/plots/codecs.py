"""Figures of the compression benchmark (ID(O) paper Fig. 10 style): each metric against
the compression ratio, one curve per method."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def series_by_method(agg: dict[tuple[str, str], dict[str, Any]]) -> dict[str, list[dict[str, Any]]]:
    """Per method, its aggregated settings sorted by CR (the curves of Fig. 10)."""
    by: dict[str, list[dict[str, Any]]] = {}
    for a in agg.values():
        by.setdefault(a["method"], []).append(a)
    for v in by.values():
        v.sort(key=lambda a: a["cr"])
    return by


_PANELS = (("mse", "MSE (m²)", True), ("nmf", "NMF", False), ("fpr", "FPR", False),
           ("fmr", "FMR", False), ("encode_s", "CT (s)", True), ("decode_s", "RT (s)", True))


def plot_panel(ax: Any, series: dict[str, list[dict[str, Any]]], metric: str, label: str, log_y: bool) -> None:
    """One Fig. 10 panel: ``metric`` vs CR for each method (log-x)."""
    for method, pts in sorted(series.items()):
        cr = np.array([p["cr"] for p in pts])
        y = np.array([p[metric] for p in pts])
        ok = np.isfinite(cr) & np.isfinite(y) & ((y > 0) if log_y else True)
        if ok.any():
            ax.plot(cr[ok], y[ok], marker="o", ms=3, lw=1, label=method)
    ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel("CR")
    ax.set_ylabel(label)
    ax.grid(True, which="both", alpha=0.3)


def write_plots(agg: dict[tuple[str, str], dict[str, Any]], out_dir: Path) -> list[Path]:
    """``fig10_codecs.png`` (six panels) and one PNG per panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = series_by_method(agg)
    paths = []
    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    for ax, (metric, label, log_y) in zip(axes.ravel(), _PANELS):
        plot_panel(ax, series, metric, label, log_y)
    axes[0, 0].legend(fontsize=8, ncol=2)
    fig.suptitle("Codec benchmark: means over submaps vs compression ratio (timings: medians)")
    fig.tight_layout()
    p = out_dir / "fig10_codecs.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    for metric, label, log_y in _PANELS:
        fig, ax = plt.subplots(figsize=(6, 4.5))
        plot_panel(ax, series, metric, label, log_y)
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        p = out_dir / f"fig10_{metric}.png"
        fig.savefig(p, dpi=100)
        plt.close(fig)
        paths.append(p)
    return paths

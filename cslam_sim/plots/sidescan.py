"""Figures of the side-scan products (docs/sidescan.md, "Files"): the landmark detector's
precision-recall curve over its Canny threshold, and the ground-range mosaic with the
landmarks marked true (green) and false (red) at their estimated positions.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.plots.run import _imshow_grid, _new_figure, _save


def save_pr_figure(path: Path, curve: Sequence[Sequence[float]],
                   shipped: tuple[float | None, float | None]) -> Path:
    """``landmarks_pr.png``: precision and recall of the detections per Canny high
    threshold (``[[threshold, precision, recall], ...]``), the shipped default marked."""
    fig, ax = _new_figure(5.5, 5.0)
    pts = np.array(curve, dtype=float).reshape(-1, 3)
    if len(pts):
        ax.plot(pts[:, 2], pts[:, 1], "o-", color="tab:blue", label="Canny high threshold")
        for t, p, r in pts:
            ax.annotate(f"{t:g}", (r, p), textcoords="offset points", xytext=(4, 4), fontsize="x-small")
    if shipped[0] is not None and shipped[1] is not None:
        ax.plot([shipped[1]], [shipped[0]], "*", color="tab:orange", ms=14, label="this run (defaults)")
    ax.axhline(0.8, color="0.6", lw=0.8, ls="--")
    ax.axvline(0.8, color="0.6", lw=0.8, ls="--")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel("recall (targets found per pass that saw them)")
    ax.set_ylabel("precision (true detections)")
    ax.set_title("landmark detection")
    ax.legend(fontsize="small", loc="lower left")
    return _save(fig, path)


def save_mosaic_figure(path: Path, mosaic: Grid, rows: Sequence[dict]) -> Path:
    """``sidescan/mosaic.png``: the mosaic (dB, grey) with every landmark at its estimated
    position, true ones green, false ones red."""
    fig, ax = _new_figure(7.0, 6.5)
    z = np.asarray(mosaic.z, dtype=float)
    finite = z[np.isfinite(z)]
    lo, hi = (np.percentile(finite, [2, 99.5]) if finite.size else (-60.0, -20.0))
    image = _imshow_grid(ax, mosaic, cmap="copper", vmin=lo, vmax=hi)
    fig.colorbar(image, ax=ax, shrink=0.7, label="intensity (dB)")
    true = np.array([(r["x_est_m"], r["y_est_m"]) for r in rows if r["object_id"] is not None]).reshape(-1, 2)
    false = np.array([(r["x_est_m"], r["y_est_m"]) for r in rows if r["object_id"] is None]).reshape(-1, 2)
    ax.plot(true[:, 0], true[:, 1], "o", mfc="none", mec="limegreen", ms=7, label=f"true landmark ({len(true)})")
    ax.plot(false[:, 0], false[:, 1], "x", color="red", ms=6, label=f"false landmark ({len(false)})")
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    ax.set_title("side-scan mosaic (placed with the estimate)")
    ax.legend(fontsize="small", loc="upper right", framealpha=0.8)
    return _save(fig, path)

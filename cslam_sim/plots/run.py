"""Figures of a run (described in docs/outputs.md#figures): trajectories over the terrain
with loop closures, the fused map, its error map, and the consistency-error histogram.

Two layers, as in GTSAM's plotting examples: ``plot_*(ax, ...)`` draws on a given
matplotlib axes and returns the main artist; ``save_trajectory_figure`` and
``save_map_figures`` make the figures, write the PNGs and close them. The non-interactive Agg backend is used for saving, so
nothing here needs a display. Maps are drawn with ``origin="lower"`` and their cell-edge
extent, because ``Grid`` rows run north (docs/outputs.md#frames-and-units): north is up in
every figure.

Readability rules: the trajectories legend is compact (one entry per vehicle, one per line
style, one per closure group); loop closures use colours no vehicle uses; the consistency
histogram labels its overflow bin; any colour-scale clipping is written on the figure.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from cslam_sim.core.grid import Grid

Traj = Mapping[str, np.ndarray | None]
"""One vehicle's ``{"true": (P, 2), "dr": (P, 2), "est": (P, 2) | None}`` positions (m)."""
LoopClosure = tuple[tuple[float, float], tuple[float, float], bool, bool]
"""``((xa, ya), (xb, yb), accepted, true_inlier)``: the two submap anchors joined."""

_VEHICLE_COLOURS = ("tab:blue", "tab:orange", "tab:purple", "tab:cyan", "tab:brown",
                    "tab:pink", "tab:olive", "navy")
"""Vehicle colours: no green, red or grey — those mean true, false and rejected closures."""
_CLOSURE_STYLES = {"rejected": ("0.55", 0.5, "rejected"), "outlier": ("red", 1.4, "accepted, false"),
                   "inlier": ("limegreen", 1.4, "accepted, true")}
_TRACK_STYLES = (("true", "-", 1.4, "truth"), ("dr", "--", 1.0, "DR"), ("est", ":", 1.6, "estimate"))


_MAX_IMAGE_CELLS = 1200
"""Grids longer than this on a side are drawn decimated (every k-th cell): a figure a
few hundred pixels wide cannot show more, and drawing stays fast for big terrains."""


def _imshow_grid(ax: Axes, grid: Grid, **kwargs: Any) -> Any:
    x_min, x_max, y_min, y_max = grid.extent
    step = max(1, int(np.ceil(max(grid.shape) / _MAX_IMAGE_CELLS)))
    z = np.ma.masked_invalid(np.asarray(grid.z[::step, ::step], dtype=float))
    return ax.imshow(z, origin="lower", extent=(x_min, x_max, y_min, y_max),
                     interpolation="nearest", **kwargs)


def plot_trajectories(
    ax: Axes,
    terrain_grid: Grid | None,
    trajs: Mapping[str, Traj],
    loop_closures: Sequence[LoopClosure] | None = None,
    *,
    legend: bool = True,
) -> Any:
    """True (solid), DR (dashed) and estimated (dotted) tracks per vehicle over a grey
    shaded terrain; loop closures as segments between submap anchors — accepted true
    inliers green, accepted outliers red, rejected candidates thin grey (no vehicle is
    drawn in these colours). ``legend`` adds the compact legend inside the axes."""
    image = None
    if terrain_grid is not None:
        image = _imshow_grid(ax, terrain_grid, cmap="Greys", alpha=0.6)
    if loop_closures:
        _draw_loop_closures(ax, loop_closures)
    for k, (name, tr) in enumerate(trajs.items()):
        colour = _VEHICLE_COLOURS[k % len(_VEHICLE_COLOURS)]
        for key, style, width, label in _TRACK_STYLES:
            xy = tr.get(key)
            if xy is None:
                continue
            xy = np.asarray(xy, dtype=float)
            if xy.size == 0 or not np.isfinite(xy).any():
                continue
            ax.plot(xy[:, 0], xy[:, 1], style, color=colour, lw=width,
                    label=f"{name} {label}")
        start = np.asarray(tr["true"], dtype=float)[0] if tr.get("true") is not None else None
        if start is not None and np.isfinite(start).all():
            ax.plot(*start, "o", color=colour, ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    if trajs and legend:
        ax.legend(handles=trajectory_legend_handles(ax, list(trajs)), fontsize="x-small", loc="best",
                  framealpha=0.8)
    return image


def trajectory_legend_handles(ax: Axes, vehicles: Sequence[str]) -> list[Any]:
    """Compact legend of a trajectories plot: one colour entry per vehicle, one entry per
    line style (truth, DR, estimate), then the loop-closure groups drawn on ``ax``."""
    handles: list[Any] = [Line2D([], [], color=_VEHICLE_COLOURS[k % len(_VEHICLE_COLOURS)], lw=2.5, label=name)
                          for k, name in enumerate(vehicles)]
    handles += [Line2D([], [], color="black", ls=style, lw=width, label=label)
                for _, style, width, label in _TRACK_STYLES]
    handles += [c for c in ax.collections if str(c.get_label()).startswith("loop closure")]
    return handles


def _draw_loop_closures(ax: Axes, loop_closures: Sequence[LoopClosure]) -> None:
    groups: dict[str, list] = {"rejected": [], "outlier": [], "inlier": []}
    for a, b, accepted, inlier in loop_closures:
        key = "rejected" if not accepted else ("inlier" if inlier else "outlier")
        groups[key].append([a, b])
    for key, segs in groups.items():
        if segs:
            colour, width, label = _CLOSURE_STYLES[key]
            ax.add_collection(LineCollection(segs, colors=colour, linewidths=width,
                                             label=f"loop closure {label} ({len(segs)})",
                                             zorder=3))


def plot_map(ax: Axes, grid: Grid, title: str = "fused map", cmap: str = "viridis_r") -> Any:
    """A DEM (depth positive down: deeper is darker with the default colormap)."""
    image = _imshow_grid(ax, grid, cmap=cmap)
    ax.set_title(title)
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    return image


def error_map_limit(error_grid: Grid, limit: float | None = None) -> tuple[float, float]:
    """``(limit, share_clipped)``: the colour limit of the error map (99th percentile of
    |error| unless ``limit`` is given) and the share of covered cells beyond it."""
    vals = np.abs(np.asarray(error_grid.z, dtype=float))
    vals = vals[np.isfinite(vals)]
    if limit is None:
        limit = float(np.percentile(vals, 99)) if vals.size else 1.0
    limit = limit if limit > 0 else 1.0
    return limit, float(np.mean(vals > limit)) if vals.size else 0.0


def plot_error_map(ax: Axes, error_grid: Grid, title: str = "map error (DEM − truth)",
                   limit: float | None = None) -> Any:
    """Signed depth error on a diverging colormap symmetric about 0, limited to the 99th
    percentile of |error| (or ``limit``, to share a scale between panels) so a few wild
    cells do not wash out the rest; the clipping is written under the title."""
    shared = limit is not None
    limit, clipped = error_map_limit(error_grid, limit)
    image = _imshow_grid(ax, error_grid, cmap="RdBu_r", vmin=-limit, vmax=limit)
    how = "shared scale" if shared else "99th percentile of |error|"
    ax.set_title(f"{title}\ncolours clipped at ±{limit:.2f} m ({how}; "
                 f"{100 * clipped:.1f} % of cells beyond)", fontsize="medium" if not shared else "small")
    ax.set_aspect("equal")
    ax.set_xlabel("x east (m)")
    ax.set_ylabel("y north (m)")
    return image


def plot_consistency_histogram(
    ax: Axes, per_bin_errors: Mapping[str, np.ndarray], bins: int = 50
) -> float | None:
    """Histograms of the per-bin consistency errors (m) of several maps (e.g. estimate,
    DR, true poses) on shared bin edges up to the 99.5th percentile of all values; values
    beyond fall in the last bin, which is labelled as the overflow bin with each map's count
    in it. Each map's mean is in the legend. Returns the overflow edge (None: no data)."""
    arrays = {k: np.asarray(v, dtype=float) for k, v in per_bin_errors.items()}
    arrays = {k: v[np.isfinite(v)] for k, v in arrays.items()}
    finite = [v for v in arrays.values() if v.size]
    upper = None
    if finite:
        upper = float(np.percentile(np.concatenate(finite), 99.5))
        upper = upper if upper > 0 else 1.0
        edges = np.linspace(0.0, upper, bins + 1)
        for label, v in arrays.items():
            if v.size:
                over = int(np.sum(v >= upper))
                ax.hist(np.clip(v, 0, upper), bins=edges.tolist(), histtype="step", lw=1.5,
                        label=f"{label} (mean {v.mean():.3f} m, {v.size} bins, {over} in overflow)")
        ax.axvspan(edges[-2], edges[-1], color="0.85", zorder=0)
        ax.annotate(f"overflow:\n≥ {upper:.2f} m", xy=(edges[-1], 1.0), xycoords=("data", "axes fraction"),
                    xytext=(-2, -4), textcoords="offset points", ha="right", va="top", fontsize="x-small")
        ax.legend(fontsize="small", loc="upper center")
    ax.set_xlabel("per-bin consistency error (m); last bin: everything beyond the 99.5th percentile")
    ax.set_ylabel("bins")
    ax.set_title("Roman & Singh consistency error")
    return upper


def _new_figure(width_in: float = 7.0, height_in: float = 6.0) -> tuple[Figure, Axes]:
    fig = Figure(figsize=(width_in, height_in), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=fig.dpi, bbox_inches="tight", pad_inches=0.1)
    return path


def save_trajectory_figure(out_dir: str | Path, terrain_grid: Grid | None, trajs: Mapping[str, Traj],
                           loop_closures: Sequence[LoopClosure] | None = None) -> list[Path]:
    """``trajectories.png``: truth, DR and estimate of every vehicle over the seabed."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = _new_figure(7.0, 6.5)
    plot_trajectories(ax, terrain_grid, trajs, loop_closures, legend=True)
    ax.set_title("trajectories: truth, DR, estimate")
    return [_save(fig, out / "trajectories.png")]


def save_map_figures(
    out_dir: str | Path,
    *,
    fused_map: Grid | None = None,
    error_map: Grid | None = None,
    consistency_bins: Mapping[str, np.ndarray] | None = None,
    map_title: str = "fused map (estimate)",
    server_error_map: Grid | None = None,
) -> list[Path]:
    """``map.png`` (``fused_map``), ``map_error.png`` (``error_map``),
    ``consistency_hist.png`` (``consistency_bins``: label → per-bin errors),
    ``server_map_error.png`` (``error_map`` beside ``server_error_map`` on one colour scale);
    those whose inputs are given."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    if fused_map is not None:
        fig, ax = _new_figure()
        image = plot_map(ax, fused_map, map_title)
        fig.colorbar(image, ax=ax, label="depth (m, positive down)")
        written.append(_save(fig, out / "map.png"))
    if error_map is not None:
        fig, ax = _new_figure()
        image = plot_error_map(ax, error_map)
        fig.colorbar(image, ax=ax, label="depth error (m, + = map too deep)", extend="both")
        written.append(_save(fig, out / "map_error.png"))
    if error_map is not None and server_error_map is not None:
        fig = Figure(figsize=(12.0, 5.5), dpi=100, layout="constrained")
        FigureCanvasAgg(fig)
        left, right = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
        limit = max(error_map_limit(error_map)[0], error_map_limit(server_error_map)[0])
        plot_error_map(left, error_map, "re-navigation (map.tif) − truth", limit=limit)
        image = plot_error_map(right, server_error_map, "server map (server_map.tif) − truth", limit=limit)
        fig.colorbar(image, ax=[left, right], label="depth error (m, + = map too deep)", extend="both")
        written.append(_save(fig, out / "server_map_error.png"))
    if consistency_bins is not None:
        fig, ax = _new_figure(7.0, 4.5)
        plot_consistency_histogram(ax, consistency_bins)
        written.append(_save(fig, out / "consistency_hist.png"))
    return written

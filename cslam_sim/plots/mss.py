"""Figures of an MSS run (docs/mss.md, "Outputs"): per method the map of every scan-line
placed with the method's line poses, and one scan's polar and Cartesian images.

``plot_*(ax, ...)`` draws on an axes; ``save_mss_figures`` writes the PNGs (Agg canvas,
nothing needs a display). Images are drawn with ``origin="lower"``: y (north, or the
scan's left) is up.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def plot_intensity(ax: Axes, image: np.ndarray, extent: tuple[float, float, float, float], title: str,
                   xlabel: str = "x (m)", ylabel: str = "y (m)"):  # noqa: ANN201 - an AxesImage
    """An intensity image (0..1, the top percent saturated) over ``extent``."""
    img = np.asarray(image, dtype=float)
    top = float(np.quantile(img[img > 0], 0.99)) if np.any(img > 0) else 1.0
    art = ax.imshow(img, origin="lower", extent=extent, cmap="magma", vmin=0.0, vmax=max(top, 1e-6),
                    interpolation="nearest", aspect="equal" if xlabel == ylabel or ylabel == "y (m)" else "auto")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    return art


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=110)
    return path


def save_mss_figures(out_dir: str | Path, maps: Mapping[str, dict], scans: Mapping[str, dict],
                     polar: dict | None) -> list[Path]:
    """``mss/<method>_map.png`` for each method's map (``{"image", "extent"}``),
    ``mss/<method>_scan<id>_cartesian.png`` for its image of the chosen scan
    (``{"image", "extent", "scan"}``) and ``mss/<method>_scan<id>_polar.png``: the polar
    image ``I[gamma][d]`` of the scan's lines (the same lines for every method; ``polar``
    = ``{"image", "max_range_m", "scan"}``)."""
    out = Path(out_dir) / "mss"
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for method, m in maps.items():
        fig = Figure(figsize=(6.4, 4.2))
        ax = fig.add_subplot()
        plot_intensity(ax, m["image"], tuple(m["extent"]), f"{method}: scan-lines placed with its line poses")
        fig.tight_layout()
        written.append(_save(fig, out / f"{method}_map.png"))
    for method, s in scans.items():
        fig = Figure(figsize=(4.6, 4.2))
        ax = fig.add_subplot()
        plot_intensity(ax, s["image"], tuple(s["extent"]),
                       f"{method}: scan {s['scan']} (version {s['version']}), its reference frame")
        fig.tight_layout()
        written.append(_save(fig, out / f"{method}_scan{s['scan']}_cartesian.png"))
        if polar is not None:
            fig = Figure(figsize=(4.6, 4.2))
            ax = fig.add_subplot()
            plot_intensity(ax, polar["image"], (0.0, polar["max_range_m"], -180.0, 180.0),
                           f"scan {polar['scan']}: polar image I[gamma][d]", "range d (m)", "beam angle gamma (deg)")
            fig.tight_layout()
            written.append(_save(fig, out / f"{method}_scan{polar['scan']}_polar.png"))
    return written

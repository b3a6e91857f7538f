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
                   xlabel: str = "x (m)", ylabel: str = "y (m)"):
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


def save_two_vehicle_figure(out_dir: str | Path, data: Mapping) -> Path:
    """``mss/two_vehicles.png`` of a two-vehicle run (``mss_onboard``): each vehicle's true
    and DR track, the reference lines of the scans the server received at its final
    estimate, their returns placed there, the walls, and the accepted registrations across
    vehicles (green: within 0.3 m and 2° of the truth, red: not)."""
    out = Path(out_dir) / "mss"
    out.mkdir(parents=True, exist_ok=True)
    fig = Figure(figsize=(8.8, 5.2))
    ax = fig.add_subplot()
    for wall in data.get("walls", []):
        w = np.vstack([wall, wall[:1]])
        ax.plot(w[:, 0], w[:, 1], color="0.3", lw=1.0)
    colours = ("tab:blue", "tab:orange", "tab:purple", "tab:brown")
    for k, (v, d) in enumerate(data["vehicles"].items()):
        c = colours[k % len(colours)]
        if len(d["returns"]):
            ax.scatter(d["returns"][:, 0], d["returns"][:, 1], s=1.5, color=c, alpha=0.35, lw=0)
        ax.plot(d["line_true"][:, 0], d["line_true"][:, 1], color="k", lw=0.6)
        ax.plot(d["line_dr"][:, 0], d["line_dr"][:, 1], color=c, lw=0.6, ls=":", label=f"{v} DR")
        ax.plot(d["est"][:, 0], d["est"][:, 1], "o-", color=c, ms=3, lw=0.8, label=f"{v} server")
        ax.plot(d["true"][:, 0], d["true"][:, 1], "x", color="k", ms=4)
    for xa, ya, xb, yb, good in data.get("links", []):
        ax.plot([xa, xb], [ya, yb], color="tab:green" if good else "tab:red", lw=0.8, alpha=0.8)
    ax.plot([], [], color="k", lw=0.6, label="truth (x: received scans)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("compact scans at the server: returns at the final estimate, links across vehicles", fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return _save(fig, out / "two_vehicles.png")

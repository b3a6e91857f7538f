"""Run figures: every writer produces a non-empty PNG; draw functions work on given axes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cslam_sim.core.grid import Grid
from cslam_sim.metrics.consistency import consistency_bins
from cslam_sim.plots.run import plot_map, plot_trajectories, save_map_figures, save_trajectory_figure

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _inputs():
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[0:40, 0:50]
    terrain = Grid(z=100 + 5 * np.sin(xx / 6.0) + yy * 0.1, x0=0.0, y0=0.0, resolution_m=10.0)
    t = np.linspace(0, 1, 60)[:, None]
    true = np.hstack([50 + 400 * t, 100 + 200 * t])
    dr = true + np.cumsum(rng.normal(0, 1, true.shape), axis=0)
    trajs = {"auv1": {"true": true, "dr": dr, "est": true + 0.5},
             "auv2": {"true": true[::-1] + [0, 50], "dr": dr[::-1] + [0, 50], "est": None}}
    lcs = [((60.0, 110.0), (300.0, 250.0), True, True),
           ((80.0, 120.0), (200.0, 200.0), True, False),
           ((90.0, 130.0), (150.0, 180.0), False, False)]
    pts = np.column_stack([rng.uniform(0, 50, (3000, 2)), rng.normal(100, 1, 3000)])
    res = consistency_bins(pts, rng.integers(0, 3, 3000), 5.0)
    err = terrain.with_z(rng.normal(0, 1, terrain.shape))
    err.z[:5] = np.nan
    return terrain, trajs, lcs, res, err


def test_save_run_figures_writes_nonempty_pngs(tmp_path: Path) -> None:
    terrain, trajs, lcs, res, err = _inputs()
    paths = save_trajectory_figure(tmp_path, terrain, trajs, lcs) + save_map_figures(
        tmp_path, fused_map=terrain, error_map=err,
        consistency_bins={"estimate": res.bin_errors_m, "DR": res.bin_errors_m * 2, "empty": np.zeros(0)},
    )
    names = sorted(p.name for p in paths)
    assert names == ["consistency_hist.png", "map.png", "map_error.png", "trajectories.png"]
    for p in paths:
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC and len(data) > 5000


def test_only_figures_with_inputs_are_written(tmp_path: Path) -> None:
    terrain, *_ = _inputs()
    paths = save_map_figures(tmp_path, fused_map=terrain)
    assert [p.name for p in paths] == ["map.png"]
    assert not (tmp_path / "trajectories.png").exists()


def test_draw_layer_uses_given_axes_north_up() -> None:
    terrain, trajs, lcs, _, _ = _inputs()
    fig = Figure()
    ax = fig.add_subplot()
    image = plot_map(ax, terrain, "t", "viridis")
    assert image.origin == "lower"
    assert tuple(image.get_extent()) == terrain.extent
    ax2 = fig.add_subplot()
    plot_trajectories(ax2, None, trajs, lcs)
    labels = [line.get_label() for line in ax2.get_lines()]
    assert "auv1 estimate" in labels and "auv2 estimate" not in labels
    assert len(ax2.collections) == 3  # inlier, outlier, rejected groups


def test_big_grids_are_drawn_decimated_with_the_same_extent() -> None:
    """A 3000 x 2500 grid is drawn at most 1200 cells a side, over its true extent."""
    big = Grid(z=np.zeros((3000, 2500), dtype=np.float32), x0=-10.0, y0=5.0, resolution_m=1.0)
    fig = Figure()
    image = plot_map(fig.add_subplot(), big)
    assert max(image.get_array().shape) <= 1200
    assert tuple(image.get_extent()) == big.extent


def test_trajectories_legend_is_compact_and_closures_use_no_vehicle_colour() -> None:
    from matplotlib.colors import to_rgba

    from cslam_sim.plots.run import _VEHICLE_COLOURS, trajectory_legend_handles

    terrain, trajs, lcs, _, _ = _inputs()
    many = {f"auv{k}": trajs["auv1"] for k in range(8)}
    fig = Figure()
    ax = fig.add_subplot()
    plot_trajectories(ax, terrain, many, lcs)
    handles = trajectory_legend_handles(ax, list(many))
    # one per vehicle + truth/DR/estimate + three closure groups, not 3 per vehicle
    assert len(handles) == 8 + 3 + 3
    assert len(ax.get_legend().get_texts()) == len(handles)
    vehicle_rgba = {to_rgba(c) for c in _VEHICLE_COLOURS}
    closure_rgba = {tuple(c.get_edgecolor()[0]) for c in ax.collections}
    assert len(closure_rgba) == 3 and not closure_rgba & vehicle_rgba


def test_histogram_labels_its_overflow_bin_and_error_map_states_clipping() -> None:
    from cslam_sim.plots.run import error_map_limit, plot_consistency_histogram, plot_error_map

    values = np.r_[np.linspace(0.1, 0.5, 995), [5.0, 6.0, 7.0, 8.0, 9.0]]
    fig = Figure()
    ax = fig.add_subplot()
    upper = plot_consistency_histogram(ax, {"estimate": values})
    assert upper is not None and upper < 5.0
    texts = [t.get_text() for t in ax.texts]
    assert any(t.startswith("overflow") and f"{upper:.2f}" in t for t in texts)
    assert "in overflow" in ax.get_legend().get_texts()[0].get_text()
    _, _, _, _, err = _inputs()
    limit, share = error_map_limit(err)
    ax2 = fig.add_subplot()
    plot_error_map(ax2, err)
    assert f"clipped at ±{limit:.2f} m" in ax2.get_title() and 0 < share < 0.05

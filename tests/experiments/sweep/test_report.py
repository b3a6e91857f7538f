"""``cslam-sim report``: statistics and figures of a sweep from its runs.csv."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest

from cslam_sim.cli import main
from cslam_sim.experiments.sweep.report import (
    SERVER_CPU,
    SERVER_TIME,
    add_derived,
    bootstrap_mean_ci,
    paired_ratios,
    read_runs,
    write_report,
)


def small_runs(tmp_path, axes=("comms.map_loss",)):
    """png and ido over map loss 0 / 0.4 (and optionally DR noise), 4 seeds; ido's
    consistency error is exactly 1.5x png's for every seed; one ido run failed."""
    rng = np.random.default_rng(3)
    rows = []
    values = {"comms.map_loss": [0.0, 0.4], "dr_noise": [0.01, 0.05]}
    points = [()]
    for a in axes:
        points = [p + (v,) for p in points for v in values[a]]
    for variant in ("png", "ido"):
        for point in points:
            for seed in (1, 2, 3, 4):
                base = 1.0 + point[0] + 0.1 * seed
                row = {"run_id": f"{variant}{point}{seed}", "variant": variant, "seed": seed,
                       **dict(zip(axes, point)), "status": "ok",
                       "consistency_error_m": base * (1.5 if variant == "ido" else 1.0),
                       "map_error_m": base + rng.normal(0, 0.05),
                       "loop_closures.inliers": 10 - seed - (3 if variant == "ido" else 0),
                       "loop_closures.inlier_rate": 0.9,
                       "packets.submaps_fused": 20,
                       "timing.stages_s.server": 10.0 * seed,
                       "timing.server_cpu_s": 4.0 * seed}
                rows.append(row)
    rows[-1] = {**rows[-1], "status": "failed", "consistency_error_m": np.nan}
    d = tmp_path / "sweep"
    d.mkdir()
    pd.DataFrame(rows).to_csv(d / "runs.csv", index=False)
    return d


def test_report_writes_tables_ratios_and_figures(tmp_path):
    """report.md holds per-cell mean ± std (n) and the paired per-seed ratios to png with a
    bootstrap interval; the failed run is listed and left out; a missing metric is named;
    one PNG per present metric is written against the axis."""
    d = small_runs(tmp_path)
    path = write_report(d)
    text = path.read_text()
    assert "16 runs in `runs.csv`: 15 ok, 1 failed" in text
    assert "`server_map.map_error_m`" in text.split("## Figures")[0]  # named as missing
    # png at loss 0: 1.1, 1.2, 1.3, 1.4 -> mean 1.25, std 0.129
    assert "| comms.map_loss=0.0 | 1.25 ± 0.13 (4) | 1.88 ± 0.19 (4) |" in text
    # the failed ido run (loss 0.4, seed 4) is out: 3 runs, 3 pairs
    assert "(3) |" in text.split("## fused map error")[0].split("| comms.map_loss=0.4 |")[1].split("\n")[0]
    assert "| comms.map_loss=0.0 | 1.5 [1.5, 1.5] (4) |" in text
    assert "| comms.map_loss=0.4 | 1.5 [1.5, 1.5] (3) |" in text
    for name in ("consistency_error_m", "map_error_m", "loop_closures_inliers", "loop_closures_inlier_rate",
                 "derived_server_wall_s_per_submap"):
        png = d / "figures" / f"{name}_vs_comms_map_loss.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"(figures/{png.name})" in text
    assert not (d / "figures" / "server_map_map_error_m_vs_comms_map_loss.png").exists()
    # the same input gives the same report, bootstrap included
    assert write_report(d).read_text() == text


def test_two_axes_give_figures_against_each(tmp_path):
    """With DR noise x packet loss, each metric is drawn against either axis."""
    d = small_runs(tmp_path, axes=("comms.map_loss", "dr_noise"))
    text = write_report(d, reference="ido").read_text()
    assert (d / "figures" / "consistency_error_m_vs_dr_noise.png").exists()
    assert (d / "figures" / "consistency_error_m_vs_comms_map_loss.png").exists()
    assert "png / ido" in text
    # 1/1.5 for every pair
    assert re.search(r"\| comms\.map_loss=0\.0, dr_noise=0\.01 \| 0\.667 \[0\.667, 0\.667\] \(4\) \|", text)


def test_server_time_per_fused_submap(tmp_path):
    """The derived server time is the server stage seconds over the submaps it fused."""
    df, axes = read_runs(small_runs(tmp_path) / "runs.csv")
    assert axes == ["comms.map_loss"]
    out = add_derived(df)
    assert np.allclose(out[SERVER_TIME], 10.0 * df["seed"] / 20)
    assert np.allclose(out[SERVER_CPU], 4.0 * df["seed"] / 20)
    assert SERVER_TIME not in add_derived(df.drop(columns=["packets.submaps_fused"])).columns
    assert SERVER_CPU not in add_derived(df.drop(columns=["timing.server_cpu_s"])).columns


def test_paired_ratios_pair_by_seed(tmp_path):
    """Ratios pair runs of the same seed; seeds only one variant has, and zero references,
    are left out."""
    df = pd.DataFrame({"run_id": list("abcde"), "variant": ["png", "png", "png", "ido", "ido"],
                       "seed": [1, 2, 3, 2, 3], "status": "ok", "x": [1.0, 2.0, 0.0, 3.0, 5.0]})
    assert paired_ratios(df, [], "x", "ido", "png", ()).tolist() == [1.5]


def test_bootstrap_interval_is_seeded_and_brackets_the_mean():
    v = np.array([0.8, 1.1, 0.9, 1.3, 1.0, 1.2])
    mean, lo, hi = bootstrap_mean_ci(v)
    assert mean == pytest.approx(v.mean())
    assert v.min() <= lo < mean < hi <= v.max()
    assert bootstrap_mean_ci(v) == (mean, lo, hi)
    assert bootstrap_mean_ci(np.array([2.0])) == (2.0, 2.0, 2.0)


def test_report_cli_and_bad_input(tmp_path, capsys):
    d = small_runs(tmp_path)
    assert main(["report", str(d), "--no-figures"]) == 0
    assert not (d / "figures").exists()
    assert main(["report", str(tmp_path / "nowhere")]) == 2
    assert "runs.csv: file not found" in capsys.readouterr().err
    assert main(["report", str(d), "--reference", "jpeg"]) == 2
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "runs.csv").write_text("a,b\n1,2\n")
    assert main(["report", str(tmp_path / "bad")]) == 2


def test_an_axis_with_one_value_draws_no_curve(tmp_path):
    """A grid axis held at one value (loss 0 in a DR-noise study) titles the panels of the
    other axis' figures and gets no one-point figures of its own."""
    d = small_runs(tmp_path, axes=("dr_noise", "comms.map_loss"))
    df = pd.read_csv(d / "runs.csv")
    df[df["comms.map_loss"] == 0.0].to_csv(d / "runs.csv", index=False)
    assert main(["report", str(d)]) == 0
    names = {p.name for p in (d / "figures").iterdir()}
    assert "consistency_error_m_vs_dr_noise.png" in names
    assert not any(n.endswith("_vs_comms_map_loss.png") for n in names)

"""The codec benchmark pipeline (codecs.csv, Table III, targets) on tiny grids."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.experiments.codec_bench.aggregate import METRICS, aggregate
from cslam_sim.experiments.codec_bench.pool import (
    TABLE3_THIRDS,
    available_items,
    default_sweep,
    run_benchmark,
    submap_grids,
)
from cslam_sim.experiments.codec_bench.table import CSV_COLUMNS, read_csv, write_csv
from cslam_sim.experiments.codec_bench.verdicts import summary_markdown, table3_markdown, target_rows


def _grid(seed: int) -> Grid:
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:45, 0:50] * 5.0
    z = 120.0 + 0.02 * y
    for _ in range(15):
        k, a, p = rng.uniform(0.03, 0.12), rng.uniform(0, 6.3), rng.uniform(0, 6.3)
        z = z + rng.uniform(0.5, 2.0) * np.sin(k * (np.cos(a) * x + np.sin(a) * y) + p)
    z[:4, :] = np.nan
    return Grid(z=z, x0=0.0, y0=0.0, resolution_m=5.0)


def test_default_sweep_covers_table_one() -> None:
    items = default_sweep()
    methods = {it.method for it in items}
    assert methods == {"png", "jpeg", "jpeg2000", "sgp", "quadtree", "pca", "pca-smooth", "pca-plus1", "ido"}
    jpeg = [it.config["quality"] for it in items if it.method == "jpeg"]
    assert jpeg[0] == 5 and jpeg[-1] == 90 and len(jpeg) == 10
    assert [it.config["ratio"] for it in items if it.method == "jpeg2000"] == [float(r) for r in range(1, 41, 4)]
    assert [it.param for it in items if it.method == "ido"] == ["0", "5", "10", "15", "20", "25", "30", "all"]
    assert all(it.param == "" for it in items if it.method in ("png", "jpeg", "jpeg2000", "sgp", "quadtree"))
    quick = default_sweep(quick=True, methods=["pca", "ido"])
    assert {it.method for it in quick} == {"pca", "ido"}
    assert [it.param for it in quick if it.method == "ido"] == list(TABLE3_THIRDS)


def test_benchmark_rows_and_csv_follow_the_contract(tmp_path) -> None:
    items, skipped = available_items(default_sweep(quick=True, methods=["png", "quadtree", "ido"]))
    items = [it for it in items if it.method != "ido" or it.param == "all"]
    assert {it.method for it in items} == {"png", "quadtree", "ido"}, skipped
    grids = [("a-0", _grid(0)), ("a-1", _grid(1))]
    rows = run_benchmark(grids, items, workers=1)
    assert len(rows) == len(items) * 2
    assert not [r for r in rows if r["error"]]
    path = tmp_path / "codecs.csv"
    assert write_csv(rows, path) == len(rows)
    with path.open() as fh:
        reader = csv.reader(fh)
        header = next(reader)
        body = list(reader)
    assert header == list(CSV_COLUMNS) + ["setting"]
    for rec in body:
        row = dict(zip(header, rec))
        assert row["submap"] in ("a-0", "a-1")
        assert (row["meoe_deg"] != "") == (row["method"] == "ido")
        assert float(row["cr"]) == pytest.approx(45 * 50 * 4 / int(row["packet_bytes"]), rel=1e-5)
        if row["method"] == "png":
            assert float(row["mse"]) < 0.01 and float(row["fpr"]) > 0.9
    back = read_csv(path)
    assert len(back) == len(rows) and back[0]["method"] == rows[0]["method"]


def _agg(method: str, setting: str, **m: float) -> dict:
    base = {k: float("nan") for k in METRICS}
    base.update(m)
    return {"method": method, "setting": setting, "param": setting.split("=")[1], "n": 3, **base}


def test_table3_and_targets_compare_at_the_same_third() -> None:
    agg = {}
    for third, mse_pca, mse_ido in (("0", 4.0, 2.0), ("10", 3.0, 2.4)):
        agg[("pca", f"third={third}")] = _agg("pca", f"third={third}", mse=mse_pca, fpr=0.2, fmr=0.8,
                                              nmf=100, packet_bytes=200, cr=50)
        agg[("ido", f"orientations={third}")] = _agg("ido", f"orientations={third}", mse=mse_ido, fpr=0.3,
                                                     fmr=0.5, nmf=150, packet_bytes=210, cr=48, meoe_deg=5.0)
    rows = {r["target"]: r for r in target_rows(agg)}
    assert rows["ID(O) / PCA MSE at 0"]["value"] == pytest.approx(0.5)
    assert rows["ID(O) / PCA MSE at 0"]["verdict"] == "met"
    assert rows["ID(O) / PCA MSE at 10"]["verdict"] == "MISSED"
    # FPR ratio 1.5 against the paper's 0.65 / 0.39 = 1.67 at 10: inside ±25 %
    fpr10 = rows["ID(O) / PCA FPR at 10 (paper 1.67)"]
    assert fpr10["value"] == pytest.approx(1.5) and fpr10["verdict"] == "met"
    assert not any(k.startswith("ID(O) / PCA FPR at 0") for k in rows)  # no paper bound at 0
    assert rows["ID(O) / PCA FMR at 0"]["value"] == pytest.approx(0.625)
    assert rows["ID(O) / PCA FMR at 0"]["verdict"] == "MISSED"  # bound 0.62
    assert rows["ID MEOE (deg)"]["verdict"] == "met"
    md = table3_markdown(agg)
    assert md.count("\n") == 1 + 4  # header, rule, four rows
    summary = summary_markdown(agg, "# t", ["a note"])
    assert "a note" in summary and "MISSED" in summary


def test_aggregate_means_and_timing_medians() -> None:
    rows = [{"method": "png", "param": "", "setting": "s", "error": "", "mse": v, "encode_s": t,
             "cr": 2.0, "packet_bytes": 10.0} for v, t in ((1.0, 1.0), (2.0, 2.0), (6.0, 100.0))]
    a = aggregate(rows)[("png", "s")]
    assert a["mse"] == pytest.approx(3.0)
    assert a["encode_s"] == pytest.approx(2.0)
    assert a["n"] == 3 and math.isnan(a["meoe_deg"])


LEGACY_ROWS = Path(__file__).resolve().parents[2] / "data" / "codecs_legacy_auv1-0.csv"
"""Rows of submap auv1-0 from ``results/codecs/codecs.csv`` as produced before the paper
feature mode existed (``cslam-sim codecs --out results/codecs``, commit 1f49484)."""


def test_legacy_feature_mode_reproduces_the_earlier_codecs_csv_rows(tmp_path) -> None:
    """``--features legacy`` gives the earlier rows digit for digit (timings aside). The
    first submap of a 300 s mission is the first submap of the full mission."""
    with LEGACY_ROWS.open(newline="") as fh:
        expected = list(csv.DictReader(fh))
    from cslam_sim.commands.codecs import DEFAULT_SCENARIO

    grids = submap_grids(DEFAULT_SCENARIO, ["submaps.pings=140", "duration_s=300"], limit=1)
    assert grids[0][0] == "auv1-0"
    wanted = {(r["method"], r["setting"]) for r in expected}
    items = [it for it in default_sweep() if (it.method, it.setting) in wanted]
    assert len(items) == len(expected)
    rows = run_benchmark(grids, items, workers=1, features="legacy")
    path = tmp_path / "codecs.csv"
    write_csv(rows, path)
    with path.open(newline="") as fh:
        got = {(r["method"], r["setting"]): r for r in csv.DictReader(fh)}
    for old in expected:
        new = got[(old["method"], old["setting"])]
        for col in ("packet_bytes", "cr", "mse", "nmf", "fpr", "fmr", "meoe_deg"):
            assert new[col] == old[col], (old["method"], old["setting"], col)

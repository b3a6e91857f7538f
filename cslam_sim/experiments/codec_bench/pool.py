"""The compression benchmark's pool (ID(O) paper §VIII-A: Fig. 10, Tables I and III):
every codec × parameter setting × submap, scored by
:func:`cslam_sim.metrics.compression.evaluate_codec`.

* :func:`default_sweep` — Table I's parameter ranges (a subset with ``quick``).
* :func:`run_benchmark` — evaluates the sweep on a list of grids (optionally in worker
  processes) and returns one row per method × param × submap.
* :func:`submap_grids` — the submap grids of a scenario's mission.

The rest of the benchmark: ``table`` (``codecs.csv``), ``aggregate`` (means per setting),
``verdicts`` (Table III and the targets, ``summary.md``) and the figures in
:mod:`cslam_sim.plots.codecs`. Feature scores (NMF, FPR, FMR) use a named feature mode
(``features``: ``paper`` by default, ``legacy`` for the earlier definitions;
:mod:`cslam_sim.metrics.compression`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cslam_sim.core.grid import Grid

TABLE3_THIRDS: tuple[str, ...] = ("0", "10", "20", "30", "all")
"""Third-element counts of the Table III comparison."""

@dataclass(frozen=True)
class SweepItem:
    """One codec setting of the sweep."""

    method: str
    """``codecs.csv`` method (kind, ``pca-smooth`` or ``pca-plus1``)."""
    param: str
    """``codecs.csv`` param: third / orientations (int or ``all``), else empty."""
    setting: str
    """Human-readable sweep parameter, e.g. ``quality=50``."""
    config: dict[str, Any]
    """The ``codec:`` mapping given to ``build_codec``."""


def _third_values(quick: bool) -> list[str]:
    if quick:
        return list(TABLE3_THIRDS)
    return [str(n) for n in range(0, 35, 5)] + ["all"]


def default_sweep(quick: bool = False, methods: Sequence[str] | None = None) -> list[SweepItem]:
    """Table I's ranges. JPEG quality 0:10:90 becomes 5, 10:10:90 (quality 0 is not a
    useful OpenCV setting); PCA thirds and ID(O) orientations 0:5:30 plus ``all``
    (submaps hold ~30–45 blocks, so larger counts are near ``all``); ``pca-smooth`` and
    ``pca-plus1`` at 0/10/20/30/all."""
    q = quick
    items: list[SweepItem] = [SweepItem("png", "", "step_m=0.1", {"kind": "png", "step_m": 0.1})]
    for quality in ([10, 50, 90] if q else [5, *range(10, 100, 10)]):
        items.append(SweepItem("jpeg", "", f"quality={quality}", {"kind": "jpeg", "quality": quality}))
    for ratio in ([5, 21, 37] if q else range(1, 41, 4)):
        items.append(SweepItem("jpeg2000", "", f"ratio={ratio}", {"kind": "jpeg2000", "ratio": float(ratio)}))
    for m in ([20, 60, 100] if q else range(10, 110, 10)):
        items.append(SweepItem("sgp", "", f"inducing={m}", {"kind": "sgp", "inducing": m}))
    for t in ([1, 10, 28] if q else range(1, 31, 3)):
        items.append(SweepItem("quadtree", "", f"threshold_m={t}", {"kind": "quadtree", "threshold_m": float(t)}))
    for variant, method in (("paper", "pca"), ("smooth", "pca-smooth"), ("plus1", "pca-plus1")):
        # The fairer PCA variants are compared at Table III's counts only (time budget).
        for third in _third_values(q) if variant == "paper" else TABLE3_THIRDS:
            value: int | str = third if third == "all" else int(third)
            items.append(SweepItem(method, third, f"third={third}",
                                   {"kind": "pca", "third": value, "variant": variant}))
    for n in _third_values(q):
        value = n if n == "all" else int(n)
        items.append(SweepItem("ido", n, f"orientations={n}", {"kind": "ido", "orientations": value}))
    if methods:
        wanted = set(methods)
        items = [it for it in items if it.method in wanted]
    return items


def available_items(items: Iterable[SweepItem]) -> tuple[list[SweepItem], dict[str, str]]:
    """Items whose codec can be built here, and a note per skipped method."""
    ok: list[SweepItem] = []
    skipped: dict[str, str] = {}
    try:
        from cslam_sim.codecs.config import build_codec
    except Exception as exc:  # noqa: BLE001 - the codec package itself is missing or broken
        return [], {"*": f"cslam_sim.codecs.config not importable: {exc}"}
    for it in items:
        if it.method in skipped:
            continue
        try:
            build_codec(it.config)
        except Exception as exc:  # noqa: BLE001 - a codec that cannot be built is skipped, with a note
            skipped[it.method] = f"{type(exc).__name__}: {exc}"
            continue
        ok.append(it)
    return ok, skipped


# -- evaluation (runs in worker processes) ----------------------------------------------

_WORKER: dict[str, Any] = {}


def _init_worker(items: list[SweepItem], features: str = "paper") -> None:
    from cslam_sim.codecs.base import CodecContext
    from cslam_sim.codecs.config import build_codec

    try:  # one BLAS thread per worker: the pool already uses the cores
        from threadpoolctl import threadpool_limits

        _WORKER["blas_limit"] = threadpool_limits(1)
    except ImportError:
        pass
    _WORKER["items"] = items
    _WORKER["features"] = features
    _WORKER["codecs"] = [build_codec(it.config) for it in items]
    _WORKER["ctx"] = CodecContext()


def _evaluate_submap(name: str, grid: Grid) -> list[dict[str, Any]]:
    """All sweep items on one submap grid (input features extracted once)."""
    from cslam_sim.mapping.features import extract_features
    from cslam_sim.metrics.compression import evaluate_codec, feature_mode

    features = _WORKER.get("features", "paper")
    f_in = extract_features(grid, feature_mode(features).config)
    rows = []
    for it, codec in zip(_WORKER["items"], _WORKER["codecs"]):
        try:
            scores = evaluate_codec(codec, grid, _WORKER["ctx"], input_features=f_in,
                                    with_meoe=it.method == "ido", features=features)
            error = ""
        except Exception as exc:  # noqa: BLE001 - one failing codec must not lose the whole run
            scores = {}
            error = f"{type(exc).__name__}: {exc}"
        rows.append({"method": it.method, "param": it.param, "submap": name,
                     "setting": it.setting, "error": error, **scores})
    return rows


def run_benchmark(
    grids: Sequence[tuple[str, Grid]],
    items: Sequence[SweepItem],
    workers: int = 2,
    progress: Callable[[int], None] | None = None,
    features: str = "paper",
) -> list[dict[str, Any]]:
    """Rows (dicts) for every item × grid, in grid then item order; ``features`` is the
    feature mode of NMF / FPR / FMR (``paper`` or ``legacy``)."""
    from cslam_sim.metrics.compression import feature_mode

    feature_mode(features)  # fail early on an unknown name
    items = list(items)
    results: dict[int, list[dict[str, Any]]] = {}
    if workers <= 1:
        _init_worker(items, features)
        for k, (name, grid) in enumerate(grids):
            results[k] = _evaluate_submap(name, grid)
            if progress:
                progress(1)
    else:
        with ProcessPoolExecutor(max_workers=workers, initializer=_init_worker, initargs=(items, features)) as pool:
            futures = {pool.submit(_evaluate_submap, name, grid): k for k, (name, grid) in enumerate(grids)}
            for fut in as_completed(futures):
                results[futures[fut]] = fut.result()
                if progress:
                    progress(1)
    return [row for k in sorted(results) for row in results[k]]


def submap_grids(scenario_path: Path | str, overrides: Sequence[str] = (), seed: int | None = None,
                 limit: int | None = None) -> list[tuple[str, Grid]]:
    """``(name, grid)`` of a scenario's submaps (``vehicle-index``), via the lead's
    ``generate_submaps``; empty / all-NaN grids are dropped."""
    from cslam_sim.sim.engine import generate_submaps
    from cslam_sim.scenario import load_scenario

    scenario = load_scenario(scenario_path, list(overrides), seed=seed)
    out = []
    for sm in generate_submaps(scenario):
        if np.isfinite(sm.grid.z).sum() < 81:
            continue
        out.append((f"{sm.vehicle}-{sm.index}", sm.grid))
        if limit is not None and len(out) >= limit:
            break
    return out

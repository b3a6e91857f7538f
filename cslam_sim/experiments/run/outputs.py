"""Writing a ``RunResult`` to disk as one atomic, self-describing run folder.

The files and their columns are described in ``docs/outputs.md``. ``save_run`` writes
every output into the run's temporary folder, ``run.json`` **last** (status ``complete``,
package version, scenario hash — the function a sweep's ``run_id`` uses —, seed, the
resolved scenario and the list of files); how that folder is checked before the mission
and put in place after it is :mod:`cslam_sim.experiments.run.folder` (re-exported here).
A file that cannot be written (a full disk, a permission) raises ``OutputError`` naming
it, relative to the run folder.
"""

from __future__ import annotations

import contextlib
import os
import sqlite3
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from cslam_sim import __version__
from cslam_sim.errors import OutputError, write_failure
from cslam_sim.experiments.run.folder import (  # noqa: F401  (the folder's life, re-exported)
    KEPT_SUFFIX,
    PARTIAL_SUFFIX,
    REPLACED_SUFFIX,
    RUN_JSON,
    check_output_folder,
    commit_run_folder,
    foreign_entry,
    is_complete_run,
    partial_folder,
    prepare_run_folder,
    read_run_json,
    remove_stale_siblings,
    run_identity,
)
from cslam_sim.experiments.run.identity import environment, scenario_hash
from cslam_sim.experiments.run.products import PRODUCT_RUNS
from cslam_sim.experiments.run.result import RunResult
from cslam_sim.io.jsonsafe import write_json
from cslam_sim.io.tables import (
    trajectory_columns,
    write_estimates_csv,
    write_loop_closures_csv,
    write_packets_csv,
    write_trajectories_csv,
)
from cslam_sim.io.tum import write_tum

Progress = Callable[[str], None]


# -- writing ----------------------------------------------------------------------------

def run_manifest(result: RunResult, files: list[str]) -> dict:
    """The content of ``run.json`` (deterministic: no wall-clock values)."""
    return {
        "status": "complete",
        "version": __version__,
        "scenario_name": result.scenario_name,
        "scenario_hash": scenario_hash(result.scenario),
        "seed": result.seed,
        "files": sorted(files),
        "environment": environment(),
        "scenario": result.scenario,
    }


def save_run(result: RunResult, out_dir: str | Path, figures: bool = True,
             progress: Progress | None = None, replay: bool = True) -> list[Path]:
    """Write trajectories.csv, tum/*.tum, packets.csv, loop_closures.csv, estimates.csv,
    graph.g2o, (optionally) the trajectory figure, each product kind's files (its
    ``PRODUCT_RUNS`` writer: map.tif and the map figures for the submaps), (optionally)
    replay.html — its generation time goes into ``timing.stages_s.replay`` —, then
    metrics.json and finally ``run.json`` listing every file of the folder.
    ``progress(name)`` is called before each step. Returns the written paths. A file the
    file system refuses to take (full, read-only, ...) raises ``OutputError`` naming it
    relative to ``out_dir``."""
    out = Path(out_dir)
    say = progress or (lambda _name: None)
    written: list[Path] = []
    with _writing(out, "."):
        out.mkdir(parents=True, exist_ok=True)
    say("trajectories.csv")
    blocks = [trajectory_columns(name, tr.t_s, tr.true, tr.dr, tr.est)
              for name, tr in result.trajectories.items()]
    with _writing(out, "trajectories.csv"):
        write_trajectories_csv(out / "trajectories.csv", blocks)
    written.append(out / "trajectories.csv")
    say("tum/")
    for name, tr in result.trajectories.items():
        z = -np.asarray(tr.depth_m)
        est = tr.est if tr.est is not None else np.full_like(tr.true, np.nan)
        for k, poses in (("truth", tr.true), ("dr", tr.dr), ("est", est)):
            with _writing(out, f"tum/{name}_{k}.tum"):
                write_tum(out / "tum" / f"{name}_{k}.tum", tr.t_s, poses[:, 0], poses[:, 1], poses[:, 2], z)
            written.append(out / "tum" / f"{name}_{k}.tum")
    say("packets.csv, loop_closures.csv, estimates.csv")
    with _writing(out, "packets.csv"):
        write_packets_csv(out / "packets.csv", result.packet_rows)
    with _writing(out, "loop_closures.csv"):
        write_loop_closures_csv(out / "loop_closures.csv", result.loop_closure_rows)
    with _writing(out, "estimates.csv"):
        write_estimates_csv(out / "estimates.csv", result.estimate_rows)
    written += [out / "packets.csv", out / "loop_closures.csv", out / "estimates.csv"]
    if result.extras.get("graph_g2o"):
        with _writing(out, "graph.g2o"):
            (out / "graph.g2o").write_text(result.extras["graph_g2o"])
        written.append(out / "graph.g2o")
    if figures:
        say("figures")
        from cslam_sim.plots.run import save_trajectory_figure

        trajs = {name: {"true": tr.true[:, :2], "dr": tr.dr[:, :2],
                        "est": None if tr.est is None else tr.est[:, :2]}
                 for name, tr in result.trajectories.items()}
        lcs = [((s["xa"], s["ya"]), (s["xb"], s["yb"]), bool(s["accepted"]), bool(s["true_inlier"]))
               for s in result.loop_closure_segments]
        with _writing(out, "trajectories.png"):
            written += save_trajectory_figure(out, result.terrain, trajs, lcs)
    for kind, data in result.products.items():
        writer = PRODUCT_RUNS.get(kind).write if kind in PRODUCT_RUNS else None
        if writer is not None:
            say(f"{kind} files")
            with _writing(out, f"the {kind} files"):
                written += writer(result, data, out, figures)
    metrics = result.metrics
    if replay:
        say("replay.html")
        from cslam_sim.experiments.run.replay import write_replay

        t0 = time.perf_counter()
        with _writing(out, "replay.html"):
            written.append(write_replay(out, metrics, result.scenario))
        timing = dict(metrics.get("timing", {}))
        timing["stages_s"] = {**timing.get("stages_s", {}), "replay": time.perf_counter() - t0}
        metrics = {**metrics, "timing": timing}
    say("metrics.json")
    with _writing(out, "metrics.json"):
        written.append(write_json(out / "metrics.json", metrics))
    say(RUN_JSON)
    files = [p.relative_to(out).as_posix() for p in sorted(out.rglob("*"))
             if p.is_file() and p.name != RUN_JSON]
    with _writing(out, RUN_JSON):
        written.append(write_json(out / RUN_JSON, run_manifest(result, files)))
    return written


@contextlib.contextmanager
def _writing(out: Path, name: str) -> Iterator[None]:
    """Turn the file system's refusal to write (``write_failure``) into ``OutputError``
    naming the file (``OSError.filename`` when it has one, else ``name``), relative to
    ``out``."""
    try:
        yield
    except (OSError, sqlite3.Error, RuntimeError, ValueError) as exc:
        reason = _failure_within(exc)
        if reason is None:
            raise
        where = name
        filename = getattr(exc, "filename", None)
        if isinstance(filename, (str, os.PathLike)):
            with contextlib.suppress(ValueError):
                where = Path(filename).resolve().relative_to(out.resolve()).as_posix()
        raise OutputError(where, reason) from exc


def _failure_within(exc: BaseException | None) -> str | None:
    """``write_failure`` of ``exc`` or of an exception it was raised from (a writing
    library may wrap the ``OSError`` in its own error)."""
    seen = 0
    while exc is not None and seen < 5:
        reason = write_failure(exc)
        if reason is not None:
            return reason
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def summary_lines(result: RunResult) -> list[str]:
    """A short human summary printed by ``cslam-sim run``."""
    m = result.metrics

    def f(v: object, unit: str = " m") -> str:
        return "n/a" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f"{v:.2f}{unit}"

    lc = m["loop_closures"]
    pk = m["packets"]
    t = m["timing"]
    lines = [
        f"scenario {m['scenario']} seed {m['seed']}: {len(result.trajectories)} vehicles, "
        f"{m.get('submaps', 0)} submaps, codec {m['codec']}, {m['sim_time_s']:.0f} s simulated",
        f"ATE            est {f(m['ate_m'])}   DR {f(m['dr_ate_m'])}",
    ]
    if "consistency_error_m" in m:  # the bathymetric submaps' scores
        lines += [
            f"consistency    est {f(m['consistency_error_m'])}   DR {f(m['dr_consistency_error_m'])}   "
            f"true poses {f(m['truepose_consistency_error_m'])}",
            f"map error      est {f(m['map_error_m'])}   DR {f(m['dr_map_error_m'])}   "
            f"true poses {f(m['truepose_map_error_m'])}   coverage {f(m['map_coverage'], '')}",
        ]
    if "landmarks" in m:
        lm = m["landmarks"]
        lines.append(f"landmarks      {lm['detections']} detected, precision {f(lm['precision'], '')}, recall "
                     f"{f(lm['recall'], '')}, {lm['associations']} associated, {lm['constraints']} factors kept")
    lines += [
        f"loop closures  {lc['intra']} intra + {lc['inter']} inter accepted of {lc['candidates']} "
        f"candidates, inlier rate {f(lc['inlier_rate'], '')}",
        f"packets        {pk['delivered']}/{pk['offered']} messages delivered, "
        f"{pk['bytes_delivered']} bytes, mean latency {f(pk['latency_s'], ' s')}",
        *([f"server map     {m['server_map']['submaps']} submaps held, map error "
           f"{f(m['server_map']['map_error_m'])}, coverage {f(m['server_map']['map_coverage'], '')}"]
          if "server_map" in m else []),
        f"timing         {t['wall_time_s']:.1f} s wall, realtime factor "
        f"{f(t['realtime_factor'], 'x')}, realtime ratio {f(t['realtime_ratio'], '')}",
    ]
    return lines

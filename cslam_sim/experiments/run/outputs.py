"""Writing a ``RunResult`` to disk as one atomic, self-describing run folder.

The files and their columns are described in ``docs/outputs.md``. How a folder comes
into being (``docs/outputs.md#run-folder-lifecycle``):

1. ``prepare_run_folder(DIR, overwrite)`` runs *before* the mission: it refuses (one-line
   ``ConfigError``, exit 2) an existing non-empty ``DIR`` unless ``overwrite``, refuses
   to replace a folder that is not a run folder even then, and creates the temporary
   sibling ``DIR.partial-<pid>`` that the run writes into.
2. ``save_run(result, TMP)`` writes every output, then ``run.json`` **last**: status
   ``complete``, package version, scenario hash (the same function a sweep's ``run_id``
   uses), seed, the resolved scenario and the list of files.
3. ``commit_run_folder(TMP, DIR)`` renames the temporary folder into place. With
   ``--overwrite`` the old run is first renamed aside to ``DIR.replaced-<pid>`` and
   deleted after the new one is in place, so the old and new runs never mix.

A run killed at any moment therefore leaves ``DIR`` absent, or the previous complete
run, or the new complete run — plus at most the ``.partial-<pid>`` (and
``.replaced-<pid>``) siblings, which the next run into the same ``DIR`` removes when
their process is gone. A folder without ``run.json`` is never a finished run.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from cslam_sim import __version__
from cslam_sim.errors import ConfigError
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

RUN_JSON = "run.json"
"""Written last into a run folder; its presence (status ``complete``) marks a finished run."""
PARTIAL_SUFFIX = ".partial-"
"""``DIR.partial-<pid>``: the temporary sibling a run writes into before the rename."""
REPLACED_SUFFIX = ".replaced-"
"""``DIR.replaced-<pid>``: an old run moved aside by ``--overwrite``, deleted once replaced."""
RUN_FILE_PATTERNS = (
    r"run\.json", r"metrics\.json", r"trajectories\.csv", r"packets\.csv", r"loop_closures\.csv",
    r"map\.(tif|nc)", r"server_map\.tif", r"map\.sqlite(-wal|-shm|-journal)?", r"graph\.g2o",
    r"landmarks\.csv", r"[^/]+\.png", r"tum", r"tum/[^/]+\.tum", r"sidescan", r"sidescan/[^/]+",
    r"estimates\.csv", r"replay\.html",
)
"""Names a run folder may hold; ``--overwrite`` refuses to delete a folder with anything
else in it and without ``run.json`` (it is not a run folder)."""

Progress = Callable[[str], None]


# -- the folder's lifecycle -------------------------------------------------------------

def partial_folder(out_dir: str | Path, pid: int | None = None) -> Path:
    """The temporary sibling ``DIR.partial-<pid>`` a run writes into."""
    out = Path(out_dir)
    return out.with_name(f"{out.name}{PARTIAL_SUFFIX}{os.getpid() if pid is None else pid}")


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_siblings(out_dir: Path) -> list[Path]:
    """Delete ``DIR.partial-<pid>`` / ``DIR.replaced-<pid>`` left by killed runs (their
    process no longer exists). A run killed between its two renames leaves no ``DIR`` and
    the old run in ``DIR.replaced-<pid>``: that one is renamed back to ``DIR``.
    Returns the removed folders."""
    removed: list[Path] = []
    parent = out_dir.parent
    if not parent.is_dir():
        return removed
    pattern = re.compile(re.escape(out_dir.name) + r"\.(partial|replaced)-(\d+)$")
    for p in sorted(parent.iterdir()):
        m = pattern.match(p.name)
        if not m or not p.is_dir() or p.is_symlink() or int(m.group(2)) == os.getpid() \
                or _pid_alive(int(m.group(2))):
            continue
        if m.group(1) == "replaced" and not out_dir.exists() and is_complete_run(p):
            os.rename(p, out_dir)
            continue
        shutil.rmtree(p, ignore_errors=True)
        removed.append(p)
    return removed


def _foreign_entry(folder: Path) -> str | None:
    """The first entry of ``folder`` a run does not write, or None."""
    allowed = re.compile("(" + "|".join(RUN_FILE_PATTERNS) + ")$")
    for p in folder.rglob("*"):
        rel = p.relative_to(folder).as_posix()
        if not allowed.match(rel):
            return rel
    return None


def check_output_folder(out_dir: str | Path, overwrite: bool) -> Path:
    """Clear what killed runs left beside ``out_dir`` (``remove_stale_siblings``), then
    refuse (``ConfigError`` naming the folder) an ``--out`` that cannot take this run:
    an empty path, an existing file, an existing non-empty folder without ``overwrite``,
    or — even with ``overwrite`` — a folder holding files a run does not write."""
    if str(out_dir).strip() == "":
        raise ConfigError("--out", "empty path; give the run folder to write")
    out = Path(out_dir)
    if out.name in ("", ".", ".."):  # ".", "..", "/": siblings need a real folder name
        out = out.resolve()
        if out.name == "":
            raise ConfigError(str(out_dir), "is the file-system root; give a folder to write")
    remove_stale_siblings(out)
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise ConfigError(str(out), "exists and is not a folder")
        if any(out.iterdir()):
            complete = (out / RUN_JSON).is_file()
            if not overwrite:
                what = "holds a run" if complete else "is not empty"
                raise ConfigError(str(out), f"{what}; pass --overwrite to replace it, or choose another --out")
            foreign = None if complete else _foreign_entry(out)
            if foreign is not None:
                raise ConfigError(str(out), f"is not a run folder (it holds {foreign!r}); "
                                            "--overwrite only replaces run folders")
    return out


def prepare_run_folder(out_dir: str | Path, overwrite: bool = False) -> Path:
    """Check ``--out`` (``check_output_folder``, which first clears what killed runs left)
    and create this run's ``DIR.partial-<pid>``. Returns that temporary folder.
    Call it before the mission so a refusal costs the user nothing."""
    out = check_output_folder(out_dir, overwrite)
    tmp = partial_folder(out)
    try:
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir(parents=True)
    except OSError as exc:
        raise ConfigError(str(out), f"cannot write the output folder ({exc.strerror or exc})") from None
    return tmp


def commit_run_folder(tmp_dir: str | Path, out_dir: str | Path, overwrite: bool = False) -> Path:
    """Rename the finished temporary folder into place as ``out_dir``.

    An existing empty ``out_dir`` is replaced; an existing run is replaced only with
    ``overwrite`` (renamed aside to ``DIR.replaced-<pid>`` first, deleted afterwards),
    so at every instant ``out_dir`` is absent or one complete run."""
    tmp, out = Path(tmp_dir), Path(out_dir)
    if not (tmp / RUN_JSON).is_file():
        raise RuntimeError(f"{tmp} has no {RUN_JSON}: not a finished run")
    aside: Path | None = None
    if out.is_dir() and not out.is_symlink():
        if not any(out.iterdir()):
            out.rmdir()
        elif overwrite:
            aside = out.with_name(f"{out.name}{REPLACED_SUFFIX}{os.getpid()}")
            if aside.exists():
                shutil.rmtree(aside)
            os.rename(out, aside)
        else:
            raise ConfigError(str(out), f"appeared during the run; this run is kept in {tmp}")
    elif out.exists() or out.is_symlink():
        raise ConfigError(str(out), f"exists and is not a folder; this run is kept in {tmp}")
    os.rename(tmp, out)
    if aside is not None:
        shutil.rmtree(aside, ignore_errors=True)
    return out


def read_run_json(out_dir: str | Path) -> dict | None:
    """``run.json`` of a folder, or None when it is missing or unreadable."""
    try:
        data = json.loads((Path(out_dir) / RUN_JSON).read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def is_complete_run(out_dir: str | Path) -> bool:
    """True when ``out_dir`` holds ``run.json`` with status ``complete`` and every file it
    lists exists."""
    info = read_run_json(out_dir)
    if info is None or info.get("status") != "complete" or not isinstance(info.get("files"), list):
        return False
    return all((Path(out_dir) / f).is_file() for f in info["files"])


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
    ``progress(name)`` is called before each step. Returns the written paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    say = progress or (lambda _name: None)
    written: list[Path] = []
    say("trajectories.csv")
    blocks = [trajectory_columns(name, tr.t_s, tr.true, tr.dr, tr.est)
              for name, tr in result.trajectories.items()]
    write_trajectories_csv(out / "trajectories.csv", blocks)
    written.append(out / "trajectories.csv")
    say("tum/")
    for name, tr in result.trajectories.items():
        z = -np.asarray(tr.depth_m)
        write_tum(out / "tum" / f"{name}_truth.tum", tr.t_s, tr.true[:, 0], tr.true[:, 1], tr.true[:, 2], z)
        write_tum(out / "tum" / f"{name}_dr.tum", tr.t_s, tr.dr[:, 0], tr.dr[:, 1], tr.dr[:, 2], z)
        est = tr.est if tr.est is not None else np.full_like(tr.true, np.nan)
        write_tum(out / "tum" / f"{name}_est.tum", tr.t_s, est[:, 0], est[:, 1], est[:, 2], z)
        written += [out / "tum" / f"{name}_{k}.tum" for k in ("truth", "dr", "est")]
    say("packets.csv, loop_closures.csv")
    write_packets_csv(out / "packets.csv", result.packet_rows)
    write_loop_closures_csv(out / "loop_closures.csv", result.loop_closure_rows)
    write_estimates_csv(out / "estimates.csv", result.estimate_rows)
    written += [out / "packets.csv", out / "loop_closures.csv", out / "estimates.csv"]
    if result.extras.get("graph_g2o"):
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
        written += save_trajectory_figure(out, result.terrain, trajs, lcs)
    for kind, data in result.products.items():
        writer = PRODUCT_RUNS.get(kind).write if kind in PRODUCT_RUNS else None
        if writer is not None:
            say(f"{kind} files")
            written += writer(result, data, out, figures)
    metrics = result.metrics
    if replay:
        say("replay.html")
        from cslam_sim.experiments.run.replay import write_replay

        t0 = time.perf_counter()
        written.append(write_replay(out, metrics, result.scenario))
        timing = dict(metrics.get("timing", {}))
        timing["stages_s"] = {**timing.get("stages_s", {}), "replay": time.perf_counter() - t0}
        metrics = {**metrics, "timing": timing}
    say("metrics.json")
    written.append(write_json(out / "metrics.json", metrics))
    say(RUN_JSON)
    files = [p.relative_to(out).as_posix() for p in sorted(out.rglob("*"))
             if p.is_file() and p.name != RUN_JSON]
    written.append(write_json(out / RUN_JSON, run_manifest(result, files)))
    return written


def summary_lines(result: RunResult) -> list[str]:
    """A short human summary printed by ``cslam-sim run``."""
    m = result.metrics

    def f(v: object, unit: str = " m") -> str:
        return "n/a" if v is None or (isinstance(v, float) and not np.isfinite(v)) else f"{v:.2f}{unit}"

    lc = m["loop_closures"]
    pk = m["packets"]
    t = m["timing"]
    return [
        f"scenario {m['scenario']} seed {m['seed']}: {len(result.trajectories)} vehicles, "
        f"{m['submaps']} submaps, codec {m['codec']}, {m['sim_time_s']:.0f} s simulated",
        f"ATE            est {f(m['ate_m'])}   DR {f(m['dr_ate_m'])}",
        f"consistency    est {f(m['consistency_error_m'])}   DR {f(m['dr_consistency_error_m'])}   "
        f"true poses {f(m['truepose_consistency_error_m'])}",
        f"map error      est {f(m['map_error_m'])}   DR {f(m['dr_map_error_m'])}   "
        f"true poses {f(m['truepose_map_error_m'])}   coverage {f(m['map_coverage'], '')}",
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

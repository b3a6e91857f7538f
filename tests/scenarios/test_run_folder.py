"""Run folders are atomic and self-describing (docs/outputs.md#run-folder-lifecycle):
``run.json`` last, a temporary ``DIR.partial-<pid>`` renamed into place, refusal of an
existing run unless ``--overwrite``, which replaces the old run as a whole."""

from __future__ import annotations

import ctypes
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from cslam_sim import __version__
from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.identity import scenario_hash
from cslam_sim.experiments.run.outputs import (
    PARTIAL_SUFFIX,
    commit_run_folder,
    is_complete_run,
    prepare_run_folder,
    read_run_json,
)
from cslam_sim.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def cli_args(scenario: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "cslam_sim", "run", str(scenario), "--out", str(out), *extra]


def run_cli(scenario: Path, out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(cli_args(scenario, out, *extra), capture_output=True, text=True,
                          cwd=ROOT, timeout=600, check=False)


@pytest.fixture
def short_file(tmp_path, small_scenario) -> Path:
    small_scenario["duration_s"] = 400
    small_scenario["server"] = {"frontend": {"kind": "none"}}
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(small_scenario))
    return f


def siblings(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(out.name + "."))


def test_run_json_describes_the_run(tmp_path, short_file):
    out = tmp_path / "run"
    res = run_cli(short_file, out, "--quiet", "--seed", "5")
    assert res.returncode == 0, res.stderr
    info = read_run_json(out)
    assert info["status"] == "complete" and info["version"] == __version__ and info["seed"] == 5
    # the scenario hash is the function a sweep's run_id uses, on the resolved scenario
    resolved = load_scenario(short_file, seed=5)
    assert info["scenario_hash"] == scenario_hash(resolved)
    assert info["scenario"] == resolved.model_dump(mode="json")
    on_disk = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert on_disk == sorted(info["files"] + ["run.json"])
    assert "metrics.json" in info["files"] and "tum/a_est.tum" in info["files"]
    assert is_complete_run(out) and siblings(out) == []


def test_existing_run_is_refused_before_the_mission(tmp_path, short_file):
    out = tmp_path / "run"
    first = run_cli(short_file, out, "--no-figures")
    assert first.returncode == 0, first.stderr
    # progress is shown after the mission bar too: scoring, then each saving step
    assert "final optimisation and scoring" in first.stderr and "run.json" in first.stderr
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*")}
    t0 = time.perf_counter()
    res = run_cli(short_file, out, "--quiet", "--seed", "9")
    assert res.returncode == 2
    assert res.stderr.strip() == f"error: {out}: holds a run; pass --overwrite to replace it, or choose another --out"
    assert time.perf_counter() - t0 < 30  # refused up front, the mission did not run
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*")} == before
    assert siblings(out) == []


def test_overwrite_replaces_the_whole_run(tmp_path, short_file, small_scenario):
    out = tmp_path / "run"
    assert run_cli(short_file, out, "--quiet").returncode == 0
    assert (out / "tum" / "b_truth.tum").exists() and (out / "trajectories.png").exists()
    # second run: one vehicle of another name, no figures
    one = dict(yaml.safe_load(short_file.read_text()))
    one["vehicles"] = [{**one["vehicles"][0], "name": "solo"}]
    second = tmp_path / "one.yaml"
    second.write_text(yaml.safe_dump(one))
    res = run_cli(second, out, "--quiet", "--no-figures", "--overwrite")
    assert res.returncode == 0, res.stderr
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
    assert not [f for f in files if f.endswith(".png") or f.startswith(("tum/a_", "tum/b_"))]
    assert {"tum/solo_truth.tum", "metrics.json", "run.json"} <= set(files)
    info = read_run_json(out)
    assert sorted(info["files"] + ["run.json"]) == files
    assert json.loads((out / "metrics.json").read_text())["submaps"] >= 1
    assert info["scenario_hash"] == scenario_hash(load_scenario(second))
    assert siblings(out) == []


def test_overwrite_never_deletes_a_folder_that_is_not_a_run(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "thesis.tex").write_text("precious")
    with pytest.raises(ConfigError, match="is not a run folder"):
        prepare_run_folder(folder, overwrite=True)
    assert (folder / "thesis.tex").read_text() == "precious"
    assert siblings(folder) == []


def test_commit_swaps_runs_and_an_empty_folder_is_fine(tmp_path):
    out = tmp_path / "run"
    out.mkdir()  # an empty folder made by the user is not a run: no --overwrite needed
    tmp = prepare_run_folder(out)
    assert tmp.name == f"run{PARTIAL_SUFFIX}{os.getpid()}"
    (tmp / "metrics.json").write_text("{}")
    with pytest.raises(RuntimeError, match="no run.json"):
        commit_run_folder(tmp, out)
    (tmp / "run.json").write_text(json.dumps({"status": "complete", "files": ["metrics.json"]}))
    commit_run_folder(tmp, out)
    assert is_complete_run(out) and not tmp.exists()


def test_stale_partial_folders_of_killed_runs_are_removed(tmp_path):
    out = tmp_path / "run"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f"run{PARTIAL_SUFFIX}{dead.pid}"
    stale.mkdir()
    (stale / "metrics.json").write_text("{}")
    live = tmp_path / f"run{PARTIAL_SUFFIX}1"  # pid 1 is alive: another run, left alone
    live.mkdir()
    tmp = prepare_run_folder(out)
    assert not stale.exists() and live.exists() and tmp.exists()


def test_old_run_moved_aside_by_a_killed_overwrite_is_restored(tmp_path):
    """Killed between its two renames, an --overwrite run leaves no DIR and the old run in
    DIR.replaced-<pid>: the next run puts the old run back (and so refuses without --overwrite)."""
    out = tmp_path / "run"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    aside = tmp_path / f"run.replaced-{dead.pid}"
    aside.mkdir()
    (aside / "metrics.json").write_text("{}")
    (aside / "run.json").write_text(json.dumps({"status": "complete", "files": ["metrics.json"]}))
    with pytest.raises(ConfigError, match="holds a run"):
        prepare_run_folder(out)
    assert is_complete_run(out) and not aside.exists()


def _wait_for(path: Path, proc: subprocess.Popen, timeout_s: float = 120) -> None:
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
        assert time.monotonic() - t0 < timeout_s
        time.sleep(0.05)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_interrupted_run_leaves_no_run_json(tmp_path, small_scenario, sig):
    """SIGINT or SIGTERM in the middle of the run: exit 130, no run folder, no temporary
    folder, and "interrupted" on its own line. (A 1500 s mission: on an idle machine the
    400 s one can be saving its figures, or done, 1.5 s after it starts.)"""
    small_scenario["server"] = {"frontend": {"kind": "none"}}
    long_file = tmp_path / "long.yaml"
    long_file.write_text(yaml.safe_dump(small_scenario))
    out = tmp_path / "run"
    proc = subprocess.Popen(cli_args(long_file, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=ROOT)
    _wait_for(tmp_path / f"run{PARTIAL_SUFFIX}{proc.pid}", proc)
    time.sleep(1.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert not out.exists() and siblings(out) == []
    assert "interrupted" in err.splitlines()
    assert "Traceback" not in err


def test_an_interrupt_inside_code_run_from_a_string_still_exits_130(tmp_path):
    """The signal lands while ``exec`` runs source text (as libraries do to build functions):
    the run still ends with exit 130 under ``python -m``, not by SIGINT. CPython marks a
    bare ``KeyboardInterrupt`` escaping such code as unhandled and ends the process by the
    signal after a clean exit; the run's interrupt is a subclass, which it does not mark."""
    pkg = tmp_path / "interrupt_probe"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "__main__.py").write_text(
        "import sys\n"
        "from cslam_sim.cli import _signals_as_interrupt\n"
        "try:\n"
        "    with _signals_as_interrupt():\n"
        "        print('ready', flush=True)\n"
        "        exec('while True:\\n    pass')\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(130)\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(tmp_path)])}
    proc = subprocess.Popen([sys.executable, "-m", "interrupt_probe"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    assert proc.stdout.readline().strip() == "ready", proc.stderr.read()
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err


@pytest.mark.slow
def test_sigkill_at_random_moments_leaves_nothing_or_a_complete_run(tmp_path, short_file):
    """The small version of benchmarks/faults/run_kill.py: SIGKILL three times at random moments of
    a run; the folder is either absent or complete, and the next run cleans up and succeeds."""
    out = tmp_path / "run"
    t0 = time.monotonic()
    assert run_cli(short_file, out, "--quiet").returncode == 0
    full_s = time.monotonic() - t0
    rng = random.Random(7)
    for _ in range(3):
        proc = subprocess.Popen(cli_args(short_file, out, "--quiet", "--overwrite"),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
        time.sleep(rng.uniform(0.2, full_s))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        assert not out.exists() or is_complete_run(out)
        for p in out.parent.glob("run.*"):
            assert not (p / "run.json").exists() or p.name.startswith("run.replaced-")
    res = run_cli(short_file, out, "--quiet", "--overwrite")
    assert res.returncode == 0, res.stderr
    assert is_complete_run(out) and siblings(out) == []


def test_two_runs_racing_for_one_out_both_survive(tmp_path):
    """Two runs started at once into one --out (a tiny mission, so they finish together):
    one is in place, the other is complete where its message says; nothing else is left."""
    from cslam_sim.testing.edge_cases import tiny_scenario, write_scenario
    from cslam_sim.testing.run_races import race_pair

    scenario = write_scenario(tmp_path, tiny_scenario())
    (tmp_path / "out").mkdir()
    outcome = race_pair(scenario, tmp_path / "out" / "run", cwd=ROOT)
    assert outcome.kind in ("in place + kept", "in place + refused"), outcome
    assert outcome.leftovers == []


@pytest.mark.slow
def test_fifty_racing_pairs_lose_no_finished_run(tmp_path):
    """The target: 50 pairs of runs started at the same moment into one --out; every
    finished run in place or kept under the name its message gives (the benchmark
    benchmarks/faults/field_cases.py writes the same counts to results/outputs/)."""
    from collections import Counter

    from cslam_sim.testing.edge_cases import tiny_scenario, write_scenario
    from cslam_sim.testing.run_races import race_pair

    scenario = write_scenario(tmp_path, tiny_scenario())
    kinds: Counter = Counter()
    for k in range(50):
        (tmp_path / f"p{k}").mkdir()
        outcome = race_pair(scenario, tmp_path / f"p{k}" / "run", (2 * k + 1, 2 * k + 2), cwd=ROOT)
        assert outcome.leftovers == [], outcome
        kinds[outcome.kind] += 1
    assert kinds["LOST"] == 0, kinds


def _interrupt_swallowed_in_a_callback() -> None:
    """SIGINT to this process while a Python callback called from C runs: the callback
    gets the run's interrupt, and ctypes prints it and carries on (as with numba's
    compiler, which calls back through ctypes)."""

    def callback() -> None:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs at the next bytecode boundaries
            time.sleep(0.001)

    ctypes.CFUNCTYPE(None)(callback)()


def test_an_interrupt_swallowed_in_a_callback_still_stops_the_run(tmp_path, short_file, monkeypatch,
                                                                  capsys):
    """A signal whose KeyboardInterrupt a callback from C swallowed while the run was
    scoring: the run still ends as interrupted (exit 130), and nothing is kept."""
    import cslam_sim.experiments.run.mission as mission_module
    from cslam_sim import cli

    real = mission_module.run_scenario

    def run_then_swallow(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        result = real(*args, **kwargs)
        _interrupt_swallowed_in_a_callback()
        return result

    monkeypatch.setattr(mission_module, "run_scenario", run_then_swallow)
    swallowed: list[type] = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: swallowed.append(u.exc_type))
    out = tmp_path / "run"
    code = cli.main(["run", str(short_file), "--out", str(out), "--quiet", "--no-figures"])
    err = capsys.readouterr().err
    assert swallowed == [cli.RunInterrupted]  # the interrupt really was swallowed on the way
    assert code == 130 and "interrupted" in err.splitlines()
    assert not out.exists() and siblings(out) == []

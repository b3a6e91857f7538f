"""A full disk at three moments — during the mission's store commits, while saving, while
overwriting an old run — ends in one line naming the file, exit 1, and leaves the old run
or nothing, never a half run (docs/outputs.md#run-folder-lifecycle). The disk is a small
tmpfs; where this machine does not allow mounting one, the tests are skipped."""

from __future__ import annotations

import errno
import os
import subprocess
from pathlib import Path

import pytest
import yaml

from cslam_sim.cli import main
from cslam_sim.experiments.run import outputs
from cslam_sim.experiments.run.outputs import is_complete_run, read_run_json
from cslam_sim.mapping.store import sqlite as store_sqlite
from cslam_sim.testing.edge_cases import tiny_scenario


@pytest.fixture
def disk(tmp_path):
    """A 4 MiB tmpfs mounted at ``tmp_path/disk``."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(mnt)],
                         capture_output=True, text=True, check=False)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({res.stderr.strip() or res.returncode})")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def fill(mnt: Path) -> None:
    """Write ``mnt/filler`` until the file system is full."""
    with open(mnt / "filler", "ab") as f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError as exc:
            assert exc.errno == errno.ENOSPC


@pytest.fixture
def scenario(tmp_path) -> Path:
    f = tmp_path / "tiny.yaml"
    f.write_text(yaml.safe_dump(tiny_scenario()))
    return f


def run(capsys, scenario: Path, out: Path, *extra: str) -> tuple[int, list[str]]:
    code = main(["run", str(scenario), "--out", str(out), "--quiet", *extra])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err.strip().splitlines()


def left(mnt: Path) -> list[str]:
    return sorted(p.name for p in mnt.iterdir() if p.name != "filler")


def test_full_during_the_missions_store_commits(disk, scenario, capsys, monkeypatch):
    real_put = store_sqlite.SqliteStore.put
    calls = []

    def put(self, sm):
        calls.append(1)
        if len(calls) == 1:  # the first submap's commit meets a full disk (the store exists)
            fill(disk)
        return real_put(self, sm)

    monkeypatch.setattr(store_sqlite.SqliteStore, "put", put)
    out = disk / "run"
    code, err = run(capsys, scenario, out)
    assert len(calls) == 1  # the mission stopped at that commit
    assert code == 1 and err == [f"error: {out}/map.sqlite: cannot be written: the disk is full; "
                                 f"this run was not saved and {out} was not created"]
    assert left(disk) == []


def test_full_while_saving(disk, scenario, capsys, monkeypatch):
    real_save = outputs.save_run

    def save_run(*args, **kwargs):
        fill(disk)
        return real_save(*args, **kwargs)

    monkeypatch.setattr(outputs, "save_run", save_run)
    out = disk / "run"
    code, err = run(capsys, scenario, out)
    assert code == 1 and len(err) == 1
    # the first file save_run writes (metrics.json comes last, after the replay page's timing)
    assert err[0].startswith(f"error: {out}/trajectories.csv: cannot be written: the disk is full")
    assert left(disk) == []


def test_full_while_overwriting_keeps_the_old_run(disk, scenario, capsys, monkeypatch):
    out = disk / "run"
    assert run(capsys, scenario, out)[0] == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    real_save = outputs.save_run
    moment = {"n": 0}

    def save_run(result, tmp, *args, **kwargs):
        # the old run is in place and the new one half written when the disk fills
        real_progress = kwargs.get("progress")

        def progress(name):
            moment["n"] += 1
            if name == "tum/":
                fill(disk)
            if real_progress:
                real_progress(name)

        kwargs["progress"] = progress
        return real_save(result, tmp, *args, **kwargs)

    monkeypatch.setattr(outputs, "save_run", save_run)
    code, err = run(capsys, scenario, out, "--overwrite", "--seed", "8")
    assert code == 1 and len(err) == 1
    assert "cannot be written: the disk is full" in err[0] and err[0].startswith(f"error: {out}/tum/")
    assert err[0].endswith(f"this run was not saved and {out} is as it was")
    assert left(disk) == ["run"] and is_complete_run(out) and read_run_json(out)["seed"] == 3
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    os.unlink(disk / "filler")
    monkeypatch.undo()
    assert run(capsys, scenario, out, "--overwrite", "--seed", "8")[0] == 0  # space again: it goes
    assert read_run_json(out)["seed"] == 8 and left(disk) == ["run"]


def test_full_while_a_sweep_records_a_run(disk, tmp_path, capsys, monkeypatch):
    """The journal's append meets a full disk: one line naming runs.jsonl, exit 1, the runs
    recorded before kept, no half record; with space again the same command resumes."""
    from cslam_sim.experiments.sweep import runner

    sweep = tmp_path / "s.sweep.yaml"
    sweep.write_text(yaml.safe_dump({"scenario": tiny_scenario(), "seeds": [1, 2]}))
    real_append, calls = runner._append, []

    def append(path, *recs):
        calls.append(1)
        if len(calls) == 2:
            fill(disk)
        return real_append(path, *recs)

    monkeypatch.setattr(runner, "_append", append)
    out = disk / "out"
    code = main(["sweep", str(sweep), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and err == [f"error: {out}/runs.jsonl: cannot be written: the disk is full; the runs "
                                 "recorded before are kept and the same command resumes"]
    assert (out / "runs.jsonl").read_text().count("\n") == 1
    os.unlink(disk / "filler")
    monkeypatch.undo()
    assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 0
    assert (out / "runs.jsonl").read_text().count("\n") == 2  # the first run was not redone

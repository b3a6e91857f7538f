"""A run folder never loses what the program did not write, nor a finished run
(docs/outputs.md#run-folder-lifecycle): ``--overwrite`` deletes exactly the files the old
run's ``run.json`` lists, a run that loses the race for ``--out`` is kept under
``DIR.kept-<pid>``, which no later command deletes, and only ``.partial-<pid>`` folders of
processes that are gone are cleaned."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from cslam_sim.errors import ConfigError
from cslam_sim.experiments.run.folder import (
    KEPT_SUFFIX,
    PARTIAL_SUFFIX,
    REPLACED_SUFFIX,
    check_output_folder,
    commit_run_folder,
    foreign_entry,
    is_complete_run,
    prepare_run_folder,
    read_run_json,
    remove_stale_siblings,
    run_identity,
)


def fake_run(folder: Path, tag: str, files: tuple[str, ...] = ("metrics.json", "tum/a_dr.tum")) -> Path:
    """A complete run folder whose files hold ``tag`` (what save_run leaves, in small)."""
    folder.mkdir(parents=True, exist_ok=True)
    for f in files:
        (folder / f).parent.mkdir(parents=True, exist_ok=True)
        (folder / f).write_text(tag)
    (folder / "run.json").write_text(json.dumps({"status": "complete", "files": sorted(files), "tag": tag}))
    return folder


def dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


def siblings(out: Path) -> list[str]:
    return sorted(p.name for p in out.parent.iterdir() if p.name.startswith(out.name + "."))


@pytest.mark.parametrize("added", ["notes.txt", "slope.tif", "tum/mine.tum", "exports/a.xyz"])
def test_overwrite_refuses_a_run_holding_a_file_it_did_not_write(tmp_path, added):
    out = fake_run(tmp_path / "run", "old")
    (out / added).parent.mkdir(parents=True, exist_ok=True)
    (out / added).write_text("precious")
    first = added.split("/")[0] if added.startswith("exports") else added
    with pytest.raises(ConfigError) as err:
        prepare_run_folder(out, overwrite=True)
    assert err.value.where == str(out / first)
    assert "not written by the run" in err.value.message
    assert (out / added).read_text() == "precious" and is_complete_run(out)
    assert siblings(out) == []


def test_a_folder_without_run_json_is_never_replaced(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "metrics.json").write_text("{}")  # a run's name, but no run.json says a run wrote it
    with pytest.raises(ConfigError, match="is not a run folder"):
        check_output_folder(out, overwrite=True)
    assert (out / "metrics.json").exists()


def test_overwrite_deletes_exactly_the_old_runs_files(tmp_path):
    out = fake_run(tmp_path / "run", "old", ("metrics.json", "tum/a_dr.tum", "tum/b_dr.tum", "map.sqlite"))
    (out / "map.sqlite-wal").write_text("log")  # the store's side file: the program's too
    replaces = run_identity(out)
    tmp = prepare_run_folder(out, overwrite=True)
    fake_run(tmp, "new", ("metrics.json", "tum/c_dr.tum"))
    commit_run_folder(tmp, out, overwrite=True, replaces=replaces)
    files = sorted(p.relative_to(out).as_posix() for p in out.rglob("*"))
    assert files == ["metrics.json", "run.json", "tum", "tum/c_dr.tum"]
    assert read_run_json(out)["tag"] == "new" and siblings(out) == []


def test_a_file_added_during_the_run_keeps_both_runs(tmp_path):
    """A file written into the old run while the new one ran: the old run stays whole, the
    new one is kept beside it, and the message says where."""
    out = fake_run(tmp_path / "run", "old")
    replaces = run_identity(out)
    tmp = prepare_run_folder(out, overwrite=True)
    fake_run(tmp, "new")
    (out / "slope.tif").write_text("export")
    with pytest.raises(ConfigError, match="slope.tif") as err:
        commit_run_folder(tmp, out, overwrite=True, replaces=replaces)
    kept = tmp_path / f"run{KEPT_SUFFIX}{os.getpid()}"
    assert f"kept in {kept}" in err.value.message
    assert read_run_json(kept)["tag"] == "new" and is_complete_run(kept)
    assert read_run_json(out)["tag"] == "old" and (out / "slope.tif").read_text() == "export"


def test_the_loser_of_a_race_is_kept_and_no_later_command_deletes_it(tmp_path):
    out = tmp_path / "same"
    tmp_a = prepare_run_folder(out)
    fake_run(tmp_a, "a")
    tmp_b = tmp_path / f"same{PARTIAL_SUFFIX}{dead_pid()}"  # the other run: gone by now
    fake_run(tmp_b, "b")
    commit_run_folder(tmp_b, out)
    with pytest.raises(ConfigError, match="another run that finished first") as err:
        commit_run_folder(tmp_a, out)
    kept = Path(err.value.message.rsplit("kept in ", 1)[1])
    assert kept.name == f"same{KEPT_SUFFIX}{os.getpid()}" and read_run_json(kept)["tag"] == "a"
    # later commands into the same --out, refused or not, leave it alone
    with pytest.raises(ConfigError, match="holds a run"):
        prepare_run_folder(out)
    remove_stale_siblings(out)
    assert read_run_json(kept)["tag"] == "a" and read_run_json(out)["tag"] == "b"


def test_overwrite_does_not_replace_a_run_that_appeared_meanwhile(tmp_path):
    """Two ``--overwrite`` runs of one folder: the second to finish does not delete the
    first's run, which it never saw."""
    out = fake_run(tmp_path / "run", "old")
    replaces = run_identity(out)
    tmp = prepare_run_folder(out, overwrite=True)
    fake_run(tmp, "mine")
    other = tmp_path / f"run{PARTIAL_SUFFIX}{dead_pid()}"
    fake_run(other, "theirs")
    commit_run_folder(other, out, overwrite=True)  # the other run replaced the old one first
    with pytest.raises(ConfigError, match="another run than the one"):
        commit_run_folder(tmp, out, overwrite=True, replaces=replaces)
    assert read_run_json(out)["tag"] == "theirs"
    assert read_run_json(tmp_path / f"run{KEPT_SUFFIX}{os.getpid()}")["tag"] == "mine"


def test_kept_names_do_not_collide(tmp_path):
    out = fake_run(tmp_path / "run", "first")
    names = []
    for k in range(3):
        tmp = tmp_path / f"run{PARTIAL_SUFFIX}{os.getpid()}"
        fake_run(tmp, f"loser{k}")
        with pytest.raises(ConfigError) as err:
            commit_run_folder(tmp, out)
        names.append(Path(err.value.message.rsplit("kept in ", 1)[1]).name)
    assert names == [f"run{KEPT_SUFFIX}{os.getpid()}", f"run{KEPT_SUFFIX}{os.getpid()}-2",
                     f"run{KEPT_SUFFIX}{os.getpid()}-3"]


def test_only_partial_folders_of_gone_processes_are_cleaned(tmp_path):
    out = tmp_path / "run"
    gone = dead_pid()
    stale = fake_run(tmp_path / f"run{PARTIAL_SUFFIX}{gone}", "stale")
    live = fake_run(tmp_path / f"run{PARTIAL_SUFFIX}1", "live")  # pid 1 exists
    kept = fake_run(tmp_path / f"run{KEPT_SUFFIX}{gone}", "kept")
    other = fake_run(tmp_path / f"runx{PARTIAL_SUFFIX}{gone}", "another folder's")
    fake_run(out, "current")
    # an old run left aside by a killed --overwrite, with a user's file in it
    aside = fake_run(tmp_path / f"run{REPLACED_SUFFIX}{gone}", "aside")
    (aside / "notes.txt").write_text("mine")
    removed = remove_stale_siblings(out)
    assert removed == [stale]
    assert not stale.exists() and live.exists() and kept.exists() and other.exists()
    assert sorted(p.name for p in aside.iterdir()) == ["notes.txt"]  # only the run's files went


def test_foreign_entry_names_the_first_in_sorted_order(tmp_path):
    out = fake_run(tmp_path / "run", "x")
    (out / "zz.txt").write_text("")
    (out / "aa.txt").write_text("")
    assert foreign_entry(out) == "aa.txt"
    os.symlink(out / "metrics.json", out / "tum" / "link.tum")
    (out / "aa.txt").unlink()
    assert foreign_entry(out) == "tum/link.tum"


def test_a_symlinked_out_is_refused_before_the_mission(tmp_path):
    """The rename into place would replace the link, not fill the folder it names: refused
    up front (it used to be refused only after the mission)."""
    target = tmp_path / "real"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    with pytest.raises(ConfigError, match="is a symbolic link"):
        check_output_folder(link, overwrite=True)
    assert link.is_symlink() and target.is_dir()

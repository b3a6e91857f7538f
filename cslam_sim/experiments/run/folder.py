"""The life of a run folder: checked before the mission, written aside, put in place
atomically, and never a file deleted that a run did not write (docs/outputs.md,
"Run folder lifecycle").

1. ``prepare_run_folder(DIR, overwrite)`` runs *before* the mission: it refuses (one-line
   ``ConfigError``, exit 2) an existing non-empty ``DIR`` unless ``overwrite``; even then
   it refuses a folder holding anything its ``run.json`` does not list (naming the first
   such file), and creates the temporary sibling ``DIR.partial-<pid>`` the run writes into.
2. ``save_run`` (``outputs``) writes every output there, ``run.json`` last, listing them.
3. ``commit_run_folder(TMP, DIR)`` renames the temporary folder into place, under a lock
   on the parent folder so that two runs committing at once take turns. With
   ``--overwrite`` the old run is renamed aside to ``DIR.replaced-<pid>`` and then exactly
   the files its ``run.json`` lists are deleted. A run that finds ``DIR`` taken by another
   run that finished first (or, with ``--overwrite``, a run other than the one it was
   allowed to replace, or a file the old run did not write) renames its own finished
   folder to ``DIR.kept-<pid>`` — a name no later command touches — and says so.

What a killed run leaves: ``DIR`` absent, or the previous complete run, or the new
complete run — plus at most its ``.partial-<pid>`` and ``.replaced-<pid>`` siblings. The
next run into the same ``DIR`` removes ``.partial-<pid>`` folders whose process is gone,
puts back an old run left in ``.replaced-<pid>`` when ``DIR`` is missing, and otherwise
deletes from a ``.replaced-<pid>`` only the files its ``run.json`` lists.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import re
import shutil
from collections.abc import Iterator
from pathlib import Path

from cslam_sim.errors import ConfigError

RUN_JSON = "run.json"
"""Written last into a run folder; its presence (status ``complete``) marks a finished run."""
PARTIAL_SUFFIX = ".partial-"
"""``DIR.partial-<pid>``: the temporary sibling a run writes into before the rename."""
REPLACED_SUFFIX = ".replaced-"
"""``DIR.replaced-<pid>``: an old run moved aside by ``--overwrite``; its files are deleted once replaced."""
KEPT_SUFFIX = ".kept-"
"""``DIR.kept-<pid>``: a finished run that could not take ``DIR``; never deleted by the program."""
STORE_SIDE_FILES = ("-wal", "-shm", "-journal")
"""SQLite's side files of a listed ``*.sqlite``: written by the program too."""
ANY_RUN: object = object()
"""``commit_run_folder(replaces=ANY_RUN)``: replace whatever run ``DIR`` holds."""


# -- what a run folder holds ------------------------------------------------------------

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


def run_written_files(folder: Path) -> set[str] | None:
    """Relative paths the run in ``folder`` wrote: what its ``run.json`` lists, ``run.json``
    itself and SQLite's side files of a listed store. None when ``folder`` has no readable
    ``run.json`` with a file list (it is not a run folder)."""
    info = read_run_json(folder)
    files = info.get("files") if info is not None else None
    if not isinstance(files, list) or not all(isinstance(f, str) for f in files):
        return None
    out = {RUN_JSON, *files}
    out |= {f + side for f in files if f.endswith(".sqlite") for side in STORE_SIDE_FILES}
    return out


def foreign_entry(folder: Path) -> str | None:
    """The first entry of ``folder`` (sorted, relative path) that its run did not write, or
    None. A folder without a readable ``run.json`` has only foreign entries."""
    written = run_written_files(folder)
    entries = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))
    if written is None:
        return entries[0] if entries else None
    parents = {Path(f).parent.as_posix() for f in written} | {
        p.as_posix() for f in written for p in Path(f).parents}
    for rel in entries:
        p = folder / rel
        if rel in written and (p.is_file() and not p.is_symlink()):
            continue
        if rel in parents and p.is_dir() and not p.is_symlink():
            continue
        return rel
    return None


def remove_run_files(folder: Path) -> list[str]:
    """Delete from ``folder`` exactly the files its run wrote (``run_written_files``), then
    the folders they leave empty, then ``folder`` itself if empty. Returns what is left
    (relative paths; empty when the folder is gone). ``run.json`` goes last, so a folder
    cut short by a kill still says what it holds."""
    written = run_written_files(folder)
    if written is None:
        return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))
    for rel in sorted(written - {RUN_JSON}):
        with contextlib.suppress(FileNotFoundError, IsADirectoryError, NotADirectoryError):
            (folder / rel).unlink()
    with contextlib.suppress(FileNotFoundError):
        (folder / RUN_JSON).unlink()
    for d in sorted((p for p in folder.rglob("*") if p.is_dir() and not p.is_symlink()),
                    key=lambda p: len(p.parts), reverse=True):
        with contextlib.suppress(OSError):
            d.rmdir()  # only empty ones go
    with contextlib.suppress(OSError):
        folder.rmdir()
    if not folder.exists():
        return []
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*"))


def run_identity(out_dir: Path) -> tuple[int, int] | None:
    """Which run ``out_dir`` holds right now (inode and mtime of its ``run.json``), or None."""
    try:
        st = (out_dir / RUN_JSON).stat()
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns


# -- siblings left by killed runs -------------------------------------------------------

def partial_folder(out_dir: str | Path, pid: int | None = None) -> Path:
    """The temporary sibling ``DIR.partial-<pid>`` a run writes into."""
    out = Path(out_dir)
    return out.with_name(f"{out.name}{PARTIAL_SUFFIX}{os.getpid() if pid is None else pid}")


def pid_alive(pid: int) -> bool:
    """True when a process ``pid`` exists (ours or another user's)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_siblings(out_dir: Path) -> list[Path]:
    """Clear what killed runs left beside ``out_dir``: a ``DIR.partial-<pid>`` whose process
    is gone is deleted; a ``DIR.replaced-<pid>`` whose process is gone is renamed back to
    ``DIR`` when ``DIR`` is missing (the kill came between the two renames), else only the
    files its ``run.json`` lists are deleted. ``DIR.kept-<pid>`` is never touched.
    Returns the folders removed."""
    removed: list[Path] = []
    parent = out_dir.parent
    if not parent.is_dir():
        return removed
    pattern = re.compile(re.escape(out_dir.name) + r"\.(partial|replaced)-(\d+)$")
    for p in sorted(parent.iterdir()):
        m = pattern.match(p.name)
        if not m or not p.is_dir() or p.is_symlink() or int(m.group(2)) == os.getpid() \
                or pid_alive(int(m.group(2))):
            continue
        if m.group(1) == "partial":
            shutil.rmtree(p, ignore_errors=True)
        elif not out_dir.exists() and not out_dir.is_symlink() and is_complete_run(p):
            os.rename(p, out_dir)
            continue
        elif remove_run_files(p):
            continue  # someone's files are in it: left as they are
        removed.append(p)
    return removed


# -- before the mission -----------------------------------------------------------------

def check_output_folder(out_dir: str | Path, overwrite: bool) -> Path:
    """Clear what killed runs left beside ``out_dir`` (``remove_stale_siblings``), then
    refuse (``ConfigError`` naming the folder) an ``--out`` that cannot take this run:
    an empty path, an existing file, an existing non-empty folder without ``overwrite``,
    or — even with ``overwrite`` — a folder holding anything its run did not write."""
    if str(out_dir).strip() == "":
        raise ConfigError("--out", "empty path; give the run folder to write")
    out = Path(out_dir)
    if out.name in ("", ".", ".."):  # ".", "..", "/": siblings need a real folder name
        out = out.resolve()
        if out.name == "":
            raise ConfigError(str(out_dir), "is the file-system root; give a folder to write")
    remove_stale_siblings(out)
    if out.is_symlink():
        raise ConfigError(str(out), "is a symbolic link; give the folder it points to as --out")
    if out.exists():
        if not out.is_dir():
            raise ConfigError(str(out), "exists and is not a folder")
        if any(out.iterdir()):
            if not overwrite:
                what = "holds a run" if (out / RUN_JSON).is_file() else "is not empty"
                raise ConfigError(str(out), f"{what}; pass --overwrite to replace it, or choose another --out")
            _refuse_foreign(out)
    return out


def _refuse_foreign(out: Path) -> None:
    """``ConfigError`` naming the first entry of ``out`` its run did not write."""
    foreign = foreign_entry(out)
    if foreign is None:
        return
    if run_written_files(out) is None:
        raise ConfigError(str(out), f"is not a run folder (no {RUN_JSON}; it holds {foreign!r}); "
                                    "--overwrite only replaces run folders")
    raise ConfigError(str(out / foreign), "was not written by the run in this folder; "
                                          "move it out first (--overwrite deletes only a run's own files)")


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


# -- putting a finished run in place ----------------------------------------------------

@contextlib.contextmanager
def parent_lock(out: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``out``'s parent folder: the runs committing into that
    folder take turns, so a check and the renames after it see the same folder."""
    try:
        fd = os.open(out.parent, os.O_RDONLY)
    except OSError:
        yield  # no lock possible (a platform or file system without it): renames still atomic
        return
    try:
        with contextlib.suppress(OSError):
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def keep_aside(tmp: Path, out: Path) -> Path:
    """Rename a finished run that cannot take ``out`` to a free ``DIR.kept-<pid>[-n]``."""
    kept = _free_name(out, KEPT_SUFFIX)
    os.rename(tmp, kept)
    return kept


def commit_run_folder(tmp_dir: str | Path, out_dir: str | Path, overwrite: bool = False,
                      replaces: tuple[int, int] | None | object = ANY_RUN) -> Path:
    """Rename the finished temporary folder into place as ``out_dir``.

    An absent or empty ``out_dir`` is taken. An existing run is replaced only with
    ``overwrite``, only if it is still the run ``replaces`` names (``run_identity`` at the
    check before the mission, None when there was none; ``ANY_RUN``: whichever it holds) and holds nothing it did not write: it is
    renamed aside to ``DIR.replaced-<pid>`` and then its listed files deleted, so at every
    instant ``out_dir`` is absent or one complete run. Otherwise the finished run is kept
    in ``DIR.kept-<pid>`` and ``ConfigError`` says where."""
    tmp, out = Path(tmp_dir), Path(out_dir)
    if not (tmp / RUN_JSON).is_file():
        raise RuntimeError(f"{tmp} has no {RUN_JSON}: not a finished run")
    with parent_lock(out):
        reason = _commit_refusal(out, overwrite, replaces)
        aside: Path | None = None
        try:
            if reason is None and out.is_dir() and any(out.iterdir()):
                aside = _free_name(out, REPLACED_SUFFIX)
                os.rename(out, aside)
            elif reason is None and out.is_dir():
                with contextlib.suppress(OSError):
                    out.rmdir()
            if reason is None:
                try:
                    os.rename(tmp, out)
                except OSError as exc:
                    if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST, errno.ENOTDIR, errno.EISDIR):
                        raise
                    reason = "was taken by another run during this one"
        except OSError as exc:  # the file system refused a rename: put back what moved, keep the run
            if aside is not None and not out.exists():
                with contextlib.suppress(OSError):
                    os.rename(aside, out)
            reason = f"cannot be put in place ({exc.strerror or exc})"
            aside = None
        if reason is not None:
            try:
                kept = keep_aside(tmp, out)
            except OSError:
                kept = tmp
            raise ConfigError(str(out), f"{reason}; this run is kept in {kept}")
    if aside is not None:
        remove_run_files(aside)  # anything left in it was not the old run's: it stays
    return out


def _free_name(out: Path, suffix: str) -> Path:
    """``DIR<suffix><pid>``, or ``-2``, ``-3``, ... after it when taken."""
    base = f"{out.name}{suffix}{os.getpid()}"
    name, n = out.with_name(base), 1
    while name.exists() or name.is_symlink():
        n += 1
        name = out.with_name(f"{base}-{n}")
    return name


def _commit_refusal(out: Path, overwrite: bool, replaces: tuple[int, int] | None | object) -> str | None:
    """Why the finished run may not take ``out`` now (None: it may)."""
    if out.is_symlink() or (out.exists() and not out.is_dir()):
        return "exists and is not a folder"
    if not out.exists() or not any(out.iterdir()):
        return None
    if not overwrite:
        return "was filled by another run that finished first"
    if replaces is not ANY_RUN and run_identity(out) != replaces:
        return "now holds another run than the one --overwrite was to replace"
    foreign = foreign_entry(out)
    if foreign is not None:
        return f"holds {foreign!r}, which its run did not write"
    return None

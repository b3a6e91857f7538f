"""Every bad-input, folder, kill, race, damaged-table and full-disk case the project knows,
run through the real command line, with its exit code, its last line on stderr and what
it left on disk (docs/outputs.md#run-folder-lifecycle, docs/scenario.md#validation,
docs/sweeps.md). Writes results/outputs/field_cases.md; exit 1 if any case misbehaves.

    python benchmarks/faults/field_cases.py [--pairs 50] [--out results/outputs/field_cases.md]

The full-disk cases need a small tmpfs (``mount -t tmpfs``, usually root); where mounting
is not allowed they are listed as skipped. The race section starts ``--pairs`` pairs of
runs at the same moment into one ``--out`` and counts where each finished run went.
"""

from __future__ import annotations

import argparse
import json
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import yaml

from cslam_sim.testing.edge_cases import (
    EDGE_CASES,
    bad_input_commands,
    make_prior_store,
    tiny_scenario,
    write_scenario,
)
from cslam_sim.testing.run_races import finished_seed, race_pair

ROOT = Path(__file__).resolve().parents[2]
CLI = [sys.executable, "-m", "cslam_sim"]


class Table:
    """Rows of the result table, with the temporary folder written ``TMP``."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = str(tmp)
        self.rows: list[str] = []
        self.failures = 0

    def clean(self, text: str) -> str:
        return text.replace(self.tmp, "TMP").replace("|", "\\|").replace("\n", " ")

    def add(self, section: str, name: str, code: int | str, line: str, left: str, ok: bool) -> None:
        self.failures += not ok
        self.rows.append(f"| {section} | {name} | {code} | `{self.clean(line)}` | {self.clean(left)} | "
                         f"{'ok' if ok else 'FAIL'} |")


def cli(*args: str | Path, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, cwd=ROOT,
                          timeout=timeout, check=False)


def last_line(res: subprocess.CompletedProcess) -> str:
    lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else res.stdout.strip().splitlines()[-1] if res.stdout.strip() else ""


def clean_exit(res: subprocess.CompletedProcess, code: int) -> bool:
    """Exit ``code``, no traceback, and (for a refusal) one line on stderr."""
    lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip() and not ln.startswith("warning:")]
    return res.returncode == code and "Traceback" not in res.stderr and (code == 0 or len(lines) == 1)


def on_disk(folder: Path, out_name: str = "run") -> str:
    """The run folder ``out_name`` in ``folder`` and its siblings, each described."""
    parts = []
    for p in sorted(folder.iterdir()):
        if not (p.name == out_name or p.name.startswith(out_name + ".")):
            continue
        seed = finished_seed(p)
        extra = []
        if seed is not None:
            listed = set(json.loads((p / "run.json").read_text())["files"]) | {"run.json"}
            extra = sorted(q.relative_to(p).as_posix() for q in p.rglob("*")
                           if q.is_file() and q.relative_to(p).as_posix() not in listed)
        what = (f"complete run, seed {seed}" if seed is not None
                else f"{len(list(p.iterdir()))} entries, no finished run" if p.is_dir() else "a file")
        parts.append(f"`{p.name}/` ({what}{'; plus ' + ', '.join(extra) if extra else ''})")
    return ", ".join(parts) or "nothing"


# -- sections ----------------------------------------------------------------------------

def edge_cases(t: Table, tmp: Path) -> None:
    prior = make_prior_store(tmp / "prior" / "earlier.sqlite")
    for k, case in enumerate(EDGE_CASES):
        folder = tmp / f"edge{k}"
        scenario = case.build(folder / "case", prior)
        v = cli("validate", scenario)
        r = cli("run", scenario, "--out", folder / "run", "--quiet")
        ok = clean_exit(v, case.exit_code) and clean_exit(r, case.exit_code) and case.message in (
            v.stderr + r.stderr)
        if case.exit_code != 0:
            ok &= last_line(v) == last_line(r) and not (folder / "run").exists()
        else:
            ok &= finished_seed(folder / "run") is not None
        t.add("validate = run", case.name, f"{v.returncode} / {r.returncode}",
              last_line(v) if case.exit_code else (last_line(v) or "ok"), on_disk(folder), ok)


def bad_inputs(t: Table, tmp: Path) -> None:
    folder = tmp / "bad"
    folder.mkdir()
    for name, args in bad_input_commands(folder, ROOT / "benchmarks" / "papers" / "cslam" / "ideal.sweep.yaml"):
        res = cli(*args)
        t.add("bad input", name, res.returncode, last_line(res), "no run folder made"
              if not (folder / "o").exists() else on_disk(folder, "o"), clean_exit(res, 2))


def folders(t: Table, tmp: Path, scenario: Path) -> None:
    base = tmp / "folders"
    base.mkdir()
    # a complete run holding a user's file
    f = base / "a"
    f.mkdir()
    cli("run", scenario, "--out", f / "run", "--quiet")
    (f / "run" / "slope.tif").write_text("an export")
    res = cli("run", scenario, "--out", f / "run", "--quiet", "--overwrite", "--seed", "5")
    t.add("folder", "`--overwrite` a run holding `slope.tif` (an export)", res.returncode, last_line(res),
          on_disk(f), clean_exit(res, 2) and (f / "run" / "slope.tif").exists() and finished_seed(f / "run") == 3)
    # a folder without run.json
    f = base / "b"
    (f / "run").mkdir(parents=True)
    (f / "run" / "metrics.json").write_text("{}")
    res = cli("run", scenario, "--out", f / "run", "--quiet", "--overwrite")
    t.add("folder", "`--overwrite` a folder without `run.json`", res.returncode, last_line(res), on_disk(f),
          clean_exit(res, 2) and (f / "run" / "metrics.json").exists())
    # a plain --overwrite
    f = base / "c"
    f.mkdir()
    cli("run", scenario, "--out", f / "run", "--quiet")
    res = cli("run", scenario, "--out", f / "run", "--quiet", "--overwrite", "--seed", "5")
    t.add("folder", "`--overwrite` a run folder", res.returncode, last_line(res) or "(nothing printed)",
          on_disk(f), clean_exit(res, 0) and finished_seed(f / "run") == 5 and on_disk(f).count("`") == 2)
    # a kept run and a stale partial, then a refused run into the same --out
    f = base / "d"
    f.mkdir()
    cli("run", scenario, "--out", f / "run", "--quiet")
    gone = [subprocess.Popen(["true"]) for _ in range(2)]
    for p in gone:
        p.wait()
    shutil.copytree(f / "run", f / f"run.kept-{gone[0].pid}")
    (f / f"run.partial-{gone[1].pid}").mkdir()
    res = cli("run", scenario, "--out", f / "run", "--quiet")
    t.add("folder", "a run kept by a lost race, a gone run's `.partial-`, then a refused run",
          res.returncode, last_line(res), on_disk(f),
          clean_exit(res, 2) and finished_seed(f / f"run.kept-{gone[0].pid}") == 3
          and not (f / f"run.partial-{gone[1].pid}").exists())


def kills(t: Table, tmp: Path) -> None:
    base = tmp / "kills"
    base.mkdir()
    data = tiny_scenario()
    data["duration_s"] = 1500
    data["vehicles"].append({**data["vehicles"][0], "name": "b", "plan": {
        "kind": "lawnmower", "origin": [350, 1350], "heading_deg": -90, "leg_length_m": 1000,
        "spacing_m": 180, "legs": 4}})
    long = write_scenario(base, data, "long.yaml")
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGKILL):
        f = base / sig.name
        f.mkdir()
        proc = subprocess.Popen([*CLI, "run", str(long), "--out", str(f / "run")], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True, cwd=ROOT)
        t0 = time.monotonic()
        while not (f / f"run.partial-{proc.pid}").exists() and time.monotonic() - t0 < 120:
            time.sleep(0.05)
        time.sleep(1.5)
        proc.send_signal(sig)
        err = proc.communicate(timeout=120)[1]
        left = on_disk(f)
        want = -9 if sig == signal.SIGKILL else 130
        ok = proc.returncode == want and "Traceback" not in err and not (f / "run").exists()
        if sig != signal.SIGKILL:
            ok &= left == "nothing"
        else:
            nxt = cli("run", long, "--out", f / "run", "--quiet", "--set", "duration_s=200")
            left += f"; the next run: exit {nxt.returncode}, then {on_disk(f)}"
            ok &= nxt.returncode == 0 and on_disk(f).count("`") == 2
        lines = [ln for ln in err.strip().splitlines() if ln.strip()]
        t.add("kill", f"{sig.name} during a run", proc.returncode, lines[-1] if lines else "", left, ok)
    # a sweep stopped before its first run finished
    f = base / "sweep"
    sweep = f / "long.sweep.yaml"
    f.mkdir()
    sweep.write_text(yaml.safe_dump({"scenario": data, "seeds": [1, 2]}))
    proc = subprocess.Popen([*CLI, "sweep", str(sweep), "--out", str(f / "out"), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    t0 = time.monotonic()
    while not (f / "out" / "plan.yaml").exists() and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    err = proc.communicate(timeout=120)[1]
    csv_text = (f / "out" / "runs.csv").read_text() if (f / "out" / "runs.csv").exists() else ""
    lines = err.strip().splitlines()
    ok = (proc.returncode == 128 + signal.SIGTERM and "Traceback" not in err and "no run had finished" in err
          and not (f / "out" / "runs.jsonl").exists())
    t.add("kill", "SIGTERM to a sweep before its first run finished", proc.returncode, lines[-1] if lines else "",
          f"`runs.csv` with {max(len(csv_text.splitlines()) - 1, 0)} rows, `runs.jsonl` "
          f"{'present' if (f / 'out' / 'runs.jsonl').exists() else 'absent'}", ok)
    res = cli("report", f / "out", "--no-figures")
    t.add("report", "`report` on that sweep (header-only `runs.csv`)", res.returncode, last_line(res),
          "`report.md`: " + ((f / "out" / "report.md").read_text().splitlines()[2][:60] + "..."
                             if (f / "out" / "report.md").exists() else "absent"), clean_exit(res, 0))


def damaged_tables(t: Table, tmp: Path) -> None:
    base = tmp / "tables"
    base.mkdir()
    head = "run_id,variant,seed,comms.map_loss,status,map_error_m\n"
    rows = [f"{v}{k},{v},{k},0.0,ok,{1 + k}\n" for k in (1, 2, 3) for v in ("png", "ido")]
    cases = [
        ("a malformed line in the middle", head + "".join(rows[:2]) + "x,y\n" + "".join(rows[2:]), 1),
        ("a last line cut short (no line end)", head + "".join(rows)[:-5], 1),
        ("an empty `runs.csv`", "", 2),
        ("a `runs.csv` of another program", "a,b\n1,2\n", 2),
    ]
    for k, (name, text, code) in enumerate(cases):
        d = base / f"t{k}"
        d.mkdir()
        (d / "runs.csv").write_text(text)
        res = cli("report", d, "--no-figures")
        report = (d / "report.md").read_text().splitlines()[2] if (d / "report.md").exists() else "no report.md"
        t.add("report", name, res.returncode, last_line(res) if code == 2 else res.stderr.strip().splitlines()[0],
              report[:70], res.returncode == code and "Traceback" not in res.stderr)


def sweep_lock(t: Table, tmp: Path) -> None:
    f = tmp / "lock"
    f.mkdir()
    data = tiny_scenario()
    data["duration_s"] = 1500
    sweep = f / "s.sweep.yaml"
    sweep.write_text(yaml.safe_dump({"scenario": data, "seeds": [1, 2, 3]}))
    first = subprocess.Popen([*CLI, "sweep", str(sweep), "--out", str(f / "out"), "--quiet"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    t0 = time.monotonic()
    while not (f / "out" / "plan.yaml").exists() and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    second = cli("sweep", sweep, "--out", f / "out", "--quiet")
    first.send_signal(signal.SIGTERM)
    first.wait(timeout=120)
    ok = clean_exit(second, 2) and f"pid {first.pid}" in second.stderr
    t.add("sweep", "a second sweep into a folder a sweep is running into", second.returncode,
          last_line(second).replace(str(first.pid), "PID"), "the first sweep's folder, untouched by the second", ok)


FILL = '''
import errno, sys
from pathlib import Path
from cslam_sim.cli import main
from cslam_sim.experiments.run import outputs
from cslam_sim.mapping.store import sqlite as store_sqlite

disk, moment, args = Path(sys.argv[1]), sys.argv[2], sys.argv[3:]

def fill():
    with open(disk / "filler", "ab") as f:
        try:
            while True:
                f.write(b"\\0" * 65536)
                f.flush()
        except OSError as exc:
            assert exc.errno == errno.ENOSPC

if moment == "journal":
    from cslam_sim.experiments.sweep import runner
    append, calls = runner._append, []
    def filling_append(path, *recs):
        calls.append(1)
        if len(calls) == 2:
            fill()
        return append(path, *recs)
    runner._append = filling_append
elif moment == "commits":
    put = store_sqlite.SqliteStore.put
    def filling_put(self, sm):
        fill()
        return put(self, sm)
    store_sqlite.SqliteStore.put = filling_put
else:
    save = outputs.save_run
    def filling_save(*a, **k):
        fill()
        return save(*a, **k)
    outputs.save_run = filling_save
sys.exit(main(args))
'''


def full_disk(t: Table, tmp: Path, scenario: Path) -> None:
    mnt = tmp / "disk"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(mnt)], capture_output=True,
                         text=True, check=False)
    if res.returncode != 0:
        t.add("full disk", "(all three moments)", "skipped", f"cannot mount a tmpfs: {res.stderr.strip()}",
              "-", True)
        return
    try:
        for moment, name, old in (("commits", "during the mission's store commits", False),
                                  ("saving", "while saving", False),
                                  ("saving", "while overwriting an old run", True)):
            for p in mnt.iterdir():
                shutil.rmtree(p) if p.is_dir() else p.unlink()
            if old:
                cli("run", scenario, "--out", mnt / "run", "--quiet")
            before = {p: p.read_bytes() for p in (mnt / "run").rglob("*") if p.is_file()} if old else {}
            args = ["run", str(scenario), "--out", str(mnt / "run"), "--quiet", "--seed", "8",
                    *(["--overwrite"] if old else [])]
            r = subprocess.run([sys.executable, "-c", FILL, str(mnt), moment, *args], capture_output=True,
                               text=True, cwd=ROOT, timeout=600, check=False)
            after = {p: p.read_bytes() for p in (mnt / "run").rglob("*") if p.is_file()} if old else {}
            (mnt / "filler").unlink()
            left = on_disk(mnt)
            ok = clean_exit(r, 1) and ((after == before and left.count("`") == 2) if old else left == "nothing")
            t.add("full disk", name, r.returncode, last_line(r), left + (" (old run byte for byte)"
                                                                         if old and after == before else ""), ok)
        for p in mnt.iterdir():
            shutil.rmtree(p) if p.is_dir() else p.unlink()
        sweep = tmp / "disk.sweep.yaml"
        sweep.write_text(yaml.safe_dump({"scenario": tiny_scenario(), "seeds": [1, 2]}))
        r = subprocess.run([sys.executable, "-c", FILL, str(mnt), "journal", "sweep", str(sweep), "--out",
                            str(mnt / "out"), "--quiet"], capture_output=True, text=True, cwd=ROOT, timeout=600,
                           check=False)
        (mnt / "filler").unlink()
        recorded = (mnt / "out" / "runs.jsonl").read_text().count("\n")
        resume = cli("sweep", sweep, "--out", mnt / "out", "--quiet")
        after = (mnt / "out" / "runs.jsonl").read_text().count("\n")
        t.add("full disk", "while a sweep records its second run", r.returncode, last_line(r),
              f"`runs.jsonl` with {recorded} record(s), no half line; with space again the same command: "
              f"exit {resume.returncode}, {after} records", clean_exit(r, 1) and recorded == 1 and after == 2
              and resume.returncode == 0)
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def races(t: Table, tmp: Path, scenario: Path, pairs: int) -> dict[str, Counter]:
    counts: dict[str, Counter] = {}
    for overwrite in (False, True):
        c: Counter = Counter()
        leftovers = 0
        n = pairs if not overwrite else max(pairs // 5, 1)
        for k in range(n):
            folder = tmp / f"race{int(overwrite)}_{k}"
            folder.mkdir()
            if overwrite:
                cli("run", scenario, "--out", folder / "run", "--quiet", "--seed", "9")
            o = race_pair(scenario, folder / "run", (2 * k + 1, 2 * k + 2), overwrite=overwrite, cwd=ROOT)
            c[o.kind] += 1
            leftovers += bool(o.leftovers)
            shutil.rmtree(folder)
        label = "with `--overwrite` over an old run" if overwrite else "into an absent `--out`"
        counts[label] = c
        t.add("race", f"{n} pairs of runs started at once {label}", "0 + 2", "… this run is kept in DIR.kept-<pid>",
              "; ".join(f"{kind}: {m}" for kind, m in sorted(c.items())) + f"; temporary folders left: {leftovers}",
              c["LOST"] == 0 and leftovers == 0)
    return counts


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=50, help="race pairs into an absent --out (a fifth as many "
                                                         "with --overwrite)")
    ap.add_argument("--out", default=str(ROOT / "results" / "outputs" / "field_cases.md"))
    args = ap.parse_args()
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="cslam-field-") as tmp_name:
        tmp = Path(tmp_name)
        t = Table(tmp)
        scenario = write_scenario(tmp, tiny_scenario(), "tiny.yaml")
        edge_cases(t, tmp)
        bad_inputs(t, tmp)
        folders(t, tmp, scenario)
        kills(t, tmp)
        damaged_tables(t, tmp)
        sweep_lock(t, tmp)
        full_disk(t, tmp, scenario)
        counts = races(t, tmp, scenario, args.pairs)
    minutes = (time.monotonic() - t0) / 60
    race_lines = [f"- {label}: " + ", ".join(f"{m} {kind}" for kind, m in sorted(c.items())) for label, c in counts.items()]
    text = "\n".join([
        "# Field cases: exit code, line and what is left on disk",
        "",
        f"Produced by `python benchmarks/faults/field_cases.py --pairs {args.pairs}` ({minutes:.0f} min; every "
        "case through the real command line, `TMP` = a temporary folder). `line` is the last line on "
        "stderr (stdout for a quiet success); `left` is the run folder and its siblings afterwards. "
        "Exit codes: 0 done, 1 a run that failed while running or saving (nothing of it kept) or a report "
        "of a table with unreadable lines, 2 bad input or a finished run kept aside, 130 / 128 + signal "
        "interrupted, -9 killed. The edge scenarios come from `cslam_sim/testing/edge_cases.py` "
        "(`validate` exit / `run` exit, the same line from both); the full-disk cases fill a 4 MiB tmpfs "
        "at the moment named.",
        "",
        "Races (two `cslam-sim run` started at the same moment into one `--out`, different seeds):",
        "",
        *race_lines,
        "",
        "`in place + kept`: both finished, one is `DIR`, the other is complete in the `DIR.kept-<pid>` its "
        "message names. `in place + refused`: the second started after the first had finished and was "
        "refused before its mission. `in place + replaced in turn` (`--overwrite`): the second replaced "
        "the first as asked, after it had finished. `LOST`: a finished run not where its message says.",
        "",
        "| section | case | exit | line | left on disk | check |",
        "|---|---|---|---|---|---|",
        *t.rows,
        "",
    ])
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    print(text)
    return 1 if t.failures else 0


if __name__ == "__main__":
    sys.exit(main())

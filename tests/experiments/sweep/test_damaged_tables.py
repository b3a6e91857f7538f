"""A sweep's files read defensively (docs/sweeps.md, "Failures and interruptions"):
``cslam-sim report`` on a header-only, damaged or cut ``runs.csv`` names each unreadable
line and reports the readable rows, never a traceback or an invented row; a second sweep
into a folder in use is refused naming the first one's pid."""

from __future__ import annotations

import os

import pandas as pd
import pytest

from cslam_sim.cli import main
from cslam_sim.errors import ConfigError
from cslam_sim.experiments.sweep.report import read_runs_checked
from cslam_sim.experiments.sweep.runner import LOCK_FILE, sweep_lock


def table(tmp_path, n_seeds: int = 3):
    rows = [{"run_id": f"{v}{k}", "variant": v, "seed": k, "comms.map_loss": 0.0, "status": "ok",
             "map_error_m": 1.0 + k} for k in range(1, n_seeds + 1) for v in ("png", "ido")]
    d = tmp_path / "sweep"
    d.mkdir()
    pd.DataFrame(rows).to_csv(d / "runs.csv", index=False)
    return d, (d / "runs.csv").read_text().splitlines(keepends=True)


def report(capsys, d) -> tuple[int, list[str], str]:
    code = main(["report", str(d), "--no-figures"])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err.strip().splitlines(), (d / "report.md").read_text() if (d / "report.md").exists() else ""


def test_a_header_only_table_gives_an_empty_report(tmp_path, capsys):
    """What a sweep stopped before its first run leaves."""
    d, lines = table(tmp_path)
    (d / "runs.csv").write_text(lines[0])
    code, err, text = report(capsys, d)
    assert code == 0 and err == []
    assert "0 runs in `runs.csv`" in text and "No run in `runs.csv` yet" in text


def test_a_malformed_middle_line_is_named_and_the_rest_reported(tmp_path, capsys):
    d, lines = table(tmp_path)
    (d / "runs.csv").write_text("".join(lines[:3] + ["png9,png,not-a-seed,0.0,ok,1.0\n", "x,y\n"] + lines[3:]))
    code, err, text = report(capsys, d)
    assert code == 1
    assert err == [f"warning: {d / 'runs.csv'}:4: seed 'not-a-seed' is not an integer; left out",
                   f"warning: {d / 'runs.csv'}:5: 2 cells where the header has 6; left out"]
    assert "6 runs in `runs.csv`: 6 ok, 0 failed" in text and ":4: seed" in text


def test_a_cut_last_line_is_left_out_not_made_a_failed_run(tmp_path, capsys):
    d, lines = table(tmp_path)
    (d / "runs.csv").write_text("".join(lines)[:-6])  # cut inside the last row's cells
    code, err, text = report(capsys, d)
    assert code == 1 and len(err) == 1 and ":7: the last line has no line end" in err[0]
    assert "5 runs in `runs.csv`: 5 ok, 0 failed" in text  # no invented failed run
    df, _axes, problems = read_runs_checked(d / "runs.csv")
    assert len(df) == 5 and (df["status"] == "ok").all() and len(problems) == 1


@pytest.mark.parametrize("content, message", [(b"", "is empty"), (b"a,b\n1,2\n", "not a sweep's runs.csv"),
                                              (b"\xff\xfe\x00", "not a text file")])
def test_no_table_is_one_line_exit_2(tmp_path, capsys, content, message):
    d = tmp_path / "sweep"
    d.mkdir()
    (d / "runs.csv").write_bytes(content)
    code, err, _ = report(capsys, d)
    assert code == 2 and len(err) == 1 and message in err[0]


def test_a_second_sweep_into_a_folder_in_use_is_refused_naming_the_first(tmp_path, capsys):
    out = tmp_path / "out"
    sweep = tmp_path / "s.yaml"
    sweep.write_text("scenario: {name: x}\nseeds: [1]\n")
    with sweep_lock(out):
        assert (out / LOCK_FILE).read_text().strip() == str(os.getpid())
        assert main(["sweep", str(sweep), "--out", str(out), "--quiet"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err == [f"error: {out}: another sweep (pid {os.getpid()}) is running into this folder; "
                       "wait for it to finish or choose another --out"]
        with pytest.raises(ConfigError, match=f"pid {os.getpid()}"):
            with sweep_lock(out):
                pass
    with sweep_lock(out):  # released: the next sweep takes it
        pass
    assert not (out / "runs.jsonl").exists()

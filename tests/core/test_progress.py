"""Progress bars only where a person watches: on a terminal a tqdm bar, in a log one line
per stage (a run piped to a file writes no bar refreshes)."""

from __future__ import annotations

import io
import subprocess
import sys

import yaml

from cslam_sim.core.progress import StageLog, on_terminal, progress_bar


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_stage_log_writes_one_line_at_start_and_one_at_close():
    out = io.StringIO()
    log = StageLog(100, "mission", "sim s", stream=out)
    for _ in range(50):
        log.update(2)
    log.close()
    log.close()
    lines = out.getvalue().splitlines()
    assert lines[0] == "mission: started (100 sim s)"
    assert len(lines) == 2 and lines[1].startswith("mission: done (100 sim s, ")
    assert "\r" not in out.getvalue()


def test_stage_log_writes_messages_as_lines():
    """A sweep writes its messages (a failed run, a lost worker) through the bar's
    ``write``, as it does to a tqdm bar; in a log they are plain lines."""
    out = io.StringIO()
    log = StageLog(3, "sweep", "run", stream=out)
    log.write("run 1 (png, seed 1) failed: ValueError: x")
    log.close()
    assert out.getvalue().splitlines()[1] == "run 1 (png, seed 1) failed: ValueError: x"


def test_a_bar_only_on_a_terminal(monkeypatch):
    assert on_terminal(_Tty()) and not on_terminal(io.StringIO())
    monkeypatch.setattr(sys, "stderr", io.StringIO())
    assert isinstance(progress_bar(10, "x"), StageLog)
    monkeypatch.setattr(sys, "stderr", _Tty())
    bar = progress_bar(10, "x", leave=False)
    assert not isinstance(bar, StageLog)
    bar.close()


def test_a_run_piped_to_a_file_logs_stages_not_bar_refreshes(tmp_path):
    from tests.scenarios.conftest import TINY

    (tmp_path / "s.yaml").write_text(yaml.safe_dump(TINY))
    res = subprocess.run([sys.executable, "-m", "cslam_sim.cli", "run", str(tmp_path / "s.yaml"), "--out",
                          str(tmp_path / "run"), "--no-figures"], capture_output=True, text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr
    assert "\r" not in res.stderr and "%|" not in res.stderr
    lines = res.stderr.splitlines()
    assert "mission: started (300 sim s)" in lines
    assert any(line.startswith("mission: done") for line in lines)
    assert "saving replay.html" in lines and "saving run.json" in lines

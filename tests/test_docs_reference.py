"""The project's own reference in docs/ covers every scenario key and output, and the
README, docs and code point readers only at documents in this repository."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cslam_sim.commands.docgen import render_scenario_keys, scenario_sections
from cslam_sim.experiments.run.outputs import KEPT_SUFFIX, PARTIAL_SUFFIX, REPLACED_SUFFIX

ROOT = Path(__file__).resolve().parents[1]
UNFOLLOWABLE = re.compile(r"CONTRACT|ARCHITECTURE\.md|\b[Ii]ssue[ -]\d+|\bissue (?:item|target)|\bthe issue's")
"""Pointers at planning documents a reader of the repository cannot open."""
MACHINE_PATH = re.compile(r"(?<![\w.])/(?:work|root|home/[^/\s]+)/|/[\w./-]*venv/bin/python")
"""Absolute paths of one machine: its work or home folders, a virtual environment's Python."""
TEXT_SUFFIXES = {".md", ".py", ".yaml", ".yml", ".txt", ".json", ".toml", ".cfg"}
OTHERS_FIX: tuple[str, ...] = ()
"""Files allowed to keep such references for now (none)."""


def sections_of(text: str) -> dict[str, str]:
    parts = re.split(r"^### ", text, flags=re.MULTILINE)
    return {p.split("\n", 1)[0].strip(): p for p in parts[1:]}


def test_every_scenario_key_is_in_docs_scenario_md():
    doc = sections_of((ROOT / "docs" / "scenario.md").read_text())
    missing = []
    for path, model in scenario_sections():
        title = f"`{path}`" if path else "Top level"
        body = doc.get(title)
        if body is None:
            missing.append(title)
            continue
        if "Same keys as" in body:
            continue
        missing += [f"{path}.{name}" for name in model.model_fields if f"| `{name}` |" not in body]
    assert not missing, f"undocumented keys (run python -m cslam_sim.commands.docgen): {missing[:10]}"


def test_generated_tables_render_every_kind():
    text = render_scenario_keys()
    for title in ("`codec (kind: ido)`", "`comms.mac (kind: tdma)`", "`vehicles[].plan (kind: circle)`",
                  "`terrain (kind: grid)`", "`submaps`"):
        assert f"### {title}" in text


def test_every_output_file_and_run_json_key_is_documented():
    doc = (ROOT / "docs" / "outputs.md").read_text()
    for name in ("run.json", "metrics.json", "trajectories.csv", "packets.csv", "loop_closures.csv",
                 "map.tif", "trajectories.png", "map.png", "map_error.png", "consistency_hist.png",
                 "estimates.csv", "replay.html",
                 *(f"{suffix}<pid>" for suffix in (PARTIAL_SUFFIX, REPLACED_SUFFIX, KEPT_SUFFIX))):
        assert f"`{name}" in doc or name in doc, name
    for key in ("status", "version", "scenario_name", "scenario_hash", "seed", "files", "scenario"):
        assert f"| `{key}` |" in doc, key


@pytest.mark.parametrize("metric", [
    "ate_m", "dr_ate_m", "consistency_error_m", "dr_consistency_error_m", "truepose_consistency_error_m",
    "map_error_m", "dr_map_error_m", "truepose_map_error_m", "map_coverage", "sim_time_s",
    "candidates", "inlier_rate", "gnc_rejected", "offered", "energy_j", "frames_delivered",
    "wall_time_s", "realtime_factor", "realtime_ratio", "resident_gb.mission_end",
])
def test_metrics_keys_are_documented(metric):
    assert f"`{metric}`" in (ROOT / "docs" / "outputs.md").read_text()


def _text_files() -> list[Path]:
    """Every text file a reader of the repository meets: README, docs, the package, the
    benchmarks, the committed results, the scenarios and the tests (not the test data,
    which holds third-party notices)."""
    files = [ROOT / "README.md"]
    for folder in ("docs", "cslam_sim", "benchmarks", "results", "scenarios", "tests"):
        for f in sorted((ROOT / folder).rglob("*")):
            if f.suffix in TEXT_SUFFIXES and f.is_file() and "data" not in f.relative_to(ROOT).parts[1:2]:
                files.append(f)
    return files


def test_no_references_a_reader_cannot_follow():
    """No pointer at a planning document, and no path of one machine (an absolute home,
    work or virtual-environment folder), in anything the repository holds."""
    bad = []
    for f in _text_files():
        rel = f.relative_to(ROOT).as_posix()
        if rel.startswith(OTHERS_FIX) or rel == "tests/test_docs_reference.py":
            continue
        for k, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
            if UNFOLLOWABLE.search(line) or MACHINE_PATH.search(line):
                bad.append(f"{rel}:{k}: {line.strip()[:80]}")
    assert not bad, "\n".join(bad)


def test_doc_links_point_at_existing_files():
    broken = []
    for f in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", f.read_text()):
            if target.startswith(("http://", "https://")):
                continue
            if not (f.parent / target).exists():
                broken.append(f"{f.name} -> {target}")
    assert not broken, broken


def _slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    s = heading.strip().lower().replace("`", "")
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def test_doc_anchors_exist():
    """Every ``docs/FILE.md#anchor`` named in the README, docs or code is a real heading."""
    anchors = {}
    for f in (ROOT / "docs").glob("*.md"):
        anchors[f.name] = {_slug(h) for h in re.findall(r"^#+ (.+)$", f.read_text(), flags=re.MULTILINE)}
    files = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "cslam_sim").rglob("*.py")]
    missing = []
    for f in files:
        for name, anchor in re.findall(r"(?:docs/|\()([a-z_]+\.md)#([\w\-]+)", f.read_text()):
            if name in anchors and anchor not in anchors[name]:
                missing.append(f"{f.relative_to(ROOT)}: {name}#{anchor}")
    assert not missing, missing


@pytest.mark.parametrize("line, caught", [
    ("see the issue's criterion", True), ("issue-3 targets", True), ("issue item 3", True),
    ("the issue target", True), ("Issue 12", True), ("CONTRACT.md §4", True),
    ("run /srv/ci/venv/bin/python x.py", True), ("cd /home/alice/cslam", True),
    ("python benchmarks/speed/run_cpu.py --before 1a2b3c4", False), ("--out /tmp/run", False),
    (". .venv/bin/activate", False), ("a tissue 3 cm thick", False),
])
def test_the_guard_pattern_catches_what_it_must(line: str, caught: bool) -> None:
    assert bool(UNFOLLOWABLE.search(line) or MACHINE_PATH.search(line)) is caught


def test_every_benchmark_is_listed_and_takes_help():
    """benchmarks/README.md lists every script by folder, and each script parses its
    arguments with argparse (so ``python benchmarks/<folder>/<script>.py --help`` works)."""
    import ast

    readme = (ROOT / "benchmarks" / "README.md").read_text()
    scripts = sorted((ROOT / "benchmarks").glob("*/*.py"))
    assert scripts
    for script in scripts:
        assert f"`{script.name}`" in readme.split(f"## {script.parent.name}/", 1)[-1].split("\n## ")[0], script
        tree = ast.parse(script.read_text())
        assert any(isinstance(n, ast.Attribute) and n.attr == "ArgumentParser" for n in ast.walk(tree)), script
        assert not any(isinstance(n, ast.Attribute) and n.attr in ("spec_from_file_location", "exec_module")
                       for n in ast.walk(tree)), f"{script} loads a file by path"
        assert "sys.path" not in script.read_text(), f"{script} edits sys.path"

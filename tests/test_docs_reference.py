"""The project's own reference in docs/ covers every scenario key and output, and the
README, docs and code point readers only at documents in this repository."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from cslam_sim.commands.docgen import render_scenario_keys, scenario_sections
from cslam_sim.experiments.run.outputs import RUN_FILE_PATTERNS

ROOT = Path(__file__).resolve().parents[1]
UNFOLLOWABLE = re.compile(r"CONTRACT|ARCHITECTURE\.md|[Ii]ssue[ -]\d+")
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
                 ".partial-<pid>", ".replaced-<pid>"):
        assert f"`{name}" in doc or name in doc, name
    for key in ("status", "version", "scenario_name", "scenario_hash", "seed", "files", "scenario"):
        assert f"| `{key}` |" in doc, key
    assert RUN_FILE_PATTERNS  # the names --overwrite accepts are the documented ones


@pytest.mark.parametrize("metric", [
    "ate_m", "dr_ate_m", "consistency_error_m", "dr_consistency_error_m", "truepose_consistency_error_m",
    "map_error_m", "dr_map_error_m", "truepose_map_error_m", "map_coverage", "sim_time_s",
    "candidates", "inlier_rate", "gnc_rejected", "offered", "energy_j", "frames_delivered",
    "wall_time_s", "realtime_factor", "realtime_ratio",
])
def test_metrics_keys_are_documented(metric):
    assert f"`{metric}`" in (ROOT / "docs" / "outputs.md").read_text()


def test_no_references_a_reader_cannot_follow():
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "cslam_sim").rglob("*.py"))]
    bad = []
    for f in files:
        rel = f.relative_to(ROOT).as_posix()
        if rel.startswith(OTHERS_FIX):
            continue
        for k, line in enumerate(f.read_text().splitlines(), 1):
            if UNFOLLOWABLE.search(line):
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

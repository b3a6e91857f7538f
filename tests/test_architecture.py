"""The package's floors hold: import-linter's contracts (pyproject.toml) are kept by the
code, the contracts are the floors docs/architecture.md shows, and the checker really
fails on an arrow that runs back up."""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

import pytest

pytest.importorskip("importlinter")
from importlinter.cli import lint_imports  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _contracts() -> list[dict]:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]["contracts"]


def test_the_code_keeps_every_contract() -> None:
    """No circle, no arrow running back up, no import between packages of one floor."""
    assert lint_imports(config_filename=str(ROOT / "pyproject.toml"), no_cache=True, no_logo=True) == 0


def test_the_documented_floors_are_the_contract() -> None:
    """docs/architecture.md's floor table lists, top floor first, exactly the layers of the
    package contract (a floor's packages in any order)."""
    doc = (ROOT / "docs" / "architecture.md").read_text()
    table = doc.split("<!-- floors:", 1)[1].split("\n\n", 1)[0]
    floors = [frozenset(re.findall(r"`(cslam_sim[\w.]*)`", row))
              for row in table.splitlines() if re.match(r"\| \d+ \|", row)]
    layers = next(c for c in _contracts() if "containers" not in c)["layers"]
    assert floors == [frozenset(p.strip() for p in layer.split("|")) for layer in layers]


def test_every_package_stands_on_a_floor() -> None:
    """A new top-level package or module must be given a floor (or the contract would not
    watch it)."""
    layers = next(c for c in _contracts() if "containers" not in c)["layers"]
    placed = {p.strip() for layer in layers for p in layer.split("|")}
    package = ROOT / "cslam_sim"
    top = {f"cslam_sim.{p.name}" for p in package.iterdir() if (p / "__init__.py").is_file()}
    top |= {f"cslam_sim.{p.stem}" for p in package.glob("*.py") if p.stem != "__init__"}
    assert top == placed


def test_an_arrow_running_back_up_breaks_the_contract(tmp_path: Path, monkeypatch) -> None:
    """The checker is not vacuous: a low floor importing a high one fails it."""
    pkg = tmp_path / "floors_probe"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "high.py").write_text("from floors_probe import low\n")
    (pkg / "low.py").write_text("")
    config = tmp_path / "contracts.toml"
    config.write_text('[tool.importlinter]\nroot_package = "floors_probe"\n\n'
                      '[[tool.importlinter.contracts]]\nname = "probe"\ntype = "layers"\n'
                      'layers = ["floors_probe.high", "floors_probe.low"]\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    assert lint_imports(config_filename=str(config), no_cache=True, no_logo=True) == 0
    (pkg / "low.py").write_text("from floors_probe import high\n")
    sys.modules.pop("floors_probe", None)
    assert lint_imports(config_filename=str(config), no_cache=True, no_logo=True) != 0

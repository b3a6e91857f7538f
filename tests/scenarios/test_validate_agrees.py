"""``validate`` and ``run`` judge every edge scenario alike: the same exit code and, for a
refusal, the same one line naming the field or file, before any mission runs
(``cslam_sim.testing.edge_cases``, the list ``benchmarks/faults/field_cases.py`` also reads)."""

from __future__ import annotations

import pytest

from cslam_sim.cli import main
from cslam_sim.experiments.run.outputs import is_complete_run
from cslam_sim.testing.edge_cases import EDGE_CASES, make_prior_store


@pytest.fixture(scope="module")
def prior_store(tmp_path_factory):
    return make_prior_store(tmp_path_factory.mktemp("prior") / "earlier.sqlite")


def _cli(capsys, *args) -> tuple[int, str]:
    code = main([str(a) for a in args])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("case", EDGE_CASES, ids=[c.name for c in EDGE_CASES])
def test_validate_and_run_agree(case, tmp_path, prior_store, capsys):
    scenario = case.build(tmp_path / "case", prior_store)
    v_code, v_err = _cli(capsys, "validate", scenario)
    out = tmp_path / "run"
    r_code, r_err = _cli(capsys, "run", scenario, "--out", out, "--quiet")
    assert (v_code, r_code) == (case.exit_code, case.exit_code), (v_err, r_err)
    assert "Traceback" not in v_err + r_err
    errors = [line for line in r_err.splitlines() if line.startswith("error:")]
    if case.exit_code == 0:
        assert errors == [] and is_complete_run(out)
    else:
        assert len(v_err.strip().splitlines()) == 1 and r_err.strip().splitlines() == [v_err.strip()]
        assert case.message in v_err
        assert not out.exists() and not list(tmp_path.glob("run.*"))  # refused before the mission

"""One mission run: ``run_scenario(scenario) -> RunResult`` (``mission``), scored against
the mission's truth (``scoring``, ``closures``), written to a run folder (``outputs``).

``from cslam_sim.experiments.run import run_scenario`` is the library's entry point; it is
resolved on first use, so importing a light module of this package (``identity``,
``outputs``) does not load the whole simulator."""

from __future__ import annotations

from typing import Any

__all__ = ["RunResult", "VehicleTrajectory", "run_scenario"]


def __getattr__(name: str) -> Any:
    if name == "run_scenario":
        from cslam_sim.experiments.run.mission import run_scenario

        return run_scenario
    if name in ("RunResult", "VehicleTrajectory"):
        from cslam_sim.experiments.run import result

        return getattr(result, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

"""Experiments: what is done with missions, one package per job (docs/architecture.md).

- ``run``: one mission run (``run_scenario(scenario) -> RunResult``), its truth-scored
  metrics, its run folder;
- ``sweep``: Monte Carlo sweeps of runs (plan, executors, journal and tables, report);
- ``codec_bench``: the compression benchmark of ``cslam-sim codecs`` (pool, table,
  aggregation, verdicts; its figures are in ``cslam_sim.plots.codecs``).
"""

"""The compression benchmark of ``cslam-sim codecs`` (docs/codecs_benchmark.md), by job:
``pool`` (the sweep of codec settings, evaluated over submaps in worker processes),
``table`` (``codecs.csv``), ``aggregate`` (means per setting) and ``verdicts`` (Table III,
the targets, ``summary.md``); its figures are :mod:`cslam_sim.plots.codecs`."""

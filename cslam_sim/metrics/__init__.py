"""Scoring against ground truth (docs/metrics.md, docs/outputs.md).

- ``consistency``: Roman & Singh (2005, §IV-C) surface-variance consistency error of a
  merged point cloud, with its per-bin map and histogram data.
- ``cbee``: Roman & Singh (2006) consistency-based error — the metric of the ID(O)
  paper's CSLAM tables.
- ``loop_closures``: inlier rate of the accepted loop closures at three thresholds.
- ``trajectory``: position RMSE without alignment per vehicle and its mean (ATE); the pooled mean
  position error.
- ``mapping``: the fused DEM, its mean absolute depth error, signed error map and
  coverage of the surveyed area.
- ``landmarks``: side-scan landmarks against the true objects (labels, precision, recall).
- ``compression``: codec scores (MSE, NMF, FPR, FMR, CR; ID(O) paper) — separate module.
"""

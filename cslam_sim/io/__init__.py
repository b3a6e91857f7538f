"""Output file formats of a run (described in docs/outputs.md).

- ``tum``: TUM trajectory files (``timestamp x y z qx qy qz qw``) for ``evo_ape``.
- ``tables``: ``trajectories.csv``, ``loop_closures.csv``, ``packets.csv`` column lists
  and deterministic CSV writers.
- ``raster``: GeoTIFF writer/reader for ``map.tif`` (north-up, NaN nodata).
- ``jsonsafe``: strict JSON (NaN → null, numpy → Python) for ``metrics.json``.
- ``netcdf``, ``pointcloud``: ``cslam-sim export``'s NetCDF-CF, ``.xyz`` and ``.ply`` (docs/store.md).
"""

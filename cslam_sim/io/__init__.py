"""File formats, read and written in one place (docs/outputs.md, docs/terrain.md). Nothing
here needs more of the package than ``core``, so the world's terrain reads its files
through it as the run folder writes them.

- ``raster``: GeoTIFF writer/reader for ``map.tif`` (north-up, float32).
- ``netcdf``, ``pointcloud``: NetCDF-CF, ``.xyz`` and ``.ply`` (``cslam-sim export``, docs/store.md).
- ``sources``, ``bag``, ``readers``: bathymetry files as they come (GeoTIFF, NetCDF / GMT,
  ESRI ASCII, XYZ, BAG), read for ``terrain: {kind: grid}``; ``read_any`` picks the reader.
- ``nodata``: the one no-data rule every raster format follows.
- ``tum``: TUM trajectory files (``timestamp x y z qx qy qz qw``) for ``evo_ape``.
- ``tables``: ``trajectories.csv``, ``loop_closures.csv``, ``packets.csv`` column lists
  and deterministic CSV writers.
- ``jsonsafe``: strict JSON (NaN → null, numpy → Python) for ``metrics.json``.
"""

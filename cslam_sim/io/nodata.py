"""The one no-data rule of every raster the package reads or writes.

In memory a cell without data is NaN. On disk:

- formats that hold floating-point values store NaN and say so: GeoTIFF with the
  ``GDAL_NODATA`` tag ``"nan"``, NetCDF with ``_FillValue = NaN``;
- formats that hold numbers only write ``TEXT_NODATA`` and declare it (ESRI ASCII's
  ``NODATA_value``);
- point lists (``.xyz``, ``.ply``) leave cells without data out.

Readers accept any marker a file declares (a GeoTIFF's ``GDAL_NODATA``, a NetCDF
``_FillValue`` or ``missing_value``, an ESRI ``NODATA_value``, a BAG's 1 000 000) and turn
it into NaN.
"""

from __future__ import annotations

TEXT_NODATA = -9999.0
"""No-data marker of text formats that cannot hold NaN (a depth of −9999 m lies above the
sea surface: never a sounding)."""

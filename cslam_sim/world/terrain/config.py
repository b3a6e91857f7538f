"""Parameter models of the terrain kinds (the scenario's ``terrain:`` section).

Each terrain kind registers with its model in ``TERRAINS`` (``synthetic.py``, ``mosaic.py``)
and ``TerrainConfig`` validates the section through that registry
(``cslam_sim.core.plugins.plugin_field``); a mix's ``components`` accept the synthetic
kinds (``SYNTHETIC_KINDS``) the same way. Synthetic kinds share
``SyntheticBase`` (extent, resolution, mean depth, an fBm background with ``relief_m`` and
``roughness``, ``seed``, ``origin``); ``grid`` loads real gridded bathymetry. Every kind
also takes the scene fields of ``SceneFields``: ``objects`` (boulders, boxes, cylinders
resting on the seabed), ``walls`` (vertical walls along polygons: tanks, basins, quays)
and ``seabed_backscatter`` (see docs/terrain.md, "Objects and walls"). The JSON Schema of
the scenario comes from these fields.

Directions (``direction_deg``, ``heading_deg``) are counter-clockwise from east (+x), like
yaw. Backscatter strengths are linear reflectivities in 0..1 (``10·log10`` gives dB).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, model_validator

from cslam_sim.core.plugins import plugin_field

from .base import TERRAINS
from .scene_config import ObjectConfig, SceneFields, WallConfig  # noqa: F401  (re-exported)

Origin = tuple[float, float] | None
_ORIGIN_DOC = (
    "Position [x_m, y_m] of the local frame's origin measured from the terrain's south-west "
    "corner (east, north metres). Default: the origin is the south-west corner itself."
)


class SyntheticBase(SceneFields):
    """Fields shared by every synthetic seabed."""

    model_config = ConfigDict(extra="forbid")

    kind: str = Field("", description="Terrain kind (set by each subclass).")
    extent_m: tuple[
        Annotated[float, Field(gt=0, le=200_000)], Annotated[float, Field(gt=0, le=200_000)]
    ] = Field(
        (3000.0, 3000.0), description="[width, height] of the terrain in metres (east, north)."
    )
    resolution_m: float = Field(
        2.0,
        gt=0,
        le=1000,
        description="Cell size of the ground-truth grid in metres (finer than the submap grid).",
    )
    mean_depth_m: float = Field(
        100.0, gt=0, le=11_000, description="Mean seabed depth in metres, positive down."
    )
    relief_m: float = Field(
        40.0,
        ge=0,
        le=5000,
        description="Peak-to-peak height range (max - min) of the random fBm background, metres "
        "(0 switches it off).",
    )
    roughness: float = Field(
        0.25,
        ge=0,
        lt=1,
        description="fBm roughness = 1 - Hurst exponent H (fractal dimension 2 + roughness): "
        "0 is smooth, higher is rougher. Spectrum P(k) ~ (k^2 + k0^2)^-(1 + H).",
    )
    corner_wavelength_m: float = Field(
        300.0,
        gt=0,
        description="Wavelength above which the fBm spectrum flattens (2*pi/k0), metres: "
        "the largest hills of the background.",
    )
    seed: int | None = Field(
        None,
        ge=0,
        description="If given, the terrain uses its own generator seeded with this value "
        "instead of the scenario's stream, so it is reproducible on its own.",
    )
    origin: Origin = Field(None, description=_ORIGIN_DOC)


class PlaneConfig(SyntheticBase):
    """A tilted plane (analytic; used by tests)."""

    kind: Literal["plane"] = Field("plane", description="Terrain kind.")
    relief_m: float = Field(
        0.0, ge=0, le=5000, description="fBm background range; 0 = exact plane."
    )
    slope_deg: float = Field(1.0, ge=0, lt=80, description="Slope of the plane, degrees.")
    direction_deg: float = Field(
        0.0,
        ge=-360,
        le=360,
        description="Down-slope direction (depth increases along it), deg CCW from east.",
    )


class SineConfig(SyntheticBase):
    """A single sine ripple (analytic; used by tests)."""

    kind: Literal["sine"] = Field("sine", description="Terrain kind.")
    relief_m: float = Field(0.0, ge=0, le=5000, description="fBm background range; 0 = exact sine.")
    wavelength_m: float = Field(200.0, gt=0, description="Ripple wavelength, metres.")
    amplitude_m: float = Field(
        5.0, ge=0, description="Ripple amplitude (half peak-to-peak), metres."
    )
    direction_deg: float = Field(
        0.0,
        ge=-360,
        le=360,
        description="Direction of the wave vector (normal to the crests), deg CCW from east.",
    )
    phase_deg: float = Field(
        0.0, ge=-360, le=360, description="Phase at the terrain centre, degrees."
    )


class FractalConfig(SyntheticBase):
    """Spectral fractional Brownian motion (fBm) seabed."""

    kind: Literal["fractal"] = Field("fractal", description="Terrain kind.")
    relief_m: float = Field(
        60.0, ge=0, le=5000, description="Peak-to-peak height range of the fBm, metres."
    )


class RipplesConfig(SyntheticBase):
    """Sand waves: asymmetric, slightly sinuous ripples over an fBm background."""

    kind: Literal["ripples"] = Field("ripples", description="Terrain kind.")
    relief_m: float = Field(
        30.0, ge=0, le=5000, description="Peak-to-peak range of the fBm background, metres."
    )
    wavelength_m: float = Field(60.0, gt=0, description="Mean sand-wave wavelength, metres.")
    direction_deg: float = Field(
        30.0,
        ge=-360,
        le=360,
        description="Direction of the wave vector (normal to the crests), deg CCW from east.",
    )
    amplitude_m: float = Field(2.5, ge=0, description="Sand-wave amplitude (half height), metres.")
    asymmetry: float = Field(
        0.4, ge=0, lt=1, description="Profile skew: 0 = sine, towards 1 = steep lee faces."
    )
    sinuosity: float = Field(
        0.15,
        ge=0,
        le=2,
        description="Crest-line wander as a fraction of a wavelength (slowly varying phase).",
    )
    amplitude_variation: float = Field(
        0.3, ge=0, lt=1, description="Relative slow modulation of the amplitude (0 = uniform)."
    )


class ReefConfig(SyntheticBase):
    """Rough reef patches (mounds with fine-scale roughness) over a smooth base."""

    kind: Literal["reef"] = Field("reef", description="Terrain kind.")
    roughness: float = Field(
        0.1, ge=0, lt=1, description="Roughness of the smooth base fBm (1 - Hurst exponent)."
    )
    patch_count: int = Field(40, ge=0, le=10_000, description="Number of reef patches.")
    patch_radius_m: float = Field(
        120.0, gt=0, description="Median patch radius, metres (log-normal, sigma 0.35)."
    )
    patch_height_m: float = Field(
        8.0, ge=0, description="Height of a patch mound above the base, metres."
    )
    patch_roughness_m: float = Field(
        5.0, ge=0, description="Peak-to-peak range of the fine rough texture inside patches."
    )


class SeamountConfig(SyntheticBase):
    """A Gaussian seamount over an fBm background."""

    kind: Literal["seamount"] = Field("seamount", description="Terrain kind.")
    mean_depth_m: float = Field(
        200.0, gt=0, le=11_000, description="Depth of the surrounding plain, metres."
    )
    height_m: float = Field(120.0, ge=0, description="Height of the summit above the plain.")
    radius_m: float = Field(
        800.0, gt=0, description="Radius at which the mount falls to 13.5 % (2 sigma), metres."
    )
    center_m: tuple[float, float] | None = Field(
        None, description="Summit [x, y] from the south-west corner, metres (default: centre)."
    )

    @model_validator(mode="after")
    def _submerged(self) -> SeamountConfig:
        if self.height_m >= self.mean_depth_m:
            raise ValueError("height_m must be smaller than mean_depth_m (summit above the sea)")
        return self


class CanyonConfig(SyntheticBase):
    """A meandering submarine canyon with steep walls cut into an fBm background."""

    kind: Literal["canyon"] = Field("canyon", description="Terrain kind.")
    width_m: float = Field(400.0, gt=0, description="Canyon width at half depth, metres.")
    depth_m: float = Field(80.0, ge=0, description="Incision depth below the surroundings.")
    direction_deg: float = Field(
        60.0, ge=-360, le=360, description="Down-canyon axis direction, deg CCW from east."
    )
    meander_amplitude_m: float = Field(
        250.0, ge=0, description="Lateral amplitude of the axis meanders, metres."
    )
    meander_wavelength_m: float = Field(
        1500.0, gt=0, description="Along-axis wavelength of the meanders, metres."
    )
    axis_gradient: float = Field(
        0.02, ge=0, le=0.5, description="Down-canyon floor gradient (m per m along the axis)."
    )
    wall_sharpness: float = Field(
        4.0,
        ge=1,
        le=20,
        description="Exponent of the super-Gaussian cross profile: 2 = V/U, higher = flat floor "
        "and steeper walls.",
    )


SYNTHETIC_KINDS: tuple[str, ...] = ("plane", "sine", "fractal", "ripples", "reef", "seamount", "canyon")
"""The kinds a mix may hold as components."""

SyntheticConfig = plugin_field(TERRAINS, kinds=SYNTHETIC_KINDS)
"""One ``components[]`` entry of a mix: a synthetic kind with its parameters."""

_MIX_SHARED = ("extent_m", "resolution_m", "mean_depth_m", "origin", "objects", "walls",
               "seabed_backscatter", "backscatter_patches")


class MixConfig(SyntheticBase):
    """A sum of synthetic components on one lattice (e.g. fractal + canyon + ripples)."""

    kind: Literal["mix"] = Field("mix", description="Terrain kind.")
    relief_m: float = Field(0.0, ge=0, le=5000, description="Extra fBm background range.")
    components: list[SyntheticConfig] = Field(  # type: ignore[valid-type]
        ...,
        min_length=1,
        description="Synthetic components; their height anomalies (depth minus their own mean "
        "depth) are summed on the mix's lattice. Components must not set extent_m, "
        "resolution_m, mean_depth_m, origin, objects, walls, seabed_backscatter or "
        "backscatter_patches (the mix's apply).",
    )

    @model_validator(mode="after")
    def _no_shared_overrides(self) -> MixConfig:
        for n, comp in enumerate(self.components):
            clash = sorted(set(_MIX_SHARED) & comp.model_fields_set)
            if clash:
                raise ValueError(f"components.{n} sets {', '.join(clash)}; set them on the mix")
        return self


class GridConfig(SceneFields):
    """Real gridded bathymetry from files, mosaicked by georeferencing."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["grid"] = Field("grid", description="Terrain kind.")
    path: str | list[str] = Field(
        ...,
        description="A file, a list of files or a glob (GeoTIFF .tif/.tiff, NetCDF/GMT "
        ".nc/.grd, ESRI ASCII .asc, XYZ text .xyz/.txt/.csv, single-resolution BAG .bag "
        "with the 'bag' extra). 'builtin:monterey' = the "
        "bundled Monterey Canyon tiles. Relative paths are resolved against base_dir/CWD.",
    )
    values: Literal["auto", "elevation", "depth"] = Field(
        "auto",
        description="What the file stores: 'elevation' (up, negative below sea), 'depth' "
        "(positive down) or 'auto' (elevation if most values are negative).",
    )
    resolution_m: float | None = Field(
        None,
        gt=0,
        le=100_000,
        description="Cell size of the resampled ground grid, metres. Default: the finest ground "
        "cell size of the sources rounded down to a 1-1.2-1.5-2-2.5-3-4-5-6-8 series value.",
    )
    crs: Literal["auto", "local", "EPSG:3857", "EPSG:4326"] = Field(
        "auto",
        description="Coordinate system of the files: 'auto' reads it from the file (GeoTIFF "
        "geokeys, NetCDF lon/lat names/units; ESRI ASCII and XYZ default to 'local' metres).",
    )
    nodata: float | None = Field(
        None, description="Extra no-data value mapped to NaN (besides the files' own markers)."
    )
    land: Literal["nan", "keep"] = Field(
        "nan", description="Cells at or above the sea surface (depth <= 0): 'nan' drops them."
    )
    origin: Origin = Field(None, description=_ORIGIN_DOC)


TerrainConfig = plugin_field(TERRAINS)
"""The ``terrain:`` section: ``kind`` plus that terrain kind's parameters."""

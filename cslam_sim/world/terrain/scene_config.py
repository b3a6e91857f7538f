"""Parameter models of what stands on the seabed: ``terrain.objects[]`` and ``terrain.walls[]``.

Every terrain kind takes these fields (``SceneFields``, a base of the kind models). The
geometry they describe is built by ``cslam_sim.world.objects`` and documented in
docs/terrain.md ("Objects and walls").

- Objects rest on the seabed: their base is the (object-free) seabed depth at their
  ``position_m``; ``height_m`` is measured up from there. ``heading_deg`` turns the
  object's length axis counter-clockwise from east, like yaw.
  ``box``: an oriented ``length_m`` x ``width_m`` footprint with a flat top;
  ``boulder``: a half-ellipsoid cap over a ``length_m`` x ``width_m`` elliptic footprint;
  ``cylinder``: ``axis: standing`` = a disc of ``radius_m`` with a flat top (a pillar, a
  pile), ``axis: lying`` = a circular cylinder of ``radius_m`` lying along the heading,
  ``length_m`` long, its top ``height_m`` above the base (default ``2·radius_m``: resting
  on the seabed; less: partly buried, like a pipeline).
- Walls are vertical, ``thickness_m`` thick, along the segments of a polygon
  (``vertices_m``, closed unless ``closed: false``). Their top is at ``top_depth_m``
  (absolute depth; default 0 = reaching the surface, a tank or harbour wall) or
  ``height_m`` above the seabed at each segment's midpoint.
- ``backscatter`` is a linear reflectivity in 0..1 (the factor of a Lambert law:
  ``10·log10`` of it is the backscatter strength in dB); ``seabed_backscatter`` is the
  seabed's, and ``backscatter_patches`` lays sediment patches of other reflectivity on it
  (a per-cell layer, ``Terrain.layers["backscatter"]``).
- A ``random_field`` entry of ``objects`` stands for ``count`` boxes and boulders drawn
  from a seeded stream (``cslam_sim.world.object_fields``): uniform over a region, at
  least ``min_separation_m`` apart, sizes, heights and headings uniform in their ranges,
  backscatter log-uniform in its range.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (BaseModel, ConfigDict, Field, SerializerFunctionWrapHandler,
                      model_serializer, model_validator)

SEABED_BACKSCATTER = 0.3
"""Default seabed reflectivity."""
_BACKSCATTER_DOC = (
    "Linear reflectivity 0..1 (Lambert-law factor; 10*log10 of it is the strength in dB)."
)


class _ObjectBase(BaseModel):
    model_config = ConfigDict(extra="forbid")

    position_m: tuple[float, float] = Field(
        description="Centre of the footprint [x, y], local ENU metres (the plans' frame)."
    )
    heading_deg: float = Field(
        0.0, ge=-360, le=360, description="Direction of the length axis, deg CCW from east."
    )
    backscatter: float = Field(0.8, ge=0, le=1, description=_BACKSCATTER_DOC)


class BoxConfig(_ObjectBase):
    """A box: oriented rectangular footprint, vertical sides, flat top."""

    kind: Literal["box"] = Field("box", description="Object kind.")
    length_m: float = Field(gt=0, le=10_000, description="Footprint length along the heading (m).")
    width_m: float = Field(gt=0, le=10_000, description="Footprint width across the heading (m).")
    height_m: float = Field(gt=0, le=5000, description="Height of the flat top above the base (m).")


class BoulderConfig(_ObjectBase):
    """A boulder: half-ellipsoid cap over an elliptic footprint."""

    kind: Literal["boulder"] = Field("boulder", description="Object kind.")
    length_m: float = Field(gt=0, le=10_000, description="Footprint diameter along the heading (m).")
    width_m: float | None = Field(
        None, gt=0, le=10_000, description="Footprint diameter across the heading (m); "
        "default: length_m (a round boulder)."
    )
    height_m: float = Field(gt=0, le=5000, description="Height of the summit above the base (m).")

    @model_validator(mode="after")
    def _round_by_default(self) -> BoulderConfig:
        if self.width_m is None:
            self.width_m = self.length_m
        return self


class CylinderConfig(_ObjectBase):
    """A cylinder, standing (disc footprint, flat top) or lying along the heading."""

    kind: Literal["cylinder"] = Field("cylinder", description="Object kind.")
    radius_m: float = Field(gt=0, le=5000, description="Cylinder radius (m).")
    axis: Literal["standing", "lying"] = Field(
        "standing", description="'standing': vertical axis (pillar, pile); 'lying': horizontal "
        "axis along the heading (pipe, mine, wreck section)."
    )
    length_m: float | None = Field(
        None, gt=0, le=10_000, description="Length of a lying cylinder (m); required for lying, "
        "not allowed for standing."
    )
    height_m: float | None = Field(
        None, gt=0, le=5000, description="Height of the top above the base (m). Required for "
        "standing; for lying at most 2*radius_m (default 2*radius_m: resting on the seabed; "
        "less: partly buried)."
    )

    @model_validator(mode="after")
    def _axis_fields(self) -> CylinderConfig:
        if self.axis == "standing":
            if self.height_m is None:
                raise ValueError("a standing cylinder needs height_m")
            if self.length_m is not None:
                raise ValueError("length_m is for lying cylinders; a standing one has height_m")
        else:
            if self.length_m is None:
                raise ValueError("a lying cylinder needs length_m")
            if self.height_m is None:
                self.height_m = 2.0 * self.radius_m
            elif self.height_m > 2.0 * self.radius_m * (1 + 1e-12):
                raise ValueError("height_m of a lying cylinder is at most 2 * radius_m")
        return self


Range = tuple[float, float]


def _check_range(name: str, value: Range | None, low: float, high: float) -> None:
    """``value`` is ``[min, max]`` with ``low <= min <= max <= high``."""
    if value is None:
        return
    lo, hi = value
    if not (low <= lo <= hi <= high):
        raise ValueError(f"{name} must be [min, max] with {low:g} <= min <= max <= {high:g}")


class RandomFieldConfig(BaseModel):
    """A seeded field of boxes and boulders (side-scan targets, clutter): each scenario
    seed draws a new layout unless ``seed`` fixes it."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["random_field"] = Field("random_field", description="Object kind.")
    count: int = Field(ge=1, le=100_000, description="Number of objects drawn.")
    shapes: list[Literal["box", "boulder"]] = Field(
        default_factory=lambda: ["box", "boulder"], min_length=1,
        description="Shapes drawn from, uniformly (box, boulder).")
    region_m: tuple[float, float, float, float] | None = Field(
        None, description="[x_min, x_max, y_min, y_max] where the centres fall, local ENU "
        "metres; default: the terrain's extent less margin_m on every side.")
    margin_m: float = Field(20.0, ge=0, description="Border kept free when region_m is not "
                            "given (m).")
    length_m: Range = Field((1.0, 5.0), description="[min, max] footprint length (m).")
    width_m: Range | None = Field(
        None, description="[min, max] footprint width (m); default: the length range "
        "(drawn independently of the length).")
    height_m: Range = Field((0.3, 2.0), description="[min, max] height above the base (m).")
    backscatter: Range = Field(
        (0.003, 0.03), description="[min, max] linear reflectivity, drawn log-uniformly "
        "(uniform in dB).")
    min_separation_m: float = Field(
        20.0, ge=0, description="Least distance between centres (m), to the other objects "
        "of this entry and to every object listed before it.")
    seed: int | None = Field(
        None, ge=0, description="Fixes the layout with its own generator; default: a "
        "child of the scenario's terrain stream (a new layout per scenario seed).")

    @model_validator(mode="after")
    def _ranges(self) -> RandomFieldConfig:
        _check_range("length_m", self.length_m, 1e-3, 10_000)
        _check_range("width_m", self.width_m, 1e-3, 10_000)
        _check_range("height_m", self.height_m, 1e-3, 5000)
        _check_range("backscatter", self.backscatter, 1e-9, 1)
        if self.region_m is not None:
            x0, x1, y0, y1 = self.region_m
            if not (x0 < x1 and y0 < y1):
                raise ValueError("region_m must be [x_min, x_max, y_min, y_max] with min < max")
        return self


class BackscatterPatchesConfig(BaseModel):
    """Sediment patches: discs of another seabed reflectivity (a per-cell layer)."""

    model_config = ConfigDict(extra="forbid")

    count: int = Field(10, ge=0, le=100_000, description="Number of patches.")
    radius_m: Range = Field((10.0, 40.0), description="[min, max] patch radius (m), uniform.")
    backscatter: Range = Field(
        (0.003, 0.01), description="[min, max] reflectivity inside a patch, log-uniform.")
    edge_m: float = Field(2.0, ge=0, description="Width of the soft edge over which the "
                          "reflectivity blends (in dB) into the seabed's (m).")
    seed: int | None = Field(
        None, ge=0, description="Fixes the patches with their own generator; default: a "
        "child of the scenario's terrain stream.")

    @model_validator(mode="after")
    def _ranges(self) -> BackscatterPatchesConfig:
        _check_range("radius_m", self.radius_m, 1e-3, 1e6)
        _check_range("backscatter", self.backscatter, 1e-9, 1)
        return self


ObjectConfig = Annotated[BoxConfig | BoulderConfig | CylinderConfig | RandomFieldConfig,
                         Field(discriminator="kind")]
"""One entry of ``terrain.objects``: ``box``, ``boulder``, ``cylinder`` or a
``random_field`` of boxes and boulders."""


class WallConfig(BaseModel):
    """A vertical wall along a polygon (one entry of ``terrain.walls``)."""

    model_config = ConfigDict(extra="forbid")

    vertices_m: list[tuple[float, float]] = Field(
        min_length=2, description="Corner points [[x, y], ...] of the wall line, local ENU metres."
    )
    closed: bool = Field(
        True, description="Join the last vertex back to the first (a tank or basin); false = "
        "an open line (a quay, a breakwater)."
    )
    top_depth_m: float | None = Field(
        None, ge=0, le=11_000, description="Depth of the wall top (m, positive down); default "
        "0 (the wall reaches the surface) unless height_m is given."
    )
    height_m: float | None = Field(
        None, gt=0, le=5000, description="Height of the wall top above the seabed at each "
        "segment's midpoint (m); exclusive with top_depth_m."
    )
    thickness_m: float = Field(0.3, gt=0, le=1000, description="Wall thickness (m).")
    backscatter: float = Field(0.9, ge=0, le=1, description=_BACKSCATTER_DOC)

    @model_validator(mode="after")
    def _shape(self) -> WallConfig:
        if self.top_depth_m is not None and self.height_m is not None:
            raise ValueError("give top_depth_m or height_m, not both")
        if self.top_depth_m is None and self.height_m is None:
            self.top_depth_m = 0.0
        if self.closed and len(self.vertices_m) < 3:
            raise ValueError("a closed wall needs at least 3 vertices (or closed: false)")
        ring = list(self.vertices_m) + ([self.vertices_m[0]] if self.closed else [])
        for k in range(len(ring) - 1):
            if ring[k] == ring[k + 1]:
                raise ValueError(f"vertices_m: segment {k} has zero length (repeated vertex)")
        return self


class SceneFields(BaseModel):
    """Scene fields every terrain kind has: what stands on the seabed, and its reflectivity."""

    model_config = ConfigDict(extra="forbid")

    objects: list[ObjectConfig] = Field(
        default_factory=list, description="Objects resting on the seabed (box, boulder, "
        "cylinder); they change the depth every sensor sees and the true depth maps are "
        "scored against."
    )
    walls: list[WallConfig] = Field(
        default_factory=list, description="Vertical walls along polygons (tanks, basins, "
        "harbours)."
    )
    seabed_backscatter: float = Field(
        SEABED_BACKSCATTER, ge=0, le=1, description="Seabed reflectivity 0..1 (Lambert-law "
        "factor) for imaging sonars."
    )
    backscatter_patches: BackscatterPatchesConfig | None = Field(
        None, description="Sediment patches of another reflectivity on the seabed (a "
        "per-cell backscatter layer); default none: seabed_backscatter everywhere."
    )

    @model_serializer(mode="wrap")
    def _omit_empty_scene(self, handler: SerializerFunctionWrapHandler) -> Any:
        """Leave the scene fields out of a dump while they are empty / default, so a
        scenario without objects dumps (and hashes, for run ids) as it always did."""
        data = handler(self)
        if isinstance(data, dict):
            for key in ("objects", "walls"):
                if key in data and not data[key]:
                    del data[key]
            if data.get("seabed_backscatter", None) == SEABED_BACKSCATTER:
                del data["seabed_backscatter"]
            if "backscatter_patches" in data and data["backscatter_patches"] is None:
                del data["backscatter_patches"]
        return data

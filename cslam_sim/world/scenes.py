"""Named terrain sections used by benchmarks, tests and examples (plain ``terrain:``
mappings, validated by ``build_terrain`` like any scenario's).

``sidescan_targets``: the side-scan targets scene — a gently sloping sandy bed (0.5 deg,
sand ripples of 3 m wavelength and under 0.1 m crest to trough, seabed backscatter 0.001)
with 30 targets (boxes and boulders, 1–5 m footprint, 0.3–2 m high, backscatter
0.003–0.03, at least 20 m apart) and 30 clutter boulders (0.2–0.6 m long, at most 0.2 m
high, same backscatter), drawn per scenario seed (docs/terrain.md, docs/sidescan.md).
"""

from __future__ import annotations

from typing import Any


def sidescan_targets(extent_m: tuple[float, float] = (600.0, 600.0),
                     region_m: tuple[float, float, float, float] | None = None,
                     resolution_m: float = 0.5, mean_depth_m: float = 30.0,
                     targets: int = 30, clutter: int = 30) -> dict[str, Any]:
    """The side-scan targets terrain section; ``region_m`` ``[x_min, x_max, y_min,
    y_max]`` confines the objects (default: the extent less 20 m)."""
    where: dict[str, Any] = {} if region_m is None else {"region_m": list(region_m)}
    return {
        "kind": "mix", "extent_m": list(extent_m), "resolution_m": resolution_m,
        "mean_depth_m": mean_depth_m, "seabed_backscatter": 0.001,
        "components": [{"kind": "plane", "slope_deg": 0.5, "direction_deg": 20.0},
                       {"kind": "ripples", "relief_m": 0.0, "wavelength_m": 3.0,
                        "amplitude_m": 0.03, "direction_deg": 10.0}],
        "objects": [{"kind": "random_field", "count": targets, **where},
                    {"kind": "random_field", "count": clutter, "length_m": [0.2, 0.6],
                     "height_m": [0.05, 0.2], "min_separation_m": 5.0, **where}],
    }

"""Ground-truth seabeds: synthetic generators and real gridded bathymetry.

``build_terrain(cfg, rng) -> Terrain`` builds the scenario's ``terrain:`` section
(``TerrainConfig``, validated through ``TERRAINS``, the registry of kinds and their
parameter models).
Importing this package registers every kind.
"""

from . import synthetic, mosaic  # noqa: F401  # isort: skip  (registers the kinds; synthetic ones first)
from .base import TERRAINS, Terrain, build_terrain, parse_terrain_config
from .config import GridConfig, MixConfig, SyntheticBase, TerrainConfig
from .mosaic import resolve_paths

__all__ = [
    "TERRAINS",
    "GridConfig",
    "MixConfig",
    "SyntheticBase",
    "Terrain",
    "TerrainConfig",
    "build_terrain",
    "parse_terrain_config",
    "resolve_paths",
]

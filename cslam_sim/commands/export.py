"""``cslam-sim export STORE --out FILE``: the map a submap store holds, as a file.

Fuses the store's bathymetry grids at their stored anchor estimates
(``cslam_sim.mapping.store.store_dem``) and writes the DEM by the output's extension:
``.tif`` (GeoTIFF, georeferenced by the store's ``crs`` metadata or in the local frame),
``.nc`` (NetCDF-CF), ``.xyz`` (``x y depth`` text) or ``.ply`` (mesh, z up).
``--layer slope`` adds the seabed slope in degrees (band 2 / variable ``slope`` / a
fourth column / vertex property ``slope_deg``). docs/store.md describes the formats.
A missing, foreign, damaged or newer store, or an unknown extension, exits 2 naming it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cslam_sim.errors import ConfigError

FORMATS = (".tif", ".nc", ".xyz", ".ply")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export", help="write the map a submap store holds (.tif, .nc, .xyz, .ply)",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("store", help="submap store (map.sqlite, or a run directory holding one)")
    p.add_argument("--out", required=True, help="output file: .tif, .tiff, .nc, .xyz or .ply")
    p.add_argument("--layer", choices=("depth", "slope"), default="depth",
                   help="depth only (default), or depth plus slope in degrees")
    p.add_argument("--mission", default=None, help="only this mission's submaps")
    p.add_argument("--resolution", type=float, default=None, metavar="M",
                   help="cell size in metres (default: the finest stored resolution)")
    p.set_defaults(func=run)


def output_format(out: Path) -> str:
    suffix = out.suffix.lower()
    suffix = ".tif" if suffix == ".tiff" else suffix
    if suffix not in FORMATS:
        raise ConfigError(str(out), f"unknown output format {out.suffix or '(none)'!r}: "
                          f"use {', '.join(FORMATS)}")
    return suffix


def export_store(store_path: str | Path, out: str | Path, *, layer: str = "depth",
                 mission: str | None = None, resolution_m: float | None = None) -> tuple[Path, int]:
    """Fuse a store's grid products and write them to ``out`` (format by extension);
    returns the path and how many rows of other products (no depth grid) were skipped.
    ``ConfigError`` for bad input, naming the file or option."""
    from cslam_sim.io.netcdf import write_netcdf
    from cslam_sim.io.pointcloud import write_ply, write_xyz
    from cslam_sim.io.raster import write_geotiff
    from cslam_sim.mapping.store import open_store, slope_deg
    from cslam_sim.mapping.store.dem import fuse_grids, store_crs

    out = Path(out)
    fmt = output_format(out)
    store_path = Path(store_path)
    if store_path.is_dir() and (store_path / "map.sqlite").is_file():
        store_path = store_path / "map.sqlite"  # a run directory
    if resolution_m is not None and not resolution_m > 0:
        raise ConfigError("--resolution", f"must be > 0, got {resolution_m}")
    with open_store(store_path, "r") as store:
        if mission is not None and mission not in store.missions():
            raise ConfigError("--mission", f"{mission!r} is not in {store_path} "
                              f"(missions: {', '.join(store.missions()) or 'none'})")
        try:
            dem, skipped = fuse_grids(store, mission, resolution_m)
        except ValueError as exc:
            raise ConfigError(str(store_path), f"nothing to export ({exc})") from None
        crs = store_crs(store)
    layers = {"slope": slope_deg(dem).z} if layer == "slope" else {}
    try:
        if fmt == ".tif":
            write_geotiff(out, dem, crs, extra_bands=tuple(layers.values()))
        elif fmt == ".nc":
            write_netcdf(out, dem, layers)
        elif fmt == ".xyz":
            write_xyz(out, dem, layers)
        else:
            write_ply(out, dem, layers)
    except OSError as exc:
        raise ConfigError(str(out), f"cannot write ({exc.strerror or exc})") from None
    return out, skipped


def run(args: argparse.Namespace) -> int:
    out, skipped = export_store(args.store, args.out, layer=args.layer, mission=args.mission,
                                resolution_m=args.resolution)
    note = f" ({skipped} rows of other products skipped: no depth grid)" if skipped else ""
    print(f"wrote {out}{note}")
    return 0

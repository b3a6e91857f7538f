"""``cslam-sim train-pca``: train the PCA codec's eigen-surface basis on the Shape BoW
training terrains (ripples, reef) and write it as package data (or ``--out``)."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

# Registering this command imports nothing numerical (every ``cslam-sim`` call builds the
# whole parser): the trainer and its defaults are imported when the command runs.


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "train-pca", help="train the PCA codec basis (eigen-surfaces) on ripples and reef terrains",
        description=__doc__)
    p.add_argument("--out", type=Path, default=None,
                   help="output .npz (default: the shipped asset, cslam_sim/data/pca_basis.npz)")
    p.add_argument("--components", type=int, default=None,
                   help="number of eigen-surfaces kept (>= 3; default: the shipped basis's)")
    p.add_argument("--block", type=int, default=None,
                   help="block size J in cells (default: the shipped basis's)")
    p.add_argument("--terrain-seeds", type=int, nargs="+", default=None,
                   help="seeds of the training terrains (default: the shipped basis's)")
    p.add_argument("--extent-m", type=float, default=3000.0, help="training terrain side, metres")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from cslam_sim.codecs.pca import BASIS_PATH
    from cslam_sim.codecs.train_pca import (
        DEFAULT_BLOCK,
        DEFAULT_COMPONENTS,
        DEFAULT_TERRAIN_SEEDS,
        build_basis,
        save_basis,
    )

    args.out = BASIS_PATH if args.out is None else args.out
    args.components = DEFAULT_COMPONENTS if args.components is None else args.components
    args.block = DEFAULT_BLOCK if args.block is None else args.block
    args.terrain_seeds = list(DEFAULT_TERRAIN_SEEDS) if args.terrain_seeds is None else args.terrain_seeds
    if args.components < 3 or args.components > args.block ** 2 - 1:
        print(f"--components: must be 3..{args.block ** 2 - 1}", file=sys.stderr)
        return 2
    if args.block < 3 or args.extent_m <= args.block * 5.0:
        print("--block/--extent-m: the terrain must hold at least one block", file=sys.stderr)
        return 2
    start = time.perf_counter()
    basis, meta = build_basis(args.block, args.components, args.terrain_seeds, args.extent_m,
                              progress=lambda s: print(f"  {s}", file=sys.stderr))
    save_basis(basis, meta, args.out)
    var = meta["variance_m2"]
    print(f"wrote {args.out}: {basis.components.shape[0]} eigen-surfaces of {args.block}x{args.block} "
          f"from {meta['n_blocks']} blocks, variance {', '.join(f'{v:.3g}' for v in var)} m^2 "
          f"(tag {basis.tag:04x}, {time.perf_counter() - start:.1f} s)")
    return 0

"""ID(O) vs the PCA baselines at equal numbers of third elements (Table III style
targets): MSE ratio of ID(O) to PCA (paper protocol), PCA-smooth and PCA-plus1 (byte
matched), and packet sizes, on mission submaps (``cslam_sim.testing.mission_grids``).

    python benchmarks/papers/codec_ido_vs_pca.py [--duration-s 1500]

Writes ``results/ido/vs_pca.md``. The full comparison (FPR/FMR/NMF too) is ``cslam-sim
codecs``; this is a quick check of the codec alone.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec
from cslam_sim.testing.mission_grids import mission_grids

THIRDS: tuple[int | str, ...] = (0, 10, 20, 30, "all")


def mse_and_bytes(codec, grids, ctx) -> tuple[float, float]:
    mses, sizes = [], []
    for g in grids:
        data = codec.encode(g, ctx)
        out = codec.decode(data, ctx)
        m = np.isfinite(g.z)
        mses.append(float(np.mean((out.z[m].astype(float) - g.z[m]) ** 2)))
        sizes.append(len(data))
    return float(np.mean(mses)), float(np.mean(sizes))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration-s", dest="duration_s", type=float, default=1500.0)
    ap.add_argument("--out", type=Path, default=Path("results/ido"))
    args = ap.parse_args(argv)
    ctx = CodecContext()
    lines = ["# ID(O) vs PCA at equal third elements (mean MSE over covered cells, m²; mean bytes)", "",
             (f"Produced by `python {' '.join(sys.argv)}`; shipped Shape BoW and PCA "
             f"basis (both trained on ripples + reef); default scenario, {args.duration_s:g} s of "
             "mission over each seabed."), ""]
    for terrain in ("fractal", "canyon"):
        grids = mission_grids(terrain, args.duration_s)
        lines += [f"## {terrain} ({len(grids)} submaps)", "",
                  "| third | ID(O) MSE | PCA MSE | ratio | PCA-smooth | ratio | PCA-plus1 | ratio | ID(O) B | PCA B | plus1 B |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for third in THIRDS:
            ido = mse_and_bytes(build_codec({"kind": "ido", "orientations": third}), grids, ctx)
            pca = mse_and_bytes(build_codec({"kind": "pca", "third": third}), grids, ctx)
            smooth = mse_and_bytes(build_codec({"kind": "pca", "third": third, "variant": "smooth"}), grids, ctx)
            plus1 = mse_and_bytes(build_codec({"kind": "pca", "third": third, "variant": "plus1"}), grids, ctx)
            lines.append(f"| {third} | {ido[0]:.3f} | {pca[0]:.3f} | {ido[0] / pca[0]:.2f} | {smooth[0]:.3f} | "
                         f"{ido[0] / smooth[0]:.2f} | {plus1[0]:.3f} | {ido[0] / plus1[0]:.2f} | "
                         f"{ido[1]:.0f} | {pca[1]:.0f} | {plus1[1]:.0f} |")
            print(terrain, lines[-1], flush=True)
        lines.append("")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "vs_pca.md").write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

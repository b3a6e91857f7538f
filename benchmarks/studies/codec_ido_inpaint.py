"""DCT-PLS gap-filling speed and accuracy (``mapping.inpaint.inpaint_dctpls``) on a
~100×100 smooth field with 30 % random holes plus a 15×20 gap, for fixed s and GCV.

    python benchmarks/studies/codec_ido_inpaint.py

Writes ``results/ido/inpaint.md``. Times are medians of 30 runs (wall and CPU).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from cslam_sim.mapping.inpaint import inpaint_dctpls


def field(n: int) -> np.ndarray:
    yy, xx = np.mgrid[0:n, 0:n] / n
    return 50.0 + 5.0 * np.sin(3 * xx) * np.cos(2 * yy) + 3.0 * xx**2


def main() -> int:
    argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    rng = np.random.default_rng(0)
    lines = ["# DCT-PLS gap filling: speed and accuracy", "",
             f"Produced by `python {' '.join(sys.argv)}` ({os.cpu_count()} cores, "
             f"load average {os.getloadavg()[0]:.1f}: shared machine). Field: 5 m-amplitude smooth "
             "surface, 30 % random holes + a 15×20 gap.", "",
             "| size | s | n_iter | wall ms | CPU ms | max hole error m | max known change m |",
             "|---|---|---|---|---|---|---|"]
    for n in (60, 100, 103):
        f = field(n)
        z = f.copy()
        z[rng.random(f.shape) < 0.3] = np.nan
        z[n // 3:n // 3 + 15, n // 4:n // 4 + 20] = np.nan
        holes = ~np.isfinite(z)
        for s, it in ((0.01, 30), (0.01, 60), (0.01, 100), (None, 60)):
            walls, cpus = [], []
            for _ in range(30 if s is not None else 5):
                t0, c0 = time.perf_counter(), time.process_time()
                out = inpaint_dctpls(z, s=s, n_iter=it)
                walls.append(time.perf_counter() - t0)
                cpus.append(time.process_time() - c0)
            lines.append(f"| {n}×{n} | {s if s is not None else 'GCV'} | {it} | {1e3 * np.median(walls):.1f} | "
                         f"{1e3 * np.median(cpus):.1f} | {np.abs(out - f)[holes].max():.3f} | "
                         f"{np.abs(out - f)[~holes].max():.4f} |")
    out_dir = Path("results/ido")
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "inpaint.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

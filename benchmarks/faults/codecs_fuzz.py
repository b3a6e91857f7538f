"""Fuzzing every registered codec at scale: mutated payloads of real encoded submaps.

Run:  python benchmarks/faults/codecs_fuzz.py [--per-kind N] [--submaps N] [--out FILE]

For each codec setting (every registered kind with its defaults, plus the PCA layouts
that differ), ``--per-kind`` mutations (default 2500) of each of four kinds are decoded,
i.e. >= 10,000 payloads per setting:

- **truncation**: a random strict prefix of a valid payload;
- **bit flips**: 1-8 random bit flips anywhere in a valid payload;
- **random body**: the valid 18-byte header (half of the time also the valid coverage
  mask) followed by 0-2n random bytes;
- **forged header**: a valid payload whose header fields are replaced at random (shape
  up to the header's cell bound, resolution, flags, origin incl. NaN/inf, sometimes the
  magic byte, codec id or version), half of the time with a valid coverage mask *for the
  forged shape* so the decoder gets past the mask with a shape the body was not made for.

Per decode: the outcome (decoded to a grid of the header's shape / ``DecodeError`` /
anything else, which is a failure), the wall time (with ``tracemalloc`` running, so an upper bound) and the peak
Python-heap allocation (``tracemalloc``; numpy buffers included, OpenCV's own C++ heap
not) against the bound the payload's header allows: ``ALLOC_BYTES_PER_CELL`` x rows x cols
+ ``ALLOC_SLACK_BYTES``. Pass = no other exception, every decode < 1 s, every peak within
its bound. Source payloads: the first ``--submaps`` submaps of the default scenario
(``experiments.codec_bench.pool.submap_grids``, 5 m cells). Randomness: ``RngStreams(seed)``,
stream ``bench/codecs_fuzz/<setting>``. Writes ``results/codecs/fuzz.md``; exit 1 if any
setting fails.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from cslam_sim.testing.codec_fuzz import (
    ALLOC_BYTES_PER_CELL,
    ALLOC_SLACK_BYTES,
    MUTATIONS,
    SETTINGS,
    SGP_BYTES_PER_KERNEL_ENTRY,
    TIME_LIMIT_S,
    fuzz_setting,
)

ROOT = Path(__file__).resolve().parents[2]
def write_markdown(path: Path, rows: list[dict], command: str, wall_s: float) -> None:
    lines = [
        "# Codec fuzzing at scale",
        "",
        (
            "Mutated payloads of real encoded submaps decoded by every registered codec: any "
            "outcome but a grid of the declared shape or `DecodeError` is a failure, as is a "
            f"decode over {TIME_LIMIT_S:g} s or a peak allocation above the header's bound "
            f"({ALLOC_BYTES_PER_CELL} B x rows x cols + {ALLOC_SLACK_BYTES // 2**20} MiB; SGP "
            f"also {SGP_BYTES_PER_KERNEL_ENTRY} B x M^2 for the M inducing points its "
            "sub-header declares). Mutation kinds: truncation, 1-8 bit flips, random body "
            "behind the valid header (and mask), forged header (with a valid mask for the "
            "forged shape half of the time). Decode time is the process's CPU time (the "
            "machine is shared, so wall time includes other jobs' load; the largest wall time "
            "is shown too), measured with `tracemalloc` running (an upper bound); allocations "
            "are the Python heap incl. numpy buffers (OpenCV's own C++ heap is not traced)."
        ),
        "",
        f"Command: `{command}` (wall {wall_s:.0f} s).",
        "",
        (
            "| setting | payloads | decoded | DecodeError | other exceptions | "
            "max decode CPU s (kind) | max wall s | worst peak alloc / bound | result |"
        ),
        "|---|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['setting']} | {r['count']} | {r['decoded']} | {r['decode_error']} | {r['other']} | "
            f"{r['max_time_s']:.3f} ({r['max_time_kind']}) | {r['max_wall_s']:.3f} | "
            f"{r['alloc_ratio']:.3f} ({r['alloc_peak_b'] / 2**20:.1f} of {r['alloc_bound_b'] / 2**20:.1f} MiB, "
            f"{r['alloc_kind']}) | {'pass' if r['ok'] else 'FAIL'} |"
        )
    lines += ["", "Outcomes per mutation kind (decoded / DecodeError / other):", "",
              "| setting | " + " | ".join(MUTATIONS) + " |", "|---|" + "---|" * len(MUTATIONS)]
    for r in rows:
        cells = [f"{b['decoded']} / {b['DecodeError']} / {b['other']}" for b in r["by_kind"].values()]
        lines.append(f"| {r['setting']} | " + " | ".join(cells) + " |")
    bad = [r for r in rows if r["failures"]]
    if bad:
        lines += ["", "First failures:", ""]
        for r in bad:
            lines += [f"- {r['setting']}: {f}" for f in r["failures"]]
    lines += [
        "",
        (
            "Bit flips that a codec decodes (the `decoded` count of `bit_flips`) are not "
            "caught by the codec itself; on the channel the modem's CRC-32 drops such frames "
            "before any decoder sees them (`tests/comms/test_crc_guard.py`)."
        ),
        "",
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-kind", type=int, default=2500, help="mutations per kind per setting")
    ap.add_argument("--submaps", type=int, default=4, help="real submaps used as sources")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--only", default=None, help="comma-separated codec kinds to run")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "codecs" / "fuzz.md")
    args = ap.parse_args(argv)
    from cslam_sim.experiments.codec_bench.pool import submap_grids

    grids = submap_grids(ROOT / "scenarios" / "default.yaml", ["duration_s=1500"], limit=args.submaps)
    settings = [c for c in SETTINGS if args.only is None or c["kind"] in args.only.split(",")]
    import cv2
    from threadpoolctl import threadpool_limits

    cv2.setNumThreads(1)  # one thread everywhere: CPU time = the decode's own work
    t0 = time.perf_counter()
    rows = []
    for cfg in settings:
        with threadpool_limits(limits=1):
            r = fuzz_setting(cfg, grids, args.per_kind, args.seed)
        rows.append(r)
        print(f"{r['setting']:>24}: {r['count']} payloads, other={r['other']}, "
              f"max {r['max_time_s']:.3f} s, alloc {r['alloc_ratio']:.3f} -> {'ok' if r['ok'] else 'FAIL'}",
              flush=True)
        for f in r["failures"]:
            print("    ", f, flush=True)
    command = "python benchmarks/faults/codecs_fuzz.py " + " ".join(argv if argv is not None else sys.argv[1:])
    write_markdown(args.out, rows, command.strip(), time.perf_counter() - t0)
    return 0 if all(r["ok"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

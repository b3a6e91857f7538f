"""The replay page and the ROS 2 bag of real runs: sizes, generation times, screenshots.

Runs the default scenario for each seed (over the 200 bps channel and, with
``--ideal``, the ideal one) with ``cslam-sim run``, then records per run the page's size,
its generation time (``timing.stages_s.replay``) against the run's wall time, and the
bag's size, export time and topic table; screenshots of the first run's page at three
times go next to the table.

    python benchmarks/studies/replay_page.py --seeds 1 2 --ideal --out results/replay
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

from cslam_sim.cli import main as cli

ROOT = Path(__file__).resolve().parents[2]


def screenshots(page: Path, times: list[float | None], out: Path, stem: str) -> list[Path]:
    """PNG screenshots of ``page`` at ``times`` (``None``: the slider's end) with the
    system's headless Chromium."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    opts = Options()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,980"):
        opts.add_argument(arg)
    opts.binary_location = shutil.which("chromium") or shutil.which("chromium-browser") or "chromium"
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver") or "chromedriver"), options=opts)
    paths = []
    try:
        driver.get(page.resolve().as_uri())
        for t in times:
            t = driver.execute_script("return replay.meta.t_end") if t is None else t
            driver.execute_script(f"replay.setTime({t})")
            path = out / f"{stem}_t{int(t)}.png"
            driver.save_screenshot(str(path))
            _shrink_png(path)
            paths.append(path)
    finally:
        driver.quit()
    return paths


def _shrink_png(path: Path) -> None:
    """Re-save a screenshot with a 256-colour palette (a fifth of the bytes, legend colours kept)."""
    from PIL import Image

    with Image.open(path) as im:
        small = im.convert("RGB").quantize(colors=256, method=Image.Quantize.MAXCOVERAGE)
    small.save(path, optimize=True)


def measure(run: Path, bag_dir: Path) -> dict:
    from cslam_sim.experiments.run.rosbag_export import export_bag

    m = json.loads((run / "metrics.json").read_text())
    t0 = time.perf_counter()
    counts = export_bag(run, bag_dir / f"{run.name}.mcap")
    bag_s = time.perf_counter() - t0
    return {"page_mb": (run / "replay.html").stat().st_size / 1e6, "replay_s": m["timing"]["stages_s"]["replay"],
            "wall_s": m["timing"]["wall_time_s"], "bag_mb": (bag_dir / f"{run.name}.mcap").stat().st_size / 1e6,
            "bag_s": bag_s, "counts": counts, "offered": m["packets"]["offered"],
            "closures": m["loop_closures"]["intra"] + m["loop_closures"]["inter"]}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--ideal", action="store_true", help="also run each seed over the ideal channel")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "replay")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        for seed in args.seeds:
            for channel in ["protocol"] + (["ideal"] if args.ideal else []):
                run = tmp_path / f"default_s{seed}_{channel}"
                extra = ["--set", "comms.channel.kind=ideal"] if channel == "ideal" else []
                assert cli(["run", str(ROOT / "scenarios" / "default.yaml"), "--seed", str(seed), "--out", str(run),
                            "--quiet", *extra]) == 0
                rows.append((seed, channel, run, measure(run, tmp_path)))
                if len(rows) == 1:
                    shots = screenshots(run / "replay.html", [1500.0, 3000.0, None], args.out, f"default_s{seed}")
    lines = ["# The replay page and the ROS 2 bag of the default run", "",
             "Made by `python benchmarks/studies/replay_page.py " + " ".join(
                 ["--seeds", *map(str, args.seeds)] + (["--ideal"] if args.ideal else [])) + "` "
             "(every run on this shared 2-core VM, figures on). `replay_s` is the page's generation "
             "time (`timing.stages_s.replay`), `wall_s` the run's `timing.wall_time_s`.", "",
             "| seed | channel | page MB | replay_s | wall_s | replay / wall | bag MB | export-bag s | "
             "messages offered | closures |", "|---|---|---|---|---|---|---|---|---|---|"]
    for seed, channel, _run, r in rows:
        lines.append(f"| {seed} | {channel} | {r['page_mb']:.2f} | {r['replay_s']:.2f} | {r['wall_s']:.1f} | "
                     f"{r['replay_s'] / r['wall_s']:.1%} | {r['bag_mb']:.1f} | {r['bag_s']:.1f} | {r['offered']} | "
                     f"{r['closures']} |")
    seed, channel, _run, first = rows[0]
    lines += ["", f"Topics of the seed-{seed} {channel} bag (one message per source row):", "",
              "| topic | messages |", "|---|---|"]
    lines += [f"| `{t}` | {n} |" for t, n in sorted(first["counts"].items())]
    lines += ["", "Screenshots of the seed-1 page at t = 1500 s, 3000 s and the end:", ""]
    lines += [f"![{p.stem}]({p.name})" for p in shots]
    (args.out / "README.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

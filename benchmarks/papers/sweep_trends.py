"""The ID(O) paper's Monte Carlo trends, checked on a finished study's ``runs.csv``.

    python benchmarks/papers/sweep_trends.py results/sweeps/packet_loss
    python benchmarks/papers/sweep_trends.py results/sweeps/dr_noise

Writes ``DIR/trends.md``: each trend as a yes/no with the numbers behind it, means over
seeds and paired per-seed ratios (runs of one seed share the DR draws, the sensing noise
and which submaps are lost). The paper's figures are quoted beside ours for orientation
only: its seabeds, vehicles and MATLAB timings are not ours, so the *direction* of each
trend is what is compared, not the value. Which of our metrics stands for the paper's is
in docs/metrics.md and docs/sweeps.md.

packet_loss (Section VIII-D, Fig. 13): IDO at 40 % loss <= 1.15x its 0 % value; IDO within
10 % of PNG at 20 % and 60 %; PCA-S and SGP worse than IDO at every loss <= 60 %; ID the
highest server CPU per fused submap. The consistency error is the consistency-based error
(CBEE) of the maps the server holds, ``server_map.consistency_cbee_m`` (the paper's
population: its consistency error carries each codec's restoration error, so it is
computed on the restored maps); the same checks on the re-navigated map of every raw
sounding, ``consistency_cbee_m``, follow.
dr_noise (Section VIII-E, Figs. 17-18): the loop-closure inlier rate falls from DR noise
0.01 to 0.05 for every codec.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from cslam_sim.experiments.sweep.report import SERVER_CPU, add_derived, read_runs

ROOT = Path(__file__).resolve().parents[2]

CONSISTENCY = "server_map.consistency_cbee_m"
RENAVIGATED = "consistency_cbee_m"
INLIER_RATE = "loop_closures.inlier_rate"
LOSS = "comms.map_loss"
NOISE = "dr_noise"
PAPER_FIG13 = {0.2: {"sgp": 12.45, "pca-s": 13.00, "pca-f": 7.14, "id": 6.90, "ido": 6.89, "png": 6.63},
               0.6: {"pca-f": 8.01, "id": 7.53, "ido": 7.33, "png": 7.26}}
"""Mean consistency error (m) quoted in Section VIII-D (Antarctica, DR noise 0.05)."""
PAPER_FIG18A = {"sgp": (0.76, 0.59), "pca-f": (0.69, 0.47), "id": (0.82, 0.69),
                "ido": (0.90, 0.77), "png": (0.94, 0.80)}
"""Inlier rate at DR noise 0.01 and 0.05 without packet loss (Section VIII-E)."""


def cell(df: pd.DataFrame, variant: str, **axes: float) -> pd.DataFrame:
    """The ok runs of one variant at one grid point, indexed by seed."""
    sel = (df["variant"] == variant) & (df["status"] == "ok")
    for axis, value in axes.items():
        sel &= np.isclose(pd.to_numeric(df[axis]), value)
    return df[sel].set_index("seed")


def paired_ratio(a: pd.Series, b: pd.Series) -> tuple[float, int, list[float]]:
    """Mean of the per-seed ratios a/b over the seeds both have, their count and values."""
    common = a.index.intersection(b.index)
    r = (a.loc[common] / b.loc[common]).replace([np.inf, -np.inf], np.nan).dropna()
    return (float(r.mean()) if len(r) else float("nan")), len(r), [round(float(v), 3) for v in r]


def fmt(x: float) -> str:
    return "nan" if not np.isfinite(x) else f"{x:.3f}"


def packet_loss(df: pd.DataFrame, metric: str = CONSISTENCY, timing: bool = True) -> list[str]:
    out = [f"## Packet loss (Fig. 13): consistency error `{metric}`, m", ""]
    variants = [v for v in ("png", "ido", "id", "pca-f", "pca-s", "sgp") if v in set(df["variant"])]
    losses = sorted(pd.to_numeric(df[LOSS]).unique())
    out += ["| loss | " + " | ".join(variants) + " |", "|---|" + "---|" * len(variants)]
    for loss in losses:
        vals = []
        for v in variants:
            c = cell(df, v, **{LOSS: loss})[metric]
            vals.append(f"{c.mean():.3f} ± {c.std():.3f} ({len(c)})")
        out.append(f"| {loss:g} | " + " | ".join(vals) + " |")
    out += ["", "Paper (Antarctica, DR noise 0.05; MATLAB): at 20 % loss SGP 12.45, PCA-S 13.00, "
            "PCA-F 7.14, ID 6.90, IDO 6.89, PNG 6.63 m; at 60 % PCA-F 8.01, ID 7.53, IDO 7.33, PNG 7.26 m.", ""]
    checks = []
    ido0, ido40 = cell(df, "ido", **{LOSS: 0.0})[metric], cell(df, "ido", **{LOSS: 0.4})[metric]
    r, n, per = paired_ratio(ido40, ido0)
    m = ido40.mean() / ido0.mean()
    checks.append(("IDO at 40 % loss ≤ 1.15× its 0 % value", m <= 1.15,
                   f"means {ido40.mean():.3f} / {ido0.mean():.3f} = {m:.3f}; paired mean {fmt(r)} over {n} seeds {per}"))
    for loss in (0.2, 0.6):
        ido, png = cell(df, "ido", **{LOSS: loss})[metric], cell(df, "png", **{LOSS: loss})[metric]
        m = ido.mean() / png.mean()
        r, n, per = paired_ratio(ido, png)
        paper = PAPER_FIG13[loss]["ido"] / PAPER_FIG13[loss]["png"]
        checks.append((f"IDO within 10 % of PNG at {loss:.0%} loss", abs(m - 1.0) <= 0.10,
                       f"means {ido.mean():.3f} / {png.mean():.3f} = {m:.3f} (paper {paper:.3f}); "
                       f"paired mean {fmt(r)} over {n} seeds {per}"))
    for other in ("pca-s", "sgp"):
        if other not in variants:
            continue
        worse, parts = True, []
        for loss in [x for x in losses if x <= 0.6 + 1e-9]:
            o, i = cell(df, other, **{LOSS: loss})[metric], cell(df, "ido", **{LOSS: loss})[metric]
            worse &= bool(o.mean() > i.mean())
            r, n, _ = paired_ratio(o, i)
            parts.append(f"{loss:g}: {o.mean():.3f} vs {i.mean():.3f} (paired {fmt(r)}, {n})")
        checks.append((f"{other.upper()} worse than IDO at every loss ≤ 60 %", worse, "; ".join(parts)))
    if timing and SERVER_CPU in df.columns:
        highest, parts = True, []
        for loss in losses:
            means = {v: cell(df, v, **{LOSS: loss})[SERVER_CPU].mean() for v in variants}
            top = max(means, key=lambda k: means[k])
            highest &= top == "id"
            parts.append(f"{loss:g}: " + ", ".join(f"{v} {means[v]:.3f}" for v in variants))
        checks.append(("ID has the highest server CPU per fused submap (every loss)", highest,
                       "; ".join(parts) + " s"))
    decode = "timing.stages_s.server_decode"
    if timing and decode in df.columns and "packets.delivered" in df.columns:
        per = pd.to_numeric(df[decode]) / pd.to_numeric(df["packets.delivered"]).where(lambda d: d > 0)
        dfd = df.assign(**{"derived.decode_s_per_delivered": per})
        slowest, parts = True, []
        for loss in [x for x in losses if x < 1.0]:
            means = {v: cell(dfd, v, **{LOSS: loss})["derived.decode_s_per_delivered"].mean() for v in variants}
            slowest &= max(means, key=lambda k: means[k]) == "id"
            parts.append(f"{loss:g}: " + ", ".join(f"{v} {1000 * means[v]:.1f}" for v in variants))
        checks.append(("ID has the slowest decoding per delivered submap (every loss)", slowest,
                       "; ".join(parts) + " ms (wall seconds of `server_decode` in a one-thread worker "
                       "/ `packets.delivered`)"))
    out += ["| trend | holds | numbers |", "|---|---|---|"]
    out += [f"| {name} | {'yes' if ok else '**no**'} | {text} |" for name, ok, text in checks]
    return out


def dr_noise(df: pd.DataFrame) -> list[str]:
    out = ["## DR noise (Fig. 18a): loop-closure inlier rate `loop_closures.inlier_rate`", ""]
    variants = [v for v in ("png", "ido", "id", "pca-f", "pca-s", "sgp") if v in set(df["variant"])]
    noises = sorted(pd.to_numeric(df[NOISE]).unique())
    losses = sorted(pd.to_numeric(df[LOSS]).unique()) if LOSS in df.columns else [None]
    checks = []
    for loss in losses:
        extra = {LOSS: loss} if loss is not None else {}
        out += [f"Loss {loss:g}:" if loss is not None else "", "",
                "| noise | " + " | ".join(variants) + " |", "|---|" + "---|" * len(variants)]
        for noise in noises:
            vals = []
            for v in variants:
                c = cell(df, v, **{NOISE: noise, **extra})[INLIER_RATE]
                vals.append(f"{c.mean():.3f} ± {c.std():.3f} ({c.notna().sum()})")
            out.append(f"| {noise:g} | " + " | ".join(vals) + " |")
        out.append("")
        for v in variants:
            lo = cell(df, v, **{NOISE: noises[0], **extra})[INLIER_RATE]
            hi = cell(df, v, **{NOISE: noises[-1], **extra})[INLIER_RATE]
            paper = PAPER_FIG18A.get(v)
            ptxt = f" (paper, loss 0: {paper[0]:.2f} → {paper[1]:.2f})" if paper else ""
            checks.append((f"{v}: inlier rate falls from noise {noises[0]:g} to {noises[-1]:g}"
                           + (f", loss {loss:g}" if loss is not None else ""),
                           bool(hi.mean() < lo.mean()), f"{lo.mean():.3f} → {hi.mean():.3f}{ptxt}"))
    out += ["| trend | holds | numbers |", "|---|---|---|"]
    out += [f"| {name} | {'yes' if ok else '**no**'} | {text} |" for name, ok, text in checks]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path)
    args = ap.parse_args(argv)
    df, axes = read_runs(args.dir / "runs.csv")
    df = add_derived(df)
    seeds = sorted(df["seed"].unique())
    lines = [f"# Paper trends: {args.dir.name}", "",
             f"`python benchmarks/papers/sweep_trends.py {args.dir}` on {len(df)} runs "
             f"({int((df['status'] == 'ok').sum())} ok), seeds {seeds[0]}–{seeds[-1]}; axes {axes}.", ""]
    if NOISE in axes:
        lines += dr_noise(df)
    elif LOSS in axes:
        lines += packet_loss(df) + ["", "The same checks on the re-navigated map:", ""]
        lines += packet_loss(df, RENAVIGATED, timing=False)
    else:
        print("no comms.map_loss or dr_noise axis: nothing to check", file=sys.stderr)
        return 2
    (args.dir / "trends.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

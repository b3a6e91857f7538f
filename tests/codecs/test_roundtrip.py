"""Round trips of every registered codec.

One parametrized round trip runs over every codec kind in ``CODECS`` (plus the PCA and
ID(O) modes): the payload decodes in a fresh context to a grid with the same shape,
georeferencing and coverage (NaN exactly where the input had none), within the codec's
error bound on a smooth synthetic surface with holes; encoding is deterministic.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cslam_sim.codecs.base import CODECS, CodecContext
from cslam_sim.codecs.config import CODEC_KINDS, build_codec, codec_label, parse_codec_config
from cslam_sim.core.grid import Grid
from cslam_sim.mapping.bow import VOCAB_PATH

NEEDS_VOCAB = pytest.mark.skipif(not VOCAB_PATH.exists(),
                                 reason="Shape BoW vocabulary not shipped yet (cslam-sim train-bow)")


def _param(value: object, kind: str, **kw: object) -> object:
    """pytest.param that skips ID(O) cases while its vocabulary asset is missing."""
    needs = parse_codec_config(kind).kind in ("ido", "id")
    return pytest.param(value, marks=[NEEDS_VOCAB] if needs else [], **kw)


def smooth_surface(rows: int = 90, cols: int = 72, seed: int = 0) -> Grid:
    """Smooth seabed (≈480 m deep, ±15 m relief) with a swath edge, a hole and dropouts."""
    rng = np.random.default_rng(seed)
    i, j = np.mgrid[0:rows, 0:cols].astype(float)
    z = (480.0 + 8.0 * np.sin(j / 11.0 + 0.3) + 5.0 * np.cos(i / 14.0) + 0.05 * i
         + 3.0 * np.sin((i + j) / 23.0))
    z[:, :6] = np.nan                          # outside the swath
    z[30:38, 40:47] = np.nan                   # interior hole
    z[rng.random(z.shape) < 0.02] = np.nan     # scattered dropouts
    return Grid(z=z, x0=1000.0, y0=-250.0, resolution_m=5.0)


# (config, MSE bound m², max |error| bound m or None). Measured MSEs on this surface are
# 2-7x below the bounds (SGP at M = 100: 3.7e-4, 1.4x; PNG's is its exact step²/12 plus float32 rounding); a transposition, sign or offset bug gives MSE of order 50 m².
CASES: list[tuple[dict, float, float | None]] = [
    ({"kind": "png", "step_m": 0.1}, 0.0009, 0.05 + 1e-3),
    ({"kind": "png", "step_m": 0.5}, 0.025, 0.25 + 1e-3),
    ({"kind": "jpeg", "quality": 90}, 0.02, None),
    ({"kind": "jpeg", "quality": 50}, 0.1, None),
    ({"kind": "jpeg2000", "ratio": 5}, 1e-5, None),
    ({"kind": "jpeg2000", "ratio": 20}, 5e-4, None),
    ({"kind": "sgp", "inducing": 100}, 5e-4, None),
    ({"kind": "sgp", "inducing": 30}, 4e-3, None),
    ({"kind": "quadtree", "threshold_m": 1.0}, 0.25, 1.0 + 0.125 + 1e-3),
    ({"kind": "quadtree", "threshold_m": 4.0}, 2.0, 4.0 + 0.5 + 1e-3),
    ({"kind": "pca-s"}, 2.5, None),
    ({"kind": "pca", "third": 40}, 0.4, None),
    ({"kind": "pca-f"}, 0.2, None),
    ({"kind": "pca", "third": "all", "variant": "smooth"}, 0.1, None),
    ({"kind": "pca", "third": "all", "variant": "plus1"}, 0.2, None),
    ({"kind": "pca", "third": 0, "variant": "plus1"}, 0.2, None),
    ({"kind": "ido"}, 0.1, None),
    ({"kind": "ido", "orientations": 10}, 0.15, None),
    ({"kind": "id"}, 0.2, None),
]


def _ids(case: tuple[dict, float, float | None]) -> str:
    return codec_label(case[0]) + "".join(f"-{v}" for k, v in case[0].items()
                                          if k not in ("kind", "third", "orientations", "variant"))


def test_every_registered_kind_is_covered() -> None:
    """The round trip below covers every registered codec kind (and only known ones)."""
    covered = {CODECS.canonical(parse_codec_config(c[0]).kind) for c in CASES}
    assert covered == set(CODECS.kinds()) == set(CODEC_KINDS)


@pytest.fixture(scope="module")
def surface() -> Grid:
    return smooth_surface()


@pytest.mark.parametrize("case", [_param(c, c[0]["kind"], id=_ids(c)) for c in CASES])
def test_round_trip_fresh_context(case: tuple[dict, float, float | None], surface: Grid) -> None:
    """encode → bytes → decode with a new codec instance and a new CodecContext: same
    shape, origin, resolution, coverage; error within the codec's bound; deterministic."""
    cfg, mse_bound, max_bound = case
    payload = build_codec(cfg).encode(surface, CodecContext())
    assert isinstance(payload, bytes)
    assert payload == build_codec(cfg).encode(surface, CodecContext())
    out = build_codec(cfg).decode(payload, CodecContext())
    assert out.shape == surface.shape
    assert (out.x0, out.y0, out.resolution_m) == (surface.x0, surface.y0, surface.resolution_m)
    np.testing.assert_array_equal(np.isfinite(out.z), np.isfinite(surface.z))
    err = (out.z - surface.z)[np.isfinite(surface.z)]
    mse = float(np.mean(err**2))
    assert mse <= mse_bound, f"{codec_label(cfg)}: MSE {mse:.4g} > {mse_bound}"
    if max_bound is not None:
        assert float(np.max(np.abs(err))) <= max_bound


def test_png_lossless_at_step(surface: Grid) -> None:
    """A grid already on the 0.1 m lattice comes back bit-exact (to float32)."""
    z = np.round(surface.z / 0.1) * 0.1
    grid = surface.with_z(z)
    codec = build_codec({"kind": "png", "step_m": 0.1})
    out = codec.decode(codec.encode(grid, CodecContext()), CodecContext())
    m = np.isfinite(z)
    np.testing.assert_allclose(out.z[m], z[m].astype(np.float32), rtol=0, atol=1e-4)


@pytest.mark.parametrize("kind", [_param(k, k, id=k) for k in CODEC_KINDS])
@pytest.mark.parametrize("shape", [(1, 1), (1, 20), (9, 9), (10, 10), (3, 40), (40, 2)])
def test_tiny_grids(kind: str, shape: tuple[int, int]) -> None:
    """Degenerate grid sizes (single cells, single rows, blocks cut by the edge) encode
    and decode to the declared shape, within a loose bound (a steep plane here: PCA's
    trained eigen-surfaces are not planar ramps)."""
    z = 100.0 + 0.1 * np.arange(shape[0] * shape[1], dtype=float).reshape(shape)
    grid = Grid(z=z, x0=5.0, y0=7.0, resolution_m=2.0)
    codec = build_codec(kind)
    out = codec.decode(codec.encode(grid, CodecContext()), CodecContext())
    assert out.shape == shape and np.isfinite(out.z).all()
    assert float(np.max(np.abs(out.z - z))) <= 0.6 * float(np.ptp(z)) + 0.5


@pytest.mark.parametrize("kind", [_param(k, k, id=k) for k in CODEC_KINDS])
def test_empty_coverage(kind: str) -> None:
    """A grid without any data round-trips to an all-NaN grid of the same shape."""
    grid = Grid(z=np.full((20, 30), np.nan), x0=0.0, y0=0.0, resolution_m=5.0)
    codec = build_codec(kind)
    out = codec.decode(codec.encode(grid, CodecContext()), CodecContext())
    assert out.shape == (20, 30) and np.isnan(out.z).all()


_SUBPROCESS = """
import json, sys
import numpy as np
from cslam_sim.codecs.base import CodecContext
from cslam_sim.codecs.config import build_codec
jobs = json.load(open(sys.argv[1]))
out = {}
for name, (cfg, path) in jobs.items():
    grid = build_codec(cfg).decode(open(path, "rb").read(), CodecContext())
    out[name] = np.nan_to_num(grid.z.astype(float), nan=-1.0).tolist()
json.dump(out, open(sys.argv[2], "w"))
"""


def test_decode_in_a_fresh_process(tmp_path: Path, surface: Grid) -> None:
    """Payloads written to disk decode in another Python process to exactly the grids the
    encoding process decodes: nothing but the bytes (and shipped assets) is needed."""
    cfgs = {"png": {"kind": "png"}, "jpeg": {"kind": "jpeg"}, "jpeg2000": {"kind": "jpeg2000"},
            "sgp": {"kind": "sgp", "inducing": 40}, "quadtree": {"kind": "quadtree"},
            "pca-f": {"kind": "pca-f"}, "pca-20-plus1": {"kind": "pca", "third": 20,
                                                         "variant": "plus1"},
            "ido": {"kind": "ido"}}
    if not VOCAB_PATH.exists():   # ID(O) is covered once its vocabulary ships
        del cfgs["ido"]
    jobs, local = {}, {}
    for name, cfg in cfgs.items():
        payload = build_codec(cfg).encode(surface, CodecContext())
        path = tmp_path / f"{name}.bin"
        path.write_bytes(payload)
        jobs[name] = (cfg, str(path))
        local[name] = build_codec(cfg).decode(payload, CodecContext()).z
    (tmp_path / "jobs.json").write_text(json.dumps(jobs))
    subprocess.run([sys.executable, "-c", _SUBPROCESS, str(tmp_path / "jobs.json"),
                    str(tmp_path / "out.json")], check=True, timeout=120)
    remote = json.loads((tmp_path / "out.json").read_text())
    for name, z in local.items():
        np.testing.assert_array_equal(np.asarray(remote[name]), np.nan_to_num(z.astype(float), nan=-1.0),
                                      err_msg=name)

"""The sweep's score cache: a key changes with any input, parameter or code change; a hit
returns the computed value bit for bit; runs of a sweep that share clouds reuse their
scores and give the same rows as a sweep without the cache (docs/sweeps.md)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cslam_sim.experiments.run.score_cache import ScoreCache
from cslam_sim.metrics import cbee as cbee_module
from cslam_sim.metrics.cbee import cbee_by_pose_set, cbee_memo_params



def _cloud(seed: int, n: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 200, (n, 2))
    sid = (xy[:, 0] // 60).astype(np.int64) + 3 * (xy[:, 1] // 120).astype(np.int64)
    z = 50 + 0.05 * xy[:, 0] + rng.normal(0, 0.2, n) + 0.3 * sid
    return np.column_stack([xy, z]), sid


def test_key_changes_with_bytes_dtype_shape_and_params():
    pts, sid = _cloud(1)
    params = cbee_memo_params(3, "metrics/cbee/dr")
    base = ScoreCache.key("cbee", (pts, sid), params)
    assert ScoreCache.key("cbee", (pts.copy(), sid.copy()), dict(params)) == base
    nudged = pts.copy()
    nudged[17, 2] = np.nextafter(nudged[17, 2], np.inf)  # one ulp of one depth
    assert ScoreCache.key("cbee", (nudged, sid), params) != base
    assert ScoreCache.key("cbee", (pts, sid.astype(np.int32)), params) != base
    assert ScoreCache.key("cbee", (pts.reshape(-1), sid), params) != base
    assert ScoreCache.key("cbee", (pts, sid), cbee_memo_params(4, "metrics/cbee/dr")) != base
    assert ScoreCache.key("cbee", (pts, sid), cbee_memo_params(3, "metrics/cbee/true")) != base
    assert ScoreCache.key("cbee", (pts, sid), cbee_memo_params(3, "metrics/cbee/dr", cells=499)) != base
    assert ScoreCache.key("other", (pts, sid), params) != base
    # integer ids are hashed by their runs: any change of one id still changes the key
    changed = sid.copy()
    changed[1234] += 1
    assert ScoreCache.key("cbee", (pts, changed), params) != base
    runs = np.repeat(np.arange(5), [3, 1, 4, 1, 5])
    merged = runs.copy()
    merged[3] = 0  # [0,0,0,1,2..] -> [0,0,0,0,2..]: other run starts
    assert ScoreCache.key("x", (runs,), {}) != ScoreCache.key("x", (merged,), {})


def test_code_fingerprint_follows_the_metric_source(monkeypatch, tmp_path):
    before = cbee_memo_params(1, "metrics/cbee/est")["code"]
    edited = tmp_path / "cbee.py"
    edited.write_bytes(Path(cbee_module.__file__).read_bytes() + b"\n# edited\n")
    monkeypatch.setattr(cbee_module, "__file__", str(edited))
    monkeypatch.setattr(cbee_module, "_FINGERPRINT", None)
    assert cbee_memo_params(1, "metrics/cbee/est")["code"] != before


def test_hits_return_the_computed_values_exactly(tmp_path):
    clouds = {"est": _cloud(1), "dr": _cloud(2), "true": _cloud(3)}
    plain = cbee_by_pose_set(clouds, 5, cells=40)
    cache = ScoreCache(tmp_path / "c")
    first = cbee_by_pose_set(clouds, 5, cells=40, memo=cache.memo)
    assert (cache.hits, cache.misses) == (0, 3)
    again = ScoreCache(tmp_path / "c")  # another worker, same folder
    second = cbee_by_pose_set(clouds, 5, cells=40, memo=again.memo)
    assert (again.hits, again.misses) == (3, 0)
    for key, value in plain.items():
        assert first[key] == value and second[key] == value  # bit for bit
    # a changed cloud misses and is computed afresh
    shifted = clouds["dr"][0].copy()
    shifted[::2, 2] += 0.5
    moved = {**clouds, "dr": (shifted, clouds["dr"][1])}
    third = cbee_by_pose_set(moved, 5, cells=40, memo=again.memo)
    assert again.misses == 1
    assert third["dr_consistency_cbee_m"] == cbee_by_pose_set(moved, 5, cells=40)["dr_consistency_cbee_m"]


def test_nan_and_unreadable_entries(tmp_path):
    cache = ScoreCache(tmp_path)
    cache.put("k", float("nan"))
    assert math.isnan(cache.get("k"))
    (tmp_path / "bad.json").write_text("{not json")
    assert cache.get("bad") is None
    calls = []
    assert cache.memo("x", [np.zeros(2)], {}, lambda: calls.append(1) or 2.5) == 2.5
    assert calls == [1]


def test_an_unwritable_folder_only_loses_the_reuse(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")  # a folder cannot be made under a file, even by root
    cache = ScoreCache(blocker / "cache")
    assert cache.memo("x", [np.ones(3)], {}, lambda: 1.25) == 1.25
    assert cache.memo("x", [np.ones(3)], {}, lambda: 1.25) == 1.25
    assert cache.hits == 0 and cache.misses == 2



def test_environment_names_the_installed_versions(monkeypatch):
    import json

    import numpy

    from cslam_sim.experiments.run import identity

    env = identity.environment()
    assert env["numpy"] == numpy.__version__ and env["python"].count(".") == 2
    monkeypatch.setattr(identity, "NUMERIC_PACKAGES", ("numpy", "no-such-package-here"))
    assert identity.environment()["no-such-package-here"] is None
    json.dumps(env)  # JSON-ready, as run.json and environment.json hold it

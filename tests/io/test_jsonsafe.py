"""Strict JSON for metrics.json (docs/outputs.md): no NaN, numpy converted, order kept."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from cslam_sim.io.jsonsafe import dumps, to_jsonable, write_json


@dataclasses.dataclass
class _Timing:
    wall_time_s: float
    stages: dict


def test_nan_and_inf_become_null_and_numpy_becomes_python() -> None:
    obj = {"ate_m": np.float64("nan"), "n": np.int32(3), "ok": np.bool_(True),
           "arr": np.array([1.0, np.inf, 2.5]), "t": (1, np.float32(0.5)), "p": Path("a/b")}
    out = to_jsonable(obj)
    assert out == {"ate_m": None, "n": 3, "ok": True, "arr": [1.0, None, 2.5],
                   "t": [1, 0.5], "p": "a/b"}
    assert type(out["n"]) is int and type(out["ok"]) is bool
    text = dumps(obj)
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text)["ate_m"] is None


def test_key_order_is_kept_or_sorted_and_deterministic(tmp_path: Path) -> None:
    obj = {"scenario": "default", "seed": 1, "codec": "ido", 5: {"b": 1, "a": 2}}
    text = dumps(obj)
    assert list(json.loads(text)) == ["scenario", "seed", "codec", "5"]
    assert list(json.loads(dumps(obj, sort_keys=True))) == ["5", "codec", "scenario", "seed"]
    write_json(tmp_path / "m1.json", obj)
    write_json(tmp_path / "m2.json", obj)
    assert (tmp_path / "m1.json").read_bytes() == (tmp_path / "m2.json").read_bytes()


def test_dataclasses_sets_and_unknown_types() -> None:
    out = to_jsonable({"timing": _Timing(1.5, {"mbes": np.float64(0.25)}), "s": {"b", "a"}})
    assert out == {"timing": {"wall_time_s": 1.5, "stages": {"mbes": 0.25}}, "s": ["a", "b"]}
    with pytest.raises(TypeError):
        to_jsonable({"x": object()})

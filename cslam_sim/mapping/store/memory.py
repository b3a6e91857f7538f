"""``MemoryStore``: the in-memory submap store (dict-backed), the reference behaviour the
SQLite back-end matches call for call (docs/store.md).

It keeps validated deep copies and hands out copies, so callers can neither change what
is stored by mutating their objects nor see later writes through an old result.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from typing import Self

import numpy as np

from cslam_sim.mapping.store.base import (
    FORMAT_VERSION,
    Constraint,
    StoredSubmap,
    SubmapKey,
    as_key,
    check_box,
    check_constraint,
    check_submap,
    cov3,
    overlaps,
    pose3,
)


def _copy(sm: StoredSubmap) -> StoredSubmap:
    return replace(
        sm, grid=None if sm.grid is None else sm.grid.with_z(sm.grid.z.copy()), anchor_dr=sm.anchor_dr.copy(),
        anchor_dr_cov=sm.anchor_dr_cov.copy(), anchor=sm.anchor.copy(),
        anchor_cov=sm.anchor_cov.copy(), bow=None if sm.bow is None else dict(sm.bow),
        extra=copy.deepcopy(sm.extra),
    )


class MemoryStore:
    """Submaps in a dict; same interface and results as ``SqliteStore``."""

    def __init__(self) -> None:
        self._submaps: dict[SubmapKey, StoredSubmap] = {}
        self._constraints: dict[tuple[SubmapKey, SubmapKey, str], Constraint] = {}
        self._meta: dict[str, str] = {"format_version": str(FORMAT_VERSION)}
        self._closed = False

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError("the store is closed")

    # -- submaps -------------------------------------------------------------------------
    def put(self, sm: StoredSubmap) -> None:
        self._check_open()
        stored = check_submap(sm)
        self._submaps[stored.key] = stored

    def get(self, key: SubmapKey) -> StoredSubmap:
        self._check_open()
        return _copy(self._submaps[as_key(key)])

    def __contains__(self, key: object) -> bool:
        try:
            return as_key(key) in self._submaps
        except KeyError:
            return False

    def __len__(self) -> int:
        return len(self._submaps)

    def keys(self, mission: str | None = None, product: str | None = None) -> list[SubmapKey]:
        return sorted(k for k in self._submaps
                      if (mission is None or k[0] == mission) and (product is None or k[2] == product))

    def missions(self) -> list[str]:
        return sorted({k[0] for k in self._submaps})

    def query_box(self, x_min: float, x_max: float, y_min: float, y_max: float,
                  mission: str | None = None, *, placed: bool = False) -> list[SubmapKey]:
        box = check_box(x_min, x_max, y_min, y_max)
        return sorted(
            k for k, sm in self._submaps.items()
            if (mission is None or k[0] == mission)
            and overlaps(sm.placed_bounds if placed else sm.bounds, box)
        )

    # -- anchors -------------------------------------------------------------------------
    def update_anchors(self, anchors: dict[SubmapKey, tuple[np.ndarray, np.ndarray]]) -> None:
        self._check_open()
        new = {}
        for key, (pose, cov) in anchors.items():  # validate everything before changing anything
            k = as_key(key)
            if k not in self._submaps:
                raise KeyError(key)
            new[k] = (pose3(pose, f"anchor of {k}"), cov3(cov, f"anchor covariance of {k}"))
        for k, (pose, cov) in new.items():
            sm = self._submaps[k]
            self._submaps[k] = replace(sm, anchor=pose, anchor_cov=cov, version=sm.version + 1)

    def anchors(self, mission: str | None = None) -> dict[SubmapKey, tuple[np.ndarray, np.ndarray, int]]:
        return {k: (self._submaps[k].anchor.copy(), self._submaps[k].anchor_cov.copy(),
                    self._submaps[k].version) for k in self.keys(mission)}

    # -- constraints ---------------------------------------------------------------------
    def put_constraints(self, cs: list[Constraint]) -> None:
        self._check_open()
        checked = [check_constraint(c) for c in cs]
        for c in checked:
            self._constraints[c.key] = c

    def constraints(self, mission: str | None = None) -> list[Constraint]:
        return [Constraint(a=c.a, b=c.b, kind=c.kind, z=c.z.copy(), cov=c.cov.copy())
                for key, c in sorted(self._constraints.items())
                if mission is None or c.a[0] == mission or c.b[0] == mission]

    # -- meta ----------------------------------------------------------------------------
    def set_meta(self, key: str, value: str) -> None:
        self._check_open()
        if key == "format_version":
            raise ValueError("format_version is set by the store")
        self._meta[str(key)] = str(value)

    def get_meta(self, key: str) -> str | None:
        return self._meta.get(key)

    def meta_keys(self) -> list[str]:
        return sorted(self._meta)

    def close(self) -> None:
        self._closed = True

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

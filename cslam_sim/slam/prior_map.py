"""Prior maps: submap stores of earlier missions over the same area, loaded by the server
before the mission (docs/store.md, "Prior maps"; the multi-submap navigation-map paper's
reuse of stored submaps in one global frame across runs).

:func:`read_prior_maps` reads the stores into plain data (:class:`PriorMap`); the server
adds it to its map and graph. Each stored submap becomes a server entry (its decoded grid, its navigation header, its
stored anchor estimate) indexed by the front-end — from its stored Shape-BoW histogram
when the store was made with the same vocabulary, else from its grid — so today's submaps
close loops against it. In the pose graph each prior vehicle gets its own key character;
its nodes are tied together by the stored constraints (odometry and accepted loop
closures, known inliers), and each connected group of prior nodes gets **one** prior: on
its most certain node, with that node's stored anchor covariance. Independent priors on
every node would claim the prior map's anchors are independently known, which they are
not (their errors are strongly correlated along a trajectory), and would make the graph
overconfident in them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError
from cslam_sim.mapping.bow import vocabulary_sha256
from cslam_sim.mapping.store import META_BOW_VOCABULARY, META_TERRAIN, open_store
from cslam_sim.mapping.store.base import DEPTH_PRODUCT

PRIOR_KEY_CHARS = "0123456789@$%&+=?^~"
"""Graph key characters of prior vehicles (today's vehicles use lower case, their scan-lines
upper case, landmarks ``#``)."""


@dataclass
class PriorSubmap:
    """One stored submap of a prior mission, keyed ``(vehicle, idx)`` with ``vehicle`` =
    ``"<mission>/<vehicle>"``."""

    vehicle: str
    idx: int
    grid: Grid
    t_anchor_s: float
    anchor_dr: np.ndarray
    anchor: np.ndarray
    """The stored anchor estimate."""
    anchor_cov: np.ndarray
    """Its stored covariance."""
    bow: dict[int, float] | None
    """The stored BoW histogram when made with this vocabulary, else ``None``."""
    store_key: tuple[str, str, str, int]

    @property
    def key(self) -> tuple[str, int]:
        return (self.vehicle, self.idx)


@dataclass
class PriorMap:
    """What the server adds: submaps, known-inlier constraints between them, and the one
    node per connected group that gets the prior."""

    submaps: list[PriorSubmap] = field(default_factory=list)
    constraints: list[tuple[tuple[str, int], tuple[str, int], np.ndarray, np.ndarray]] = field(default_factory=list)
    """``(key a, key b, z = between(a, b), covariance)``."""
    anchored: list[tuple[str, int]] = field(default_factory=list)
    """Per connected group, the key of its most certain submap (it gets the one prior)."""
    seabeds: dict[str, str | None] = field(default_factory=dict)
    """Per store path, the hash of the seabed it was made over (``meta.terrain_sha256``):
    the mission checks it against its own; the server never reads it."""

    def vehicles(self) -> list[str]:
        return list(dict.fromkeys(sm.vehicle for sm in self.submaps))


def prior_map_paths(prior_map: str | list[str] | None) -> list[str]:
    """The store paths of ``server.prior_map`` (one path, a list of them, or none)."""
    if not prior_map:
        return []
    return [prior_map] if isinstance(prior_map, str) else list(prior_map)


def prior_field(paths: list[str], k: int, single: bool | None = None) -> str:
    """The scenario field naming the ``k``-th prior store (``server.prior_map`` or
    ``server.prior_map.<k>``)."""
    return "server.prior_map" if (single if single is not None else len(paths) == 1) else f"server.prior_map.{k}"


def check_prior_maps(paths: list[str], this_mission: str, single: bool | None = None) -> dict[str, str | None]:
    """Everything about the prior stores that would stop a mission, checked before it
    starts (``run``, ``validate`` and sweep planning call this one function): each opens
    as a submap store (``ConfigError`` naming a missing, damaged or foreign file), none
    holds ``this_mission`` itself, no store is listed twice — by another spelling of its
    path or as a copy (the same mission in two stores would be loaded twice) — and the
    prior vehicles fit the graph's key characters. ``single``: the field is one path, not
    a list (default: guessed from ``len(paths)``). Returns each store's recorded seabed
    hash (``PriorMap.seabeds``)."""
    seabeds: dict[str, str | None] = {}
    seen_files: list[tuple[int, str]] = []
    owner: dict[str, tuple[int, str]] = {}
    vehicles: set[tuple[str, str]] = set()
    for k, path in enumerate(paths):
        where = prior_field(paths, k, single)
        for j, earlier in seen_files:
            if os.path.exists(path) and os.path.samefile(path, earlier):
                raise ConfigError(where, f"{path} is the same file as {prior_field(paths, j, single)} "
                                         f"({earlier}): list each prior store once")
        try:
            store = open_store(path, "r")
        except ConfigError as exc:
            raise ConfigError(where, str(exc)) from None
        try:
            seabeds[str(path)] = store.get_meta(META_TERRAIN)
            for mission in store.missions():
                if mission == this_mission:
                    raise ConfigError(where, f"{path}: holds this very mission ({mission!r})")
                if mission in owner:
                    j, earlier = owner[mission]
                    raise ConfigError(where, f"{path} holds mission {mission!r}, which "
                                             f"{prior_field(paths, j, single)} ({earlier}) holds too: "
                                             "the same store listed twice (a copy?); list it once")
                owner[mission] = (k, path)
                vehicles |= {(mission, key[1]) for key in store.keys(mission, DEPTH_PRODUCT)}
        finally:
            store.close()
        seen_files.append((k, path))
    if len(vehicles) > len(PRIOR_KEY_CHARS):
        raise ConfigError("server.prior_map", f"more than {len(PRIOR_KEY_CHARS)} prior vehicles")
    return seabeds


def read_prior_maps(paths: list[str], this_mission: str, single: bool | None = None) -> PriorMap:
    """Read the stores at ``paths``, after :func:`check_prior_maps` (``ConfigError``
    naming the field and the file of a store that cannot be a prior map)."""
    check_prior_maps(paths, this_mission, single)
    vocab = vocabulary_sha256()
    out = PriorMap()
    for path in paths:
        store = open_store(path, "r")
        try:
            same_words = store.get_meta(META_BOW_VOCABULARY) == vocab
            out.seabeds[str(path)] = store.get_meta(META_TERRAIN)
            by_store: dict[tuple, tuple[str, int]] = {}
            for mission in store.missions():
                anchors = store.anchors(mission)
                for store_key in store.keys(mission):
                    sm = store.get(store_key)
                    if not sm.has_depth_grid:  # landmarks, scans, mosaics: no depth to close loops on
                        continue
                    pose, cov, _version = anchors[store_key]
                    prior = PriorSubmap(f"{mission}/{sm.vehicle}", sm.idx, sm.grid, float(sm.t_anchor_s),
                                        np.asarray(sm.anchor_dr, dtype=float), np.asarray(pose, dtype=float),
                                        np.asarray(cov, dtype=float), sm.bow if (same_words and sm.bow) else None,
                                        tuple(store_key))
                    out.submaps.append(prior)
                    by_store[tuple(store_key)] = prior.key
            for c in store.constraints():
                a, b = by_store.get(tuple(c.a)), by_store.get(tuple(c.b))
                if a is not None and b is not None:
                    out.constraints.append((a, b, np.asarray(c.z, dtype=float), np.asarray(c.cov, dtype=float)))
        finally:
            store.close()
    if len(out.vehicles()) > len(PRIOR_KEY_CHARS):
        raise ConfigError("server.prior_map", f"more than {len(PRIOR_KEY_CHARS)} prior vehicles")
    out.anchored = _anchored_nodes(out)
    return out


def _anchored_nodes(prior: PriorMap) -> list[tuple[str, int]]:
    """The most certain submap of each group connected by the stored constraints."""
    parent = {sm.key: sm.key for sm in prior.submaps}

    def root(k: tuple[str, int]) -> tuple[str, int]:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for a, b, _z, _cov in prior.constraints:
        parent[root(a)] = root(b)
    trace = {sm.key: float(np.trace(sm.anchor_cov[:2, :2])) for sm in prior.submaps}
    groups: dict[tuple[str, int], list[tuple[str, int]]] = {}
    for sm in prior.submaps:
        groups.setdefault(root(sm.key), []).append(sm.key)
    return [min(sorted(members), key=lambda k: trace[k]) for members in groups.values()]

"""The submap store: both back-ends keep submaps bit for bit, answer box queries exactly,
update anchors atomically and leave a closed SQLite store as one file (docs/store.md)."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest

from cslam_sim.core.grid import Grid
from cslam_sim.mapping.store import (
    FORMAT_VERSION,
    Constraint,
    MemoryStore,
    SqliteStore,
    open_store,
)
from cslam_sim.mapping.store import sqlite as sqlite_backend
from cslam_sim.mapping.store.base import overlaps
from cslam_sim.mapping.store.sqlite import side_files
from cslam_sim.testing.stored_submaps import make_submap


@pytest.fixture(params=["memory", "sqlite", "sqlite-no-rtree"])
def store(request, tmp_path, monkeypatch):
    """Each back-end; ``sqlite-no-rtree`` is the indexed-columns fallback for SQLite
    builds without the R*Tree module."""
    if request.param == "memory":
        s = MemoryStore()
    else:
        if request.param == "sqlite-no-rtree":
            monkeypatch.setattr(sqlite_backend, "rtree_available", lambda: False)
        s = SqliteStore(tmp_path / "map.sqlite", "w")
        assert s.get_meta("spatial_index") == ("columns" if "no-rtree" in request.param else "rtree")
    yield s
    s.close()


def assert_same(a, b) -> None:
    assert a.key == b.key and a.product == b.product and a.codec == b.codec
    assert a.payload == b.payload
    assert a.grid.z.dtype == b.grid.z.dtype and a.grid.z.shape == b.grid.z.shape
    assert a.grid.z.tobytes() == b.grid.z.tobytes()  # NaN bit patterns included
    assert (a.grid.x0, a.grid.y0, a.grid.resolution_m) == (b.grid.x0, b.grid.y0, b.grid.resolution_m)
    assert a.t_anchor_s == b.t_anchor_s
    for f in ("anchor_dr", "anchor_dr_cov", "anchor", "anchor_cov"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert a.version == b.version and a.bow == b.bow and a.extra == b.extra


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_round_trip_keeps_bytes_grid_and_dtype(store, dtype):
    rng = np.random.default_rng(1)
    sm = make_submap(rng, idx=3, dtype=dtype)
    sm.grid.z[0, 0] = np.float32(np.nan) if dtype == np.float32 else np.nan
    store.put(sm)
    got = store.get(sm.key)
    assert_same(got, sm)
    assert got.grid.z.dtype == np.dtype(dtype)
    assert np.isnan(got.grid.z[0, 0])
    assert sm.key in store and ("m1", "auv0", 4) not in store and len(store) == 1


def test_round_trip_own_submap_without_payload_or_bow(store):
    sm = make_submap(np.random.default_rng(2), payload=None)
    sm.codec, sm.bow, sm.extra = "raw", None, {}
    store.put(sm)
    got = store.get(sm.key)
    assert got.payload is None and got.bow is None and got.extra == {}
    assert_same(got, sm)


def test_sqlite_round_trip_survives_close_and_reopen(tmp_path):
    rng = np.random.default_rng(3)
    sms = [make_submap(rng, vehicle=v, idx=i, x0=100.0 * i) for v in ("a", "b") for i in range(4)]
    with SqliteStore(tmp_path / "m.sqlite", "w") as s:
        for sm in sms:
            s.put(sm)
        s.set_meta("bow_vocabulary_sha256", "ab" * 32)
    with open_store(tmp_path / "m.sqlite") as r:
        assert r.keys() == sorted(sm.key for sm in sms)
        for sm in sms:
            assert_same(r.get(sm.key), sm)
        assert r.get_meta("bow_vocabulary_sha256") == "ab" * 32
        assert r.get_meta("format_version") == str(FORMAT_VERSION)
        with pytest.raises(ValueError, match="read-only"):
            r.put(sms[0])


def test_stored_copy_is_isolated_from_caller_mutation(store):
    sm = make_submap(np.random.default_rng(4))
    before = sm.grid.z.copy()
    store.put(sm)
    sm.grid.z[:] = 0.0
    sm.anchor[:] = 9.0
    got = store.get(sm.key)
    assert got.grid.z.tobytes() == before.tobytes()
    got.grid.z[:] = 1.0
    got.extra["node"] = -1
    again = store.get(sm.key)
    assert again.grid.z.tobytes() == before.tobytes() and again.extra["node"] == 0


def test_put_replaces_a_key_and_its_footprint(store):
    rng = np.random.default_rng(5)
    store.put(make_submap(rng, x0=0.0))
    store.put(make_submap(rng, x0=5000.0))
    assert len(store) == 1
    assert store.query_box(0, 10, 0, 10) == []
    assert store.query_box(5000, 5010, 0, 10) == [("m1", "auv0", "bathy", 0)]


def test_keys_and_missions_are_sorted_and_filtered(store):
    rng = np.random.default_rng(6)
    for m, v, i in [("m2", "b", 1), ("m1", "b", 0), ("m1", "a", 10), ("m1", "a", 2)]:
        store.put(make_submap(rng, mission=m, vehicle=v, idx=i, shape=(4, 4)))
    assert store.keys() == [("m1", "a", "bathy", 2), ("m1", "a", "bathy", 10), ("m1", "b", "bathy", 0), ("m2", "b", "bathy", 1)]
    assert store.keys("m2") == [("m2", "b", "bathy", 1)]
    assert store.missions() == ["m1", "m2"]


def test_box_query_matches_brute_force(store):
    """Footprints on a 0.5 m lattice, so many touch the box edges exactly (closed
    intervals must count them), in two missions."""
    rng = np.random.default_rng(7)
    sms = []
    for k in range(300):
        shape = (int(rng.integers(1, 6)), int(rng.integers(1, 6)))
        sm = make_submap(rng, mission=f"m{k % 2}", vehicle="v", idx=k, shape=shape,
                         x0=float(rng.integers(-400, 400)) / 2, y0=float(rng.integers(-400, 400)) / 2,
                         resolution_m=float(rng.choice([0.5, 1.0, 2.5])))
        store.put(sm)
        sms.append(sm)
    for _ in range(200):
        x0, y0 = rng.integers(-420, 420, 2) / 2
        box = (float(x0), float(x0 + rng.integers(0, 60) / 2), float(y0), float(y0 + rng.integers(0, 60) / 2))
        mission = [None, "m0", "m1"][int(rng.integers(3))]
        want = sorted(sm.key for sm in sms if overlaps(sm.bounds, box)
                      and (mission is None or sm.mission == mission))
        assert store.query_box(*box, mission=mission) == want


def test_box_query_is_exact_below_single_precision(store):
    """The R*Tree keeps float32 bounds; a footprint ending 1e-8 m before the box must
    still be left out, one touching it kept."""
    rng = np.random.default_rng(8)
    store.put(make_submap(rng, idx=0, shape=(1, 1), x0=1000.1 - 5.0, resolution_m=5.0))
    x_max = 1000.1
    assert store.query_box(x_max + 1e-8, x_max + 10, -100, 100) == []
    assert store.query_box(x_max, x_max + 10, -100, 100) == [("m1", "auv0", "bathy", 0)]


def test_placed_box_query_follows_the_anchor_estimate(store):
    rng = np.random.default_rng(9)
    sms = [make_submap(rng, idx=k, shape=(10, 10), x0=100.0 * k) for k in range(40)]
    for sm in sms:
        store.put(sm)
    moves = {}
    for sm in sms[::2]:
        pose = sm.anchor_dr + np.array([rng.uniform(-80, 80), rng.uniform(-80, 80), rng.uniform(-1, 1)])
        moves[sm.key] = (pose, np.eye(3))
        sm.anchor = pose
    store.update_anchors(moves)
    for _ in range(100):
        x0, y0 = rng.uniform(-200, 4200), rng.uniform(-150, 200)
        box = (x0, x0 + rng.uniform(0, 150), y0, y0 + rng.uniform(0, 100))
        assert store.query_box(*box, placed=True) == sorted(
            sm.key for sm in sms if overlaps(sm.placed_bounds, box))
        assert store.query_box(*box) == sorted(sm.key for sm in sms if overlaps(sm.bounds, box))


def test_update_anchors_bumps_versions_all_or_nothing(store):
    rng = np.random.default_rng(10)
    sms = [make_submap(rng, idx=k, shape=(3, 3)) for k in range(5)]
    for sm in sms:
        store.put(sm)
    new = {sm.key: (sm.anchor_dr + [1.0, 2.0, 0.1], np.eye(3) * (k + 1)) for k, sm in enumerate(sms[:3])}
    store.update_anchors(new)
    store.update_anchors({sms[0].key: (np.zeros(3), np.eye(3))})
    got = store.anchors()
    assert [got[sm.key][2] for sm in sms] == [2, 1, 1, 0, 0]
    assert np.array_equal(got[sms[1].key][0], new[sms[1].key][0])
    assert np.array_equal(got[sms[2].key][1], np.eye(3) * 3)
    assert np.array_equal(store.get(sms[1].key).anchor, new[sms[1].key][0])
    assert np.array_equal(store.get(sms[4].key).anchor, sms[4].anchor)
    before = store.anchors()
    bad = {sms[3].key: (np.ones(3), np.eye(3)), ("m1", "auv0", 99): (np.ones(3), np.eye(3))}
    with pytest.raises(KeyError):
        store.update_anchors(bad)
    after = store.anchors()
    assert all(np.array_equal(before[k][0], after[k][0]) and before[k][2] == after[k][2] for k in before)


def test_sqlite_writes_are_one_transaction_each(tmp_path):
    """One put, one update of 50 anchors, one batch of constraints: one COMMIT each."""
    rng = np.random.default_rng(11)
    with SqliteStore(tmp_path / "m.sqlite", "w") as s:
        sms = [make_submap(rng, idx=k, shape=(4, 4)) for k in range(50)]
        statements: list[str] = []
        s._con.set_trace_callback(statements.append)
        s.put(sms[0])
        assert sum(st.strip().upper() == "COMMIT" for st in statements) == 1
        for sm in sms[1:]:
            s.put(sm)
        statements.clear()
        s.update_anchors({sm.key: (sm.anchor + 1.0, np.eye(3)) for sm in sms})
        assert [st.strip().upper() for st in statements if st.strip().upper() in
                ("BEGIN IMMEDIATE", "COMMIT")] == ["BEGIN IMMEDIATE", "COMMIT"]
        statements.clear()
        s.put_constraints([Constraint(sms[k].key, sms[k + 1].key, "odometry", np.ones(3), np.eye(3))
                           for k in range(49)])
        assert sum(st.strip().upper() == "COMMIT" for st in statements) == 1


def test_constraints_round_trip_replace_and_filter(store):
    rng = np.random.default_rng(12)
    a = make_submap(rng, mission="m1", idx=0, shape=(2, 2))
    b = make_submap(rng, mission="m1", idx=1, shape=(2, 2))
    c = make_submap(rng, mission="m2", vehicle="x", idx=0, shape=(2, 2))
    for sm in (a, b, c):
        store.put(sm)
    cov = np.array([[0.5, 0.1, 0.0], [0.1, 0.4, 0.0], [0.0, 0.0, 0.01]])
    edges = [Constraint(c.key, a.key, "loop", np.array([1.5, -2.0, 0.3]), cov),
             Constraint(a.key, b.key, "odometry", np.array([10.0, 0.0, 0.01]), cov * 2),
             Constraint(a.key, b.key, "loop", np.array([9.5, 0.2, 0.02]), cov)]
    store.put_constraints(edges)
    got = store.constraints()
    assert [g.key for g in got] == sorted(e.key for e in edges)
    for g in got:
        e = next(e for e in edges if e.key == g.key)
        assert np.array_equal(g.z, e.z) and np.array_equal(g.cov, e.cov)
    store.put_constraints([Constraint(a.key, b.key, "loop", np.array([9.0, 0.0, 0.0]), cov)])
    got = store.constraints()
    assert len(got) == 3
    assert np.array_equal(next(g for g in got if g.key == (a.key, b.key, "loop")).z, [9.0, 0.0, 0.0])
    assert [g.key for g in store.constraints("m2")] == [(c.key, a.key, "loop")]
    with pytest.raises(ValueError):
        store.put_constraints([Constraint(a.key, b.key, "gps", np.zeros(3), np.eye(3))])


def test_meta_and_invalid_submaps(store):
    store.set_meta("bow_vocabulary_sha256", "f" * 64)
    assert store.get_meta("bow_vocabulary_sha256") == "f" * 64
    assert store.get_meta("absent") is None
    assert store.get_meta("format_version") == str(FORMAT_VERSION)
    with pytest.raises(ValueError):
        store.set_meta("format_version", "2")
    sm = make_submap(np.random.default_rng(13), shape=(2, 2))
    sm.grid = Grid(z=np.zeros((2, 2), dtype=np.int16), x0=0.0, y0=0.0, resolution_m=1.0)
    with pytest.raises(ValueError, match="dtype"):
        store.put(sm)
    sm = make_submap(np.random.default_rng(13), shape=(2, 2))
    sm.extra = {"x": object()}
    with pytest.raises(ValueError, match="JSON"):
        store.put(sm)
    assert len(store) == 0
    with pytest.raises(KeyError):
        store.get(("m1", "auv0", 0))


def test_closed_store_leaves_one_file(tmp_path):
    path = tmp_path / "map.sqlite"
    s = SqliteStore(path, "w")
    s.put(make_submap(np.random.default_rng(14)))
    assert side_files(path)  # WAL while running
    probe = sqlite3.connect(path)
    assert probe.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    probe.close()
    s.close()
    assert side_files(path) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["map.sqlite"]
    r = open_store(path)
    assert len(r) == 1 and side_files(path) == []
    r.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.sqlite"]
    a = open_store(path, "a")
    a.put(make_submap(np.random.default_rng(15), idx=1))
    a.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.sqlite"]
    assert len(open_store(path)) == 2


def test_damaged_blob_is_caught_by_the_row_checksum(tmp_path):
    path = tmp_path / "map.sqlite"
    with SqliteStore(path, "w") as s:
        s.put(make_submap(np.random.default_rng(16)))
    con = sqlite3.connect(path)
    blob = bytearray(con.execute("SELECT grid_z FROM submaps").fetchone()[0])
    blob[100] ^= 0xFF
    con.execute("UPDATE submaps SET grid_z = ?", (bytes(blob),))
    con.commit()
    con.close()
    from cslam_sim.errors import ConfigError

    with open_store(path) as r, pytest.raises(ConfigError, match="damaged"):
        r.get(("m1", "auv0", 0))


def test_placed_bounds_is_the_moved_extent():
    """The placed footprint is the bounding box of the extent's corners moved by the
    correction anchor ⊕ anchor_dr⁻¹ (as ``se2`` computes it)."""
    from cslam_sim.core import se2
    from cslam_sim.mapping.store.base import correction, placed_bounds

    rng = np.random.default_rng(17)
    bounds = (0.0, 10.0, 5.0, 20.0)
    corners = np.array([[0.0, 5.0], [10.0, 5.0], [0.0, 20.0], [10.0, 20.0]])
    for _ in range(50):
        dr, est = rng.normal(size=3) * [50, 50, 2], rng.normal(size=3) * [50, 50, 2]
        moved = se2.transform_points(correction(dr, est), corners)
        want = (moved[:, 0].min(), moved[:, 0].max(), moved[:, 1].min(), moved[:, 1].max())
        np.testing.assert_allclose(placed_bounds(bounds, dr, est), want, atol=1e-9)
    assert placed_bounds(bounds, np.array([1.0, 2.0, 0.3]), np.array([1.0, 2.0, 0.3])) == bounds


def test_reader_beside_a_live_writer(tmp_path):
    """Export while the server writes: a read-only open sees the committed submaps, the
    writer carries on, and after both close one file remains."""
    path = tmp_path / "map.sqlite"
    rng = np.random.default_rng(18)
    writer = SqliteStore(path, "w")
    for k in range(3):
        writer.put(make_submap(rng, idx=k, shape=(5, 5)))
    reader = open_store(path)
    assert len(reader) == 3
    writer.put(make_submap(rng, idx=3, shape=(5, 5)))
    assert len(reader) == 4  # autocommit reader: each query sees the last commit
    reader.close()
    writer.put(make_submap(rng, idx=4, shape=(5, 5)))
    writer.close()
    assert side_files(path) == [] and len(open_store(path)) == 5


def test_big_endian_grid_is_stored_as_native_float32(store):
    sm = make_submap(np.random.default_rng(19), shape=(6, 7))
    want = sm.grid.z.copy()
    sm.grid = sm.grid.with_z(want.astype(">f4"))
    store.put(sm)
    got = store.get(sm.key).grid.z
    assert got.dtype == np.float32 and got.dtype.isnative
    assert got.tobytes() == want.tobytes()


def test_copy_store_memory_to_file_keeps_everything(tmp_path):
    """A run's in-memory store copied into map.sqlite (and a memory store pickles, as
    sweeps on processes need)."""
    import pickle

    from cslam_sim.mapping.store import copy_store

    rng = np.random.default_rng(20)
    mem = MemoryStore()
    sms = [make_submap(rng, idx=k, shape=(8, 8), x0=50.0 * k) for k in range(4)]
    for sm in sms:
        mem.put(sm)
    mem.update_anchors({sms[1].key: (np.array([1.0, 2.0, 0.5]), np.eye(3))})
    mem.put_constraints([Constraint(sms[0].key, sms[1].key, "odometry", np.ones(3), np.eye(3))])
    mem.set_meta("bow_vocabulary_sha256", "c" * 64)
    mem = pickle.loads(pickle.dumps(mem))
    with SqliteStore(tmp_path / "map.sqlite", "w") as s:
        copy_store(mem, s)
    with open_store(tmp_path / "map.sqlite") as r:
        for key in mem.keys(None):
            assert_same(r.get(key), mem.get(key))
        assert r.get(sms[1].key).version == 1
        assert [c.key for c in r.constraints()] == [c.key for c in mem.constraints()]
        assert r.get_meta("bow_vocabulary_sha256") == "c" * 64
        assert r.meta_keys() == ["bow_vocabulary_sha256", "created_by", "format_version",
                                 "spatial_index"]


def test_a_format_1_store_opens_read_only_with_four_part_keys():
    """A store of the bathymetry-only release: keys gain the product (``bathy``), its
    grids and constraints read as written, and writing to it is refused (a copy would be
    converted, never the file in place)."""
    from pathlib import Path

    from cslam_sim.errors import ConfigError
    from cslam_sim.mapping.store import open_store

    path = Path(__file__).parents[2] / "data" / "store_v1" / "map.sqlite"
    with open_store(path) as store:
        assert store.format_version == 1 and len(store) == 16
        keys = store.keys()
        assert {k[2] for k in keys} == {"bathy"} and {k[1] for k in keys} == {"a", "b"}
        assert store.keys(product="landmarks") == []
        sm = store.get(keys[0])
        assert sm.grid is not None and sm.content is None and np.isfinite(sm.grid.z).any()
        assert store.get(("v1fixture/seed1", "a", 0)).key == ("v1fixture/seed1", "a", "bathy", 0)  # old 3-part keys still work
        cons = store.constraints()
        assert len(cons) == 17 and all(len(c.a) == 4 and c.a[2] == "bathy" for c in cons)
        assert sum(c.kind == "loop" for c in cons) == 3
    with pytest.raises(ConfigError, match="format_version 1"):
        open_store(path, "a")

"""``SqliteStore``: the submap store in one SQLite file (``map.sqlite``; docs/store.md).

Standard-library ``sqlite3`` only. Layout (``FORMAT_VERSION`` 2):

- ``meta(key, value)``: ``format_version``, ``created_by``, ``spatial_index`` (``rtree``
  or ``columns``) and whatever the caller sets (e.g. ``bow_vocabulary_sha256``, ``crs``);
- ``submaps``: one row per product, unique by ``(mission, vehicle, product, idx)``: key,
  codec, the payload as received (NULL for the server's own), the decoded grid of a grid
  product (shape, dtype, origin, resolution and the raw little-endian bytes of ``z``, so
  NaN and dtype survive bit for bit; all NULL for a product without a grid), the decoded
  ``content`` of a product without a grid (its kind's own bytes), the navigation header
  (anchor time, DR pose, 9 DR covariance values), the footprint bounds, the BoW histogram
  (packed word ids and weights), ``extra`` as JSON and a CRC-32 of the row's blobs
  (checked on every read);
- ``anchors``: the current estimate per product (pose, 9 covariance values, ``version``,
  placed footprint), rewritten in one transaction per optimisation;
- ``constraints``: pose-graph edges between products, one per ``(a, b, kind)``;
- ``footprints`` / ``placed_footprints``: R*Tree indexes of the stored and the placed
  footprints (indexed bound columns when this SQLite lacks the R*Tree module).

Format 1 (the bathymetry-only store of the first release: no product in the unique key
of ``anchors`` and ``constraints``, no ``content``, every grid column NOT NULL) opens
read-only, every row a ``bathy`` product; writing to one is refused.

Integrity: WAL with ``synchronous=NORMAL`` while writing and one transaction per call,
so a killed writer's file opens at its last commit; ``close()`` checkpoints the log back
into the file and leaves journal mode DELETE, so a closed store is one self-contained
file. ``open_store`` refuses missing, non-SQLite, truncated, corrupted, foreign or newer
files with a ``ConfigError`` naming the file.
"""

from __future__ import annotations

import json
import os
import sqlite3
import struct
import zlib
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Self
from urllib.parse import quote

import numpy as np

from cslam_sim.core.grid import Grid
from cslam_sim.errors import ConfigError, write_failure
from cslam_sim.mapping.store.base import (
    FORMAT_VERSION,
    GRID_DTYPES,
    LEGACY_PRODUCT,
    Constraint,
    StoredSubmap,
    SubmapKey,
    as_key,
    check_box,
    check_constraint,
    check_submap,
    cov3,
    placed_bounds,
    pose3,
)

SQLITE_MAGIC = b"SQLite format 3\x00"
SIDE_SUFFIXES = ("-wal", "-shm", "-journal")
TABLES = ("meta", "submaps", "anchors", "constraints")
LEGACY_FORMAT = 1
"""The bathymetry-only layout, read but not written."""


def _cov_cols(prefix: str) -> list[str]:
    return [f"{prefix}{i}{j}" for i in range(3) for j in range(3)]


DR_COV = _cov_cols("dr_c")
COV = _cov_cols("c")

SCHEMA = f"""
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE submaps (
    id INTEGER PRIMARY KEY,
    mission TEXT NOT NULL, vehicle TEXT NOT NULL, idx INTEGER NOT NULL,
    product TEXT NOT NULL, codec TEXT NOT NULL,
    t_anchor_s REAL NOT NULL, dr_x REAL NOT NULL, dr_y REAL NOT NULL, dr_yaw REAL NOT NULL,
    {", ".join(c + " REAL NOT NULL" for c in DR_COV)},
    x_min REAL NOT NULL, x_max REAL NOT NULL, y_min REAL NOT NULL, y_max REAL NOT NULL,
    grid_rows INTEGER, grid_cols INTEGER, grid_dtype TEXT,
    grid_x0 REAL, grid_y0 REAL, grid_resolution_m REAL,
    extra TEXT NOT NULL, crc32 INTEGER NOT NULL,
    payload BLOB, content BLOB, bow_words BLOB, bow_weights BLOB, grid_z BLOB,
    UNIQUE (mission, vehicle, product, idx)
);
CREATE TABLE anchors (
    id INTEGER PRIMARY KEY,
    mission TEXT NOT NULL, vehicle TEXT NOT NULL, product TEXT NOT NULL, idx INTEGER NOT NULL,
    x REAL NOT NULL, y REAL NOT NULL, yaw REAL NOT NULL,
    {", ".join(c + " REAL NOT NULL" for c in COV)},
    version INTEGER NOT NULL,
    px_min REAL NOT NULL, px_max REAL NOT NULL, py_min REAL NOT NULL, py_max REAL NOT NULL,
    UNIQUE (mission, vehicle, product, idx)
);
CREATE TABLE constraints (
    a_mission TEXT NOT NULL, a_vehicle TEXT NOT NULL, a_product TEXT NOT NULL, a_idx INTEGER NOT NULL,
    b_mission TEXT NOT NULL, b_vehicle TEXT NOT NULL, b_product TEXT NOT NULL, b_idx INTEGER NOT NULL,
    kind TEXT NOT NULL, zx REAL NOT NULL, zy REAL NOT NULL, zyaw REAL NOT NULL,
    {", ".join(c + " REAL NOT NULL" for c in COV)},
    PRIMARY KEY (a_mission, a_vehicle, a_product, a_idx, b_mission, b_vehicle, b_product, b_idx, kind)
);
"""
RTREE_SCHEMA = """
CREATE VIRTUAL TABLE footprints USING rtree(id, x_min, x_max, y_min, y_max);
CREATE VIRTUAL TABLE placed_footprints USING rtree(id, x_min, x_max, y_min, y_max);
"""
COLUMN_INDEX_SCHEMA = """
CREATE INDEX submaps_x_min ON submaps (x_min);
CREATE INDEX anchors_px_min ON anchors (px_min);
"""

SUBMAP_COLS = ["id", "mission", "vehicle", "idx", "product", "codec", "t_anchor_s", "dr_x",
               "dr_y", "dr_yaw", *DR_COV, "x_min", "x_max", "y_min", "y_max", "grid_rows",
               "grid_cols", "grid_dtype", "grid_x0", "grid_y0", "grid_resolution_m", "extra",
               "crc32", "payload", "content", "bow_words", "bow_weights", "grid_z"]
"""Small columns first: SQLite reads a row's fields in order, so the blobs (overflow
pages) at the end are not touched by queries of the header or bounds."""
ANCHOR_COLS = ["id", "mission", "vehicle", "product", "idx", "x", "y", "yaw", *COV, "version",
               "px_min", "px_max", "py_min", "py_max"]
CONSTRAINT_COLS = ["a_mission", "a_vehicle", "a_product", "a_idx", "b_mission", "b_vehicle",
                   "b_product", "b_idx", "kind", "zx", "zy", "zyaw", *COV]
LEGACY_CONSTRAINT_COLS = [f"'{LEGACY_PRODUCT}'" if c in ("a_product", "b_product") else c for c in CONSTRAINT_COLS]
"""Format 1's constraint columns, read as format 2's (every product a submap)."""
_INSERT_SUBMAP = (f"INSERT INTO submaps ({', '.join(SUBMAP_COLS)}) "
                  f"VALUES ({', '.join('?' * len(SUBMAP_COLS))})")
_INSERT_ANCHOR = (f"INSERT INTO anchors ({', '.join(ANCHOR_COLS)}) "
                  f"VALUES ({', '.join('?' * len(ANCHOR_COLS))})")
_UPSERT_CONSTRAINT = (f"INSERT OR REPLACE INTO constraints ({', '.join(CONSTRAINT_COLS)}) "
                      f"VALUES ({', '.join('?' * len(CONSTRAINT_COLS))})")
_KEY_WHERE = "mission = ? AND vehicle = ? AND product = ? AND idx = ?"


def _select_submap(format_version: int) -> str:
    """The row of one product with its anchor; format 1 has no ``content`` column."""
    cols = [("NULL" if (c == "content" and format_version == LEGACY_FORMAT) else "s." + c)
            for c in SUBMAP_COLS]
    return (f"SELECT {', '.join(cols)}, a.x, a.y, a.yaw, "
            f"{', '.join('a.' + c for c in COV)}, a.version "
            "FROM submaps s JOIN anchors a ON a.id = s.id "
            "WHERE s.mission = ? AND s.vehicle = ? AND s.product = ? AND s.idx = ?")


def _row_crc(*parts: bytes | str | None) -> int:
    """CRC-32 over a row's blobs and JSON (``None`` parts marked as such), so damage
    inside a blob, which SQLite's own checks cannot see, is caught on read."""
    crc = 0
    for part in parts:
        if part is None:
            crc = zlib.crc32(b"\x00N", crc)
        else:
            data = part.encode() if isinstance(part, str) else bytes(part)
            crc = zlib.crc32(data, zlib.crc32(struct.pack("<Q", len(data)), crc))
    return crc


def rtree_available() -> bool:
    """Whether this Python's SQLite has the R*Tree module."""
    con = sqlite3.connect(":memory:")
    try:
        con.execute("CREATE VIRTUAL TABLE t USING rtree(id, a, b)")
        return True
    except sqlite3.OperationalError:
        return False
    finally:
        con.close()


def side_files(path: str | Path) -> list[Path]:
    """The SQLite side files (``-wal``, ``-shm``, ``-journal``) present beside ``path``."""
    return [Path(f"{path}{s}") for s in SIDE_SUFFIXES if Path(f"{path}{s}").exists()]


class SqliteStore:
    """The submap store in one SQLite file. ``mode``: ``"w"`` creates a new store
    (replacing any file at ``path``), ``"a"`` opens an existing store for writing (or
    creates it), ``"r"`` opens read-only. Existing files are validated as by
    ``open_store``."""

    def __init__(self, path: str | Path, mode: str = "a") -> None:
        if mode not in ("w", "a", "r"):
            raise ValueError(f"mode must be 'w', 'a' or 'r', got {mode!r}")
        self.path = Path(path)
        self.mode = mode
        self.writable = mode != "r"
        self._con: sqlite3.Connection | None = None
        before = set(side_files(self.path))
        self.format_version = FORMAT_VERSION
        """The file's layout version (1: the bathymetry-only store, read-only)."""
        try:
            if mode == "w" or (mode == "a" and not self.path.exists()):
                self._create()
            else:
                validate_store_file(self.path)
                if mode == "r":
                    _fold_log(self.path)
                self._con = _connect(self.path, read_only=mode == "r")
                self.format_version = _check_contents(self._con, self.path)
                if self.writable and self.format_version < FORMAT_VERSION:
                    raise ConfigError(str(self.path), f"format_version {self.format_version} (the "
                                      "bathymetry-only store) is read, not extended: open it "
                                      "read-only, or copy it into a new store (copy_store)")
                if self.writable:
                    self._start_wal()
            self._rtree = self._has_rtree()
            self._select_sql = _select_submap(self.format_version)
        except sqlite3.DatabaseError as exc:
            with suppress(sqlite3.Error):
                self.close()
            if self.writable and write_failure(exc) is not None:
                raise  # a full disk, not a bad file: the caller names what it was writing
            raise ConfigError(str(self.path), f"corrupted or unreadable store ({exc})") from None
        except ConfigError:
            self.close()
            if mode == "r":
                _drop_empty_side_files(self.path, before)
            raise

    # -- opening and closing ---------------------------------------------------------------
    def _create(self) -> None:
        from cslam_sim import __version__

        for p in [self.path, *side_files(self.path)]:
            if p.exists():
                p.unlink()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._con = _connect(self.path, read_only=False)
        self._start_wal()
        rtree = rtree_available()
        with self._transaction():
            for stmt in (SCHEMA + (RTREE_SCHEMA if rtree else COLUMN_INDEX_SCHEMA)).split(";"):
                if stmt.strip():
                    self._con.execute(stmt)
            self._con.executemany("INSERT INTO meta (key, value) VALUES (?, ?)", [
                ("format_version", str(FORMAT_VERSION)),
                ("created_by", f"cslam_sim {__version__}"),
                ("spatial_index", "rtree" if rtree else "columns"),
            ])

    def _start_wal(self) -> None:
        assert self._con is not None
        mode = self._con.execute("PRAGMA journal_mode=WAL").fetchone()[0]
        if str(mode).lower() != "wal":
            raise ConfigError(str(self.path), f"cannot switch the store to WAL mode (got {mode})")
        self._con.execute("PRAGMA synchronous=NORMAL")

    def _has_rtree(self) -> bool:
        con = self._require()
        names = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "footprints" not in names:
            return False
        try:
            con.execute("SELECT id FROM footprints LIMIT 1").fetchall()
            return True
        except sqlite3.OperationalError:  # written by a SQLite with R*Tree, read without it
            if self.writable:
                raise ConfigError(str(self.path), "the store uses an R*Tree index and this "
                                  "SQLite has no R*Tree module; open it read-only") from None
            return False

    def close(self) -> None:
        """Fold the write-ahead log into the file and leave journal mode DELETE, so no
        ``-wal``/``-shm`` files remain (every call already committed). Idempotent."""
        con, self._con = self._con, None
        if con is None:
            return
        try:
            if self.writable:
                try:
                    con.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
                    con.execute("PRAGMA journal_mode=DELETE").fetchall()
                except sqlite3.OperationalError:
                    pass  # another connection holds the file: the log stays for the next open
        finally:
            con.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _require(self) -> sqlite3.Connection:
        if self._con is None:
            raise ValueError(f"{self.path}: the store is closed")
        return self._con

    def _writer(self) -> sqlite3.Connection:
        con = self._require()
        if not self.writable:
            raise ValueError(f"{self.path}: the store is open read-only")
        return con

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        con = self._writer()
        con.execute("BEGIN IMMEDIATE")
        try:
            yield con
        except BaseException:
            with suppress(sqlite3.Error):  # a full disk may have ended the transaction already
                con.execute("ROLLBACK")
            raise
        try:
            con.execute("COMMIT")
        except sqlite3.Error:
            with suppress(sqlite3.Error):
                con.execute("ROLLBACK")
            raise

    # -- submaps ---------------------------------------------------------------------------
    def put(self, sm: StoredSubmap) -> None:
        """Insert or replace one product and its anchor row: one transaction."""
        s = check_submap(sm)
        bounds = s.bounds
        placed = placed_bounds(bounds, s.anchor_dr, s.anchor)
        if s.bow is None:
            words = weights = None
        else:
            words = np.fromiter(s.bow.keys(), dtype="<i8", count=len(s.bow)).tobytes()
            weights = np.fromiter(s.bow.values(), dtype="<f8", count=len(s.bow)).tobytes()
        grid_cols: dict[str, object] = dict.fromkeys(
            ("grid_rows", "grid_cols", "grid_dtype", "grid_x0", "grid_y0", "grid_resolution_m"))
        z_bytes = None
        if s.grid is not None:
            z = s.grid.z
            z_bytes = z.astype(z.dtype.newbyteorder("<"), copy=False).tobytes()
            grid_cols = {"grid_rows": z.shape[0], "grid_cols": z.shape[1],
                         "grid_dtype": z.dtype.newbyteorder("<").str, "grid_x0": s.grid.x0,
                         "grid_y0": s.grid.y0, "grid_resolution_m": s.grid.resolution_m}
        extra = json.dumps(s.extra, sort_keys=True)
        crc = _row_crc(z_bytes, s.payload, words, weights, extra, s.content)
        with self._transaction() as con:
            self._delete(con, s.key)
            row = {
                "id": None, "mission": s.mission, "vehicle": s.vehicle, "idx": s.idx,
                "product": s.product, "codec": s.codec, "t_anchor_s": s.t_anchor_s,
                "dr_x": s.anchor_dr[0], "dr_y": s.anchor_dr[1], "dr_yaw": s.anchor_dr[2],
                **dict(zip(DR_COV, s.anchor_dr_cov.ravel().tolist())),
                **dict(zip(("x_min", "x_max", "y_min", "y_max"), bounds)),
                **grid_cols, "extra": extra, "crc32": crc, "payload": s.payload,
                "content": s.content, "bow_words": words, "bow_weights": weights,
                "grid_z": z_bytes,
            }
            cur = con.execute(_INSERT_SUBMAP, [float(row[c]) if isinstance(row[c], np.floating)
                                               else row[c] for c in SUBMAP_COLS])
            rid = cur.lastrowid
            con.execute(_INSERT_ANCHOR, (rid, *s.key, *s.anchor.tolist(),
                                         *s.anchor_cov.ravel().tolist(), s.version, *placed))
            if self._rtree:
                con.execute("INSERT INTO footprints VALUES (?, ?, ?, ?, ?)", (rid, *bounds))
                con.execute("INSERT INTO placed_footprints VALUES (?, ?, ?, ?, ?)", (rid, *placed))

    def _delete(self, con: sqlite3.Connection, key: SubmapKey) -> None:
        row = con.execute(f"SELECT id FROM submaps WHERE {_KEY_WHERE}", key).fetchone()
        if row is None:
            return
        for table in ("submaps", "anchors") + (("footprints", "placed_footprints")
                                               if self._rtree else ()):
            con.execute(f"DELETE FROM {table} WHERE id = ?", (row[0],))

    def get(self, key: SubmapKey) -> StoredSubmap:
        k = as_key(key)
        row = self._require().execute(self._select_sql, k).fetchone()
        if row is None:
            raise KeyError(key)
        return self._decode(row)

    def _decode(self, row: tuple) -> StoredSubmap:
        n = len(SUBMAP_COLS)
        s = dict(zip(SUBMAP_COLS, row[:n]))
        a = row[n:]
        key = (s["mission"], s["vehicle"], s["product"], s["idx"])
        try:
            parts = [s["grid_z"], s["payload"], s["bow_words"], s["bow_weights"], s["extra"]]
            if self.format_version > LEGACY_FORMAT:
                parts.append(s["content"])
            if _row_crc(*parts) != s["crc32"]:
                raise ValueError("checksum mismatch")
            grid = None
            if s["grid_z"] is not None:
                dtype = np.dtype(s["grid_dtype"])
                rows, cols = int(s["grid_rows"]), int(s["grid_cols"])
                if dtype.newbyteorder("=") not in GRID_DTYPES or len(s["grid_z"]) != rows * cols * dtype.itemsize:
                    raise ValueError("grid bytes do not match its shape and dtype")
                z = np.frombuffer(s["grid_z"], dtype=dtype).astype(dtype.newbyteorder("="))
                grid = Grid(z=z.reshape(rows, cols), x0=s["grid_x0"], y0=s["grid_y0"],
                            resolution_m=s["grid_resolution_m"])
            bow = None
            if s["bow_words"] is not None:
                words = np.frombuffer(s["bow_words"], dtype="<i8")
                weights = np.frombuffer(s["bow_weights"], dtype="<f8")
                if len(words) != len(weights):
                    raise ValueError("BoW word and weight counts differ")
                bow = dict(zip(words.tolist(), weights.tolist()))
            extra = json.loads(s["extra"])
        except (TypeError, ValueError) as exc:
            raise ConfigError(str(self.path), f"submap {key} is damaged ({exc})") from None
        return StoredSubmap(
            mission=s["mission"], vehicle=s["vehicle"], idx=int(s["idx"]), product=s["product"],
            codec=s["codec"], payload=None if s["payload"] is None else bytes(s["payload"]),
            grid=grid, t_anchor_s=float(s["t_anchor_s"]),
            anchor_dr=np.array([s["dr_x"], s["dr_y"], s["dr_yaw"]], dtype=float),
            anchor_dr_cov=np.array([s[c] for c in DR_COV], dtype=float).reshape(3, 3),
            anchor=np.array(a[:3], dtype=float), anchor_cov=np.array(a[3:12], dtype=float).reshape(3, 3),
            version=int(a[12]), bow=bow, extra=extra,
            content=None if s["content"] is None else bytes(s["content"]),
            footprint=None if grid is not None else (float(s["x_min"]), float(s["x_max"]),
                                                     float(s["y_min"]), float(s["y_max"])),
        )

    def __contains__(self, key: object) -> bool:
        try:
            k = as_key(key)
        except KeyError:
            return False
        return self._require().execute(f"SELECT 1 FROM submaps WHERE {_KEY_WHERE}", k).fetchone() is not None

    def __len__(self) -> int:
        return int(self._require().execute("SELECT COUNT(*) FROM submaps").fetchone()[0])

    def keys(self, mission: str | None = None, product: str | None = None) -> list[SubmapKey]:
        sql, params = "SELECT mission, vehicle, product, idx FROM submaps", []
        where = [(c, v) for c, v in (("mission", mission), ("product", product)) if v is not None]
        if where:
            sql += " WHERE " + " AND ".join(f"{c} = ?" for c, _ in where)
            params = [v for _, v in where]
        rows = self._require().execute(sql, params).fetchall()
        return sorted((m, v, p, int(i)) for m, v, p, i in rows)

    def missions(self) -> list[str]:
        return sorted(r[0] for r in self._require().execute("SELECT DISTINCT mission FROM submaps"))

    def query_box(self, x_min: float, x_max: float, y_min: float, y_max: float,
                  mission: str | None = None, *, placed: bool = False) -> list[SubmapKey]:
        """Keys whose (stored, or with ``placed`` the moved) footprint overlaps the closed
        box, sorted. The R*Tree (single precision, rounded outwards) narrows the search;
        the exact double-precision bounds decide."""
        bx0, bx1, by0, by1 = check_box(x_min, x_max, y_min, y_max)
        table, cols, index = (("anchors", ("px_min", "px_max", "py_min", "py_max"), "placed_footprints")
                              if placed else ("submaps", ("x_min", "x_max", "y_min", "y_max"), "footprints"))
        exact = (f"t.{cols[0]} <= :x1 AND t.{cols[1]} >= :x0 AND "
                 f"t.{cols[2]} <= :y1 AND t.{cols[3]} >= :y0")
        # the key from the submaps row (format 1's anchors have no product column)
        sql = f"SELECT s.mission, s.vehicle, s.product, s.idx FROM {table} t JOIN submaps s ON s.id = t.id"
        if self._rtree:
            sql += (f" JOIN {index} r ON r.id = t.id WHERE r.x_min <= :x1 AND r.x_max >= :x0 "
                    f"AND r.y_min <= :y1 AND r.y_max >= :y0 AND {exact}")
        else:
            sql += f" WHERE {exact}"
        params: dict[str, object] = {"x0": bx0, "x1": bx1, "y0": by0, "y1": by1}
        if mission is not None:
            sql += " AND s.mission = :mission"
            params["mission"] = mission
        return sorted((m, v, p, int(i)) for m, v, p, i in self._require().execute(sql, params))

    # -- anchors ---------------------------------------------------------------------------
    def update_anchors(self, anchors: dict[SubmapKey, tuple[np.ndarray, np.ndarray]]) -> None:
        """Set every ``(pose, cov)`` and bump each version, all in one transaction; an
        unknown key raises ``KeyError`` and changes nothing."""
        new = [(as_key(k), pose3(p, f"anchor of {k}"), cov3(c, f"anchor covariance of {k}"))
               for k, (p, c) in anchors.items()]
        sets = ", ".join(f"{c} = ?" for c in ["x", "y", "yaw", *COV, "px_min", "px_max",
                                               "py_min", "py_max"])
        with self._transaction() as con:
            rows, rtree_rows = [], []
            for key, pose, cov in new:
                found = con.execute("SELECT id, dr_x, dr_y, dr_yaw, x_min, x_max, y_min, y_max "
                                    f"FROM submaps WHERE {_KEY_WHERE}", key).fetchone()
                if found is None:
                    raise KeyError(key)
                rid = found[0]
                placed = placed_bounds(tuple(found[4:8]), np.array(found[1:4], dtype=float), pose)
                rows.append((*pose.tolist(), *cov.ravel().tolist(), *placed, rid))
                rtree_rows.append((*placed, rid))
            con.executemany(f"UPDATE anchors SET {sets}, version = version + 1 WHERE id = ?", rows)
            if self._rtree:
                con.executemany("UPDATE placed_footprints SET x_min = ?, x_max = ?, y_min = ?, "
                                "y_max = ? WHERE id = ?", rtree_rows)

    def anchors(self, mission: str | None = None) -> dict[SubmapKey, tuple[np.ndarray, np.ndarray, int]]:
        sql = (f"SELECT s.mission, s.vehicle, s.product, s.idx, a.x, a.y, a.yaw, "
               f"{', '.join('a.' + c for c in COV)}, a.version FROM anchors a JOIN submaps s ON s.id = a.id")
        rows = (self._require().execute(sql).fetchall() if mission is None else
                self._require().execute(sql + " WHERE s.mission = ?", (mission,)).fetchall())
        out = {}
        for r in sorted(rows, key=lambda r: (r[0], r[1], r[2], r[3])):
            out[(r[0], r[1], r[2], int(r[3]))] = (np.array(r[4:7], dtype=float),
                                                  np.array(r[7:16], dtype=float).reshape(3, 3), int(r[16]))
        return out

    # -- constraints -----------------------------------------------------------------------
    def put_constraints(self, cs: list[Constraint]) -> None:
        checked = [check_constraint(c) for c in cs]
        with self._transaction() as con:
            con.executemany(_UPSERT_CONSTRAINT, [
                (*c.a, *c.b, c.kind, *c.z.tolist(), *c.cov.ravel().tolist()) for c in checked])

    def constraints(self, mission: str | None = None) -> list[Constraint]:
        cols = CONSTRAINT_COLS if self.format_version > LEGACY_FORMAT else LEGACY_CONSTRAINT_COLS
        sql = f"SELECT {', '.join(cols)} FROM constraints"
        con = self._require()
        rows = (con.execute(sql).fetchall() if mission is None else
                con.execute(sql + " WHERE a_mission = ? OR b_mission = ?", (mission, mission)).fetchall())
        out = [Constraint(a=(r[0], r[1], r[2], int(r[3])), b=(r[4], r[5], r[6], int(r[7])), kind=r[8],
                          z=np.array(r[9:12], dtype=float), cov=np.array(r[12:21], dtype=float).reshape(3, 3))
               for r in rows]
        return sorted(out, key=lambda c: c.key)

    # -- meta ------------------------------------------------------------------------------
    def set_meta(self, key: str, value: str) -> None:
        if key == "format_version":
            raise ValueError("format_version is set by the store")
        with self._transaction() as con:
            con.execute("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)", (str(key), str(value)))

    def get_meta(self, key: str) -> str | None:
        row = self._require().execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return None if row is None else str(row[0])

    def meta_keys(self) -> list[str]:
        return sorted(r[0] for r in self._require().execute("SELECT key FROM meta"))


# -- opening and validation --------------------------------------------------------------------

def open_store(path: str | Path, mode: str = "r") -> SqliteStore:
    """Open an existing store (``"r"`` read-only, ``"a"`` to add to it). Missing,
    non-SQLite, truncated, corrupted, foreign (no ``meta.format_version``) or newer files
    raise ``ConfigError(str(path), ...)``."""
    path = Path(path)
    if mode not in ("r", "a"):
        raise ValueError(f"open_store mode must be 'r' or 'a', got {mode!r}")
    if not path.exists():
        raise ConfigError(str(path), "no such store file")
    return SqliteStore(path, mode)


def _connect(path: Path, read_only: bool) -> sqlite3.Connection:
    if read_only:
        uri = f"file:{quote(str(path.resolve()))}?mode=ro"
        return sqlite3.connect(uri, uri=True, isolation_level=None)
    return sqlite3.connect(str(path), isolation_level=None)


def validate_store_file(path: Path) -> None:
    """File-level checks before SQLite reads anything: a regular file, the SQLite magic,
    and (when no write-ahead log holds newer pages) the size its header promises."""
    if not path.exists():
        raise ConfigError(str(path), "no such store file")
    if not path.is_file():
        raise ConfigError(str(path), "not a file")
    size = path.stat().st_size
    with path.open("rb") as fh:
        head = fh.read(100)
    if len(head) < len(SQLITE_MAGIC) or head[:len(SQLITE_MAGIC)] != SQLITE_MAGIC:
        raise ConfigError(str(path), "not an SQLite submap store (no SQLite header)")
    if len(head) < 100:
        raise ConfigError(str(path), f"truncated: {size} bytes, shorter than the SQLite header")
    page_size = struct.unpack(">H", head[16:18])[0]
    page_size = 65536 if page_size == 1 else page_size
    n_pages = struct.unpack(">I", head[28:32])[0]
    wal = Path(f"{path}-wal")
    if page_size < 512 or page_size & (page_size - 1):
        raise ConfigError(str(path), f"corrupted: invalid SQLite page size {page_size}")
    # the in-header page count is valid only when its "valid-for" counter matches the
    # change counter (SQLite >= 3.7.0 keeps them equal)
    count_valid = head[92:96] == head[24:28]
    no_log = not wal.exists() or wal.stat().st_size == 0
    if count_valid and no_log and n_pages and size < n_pages * page_size:
        raise ConfigError(str(path), f"truncated: {size} of {n_pages * page_size} bytes")


def _fold_log(path: Path) -> None:
    """Before a read-only open: if a killed writer left a write-ahead log (or a hot
    journal), let SQLite recover the last committed state into the file and drop the side
    files. Skipped quietly when the file is not writable or another writer holds it."""
    if not side_files(path) or not os.access(path, os.W_OK) or not os.access(path.parent, os.W_OK):
        return
    wal, journal = Path(f"{path}-wal"), Path(f"{path}-journal")
    if not journal.exists() and (not wal.exists() or wal.stat().st_size == 0):
        return  # an empty log holds nothing to recover (and folding would rewrite the file's mode)
    try:
        con = sqlite3.connect(str(path), isolation_level=None, timeout=0.1)
    except sqlite3.Error:
        return
    try:
        con.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
        con.execute("PRAGMA journal_mode=DELETE").fetchall()
    except sqlite3.OperationalError:
        pass  # busy (a live writer) or not a database: the checks that follow decide
    finally:
        con.close()


def _drop_empty_side_files(path: Path, before: set[Path]) -> None:
    """Remove the empty ``-wal``/``-shm`` files a refused read-only open left beside
    ``path`` (SQLite makes them to read a write-ahead-log file; they were not there)."""
    for p in side_files(path):
        if p not in before:
            with suppress(OSError):
                if not p.name.endswith("-wal") or p.stat().st_size == 0:
                    p.unlink()


def _log_left_behind(path: Path) -> bool:
    """True when ``path`` is in WAL mode (header bytes 18-19 = 2) with no ``-wal`` beside
    it: what copying a store without its log, while its writer runs or after a kill, gives."""
    try:
        with path.open("rb") as fh:
            head = fh.read(20)
    except OSError:
        return False
    wal = Path(f"{path}-wal")
    return head[18:20] == b"\x02\x02" and (not wal.exists() or wal.stat().st_size == 0)


def _check_contents(con: sqlite3.Connection, path: Path) -> int:
    """SQLite-level checks: structural integrity, our tables, a readable format version
    (which it returns)."""
    try:
        result = [r[0] for r in con.execute("PRAGMA quick_check").fetchall()]
    except sqlite3.DatabaseError as exc:
        raise ConfigError(str(path), f"corrupted ({exc})") from None
    if result != ["ok"]:
        raise ConfigError(str(path), f"corrupted ({'; '.join(map(str, result[:3]))})")
    names = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    if "meta" not in names and _log_left_behind(path):
        raise ConfigError(str(path), "holds no tables yet: a store in write-ahead-log mode copied "
                          "without its log, where a running or killed writer keeps its commits; "
                          f"copy the log with it (as {path.name}-wal), or copy the store once its run has ended")
    if "meta" not in names:
        raise ConfigError(str(path), "not a cslam_sim submap store (no meta table)")
    row = con.execute("SELECT value FROM meta WHERE key = 'format_version'").fetchone()
    if row is None:
        raise ConfigError(str(path), "not a cslam_sim submap store (no format_version in meta)")
    try:
        version = int(row[0])
    except (TypeError, ValueError):
        raise ConfigError(str(path), f"unreadable format_version {row[0]!r}") from None
    if version > FORMAT_VERSION:
        raise ConfigError(str(path), f"format_version {version} is newer than this cslam_sim "
                          f"reads ({FORMAT_VERSION}); upgrade cslam_sim")
    if version < 1:
        raise ConfigError(str(path), f"invalid format_version {version}")
    missing = [t for t in TABLES if t not in names]
    if missing:
        raise ConfigError(str(path), f"not a complete submap store (missing tables {', '.join(missing)})")
    return version

"""A campaign's results in one SQLite file (the standard library's sqlite3, WAL mode).

Tables:

- ``campaign``: the campaign file's name, text and SHA-256, the package version, the chunk size;
- ``cases``: each case's name, hash ``key``, parameters (JSON), samples, chunks and ``status``
  (``pending`` until its last chunk is in, then ``done``);
- ``samples``: one row per (case, attitude index): the attitude [e1, e2, e3, n] (and θ0 [deg] if planar),
  admissible, min |measure| (NULL where nothing could be followed), stop fraction, reason;
- ``summary``: per finished case, the admissible fraction, the best attitude (the admissible one of largest
  min |measure|) and ``robustness_deg``, the robustness radius δ [deg] of that attitude over
  :data:`~ffsr_pin.analysis.robustness.DIRECTIONS` directions per shell (±θ0 if planar); NULL while it is not computed,
  or when no attitude is admissible;
- ``captures``: per case of a capture campaign (a ``target`` axis), what ``ffsr capture`` says of its window
  (:mod:`ffsr_pin.campaign.captures`); such a case's ``summary`` counts capture times, not attitudes.

One run owns a database (:mod:`ffsr_pin.campaign.db_file`: the file, its lock): it holds an exclusive lock (``fcntl.flock``) on the sidecar file ``DB.lock`` from
opening to closing, and a second run on the same file is refused, naming the owner's pid. ``force`` builds the
new database beside the old one (a temporary name in the same folder) and puts it in the old one's place
(``os.replace``) when the run ends with at least one chunk in, also when it is interrupted (the new file is then
consistent and resumable); a run that ends before its first chunk, such as one whose scheduler cannot be
reached, leaves the old file as it was, and a new file is not left behind either. Reading (reports) never writes:
a file is opened read-only, and as immutable when it has no ``-wal`` (no writer has it open), so that reading
creates no ``-wal`` or ``-shm`` and works on a read-only file system.

The client writes each finished chunk in one transaction, so the file never holds part of a chunk: a chunk is
done exactly when its rows are there, which is what a resumed run looks at. A case's radius is computed once its
last chunk is in and written in a transaction of its own: a finished case with a best attitude and a NULL
``robustness_deg`` is one whose radius is still missing.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
import tempfile
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from ffsr_pin.analysis.classify import ScanSample
from ffsr_pin.analysis.scan import best_sample, nearest_failing_deg
from ffsr_pin.campaign.captures import CAPTURE_SCHEMA, add_capture, capture_payloads, capture_rows, captured
from ffsr_pin.campaign.cases import Campaign, Case, shown
from ffsr_pin.campaign.db_file import (
    DbLock,
    check_db_name,
    connect,
    read_only,
    remove_db,
)
from ffsr_pin.campaign.summary import CaseSummary
from ffsr_pin.errors import CampaignError
from ffsr_pin.processes import signals_held

SCHEMA = (
    """
CREATE TABLE campaign (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    file TEXT NOT NULL, text TEXT NOT NULL, hash TEXT NOT NULL, version TEXT NOT NULL,
    chunk INTEGER NOT NULL, axes TEXT NOT NULL, created TEXT NOT NULL
);
CREATE TABLE cases (
    id INTEGER PRIMARY KEY, name TEXT NOT NULL, key TEXT NOT NULL UNIQUE, params TEXT NOT NULL,
    samples INTEGER NOT NULL, chunks INTEGER NOT NULL, status TEXT NOT NULL
);
CREATE TABLE samples (
    case_id INTEGER NOT NULL REFERENCES cases(id), attitude INTEGER NOT NULL,
    e1 REAL NOT NULL, e2 REAL NOT NULL, e3 REAL NOT NULL, n REAL NOT NULL, theta0_deg REAL,
    admissible INTEGER NOT NULL, min_abs_measure REAL, stop_fraction REAL, reason TEXT NOT NULL,
    PRIMARY KEY (case_id, attitude)
) WITHOUT ROWID;
CREATE TABLE summary (
    case_id INTEGER PRIMARY KEY REFERENCES cases(id), samples INTEGER NOT NULL, admissible INTEGER NOT NULL,
    admissible_fraction REAL NOT NULL, best_attitude INTEGER, best_min_abs_measure REAL, robustness_deg REAL
);
"""
    + CAPTURE_SCHEMA
)
TABLES = ("campaign", "cases", "samples", "summary")
"""The tables every campaign database has (``captures`` came later: a database without it has no capture case)."""


def _finite(value: float) -> float | None:
    return float(value) if value is not None and math.isfinite(value) else None


def _is_campaign_db(path: Path) -> bool:
    try:
        connection = read_only(path)
        try:
            names = {row[0] for row in connection.execute("SELECT name FROM sqlite_master WHERE type='table'")}
            return set(TABLES) <= names and connection.execute("SELECT COUNT(*) FROM campaign").fetchone()[0] == 1
        finally:
            connection.close()
    except sqlite3.DatabaseError:
        return False


class Store:
    """The results database of one campaign, opened for a run or for a report."""

    def __init__(
        self,
        path: Path,
        connection: sqlite3.Connection,
        lock: DbLock | None = None,
        building: Path | None = None,
        created: bool = False,
    ) -> None:
        self.path = path
        """The database's name (a run with ``force`` writes to ``building`` until it ends)."""
        self.db = connection
        self.lock = lock
        self.building = building
        """The new database a run with ``force`` builds beside the old one, or None."""
        self.created = created
        """This run created the file (it did not exist)."""
        self.committed = 0
        """Chunks and radii this run has committed."""

    # -- opening --------------------------------------------------------------------------------------------
    @classmethod
    def open_for_run(cls, path: str | Path, campaign: Campaign, resume: bool = False, force: bool = False) -> Store:
        """Create the database, or reopen it to resume the same campaign.

        Refused (:class:`CampaignError`): an existing database without ``resume`` (reason ``db_exists`` for the
        same campaign, ``db_other`` for another), one that is not a campaign's (``db_invalid``), and a resume
        whose cases differ from the stored ones (``db_changed``, naming the cases). ``force`` starts over.
        """
        path = check_db_name(path)
        lock = DbLock(path).acquire()
        try:
            return cls._open_locked(path, lock, campaign, resume, force)
        except BaseException:
            lock.release()
            raise

    @classmethod
    def _open_locked(cls, path: Path, lock: DbLock, campaign: Campaign, resume: bool, force: bool) -> Store:
        store: Store | None = None
        building: Path | None = None
        try:
            if not path.exists():
                remove_db(path)  # a -wal or -shm of an older file of that name would be read as this one's
                store = cls(path, connect(path), lock, created=True)
            elif force:
                with signals_held():  # the file is known to the clean-up below before a signal can interrupt
                    descriptor, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
                    os.close(descriptor)
                    building = Path(name)
                store = cls(path, connect(building), lock, building=building)
            elif path.stat().st_size == 0:
                store = cls(path, connect(path), lock)
            else:
                return cls._reopen(path, lock, campaign, resume)
            store._create(campaign)
        except BaseException:
            if store is not None:
                store.close()
            elif building is not None:
                remove_db(building)
            raise
        return store

    @classmethod
    def _reopen(cls, path: Path, lock: DbLock, campaign: Campaign, resume: bool) -> Store:
        if not _is_campaign_db(path):
            raise CampaignError(
                f"{shown(path)} exists and is not a campaign database; it is not overwritten", "db_invalid"
            )
        store = cls(path, connect(path), lock)
        try:
            stored_hash, stored_file, chunk = store.db.execute("SELECT hash, file, chunk FROM campaign").fetchone()
            if not resume:
                if stored_hash == campaign.hash:
                    done, total = store_progress(path)
                    raise CampaignError(
                        f"{shown(path)} already holds this campaign ({done} of {total} chunks done)", "db_exists"
                    )
                raise CampaignError(f"{shown(path)} holds another campaign (from {stored_file})", "db_other")
            differences = store._differences(campaign, chunk)
            if differences:
                raise CampaignError(
                    f"{shown(path)} holds a different campaign than {campaign.source}: {differences}", "db_changed"
                )
        except BaseException:
            store.close()
            raise
        return store

    @classmethod
    def open_for_report(cls, path: str | Path) -> Store:
        path = Path(os.fsdecode(path))
        if not path.is_file():
            if path.is_dir():
                raise CampaignError(f"{shown(path)} is a folder; give a campaign database file", "db_invalid")
            raise CampaignError(f"campaign database not found: {shown(path)}", "db_invalid")
        if not _is_campaign_db(path):
            raise CampaignError(
                f"{shown(path)} is not a campaign database (no campaign, cases, samples and summary tables)",
                "db_invalid",
            )
        return cls(path, read_only(path))

    def _create(self, campaign: Campaign) -> None:
        from ffsr_pin import __version__

        with self.transaction():
            for statement in SCHEMA.split(";"):
                if statement.strip():
                    self.db.execute(statement)
            self.db.execute(
                "INSERT INTO campaign VALUES (1, ?, ?, ?, ?, ?, ?, ?)",
                (
                    campaign.source,
                    campaign.text,
                    campaign.hash,
                    __version__,
                    campaign.chunk,
                    json.dumps(campaign.axes),
                    datetime.now(timezone.utc).isoformat(timespec="seconds"),
                ),
            )
            self.db.executemany(
                "INSERT INTO cases VALUES (?, ?, ?, ?, ?, ?, 'pending')",
                [
                    (
                        c.index,
                        c.name,
                        c.key,
                        json.dumps(c.params(), sort_keys=True, default=str),
                        c.samples,
                        campaign.chunks(c),
                    )
                    for c in campaign.cases
                ],
            )

    def _differences(self, campaign: Campaign, chunk: int) -> str:
        """'' when the stored cases are the campaign's, else which cases differ."""
        stored = {row[0]: (row[1], row[2]) for row in self.db.execute("SELECT id, name, key FROM cases")}
        new = {c.index: (c.name, c.key) for c in campaign.cases}
        differ = [new[i][0] for i in sorted(new) if i not in stored or stored[i][1] != new[i][1]]
        gone = [stored[i][0] for i in sorted(stored) if i not in new]
        parts = []
        if differ:
            parts.append(
                f"{len(differ)} case(s) differ or are new: "
                + "; ".join(differ[:5])
                + (" ..." if len(differ) > 5 else "")
            )
        if gone:
            parts.append(
                f"{len(gone)} stored case(s) are not in the file: "
                + "; ".join(gone[:5])
                + (" ..." if len(gone) > 5 else "")
            )
        if chunk != campaign.chunk:
            parts.append(f"chunk is {campaign.chunk}, the database's is {chunk}")
        if not parts and self.db.execute("SELECT hash FROM campaign").fetchone()[0] != campaign.hash:
            parts.append("every case is the same but the file's text changed")
        return ", ".join(parts)

    def transaction(self):
        return _Transaction(self.db)

    def publish(self) -> None:
        """End the writing: a run with ``force`` puts its new database in the old one's place (durably), and
        the store reads the file at its name from then on."""
        if self.building is None:
            return
        self.db.close()  # the last connection: SQLite checkpoints the -wal into the file and removes it
        descriptor = os.open(self.building, os.O_RDONLY)
        try:
            os.fsync(descriptor)
        finally:
            os.close(descriptor)
        for suffix in ("-wal", "-shm"):  # the old file's, which SQLite would otherwise read as the new one's
            Path(f"{os.fsdecode(self.path)}{suffix}").unlink(missing_ok=True)
        os.replace(self.building, self.path)
        self.building = None
        folder = os.open(self.path.parent, os.O_RDONLY)
        try:
            os.fsync(folder)
        finally:
            os.close(folder)
        self.db = connect(self.path)

    def close(self) -> None:
        """Close the database and release it. A run that committed nothing leaves the files as it found them
        (the old database with ``force``, no file if it created one); one that committed something and was
        built beside an old one replaces it (:meth:`publish`)."""
        try:
            if self.building is not None and self.committed:
                self.publish()
            self.db.close()
            if self.building is not None:
                remove_db(self.building)
                self.building = None
            elif self.created and not self.committed:
                remove_db(self.path)
                self.created = False
        finally:
            if self.lock is not None:
                self.lock.release()
                self.lock = None

    # -- a run ----------------------------------------------------------------------------------------------
    def done_chunks(self, chunk: int) -> set[tuple[int, int]]:
        """(case id, chunk index) of every chunk whose rows are in; (case id, 0) of every capture case done."""
        rows = self.db.execute("SELECT case_id, attitude / ? AS c FROM samples GROUP BY case_id, c", (chunk,))
        done = {(int(case), int(c)) for case, c in rows}
        return done | {(case, 0) for case in captured(self.db)}

    def add_capture(self, case: Case, payload: dict) -> None:
        """A capture case's window (``ffsr capture``'s JSON, ``payload``) and its summary, in one transaction."""
        with self.transaction():
            add_capture(self.db, case, payload)
        self.committed += 1

    def add_chunk(self, case: Case, start: int, samples: list[ScanSample], campaign: Campaign) -> bool:
        """One finished chunk, in one transaction; the case's summary too when it was the last one (then True)."""
        rows = []
        for offset, s in enumerate(samples):
            q = [float(x) for x in s.quaternion]
            rows.append(
                (
                    case.index,
                    start + offset,
                    *q,
                    s.theta0_deg,
                    int(bool(s.admissible)),
                    _finite(s.min_abs_measure),
                    _finite(s.stop_fraction),
                    s.stop_reason,
                )
            )
        with self.transaction():
            self.db.executemany("INSERT INTO samples VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)", rows)
            (count,) = self.db.execute("SELECT COUNT(*) FROM samples WHERE case_id = ?", (case.index,)).fetchone()
            if count == case.samples:
                self._summarise(case.index)
        self.committed += 1
        return count == case.samples

    def _case_samples(self, case_id: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """A case's stored samples in attitude order: attitude indices, quaternions (K, 4), admissible, min |measure|."""
        rows = self.db.execute(
            "SELECT attitude, e1, e2, e3, n, admissible, min_abs_measure FROM samples WHERE case_id = ? ORDER BY attitude",
            (case_id,),
        ).fetchall()
        table = np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float).reshape(-1, 7)
        return table[:, 0].astype(int), table[:, 1:5], table[:, 5].astype(bool), table[:, 6]

    def _summarise(self, case_id: int) -> None:
        attitudes, _, admissible, measures = self._case_samples(case_id)
        best = best_sample(admissible, measures)  # as ffsr scan picks the robustness radius's centre
        count = int(admissible.sum())
        self.db.execute(
            "INSERT OR REPLACE INTO summary VALUES (?, ?, ?, ?, ?, ?, NULL)",
            (
                case_id,
                len(attitudes),
                count,
                count / len(attitudes),
                None if best is None else int(attitudes[best]),
                None if best is None else float(measures[best]),
            ),
        )
        self.db.execute("UPDATE cases SET status = 'done' WHERE id = ?", (case_id,))

    def missing_radii(self, case_id: int | None = None) -> list[int]:
        """Finished cases (of all, or just ``case_id``) with a best attitude whose robustness radius is not stored yet."""
        query = "SELECT case_id FROM summary WHERE best_attitude IS NOT NULL AND robustness_deg IS NULL"
        if case_id is None:
            rows = self.db.execute(query + " ORDER BY case_id")
        else:
            rows = self.db.execute(query + " AND case_id = ?", (case_id,))
        return [int(found) for (found,) in rows]

    def radius_bracket(self, case_id: int) -> tuple[np.ndarray, float | None]:
        """The robustness radius's centre (the case's best attitude) and the distance [deg] of its nearest
        inadmissible sample, or None if every sample is admissible (see :func:`~ffsr_pin.analysis.scan.best_robustness`)."""
        _, quaternions, admissible, measures = self._case_samples(case_id)
        best = best_sample(admissible, measures)
        if best is None:
            raise CampaignError(
                f"case {case_id} has no admissible attitude, hence no robustness radius", "no_admissible"
            )
        return quaternions[best], nearest_failing_deg(quaternions, admissible, quaternions[best])

    def add_radius(self, case_id: int, degrees: float) -> None:
        """A finished case's robustness radius δ [deg], in one transaction."""
        with self.transaction():
            self.db.execute("UPDATE summary SET robustness_deg = ? WHERE case_id = ?", (float(degrees), case_id))
        self.committed += 1

    # -- reading --------------------------------------------------------------------------------------------
    def axes(self) -> list[str]:
        return json.loads(self.db.execute("SELECT axes FROM campaign").fetchone()[0])

    def summaries(self) -> list[CaseSummary]:
        out = []
        query = (
            "SELECT c.id, c.name, c.params, c.samples, c.chunks, (SELECT COUNT(*) FROM samples s WHERE s.case_id = c.id), "
            "(SELECT COUNT(DISTINCT s.attitude / k.chunk) FROM samples s WHERE s.case_id = c.id), "
            "m.admissible_fraction, m.best_attitude, m.best_min_abs_measure, m.robustness_deg "
            "FROM cases c JOIN campaign k LEFT JOIN summary m ON m.case_id = c.id ORDER BY c.id"
        )
        rows = self.db.execute(query).fetchall()
        captures = capture_rows(self.db)
        for case_id, name, params, samples, chunks, done, chunks_done, fraction, best, best_measure, robustness in rows:
            quaternion = theta0 = None
            capture = captures.get(case_id)
            if capture is not None:  # a capture case: its attitude is the best (T, attitude)'s
                quaternion, theta0 = capture.pop("quaternion"), capture["theta0_deg"]
                done, chunks_done = samples, chunks
            elif json.loads(params).get("capture"):  # not run yet
                capture = {}
            if best is not None:
                row = self.db.execute(
                    "SELECT e1, e2, e3, n, theta0_deg FROM samples WHERE case_id = ? AND attitude = ?", (case_id, best)
                ).fetchone()
                quaternion, theta0 = list(row[:4]), row[4]
            out.append(
                CaseSummary(
                    case_id,
                    name,
                    json.loads(params)["values"],
                    samples,
                    done,
                    chunks,
                    chunks_done,
                    fraction,
                    quaternion,
                    theta0,
                    best_measure,
                    robustness,
                    capture,
                )
            )
        return out

    def capture_payloads(self) -> dict[int, dict]:
        """``ffsr capture``'s JSON of each stored capture case."""
        return capture_payloads(self.db)

    def sample_rows(self) -> list[tuple]:
        return self.db.execute("SELECT * FROM samples ORDER BY case_id, attitude").fetchall()


def store_progress(path: Path) -> tuple[int, int]:
    """(chunks done, chunks) of a campaign database."""
    connection = read_only(path)
    try:
        (chunk,) = connection.execute("SELECT chunk FROM campaign").fetchone()
        (total,) = connection.execute("SELECT COALESCE(SUM(chunks), 0) FROM cases").fetchone()
        (done,) = connection.execute(
            "SELECT COUNT(*) FROM (SELECT DISTINCT case_id, attitude / ? FROM samples)", (chunk,)
        ).fetchone()
        return int(done), int(total)
    finally:
        connection.close()


class _Transaction:
    """BEGIN IMMEDIATE ... COMMIT, or ROLLBACK on any exception (also KeyboardInterrupt)."""

    def __init__(self, connection: sqlite3.Connection) -> None:
        self.db = connection

    def __enter__(self):
        self.db.execute("BEGIN IMMEDIATE")
        return self.db

    def __exit__(self, kind, value, traceback) -> None:
        if kind is None:
            self.db.execute("COMMIT")
        elif self.db.in_transaction:  # SQLite has rolled back itself after some errors (a full disk)
            self.db.execute("ROLLBACK")

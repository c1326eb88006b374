"""The campaign database's file: its name, its connections (WAL mode; read-only without writing a file), the
exclusive lock of the one run that owns it, and what an SQLite error on it tells the user.
(:mod:`ffsr_pin.campaign.store` keeps the tables and their rows.)"""

from __future__ import annotations

import errno
import fcntl
import os
import resource
import sqlite3
import urllib.parse
from pathlib import Path

from ffsr_pin.campaign.cases import shown
from ffsr_pin.errors import CampaignError

DB_SUFFIXES = (".sqlite", ".sqlite3", ".db")
"""What a database's name ends with; an existing file of another name must be an SQLite file to be used."""
SQLITE_MAGIC = b"SQLite format 3\x00"
"""The first 16 bytes of every SQLite database file."""


def connect(path: Path) -> sqlite3.Connection:
    connection = sqlite3.connect(os.fsencode(path), timeout=30.0, isolation_level=None)  # transactions are explicit
    connection.execute("PRAGMA journal_mode=WAL")
    connection.execute("PRAGMA synchronous=NORMAL")
    connection.execute("PRAGMA foreign_keys=ON")
    return connection


def read_only(path: Path) -> sqlite3.Connection:
    """A connection that cannot write, and creates no file: immutable when the file has no ``-wal`` (then no
    writer has it open in WAL mode, and SQLite's read-only mode would still create ``-wal`` and ``-shm``), plain
    read-only otherwise (the ``-wal`` holds committed rows)."""
    absolute = os.path.abspath(os.fsencode(path))
    mode = "ro" if os.path.exists(absolute + b"-wal") else "ro&immutable=1"
    return sqlite3.connect(f"file:{urllib.parse.quote(absolute)}?mode={mode}", uri=True, isolation_level=None)


def remove_db(path: Path) -> None:
    for suffix in ("", "-wal", "-shm"):
        Path(f"{path}{suffix}").unlink(missing_ok=True)


def check_db_name(path: str | os.PathLike) -> Path:
    """The database's path, if it can be one: a file in a folder that exists, which either does not exist yet,
    or has a database suffix (:data:`DB_SUFFIXES`), or is an SQLite file. Otherwise a :class:`CampaignError`
    (reason ``db_name``, or ``db_not_sqlite`` for an existing file of another kind, which is never replaced)."""
    if os.fspath(path) in ("", b""):
        raise CampaignError("the database's name is empty; give a file name such as study.sqlite", "db_name")
    path = Path(os.fsdecode(path))
    if path.is_dir():
        raise CampaignError(
            f"{shown(path)} is a folder; give a database file in it, such as {shown(path / 'study.sqlite')}", "db_name"
        )
    folder = path.parent
    if not folder.is_dir():
        raise CampaignError(
            f"{shown(path)}: its folder {shown(folder)} does not exist; create it, or give a database in an existing folder",
            "db_name",
        )
    if path.exists() and path.suffix.lower() not in DB_SUFFIXES:
        try:
            with path.open("rb") as stream:
                magic = stream.read(len(SQLITE_MAGIC))
        except OSError as error:
            raise CampaignError(f"{shown(path)}: cannot read it ({error.strerror})", "db_name") from None
        if magic != SQLITE_MAGIC:
            raise CampaignError(
                f"{shown(path)} exists and is neither named like a database ({', '.join(DB_SUFFIXES)}) nor an SQLite file; "
                "it is never replaced",
                "db_not_sqlite",
            )
    return path


def database_error(error: sqlite3.Error, path: str | os.PathLike) -> Exception:
    """What an SQLite error on the database ``path`` tells the user: a full disk or a file-size limit is an
    :class:`OSError` (the command says ``disk full?``), a damaged file a :class:`CampaignError`."""
    name = getattr(error, "sqlite_errorname", "") or ""
    where = shown(path)
    if name == "SQLITE_FULL" or name.startswith("SQLITE_IOERR"):
        limited = (
            resource.getrlimit(resource.RLIMIT_FSIZE)[0] != resource.RLIM_INFINITY
        )  # SQLite says the same for both
        return OSError(errno.EFBIG if limited else errno.ENOSPC, str(error), where)
    if name in ("SQLITE_CORRUPT", "SQLITE_NOTADB"):
        return CampaignError(f"{where} is damaged ({error}); restore it from a copy", "db_damaged")
    if name.startswith("SQLITE_READONLY"):
        return CampaignError(
            f"{where} cannot be written ({error}); check the file's and its folder's permissions", "db_readonly"
        )
    if name.startswith("SQLITE_CANTOPEN"):
        return CampaignError(
            f"{where} cannot be opened ({error}); check the file's and its folder's permissions", "db_readonly"
        )
    return CampaignError(f"{where}: {error}", "db_error")


class DbLock:
    """The exclusive lock of one run on a database: ``fcntl.flock`` on ``DB.lock``, which holds the owner's pid.

    The kernel releases it when the process ends, however it ends; the owner removes the file when it is done
    (a run that opened the file just before it was removed finds, once it has the lock, that its file is no
    longer the one at that name, and is refused like a run that found the lock taken)."""

    def __init__(self, db: Path) -> None:
        self.db = db
        self.path = Path(f"{os.fsdecode(db)}.lock")
        self.fd: int | None = None

    def acquire(self) -> DbLock:
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.pread(fd, 32, 0).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            raise CampaignError(
                f"{shown(self.db)} is in use by another run (pid {owner}); wait for it to end, or give another database",
                "db_busy",
            ) from None
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(self.path))
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            raise CampaignError(
                f"{shown(self.db)} was in use by another run, which has just ended; run the command again", "db_busy"
            )
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is not None:
            self.path.unlink(missing_ok=True)  # while the lock is held: see the class's docstring
            os.close(self.fd)
            self.fd = None

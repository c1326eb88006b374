"""ffsr campaign under hostile use (issue 24): the database's ownership and name, its failures, the scheduler's.

Each case runs the command and checks its status, its one line on stderr (no traceback), and what is left on
disk: as a subprocess, or, for a refusal made before any worker or scheduler is involved, in this process
(``in_process=True``: test_campaign.ffsr_in_process, which says why). Every socket is on 127.0.0.1; every wait
is bounded; nothing asserts a duration.
"""

from __future__ import annotations

import contextlib
import ctypes
import json
import os
import resource
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest
import yaml
from test_campaign import ffsr_in_process

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE2 = ROOT / "configs" / "example2.yaml"
ENV = dict(os.environ, PYTHONPATH=str(ROOT))
ENV.pop("FFSR_TRACEBACK", None)
NO_WORKER = dict(ENV, DASK_FFSR__CAMPAIGN__NO_WORKER_TIMEOUT="2s")  # how long a run waits for a worker


def _child_setup(file_size: int | None = None, memory: int | None = None):
    def apply() -> None:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # dies with the test process
        os.setpgrp()
        if file_size is not None:  # Python ignores SIGXFSZ: a write over the limit fails with EFBIG
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size, file_size))
        if memory is not None:
            resource.setrlimit(resource.RLIMIT_AS, (memory, memory))

    return apply


def start(*args, env=ENV, prefix=(), **limits) -> subprocess.Popen:
    return subprocess.Popen(
        [*prefix, sys.executable, "-m", "ffsr_pin", "campaign", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        cwd=ROOT,
        preexec_fn=_child_setup(**limits),
    )


def finish(process: subprocess.Popen, timeout: float = 180) -> tuple[int, str, str]:
    try:
        out, err = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise AssertionError(f"the command did not end within {timeout} s") from None
    return process.returncode, out.decode(errors="replace"), err.decode(errors="replace")


def ffsr(*args, timeout: float = 180, **kwargs) -> tuple[int, str, str]:
    return finish(start(*map(_arg, args), **kwargs), timeout)


def _arg(value) -> str | bytes:
    return value if isinstance(value, bytes) else str(value)


def one_line(result: tuple[int, str, str], status: int, *texts: str) -> str:
    code, _, err = result
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if not line.startswith("ffsr: warning: ")]
    assert code == status, f"status {code}, stderr {err!r}"
    assert len(lines) == 1 and lines[0].startswith("ffsr: error: "), err
    for text in texts:
        assert text in lines[0], f"{text!r} not in {lines[0]!r}"
    return lines[0]


def error_of(*args, status: int = 2, texts: tuple[str, ...] = (), in_process: bool = False, **kwargs) -> str:
    if in_process:
        assert not kwargs, "a process's environment or limits need a process"
        result = ffsr_in_process(*args)
        return one_line((result.returncode, result.stdout, result.stderr), status, *texts)
    return one_line(ffsr(*args, **kwargs), status, *texts)


def write_campaign(folder: Path, name: str = "tiny.yaml", **changes) -> Path:
    data = {"configuration": str(EXAMPLE2), "samples": 16, "chunk": 8, "axes": {"singularity.margin": [-5.0, -10.0]}}
    data.update(changes)
    path = folder / name
    path.write_text(yaml.safe_dump({k: v for k, v in data.items() if v is not None}, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("campaign_faults")


@pytest.fixture(scope="module")
def campaign_file(folder) -> Path:
    return write_campaign(folder)


@pytest.fixture(scope="module")
def reference(folder, campaign_file) -> Path:
    """One finished run of the tiny campaign (2 cases × 2 chunks)."""
    db = folder / "reference.sqlite"
    code, out, err = ffsr(campaign_file, "--db", db, "--workers", 1, "--no-progress", "--no-robustness", "--json")
    assert code == 0, err
    assert json.loads(out)["run"]["computed"] == 4
    return db


@contextlib.contextmanager
def listener(answer: bytes | None = None):
    """A TCP server on 127.0.0.1 that accepts and then says nothing (or ``answer``): not a Dask scheduler."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    stop = threading.Event()
    accepted = []

    def serve() -> None:
        while not stop.is_set():
            try:
                connection, _ = server.accept()
            except (TimeoutError, OSError):
                continue
            accepted.append(connection)
            if answer:
                with contextlib.suppress(OSError):
                    connection.sendall(answer)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        stop.set()
        thread.join(timeout=5)
        for connection in accepted:
            connection.close()
        server.close()


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def wait_for(condition, timeout: float = 60, what: str = "the condition") -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"no {what} within {timeout} s"
        time.sleep(0.05)


def db_files(folder: Path, name: str) -> list[str]:
    """The files of database ``name`` in ``folder``: itself, its -wal, -shm, lock and temporary files."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(name) or p.name.startswith(f".{name}"))


# -- 1. --force keeps the old database until the new one holds something ------------------------------------


def test_force_with_a_bad_scheduler_keeps_the_old_database(reference, tmp_path, campaign_file) -> None:
    db = tmp_path / "keep.sqlite"
    shutil.copy(reference, db)
    before = db.read_bytes()
    error_of(
        campaign_file, "--db", db, "--force", "--scheduler", f"tcp://127.0.0.1:{free_port()}", texts=("cannot reach",)
    )
    assert db.read_bytes() == before
    assert db_files(tmp_path, "keep.sqlite") == ["keep.sqlite"]  # no temporary database, no lock left behind


def test_force_replaces_the_old_database_with_the_new_one(reference, tmp_path) -> None:
    db = tmp_path / "replaced.sqlite"
    shutil.copy(reference, db)
    other = write_campaign(tmp_path, "other.yaml", axes={"singularity.margin": [-7.0]})
    code, out, err = ffsr(other, "--db", db, "--force", "--workers", 1, "--no-progress", "--no-robustness", "--json")
    assert code == 0, err
    assert json.loads(out)["db"] == str(db)
    with contextlib.closing(sqlite3.connect(db)) as connection:
        assert connection.execute("SELECT file FROM campaign").fetchone()[0] == str(other)
        assert connection.execute("SELECT COUNT(*) FROM samples").fetchone()[0] == 16
    assert db_files(tmp_path, "replaced.sqlite") == ["replaced.sqlite"]


def test_force_interrupted_after_a_chunk_replaces_the_old_database(reference, tmp_path) -> None:
    db = tmp_path / "interrupted.sqlite"
    shutil.copy(reference, db)
    slow = write_campaign(tmp_path, "slow.yaml", samples=4096, chunk=256)
    run = start(str(slow), "--db", str(db), "--force", "--workers", "1", "--no-progress", "--no-robustness")

    def chunk_in_the_new_file() -> bool:
        assert run.poll() is None, run.communicate()
        for new in tmp_path.glob(".interrupted.sqlite.*.tmp"):
            try:
                with contextlib.closing(sqlite3.connect(f"file:{new}?mode=ro", uri=True)) as connection:
                    return connection.execute("SELECT COUNT(*) FROM samples").fetchone()[0] > 0
            except sqlite3.Error:
                return False
        return False

    try:
        wait_for(chunk_in_the_new_file, timeout=120, what="chunk in the new database")
        assert db.read_bytes() == reference.read_bytes()  # the old one is intact while the new one is built
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGINT)
        code, _, err = finish(run)
    assert code == 130, err
    with contextlib.closing(sqlite3.connect(db)) as connection:
        assert connection.execute("SELECT file FROM campaign").fetchone()[0] == str(slow)
        counts = connection.execute("SELECT COUNT(*) FROM samples GROUP BY case_id, attitude / 256").fetchall()
    assert counts and all(count == (256,) for count in counts)  # whole chunks: a consistent file --resume continues
    assert db_files(tmp_path, "interrupted.sqlite") == ["interrupted.sqlite"]


# -- 2. one run owns a database ---------------------------------------------------------------------------


def test_a_second_run_on_a_database_in_use_is_refused(tmp_path, campaign_file, scheduler) -> None:
    address, _ = scheduler  # no worker: the first run holds the database while it waits for one
    db = tmp_path / "owned.sqlite"
    first = start(
        str(campaign_file),
        "--db",
        str(db),
        "--scheduler",
        address,
        "--no-progress",
        env=dict(ENV, DASK_FFSR__CAMPAIGN__NO_WORKER_TIMEOUT="600s"),
    )
    try:
        wait_for(lambda: db.exists() or first.poll() is not None, what="database of the first run")
        for flags in (("--resume",), ("--force",)):
            message = error_of(
                campaign_file,
                "--db",
                db,
                *flags,
                "--scheduler",
                address,
                texts=(f"{db} is in use by another run (pid {first.pid})",),
            )
            assert "--force" not in message.split("(pid")[1]
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGINT)
        code, _, err = finish(first)
    assert code == 130, err
    assert db_files(tmp_path, "owned.sqlite") == []  # the first run created it, committed nothing, removed it


# -- 3. --db names a database -----------------------------------------------------------------------------


def test_db_must_be_a_database_file(reference, tmp_path, campaign_file) -> None:
    own = tmp_path / "c.yaml"
    own.write_text(campaign_file.read_text())
    before = own.read_text()
    message = error_of(
        own,
        "--db",
        own,
        "--force",
        in_process=True,
        texts=("c.yaml exists and is neither named like a database", "never replaced"),
    )
    assert "add --force" not in message
    assert own.read_text() == before
    message = error_of(
        campaign_file, "--db", tmp_path, in_process=True, texts=("is a folder", "give a database file in it")
    )
    assert "--force" not in message
    message = error_of(campaign_file, "--db", "", in_process=True, texts=("--db must be a file name",))
    assert "--force" not in message
    error_of(
        campaign_file,
        "--db",
        tmp_path / "missing" / "r.sqlite",
        in_process=True,
        texts=("missing does not exist", "create it"),
    )
    renamed = tmp_path / "results.dat"  # an SQLite file of any name is a database
    shutil.copy(reference, renamed)
    error_of(campaign_file, "--db", renamed, in_process=True, texts=("already holds this campaign",))


# -- 4. reports never write -------------------------------------------------------------------------------


def test_report_of_another_sqlite_file_leaves_nothing_behind(tmp_path) -> None:
    other = tmp_path / "other.sqlite"
    with contextlib.closing(sqlite3.connect(other)) as connection:
        connection.execute("PRAGMA journal_mode=WAL")
        connection.execute("CREATE TABLE t (x)")
        connection.commit()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.sqlite"]
    error_of("--report", other, in_process=True, texts=("is not a campaign database",))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other.sqlite"]


def test_report_of_a_database_on_a_read_only_folder(reference) -> None:
    assert shutil.which("setpriv"), "setpriv (util-linux, in every Debian system) runs the report as another user"
    with tempfile.TemporaryDirectory() as top:  # pytest's own folder is private to its user
        os.chmod(top, 0o755)
        folder = Path(top) / "readonly"
        folder.mkdir()
        db = folder / "r.sqlite"
        shutil.copy(reference, db)
        db.chmod(0o444)
        folder.chmod(0o555)
        try:
            nobody = ("setpriv", "--reuid=65534", "--regid=65534", "--clear-groups")
            code, out, err = ffsr("--report", db, "--json", prefix=nobody, env=dict(ENV, HOME=top))
            assert code == 0, err
            assert [c["samples_done"] for c in json.loads(out)["cases"]] == [16, 16]
            assert sorted(p.name for p in folder.iterdir()) == ["r.sqlite"]
        finally:
            folder.chmod(0o755)


# -- 5. failures of the database and of the names ------------------------------------------------------------


def test_a_damaged_database_is_one_line(reference, tmp_path, campaign_file) -> None:
    garbage = tmp_path / "garbage.sqlite"
    garbage.write_bytes(b"SQLite format 3\x00" + os.urandom(8192))
    error_of("--report", garbage, in_process=True, texts=("garbage.sqlite",))
    error_of(campaign_file, "--db", garbage, "--resume", in_process=True, texts=("garbage.sqlite",))
    truncated = tmp_path / "truncated.sqlite"
    data = reference.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    error_of("--report", truncated, in_process=True, texts=("truncated.sqlite",))
    error_of(campaign_file, "--db", truncated, "--resume", in_process=True, texts=("truncated.sqlite",))
    # Its tables are all there, but the pages of the samples are garbage: found only when they are read.
    damaged = tmp_path / "damaged.sqlite"
    shutil.copy(reference, damaged)
    with contextlib.closing(sqlite3.connect(damaged)) as connection:
        (page_size,) = connection.execute("PRAGMA page_size").fetchone()
        (root,) = connection.execute("SELECT rootpage FROM sqlite_master WHERE name = 'samples'").fetchone()
    with open(damaged, "r+b") as stream:
        stream.seek((root - 1) * page_size)
        stream.write(b"\xff" * page_size)
    error_of("--report", damaged, in_process=True, texts=("damaged.sqlite is damaged",))
    error_of(
        campaign_file,
        "--db",
        damaged,
        "--resume",
        "--workers",
        1,
        "--no-progress",
        texts=("damaged.sqlite is damaged",),
    )


def test_a_file_size_limit_under_the_database_is_one_line_and_status_1(tmp_path, campaign_file) -> None:
    db = tmp_path / "limited.sqlite"
    error_of(
        campaign_file,
        "--db",
        db,
        "--workers",
        1,
        "--no-progress",
        status=1,
        texts=("limited.sqlite", "ulimit -f"),
        file_size=8192,
    )
    assert db_files(tmp_path, "limited.sqlite") == []


def test_a_campaign_file_that_is_not_utf8_is_one_line(tmp_path) -> None:
    latin = tmp_path / "latin.yaml"
    latin.write_bytes(write_campaign(tmp_path).read_bytes() + b"description: caf\xe9\n")
    error_of(latin, "--db", tmp_path / "l.sqlite", in_process=True, texts=("latin.yaml", "not UTF-8"))


def test_file_names_that_are_not_utf8(reference, tmp_path, campaign_file) -> None:
    folder = os.fsencode(tmp_path)
    campaign = folder + b"/caf\xe9.yaml"
    with open(campaign, "wb") as stream:
        stream.write(campaign_file.read_bytes())
    db = folder + b"/r\xe9sultats.sqlite"
    code, out, err = ffsr(campaign, "--db", db, "--workers", 1, "--no-progress", "--no-robustness")
    assert code == 0 and "Traceback" not in err, err
    assert "r\\xe9sultats.sqlite" in out
    code, out, err = ffsr("--report", db, "--csv", folder + b"/t\xe9.csv")
    assert code == 0 and "Traceback" not in err, err
    assert os.path.exists(folder + b"/t\xe9.csv")
    copy = folder + b"/c\xe9.sqlite"
    shutil.copy(reference, os.fsdecode(copy))
    one_line(ffsr(campaign, "--db", copy), 2, "c\\xe9.sqlite", "already holds this campaign")


# -- 6. the campaign file is read as a configuration is --------------------------------------------------------


def test_a_key_given_twice_in_a_campaign_is_refused(tmp_path) -> None:
    path = tmp_path / "twice.yaml"
    path.write_text(
        f"configuration: {EXAMPLE2}\nsamples: 16\nchunk: 8\nsamples: 32\naxes: {{singularity.margin: [-5.0]}}\n"
    )
    error_of(path, "--db", tmp_path / "t.sqlite", in_process=True, texts=("twice.yaml", "'samples' appears twice"))


# -- 7. sizes are checked before anything is built ---------------------------------------------------------------


def test_workers_are_bounded_as_in_scan(tmp_path, campaign_file) -> None:
    error_of(
        campaign_file,
        "--db",
        tmp_path / "w.sqlite",
        "--workers",
        10**22,
        in_process=True,
        texts=("--workers must be an integer from 0 to",),
    )


def test_a_huge_product_of_axes_is_refused_before_any_case_is_built(tmp_path) -> None:
    axes = {
        "singularity.margin": [-5.0 - i / 1000 for i in range(3300)],
        "momentum": [[0.0, 0.0, i / 1000] for i in range(3300)],
    }
    huge = write_campaign(tmp_path, "huge.yaml", samples=1, chunk=1, axes=axes)  # 10,890,000 cases
    cases = [((huge,), ("10,890,000 tasks", "--yes")), ((huge, "--yes"), ("number of cases", "too many"))]
    processes = [
        start(*map(_arg, args), "--db", str(tmp_path / f"h{i}.sqlite"), memory=2 * 2**30)
        for i, (args, _) in enumerate(cases)
    ]
    for process, (_, texts) in zip(processes, cases):
        one_line(finish(process, timeout=120), 2, *texts)


def test_a_sample_count_too_large_for_memory_is_refused(tmp_path) -> None:
    big = write_campaign(tmp_path, "big.yaml", samples=10**12, chunk=10**12)  # 2 tasks only
    error_of(big, "--db", tmp_path / "b.sqlite", texts=("samples", "too many"), memory=2 * 2**30)


# -- 8. the scheduler -------------------------------------------------------------------------------------


def test_a_scheduler_that_never_answers_is_one_line(tmp_path, campaign_file) -> None:
    with listener() as silent:
        error_of(
            campaign_file,
            "--db",
            tmp_path / "s.sqlite",
            "--scheduler",
            silent,
            texts=("did not answer", silent),
            timeout=120,
        )


def test_a_refused_port_is_said_as_such(tmp_path, campaign_file) -> None:
    address = f"tcp://127.0.0.1:{free_port()}"
    error_of(campaign_file, "--db", tmp_path / "r.sqlite", "--scheduler", address, texts=(address, "refused"))


def test_a_service_that_is_not_dask_is_not_a_dask_scheduler(tmp_path, campaign_file) -> None:
    with listener(b"HTTP/1.0 200 OK\r\nContent-Length: 0\r\n\r\n") as http:
        error_of(
            campaign_file,
            "--db",
            tmp_path / "h.sqlite",
            "--scheduler",
            http,
            texts=("is not a Dask scheduler",),
            timeout=120,
        )


@pytest.fixture
def scheduler(tmp_path):
    """A `dask scheduler` on 127.0.0.1 (random ports) and a function that starts a worker without a nanny."""
    scheduler_file = tmp_path / "scheduler.json"
    processes = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--dashboard-address",
                "127.0.0.1:0",
                "--scheduler-file",
                str(scheduler_file),
            ],
            env=ENV,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=_child_setup(),
        )
    ]

    def worker() -> subprocess.Popen:
        processes.append(
            subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "distributed.cli.dask_worker",
                    "--scheduler-file",
                    str(scheduler_file),
                    "--no-nanny",
                    "--nthreads",
                    "1",
                    "--host",
                    "127.0.0.1",
                    "--dashboard-address",
                    "127.0.0.1:0",
                ],
                env=ENV,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                preexec_fn=_child_setup(),
            )
        )
        return processes[-1]

    try:
        wait_for(scheduler_file.exists, what="scheduler file")
        wait_for(lambda: scheduler_file.read_text().strip().endswith("}"), what="scheduler address")
        yield json.loads(scheduler_file.read_text())["address"], worker
    finally:
        for process in reversed(processes):
            process.kill()
            process.wait(timeout=30)


def test_a_scheduler_without_workers_is_one_line(tmp_path, campaign_file, scheduler) -> None:
    address, _ = scheduler
    db = tmp_path / "w.sqlite"
    error_of(
        campaign_file,
        "--db",
        db,
        "--scheduler",
        address,
        texts=("no worker for 2 s", "dask worker"),
        env=NO_WORKER,
        timeout=120,
    )
    assert db_files(tmp_path, "w.sqlite") == []


def test_a_cluster_whose_workers_all_died_is_one_line(tmp_path, scheduler) -> None:
    address, worker = scheduler
    slow = write_campaign(tmp_path, "slow.yaml", samples=4096, chunk=256, axes={"singularity.margin": [-5.0, -10.0]})
    db = tmp_path / "d.sqlite"
    victim = worker()
    run = start(str(slow), "--db", str(db), "--scheduler", address, "--no-progress", "--no-robustness", env=NO_WORKER)
    try:

        def chunks() -> int:
            try:
                with contextlib.closing(sqlite3.connect(f"file:{db}?mode=ro", uri=True)) as connection:
                    return connection.execute("SELECT COUNT(*) FROM samples").fetchone()[0]
            except sqlite3.Error:
                return 0

        wait_for(lambda: chunks() > 0 or run.poll() is not None, timeout=120, what="first chunk")
        victim.kill()
    finally:
        result = finish(run, timeout=120)
    one_line(result, 2, "no worker", "keeps every finished chunk")
    with contextlib.closing(sqlite3.connect(db)) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"


# -- 9. the report tells unfinished cases apart ---------------------------------------------------------------


def test_an_unfinished_case_is_shown_as_unfinished(reference, tmp_path) -> None:
    db = tmp_path / "half.sqlite"
    shutil.copy(reference, db)
    with contextlib.closing(sqlite3.connect(db)) as connection:
        connection.execute("DELETE FROM samples WHERE case_id = 1 AND attitude >= 8")
        connection.execute("DELETE FROM summary WHERE case_id = 1")
        connection.execute("UPDATE cases SET status = 'pending' WHERE id = 1")
        connection.commit()
    code, out, err = ffsr("--report", db)
    assert code == 0, err
    (row,) = [line for line in out.splitlines() if line.startswith("singularity.margin=-10")]
    assert "unfinished: 1/2 chunks" in row and "none admissible" not in row


# -- 10. a busy port 8787 -----------------------------------------------------------------------------------


def test_a_busy_port_8787_gives_no_warning(tmp_path, campaign_file) -> None:
    busy = socket.socket()
    try:
        with contextlib.suppress(OSError):  # taken already by another program: busy all the same
            busy.bind(("127.0.0.1", 8787))
            busy.listen(1)
        code, _, err = ffsr(
            campaign_file, "--db", tmp_path / "p.sqlite", "--workers", 1, "--no-progress", "--no-robustness"
        )
    finally:
        busy.close()
    assert code == 0, err
    assert "8787" not in err and "Perhaps you already have a cluster running" not in err, err

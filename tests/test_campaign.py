"""ffsr campaign: cases, the SQLite store, Dask (embedded and a real scheduler + workers), faults, bad input.

The campaign is small: Example 2's robot, 2 paths × 2 margins × 64 attitudes, in chunks of 16 (16 tasks).
Every run's ``samples`` rows are compared with those of one uninterrupted embedded run.
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import json
import os
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE2 = ROOT / "configs" / "example2.yaml"
PAPER_PATH = {"name": "paper", "start": [1.0, 0.0, 0.0], "end": [-0.5, 0.8, 0.3317], "duration": 200.0}
SHORT_PATH = {"name": "short", "start": [1.0, 0.0, 0.0], "end": [0.2, 0.9, 0.3], "duration": 100.0}
CHUNKS = 16  # 4 cases × 64 attitudes / 16 per chunk
ENV = dict(os.environ, PYTHONPATH=str(ROOT))


def _die_with_parent() -> None:
    """Child processes of the tests get SIGKILL when the test process dies (Linux prctl PR_SET_PDEATHSIG)."""
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)


def write_campaign(folder: Path, name: str = "small.yaml", **changes) -> Path:
    data = {
        "configuration": str(EXAMPLE2),
        "samples": 64,
        "chunk": 16,
        "axes": {"path": [PAPER_PATH, SHORT_PATH], "singularity.margin": [-5.0, -10.0]},
    }
    data.update(changes)
    path = folder / name
    path.write_text(yaml.safe_dump({k: v for k, v in data.items() if v is not None}, sort_keys=False))
    return path


def ffsr(*args, timeout: float = 300, check: bool = True) -> subprocess.CompletedProcess:
    result = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "campaign", *map(str, args)],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=timeout,
        cwd=ROOT,
    )
    if check:
        assert result.returncode == 0, result.stderr
    return result


def start_campaign(*args, **popen) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "ffsr_pin", "campaign", *map(str, args), "--no-progress"],
        env=ENV,
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=_die_with_parent,
        **popen,
    )


def sample_rows(db: Path) -> list[tuple]:
    with sqlite3.connect(db) as connection:
        return connection.execute("SELECT * FROM samples ORDER BY case_id, attitude").fetchall()


def summary_rows(db: Path) -> list[tuple]:
    with sqlite3.connect(db) as connection:
        return connection.execute("SELECT * FROM summary ORDER BY case_id").fetchall()


def done_chunks(db: Path, chunk: int = 16) -> int:
    """Chunks of ``chunk`` attitudes with at least one row in ``db`` (read-only; 0 while it does not exist yet)."""
    try:
        connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        try:
            return connection.execute(
                f"SELECT COUNT(DISTINCT case_id * 1000 + attitude / {int(chunk)}) FROM samples"
            ).fetchone()[0]
        finally:
            connection.close()
    except sqlite3.Error:
        return 0


def wait_for_chunks(db: Path, process: subprocess.Popen, at_least: int, timeout: float = 240) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        done = done_chunks(db)
        if done >= at_least:
            return done
        assert process.poll() is None, process.communicate()[1]
        time.sleep(0.05)
    raise AssertionError(f"{db}: fewer than {at_least} chunks after {timeout} s")


def wait_gone(pids: list[int], timeout: float = 30) -> list[int]:
    """The pids still alive (not zombies) after ``timeout``."""
    deadline = time.monotonic() + timeout
    while True:
        alive = [p for p in pids if psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE]
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.1)


def descendants(pid: int) -> list[int]:
    try:
        return [p.pid for p in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def wait_for_workers(pid: int, count: int, timeout: float = 120) -> list[int]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        children = descendants(pid)
        if len(children) >= count:
            return children
        time.sleep(0.05)
    raise AssertionError(f"the client started no {count} worker processes in {timeout} s")


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("campaign")


@pytest.fixture(scope="module")
def campaign_file(folder) -> Path:
    return write_campaign(folder)


@pytest.fixture(scope="module")
def reference(folder, campaign_file) -> tuple[Path, list[tuple]]:
    """One uninterrupted run on the embedded LocalCluster: its database and samples rows."""
    db = folder / "reference.sqlite"
    result = ffsr(campaign_file, "--db", db, "--workers", 2, "--json", "--no-progress")
    payload = json.loads(result.stdout)
    assert payload["run"] == {"chunks": CHUNKS, "already_done": 0, "computed": CHUNKS, "workers": 2, "radii": 4}
    rows = sample_rows(db)
    assert len(rows) == 4 * 64 and len({(r[0], r[1]) for r in rows}) == len(rows)
    return db, rows


# -- the results ------------------------------------------------------------------------------------------------


def test_a_case_gives_the_samples_of_a_plain_scan(reference) -> None:
    """Case (paper path, S0 = −5) is Example 2 itself: its rows are those of `ffsr scan` (model from the URDF file)."""
    db, rows = reference
    result = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", "scan", str(EXAMPLE2), "--samples", "64", "--json", "--no-progress"],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=300,
        check=True,
    )
    scan = json.loads(result.stdout)["results"]
    case0 = [r for r in rows if r[0] == 0]
    assert len(case0) == len(scan) == 64
    for row, sample in zip(case0, scan):
        np.testing.assert_array_equal(row[2:6], sample["quaternion"])
        assert bool(row[7]) == sample["admissible"] and row[10] == sample["stop_reason"]
        # Both run the batched engine, on chunks of different sizes: stacked numpy arithmetic is not bit-identical
        # across batch compositions, so an event located to 1e-13 of a step agrees to round-off, not to the bit.
        assert row[8] == pytest.approx(sample["min_abs_measure"], rel=1e-9, abs=1e-12, nan_ok=True)
        assert row[9] == pytest.approx(sample["stop_fraction"], rel=1e-9, abs=1e-12, nan_ok=True)


def test_summary_and_report_agree_with_the_samples(reference, folder) -> None:
    db, rows = reference
    csv_path, png = folder / "table.csv", folder / "table.png"
    payload = json.loads(ffsr("--report", db, "--json", "--csv", csv_path, "--plot", png).stdout)
    assert payload["axes"] == ["path", "singularity.margin"]
    assert [c["name"] for c in payload["cases"]] == [
        "path=paper, singularity.margin=-5",
        "path=paper, singularity.margin=-10",
        "path=short, singularity.margin=-5",
        "path=short, singularity.margin=-10",
    ]
    for case in payload["cases"]:
        mine = [r for r in rows if r[0] == case["case"]]
        assert case["admissible_fraction"] == pytest.approx(np.mean([r[7] for r in mine]), abs=1e-15)
        admissible = [r for r in mine if r[7]]
        best = max(admissible, key=lambda r: r[8])
        assert case["best_min_abs_measure"] == best[8] and case["best_quaternion"] == list(best[2:6])
        assert case["robustness_deg"] > 0 and case["robustness_note"] is None  # its value: test_campaign_robustness.py
    # A larger margin |S0| can only remove admissible attitudes (the same runs, a stricter test).
    fractions = [c["admissible_fraction"] for c in payload["cases"]]
    assert fractions[1] <= fractions[0] and fractions[3] <= fractions[2]
    assert csv_path.read_text().count("\n") == 5 and png.stat().st_size > 10_000
    with sqlite3.connect(db) as connection:
        assert connection.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        assert connection.execute("SELECT COUNT(*) FROM cases WHERE status = 'done'").fetchone()[0] == 4
        text, version = connection.execute("SELECT text, version FROM campaign").fetchone()
    assert "singularity.margin" in text and version
    table = ffsr("--report", db).stdout
    assert "path=short, singularity.margin=-10" in table and "admissible" in table
    refused = ffsr_in_process("--report", db, "--csv", csv_path)
    assert refused.returncode == 2 and "--force" in refused.stderr


# -- Dask: a real scheduler and two workers ----------------------------------------------------------------


@pytest.fixture(scope="module")
def dask_cluster(folder):
    """`dask scheduler` and two `dask worker` processes on 127.0.0.1, random ports."""
    scheduler_file = folder / "scheduler.json"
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
            preexec_fn=_die_with_parent,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "distributed.cli.dask_worker",
                        "--scheduler-file",
                        str(scheduler_file),
                        "--nworkers",
                        "1",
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
                    preexec_fn=_die_with_parent,
                )
            )
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=120)
        # --no-dashboard still leaves a dashboard on 0.0.0.0: the address is given instead, on loopback.
        everything = [psutil.Process(p.pid) for p in processes] + [
            psutil.Process(c) for p in processes for c in descendants(p.pid)
        ]
        listening = {
            c.laddr.ip for p in everything for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN
        }
        assert listening == {"127.0.0.1"}
        yield address, processes[1:]
    finally:
        for process in reversed(processes):
            for pid in descendants(process.pid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            process.kill()
            process.wait(timeout=30)


def test_scheduler_and_workers_give_the_rows_of_the_embedded_cluster(
    dask_cluster, reference, folder, campaign_file
) -> None:
    address, _ = dask_cluster
    db = folder / "scheduler.sqlite"
    payload = json.loads(ffsr(campaign_file, "--db", db, "--scheduler", address, "--json", "--no-progress").stdout)
    assert payload["run"]["workers"] == 2 and payload["run"]["computed"] == CHUNKS
    assert sample_rows(db) == reference[1]
    assert summary_rows(db) == summary_rows(reference[0])  # the robustness radii too


def test_a_worker_killed_during_the_campaign_changes_nothing(dask_cluster, reference, folder, campaign_file) -> None:
    address, workers = dask_cluster
    db = folder / "worker_killed.sqlite"
    client = start_campaign(campaign_file, "--db", db, "--scheduler", address, "--json")
    done_at_kill = wait_for_chunks(db, client, 2)
    # The worker process itself (the nanny's child), busy with its chunk; its nanny starts a new one.
    victim = descendants(workers[0].pid)
    assert victim
    for pid in victim:
        os.kill(pid, signal.SIGKILL)
    out, err = client.communicate(timeout=300)
    assert client.returncode == 0, err
    assert done_at_kill < CHUNKS - 2
    assert json.loads(out)["run"]["computed"] == CHUNKS
    assert sample_rows(db) == reference[1]
    assert summary_rows(db) == summary_rows(reference[0])


# -- the embedded cluster -------------------------------------------------------------------------------------


def test_sigkill_of_the_client_half_way_then_resume(reference, folder, campaign_file) -> None:
    db = folder / "killed.sqlite"
    client = start_campaign(campaign_file, "--db", db, "--workers", 2)
    workers = wait_for_workers(client.pid, 2)
    wait_for_chunks(db, client, CHUNKS // 2)
    client.kill()
    client.wait(timeout=30)
    done = done_chunks(db)
    assert CHUNKS // 2 <= done < CHUNKS
    assert wait_gone(workers) == [], "worker processes outlived the SIGKILLed client"
    refused = ffsr_in_process(campaign_file, "--db", db)
    assert refused.returncode == 2 and "already holds this campaign" in refused.stderr and "--resume" in refused.stderr
    # The rows are what this test is about: the radii after a resume are test_campaign_robustness.py's.
    resume = (campaign_file, "--db", db, "--resume", "--no-robustness", "--json", "--no-progress")
    payload = json.loads(ffsr(*resume, "--workers", 2).stdout)
    assert payload["run"]["already_done"] == done and payload["run"]["computed"] == CHUNKS - done
    rows = sample_rows(db)
    assert rows == reference[1]  # none lost, none twice (the primary key would refuse a duplicate too)
    again = json.loads(ffsr(*resume).stdout)
    assert again["run"]["computed"] == 0 and sample_rows(db) == rows


def test_ctrl_c_leaves_a_consistent_database_and_no_worker(folder, campaign_file) -> None:
    db = folder / "interrupted.sqlite"
    client = start_campaign(campaign_file, "--db", db, "--workers", 2, start_new_session=True)
    workers = wait_for_workers(client.pid, 2)
    wait_for_chunks(db, client, 2)
    os.killpg(client.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    _, err = client.communicate(timeout=120)
    assert client.returncode == 130, err
    assert "Traceback" not in err
    assert wait_gone(workers) == []
    with sqlite3.connect(db) as connection:
        assert connection.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        counts = connection.execute("SELECT COUNT(*) FROM samples GROUP BY case_id, attitude / 16").fetchall()
    assert counts and all(count == (16,) for count in counts)  # whole chunks only


def test_every_listening_socket_of_the_embedded_cluster_is_on_loopback() -> None:
    from ffsr_pin.campaign.executor import dask_client

    me = psutil.Process()
    others = {p.pid for p in me.children(recursive=True)}  # e.g. the module's dask scheduler and workers
    with dask_client(workers=2) as client:
        client.wait_for_workers(2, timeout=120)
        processes = [me] + [p for p in me.children(recursive=True) if p.pid not in others]
        listening = [c for p in processes for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN]
        assert len(listening) >= 3  # the scheduler and each worker (and nanny)
        assert {c.laddr.ip for c in listening} == {"127.0.0.1"}
        # The worker processes, descendants of this one (forks of the forkserver, which stays until this
        # process exits, as multiprocessing's resource tracker does).
        workers = sorted(client.run(os.getpid).values())
        assert len(workers) == 2 and set(workers) <= {p.pid for p in processes[1:]}
    assert wait_gone(workers) == []


# -- cases and bad input ----------------------------------------------------------------------------------


def test_cases_are_self_contained_and_the_product_of_the_axes(tmp_path) -> None:
    import pickle

    from ffsr_pin.campaign import load_campaign
    from ffsr_pin.campaign.tasks import case_problem, run_chunk

    campaign = load_campaign(
        write_campaign(
            tmp_path,
            axes={
                "path": [PAPER_PATH],
                "singularity.margin": [-5.0, -10.0],
                "momentum": [[0, 0, 0], [0, 0, 0.5]],
                "samples": [8, 16],
            },
            chunk=5,
        )
    )
    assert len(campaign.cases) == 8 and campaign.tasks == 4 * 2 + 4 * 4
    assert len({c.key for c in campaign.cases}) == 8
    case = pickle.loads(pickle.dumps(campaign.cases[0]))
    assert "<robot" in case.urdf_text and case.samples == 8 and not case.planar
    assert all(str(ROOT) not in value for value in map(str, case.values.values()))
    samples = run_chunk(case, case.attitudes()[:2])
    assert len(samples) == 2 and all(s.stop_reason for s in samples)
    # A worker builds a case's model once: another unpickled copy of the case finds it in the cache.
    assert case_problem(pickle.loads(pickle.dumps(case))) is case_problem(case)
    assert case_problem(campaign.cases[1]) is not case_problem(case)
    explicit = load_campaign(
        write_campaign(
            tmp_path,
            "explicit.yaml",
            axes=None,
            cases=[
                {"name": "drifting", "path": PAPER_PATH, "momentum": [0, 0, 0.5]},
                {"singularity.margin": -7},
            ],
        )
    )
    assert [c.name for c in explicit.cases] == ["drifting", "singularity.margin=-7"]
    assert explicit.axes == ["path", "singularity.margin", "momentum"]


def test_a_path_axis_takes_any_path_type(tmp_path) -> None:
    from ffsr_pin.campaign import load_campaign
    from ffsr_pin.campaign.tasks import case_problem

    corner = {
        "name": "corner",
        "type": "polyline",
        "points": [[1.0, 0.0, 0.0], [0.2, 0.9, 0.3], [-0.5, 0.8, 0.3317]],
        "duration": 200.0,
    }
    campaign = load_campaign(write_campaign(tmp_path, axes={"path": [PAPER_PATH, corner]}))
    assert [c.name for c in campaign.cases] == ["path=paper", "path=corner"]
    path = case_problem(campaign.cases[1]).path
    assert type(path).__name__ == "Polyline"
    np.testing.assert_allclose(path.position(np.array([0.0, 1.0])), [[1.0, 0.0, 0.0], [-0.5, 0.8, 0.3317]], atol=1e-12)


def test_a_mounted_arm_case_carries_its_composed_urdf(tmp_path) -> None:
    from ffsr_pin.campaign import load_campaign

    before = sorted(p.name for p in (ROOT / "configs").iterdir())
    campaign = load_campaign(write_campaign(tmp_path, axes={"robot": [str(ROOT / "configs" / "ur5_spacecraft.yaml")]}))
    (case,) = campaign.cases
    assert "ur5_on_spacecraft" in case.urdf_text and case.end_effector == "tool0"
    assert sorted(p.name for p in (ROOT / "configs").iterdir()) == before


def ffsr_in_process(*args) -> subprocess.CompletedProcess:
    """``ffsr campaign ARGS`` run by :func:`ffsr_pin.cli.main` in this process, in ROOT as :func:`ffsr` runs it.

    For the tests of a refusal's message and status, which ``main`` makes (its catch-all, its one line, its
    warnings after the command): each subprocess paid the interpreter's start-up, the campaign's imports and the
    worker forkserver that ``ffsr campaign`` starts before it reads its file (4-10 s on two loaded cores), here paid
    once per test process. What needs a real process (signals, a killed client, the workers' lifetime, resource
    limits, a scheduler's network errors) still runs one."""
    from ffsr_pin.cli import main

    out, err, here = io.StringIO(), io.StringIO(), os.getcwd()
    traceback = os.environ.pop("FFSR_TRACEBACK", None)  # as in a subprocess of test_campaign_faults.py's ENV
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(["campaign", *map(str, args)])
            except SystemExit as exit:  # argparse's own exits, which main() lets through as the program does
                code = exit.code if isinstance(exit.code, int) else int(exit.code is not None)
    finally:
        os.chdir(here)
        if traceback is not None:
            os.environ["FFSR_TRACEBACK"] = traceback
    return subprocess.CompletedProcess(["ffsr", "campaign", *map(str, args)], code, out.getvalue(), err.getvalue())


def error_of(*args, in_process: bool = True) -> str:
    """The one line of a refusal (status 2); in this process unless ``in_process`` is False (see above)."""
    result = ffsr_in_process(*args) if in_process else ffsr(*args, check=False)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ffsr: error: "), result.stderr
    return lines[0]


def test_bad_campaigns_are_one_line_errors(tmp_path) -> None:
    assert "unknown axis key 'singularity.measure'" in error_of(
        write_campaign(tmp_path, axes={"singularity.measure": ["det"]})
    )
    assert "axes.momentum is empty" in error_of(write_campaign(tmp_path, axes={"momentum": []}))
    bad_path = {"name": "flat", "start": [1.0, 0.0], "end": [0.0, 1.0]}
    message = error_of(write_campaign(tmp_path, axes={"path": [PAPER_PATH, bad_path]}))
    assert "case 'path=flat'" in message and "coordinates" in message
    message = error_of(write_campaign(tmp_path, axes={"singularity.margin": [-5.0, "big"]}))
    assert "case 'singularity.margin=big'" in message and "margin" in message
    message = error_of(write_campaign(tmp_path, samples=250_001, chunk=1))  # 4 cases
    assert "1,000,004 tasks" in message and "--yes" in message
    assert "unknown key 'sweep'" in error_of(write_campaign(tmp_path, sweep={}))
    assert "not found" in error_of("--report", tmp_path / "none.sqlite")


def test_a_database_is_never_silently_reused(reference, tmp_path, campaign_file) -> None:
    db = tmp_path / "copy.sqlite"
    db.write_bytes(reference[0].read_bytes())
    assert "already holds this campaign (16 of 16 chunks done)" in error_of(campaign_file, "--db", db)
    other = write_campaign(
        tmp_path, "other.yaml", axes={"path": [PAPER_PATH, SHORT_PATH], "singularity.margin": [-5.0, -12.0]}
    )
    assert "holds another campaign" in error_of(other, "--db", db)
    message = error_of(other, "--db", db, "--resume")
    assert (
        "2 case(s) differ or are new: path=paper, singularity.margin=-12; path=short, singularity.margin=-12" in message
    )
    assert "2 stored case(s) are not in the file" not in message  # the ids are the same, their keys differ
    junk = tmp_path / "junk.sqlite"
    junk.write_text("not a database")
    assert "is not a campaign database" in error_of(campaign_file, "--db", junk)
    assert junk.read_text() == "not a database"


def test_an_unreachable_scheduler_is_one_line_and_leaves_no_database(tmp_path, campaign_file) -> None:
    with socket.socket() as closed:  # a free port that nothing listens on
        closed.bind(("127.0.0.1", 0))
        port = closed.getsockname()[1]
    db = tmp_path / "never.sqlite"
    # A real process: the Dask client's failed connection is left to the process's end.
    message = error_of(campaign_file, "--db", db, "--scheduler", f"tcp://127.0.0.1:{port}", in_process=False)
    assert f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in message
    assert not db.exists()


def test_a_robot_shared_by_cases_warns_about_its_model_once(tmp_path) -> None:
    """Example 2's Table II inertia breaks the triangle inequality: said once per robot, not once per case."""
    import warnings

    from ffsr_pin.campaign import load_campaign

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        campaign = load_campaign(write_campaign(tmp_path))
    inertia = [w for w in caught if "triangle inequality" in str(w.message)]
    assert len(campaign.cases) == 4 and len(inertia) == 1
    assert campaign.cases[0].name in str(inertia[0].message)

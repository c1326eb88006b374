"""Faults, continued from tests/test_faults.py: signals leave nothing behind, files are never clobbered or
half-written, and nothing invalid is accepted silently; each through the ``ffsr`` command as a subprocess."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from tests.faults_support import (
    ENV,
    EXAMPLE1,
    PLANAR_URDF,
    all_fail,
    config,
    fails,
    ffsr,
    no_survivors,
    one_line,
    start,
    wait_for_workers,
)

# -- 3. signals leave nothing behind ----------------------------------------------------------------------------


def test_a_signal_during_a_scan_stops_it_and_its_workers():
    # SIGTERM and SIGHUP behave like Ctrl-C; after SIGKILL, which the scan cannot handle, the kernel's
    # parent-death signal stops the workers. The four scans run at once, each with two workers.
    expected = {
        signal.SIGINT: (130, "ffsr: interrupted"),
        signal.SIGTERM: (143, "ffsr: stopped by SIGTERM"),
        signal.SIGHUP: (129, "ffsr: stopped by SIGHUP"),
        signal.SIGKILL: (-signal.SIGKILL, None),
    }
    processes = {
        signum: start("scan", EXAMPLE1, "--samples", "20000", "--workers", "2", "--no-progress") for signum in expected
    }
    workers = {signum: wait_for_workers(process, 2) for signum, process in processes.items()}
    for signum, process in processes.items():
        process.send_signal(signum)
    for signum, process in processes.items():
        _, err = process.communicate(timeout=60)
        status, line = expected[signum]
        if line is None:
            assert process.returncode == status and err == b""
        else:
            one_line(process.returncode, err.decode(), status, prefix=line)
        no_survivors(workers[signum])


def test_under_nohup_a_hang_up_does_not_stop_a_scan_or_its_workers():
    # ``nohup ffsr scan ... &`` then logging out: the hang-up reaches the whole process group, and the user asked
    # the run to survive it. Before, ffsr put its own handler over the ignored SIGHUP, and its workers the default.
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "ffsr_pin",
            "scan",
            str(EXAMPLE1),
            "--samples",
            "3000",
            "--workers",
            "2",
            "--no-progress",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=ENV,
        preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN),
        start_new_session=True,
    )
    workers = wait_for_workers(process, 2)
    os.killpg(process.pid, signal.SIGHUP)
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err.decode()
    assert b"SIGHUP" not in err and b"admissible" in out.lower()
    no_survivors(workers)


# -- 4. files are never clobbered and never half-written ----------------------------------------------------------


def test_killed_in_the_middle_of_a_write_the_old_file_is_intact(tmp_path):
    # The old code opened the CSV for writing (truncating it) and wrote rows: a kill left a part of a file.
    old = b"the result of an earlier run\n"
    runs = {}
    for signum in (signal.SIGTERM, signal.SIGKILL):
        folder = tmp_path / signal.Signals(signum).name
        folder.mkdir()
        (folder / "t.csv").write_bytes(old)
        runs[signum] = (
            folder,
            start(
                "torques",
                EXAMPLE1,
                "--samples",
                "4000",
                "--csv",
                folder / "t.csv",
                "--force",
                stdout=subprocess.DEVNULL,
            ),
        )
    deadline = time.monotonic() + 180
    waiting = dict(runs)
    while waiting:
        for signum, (folder, process) in list(waiting.items()):
            if any(p.name.startswith(".t.csv.") for p in folder.iterdir()):  # the new CSV is being written
                process.send_signal(signum)
                del waiting[signum]
            else:
                assert process.poll() is None and time.monotonic() < deadline, "the run ended before writing"
        time.sleep(0.001)
    for signum, (folder, process) in runs.items():
        _, err = process.communicate(timeout=60)
        assert (folder / "t.csv").read_bytes() == old
        if signum == signal.SIGTERM:
            one_line(process.returncode, err.decode(), 143, prefix="ffsr: stopped by SIGTERM")
            assert [p.name for p in folder.iterdir()] == ["t.csv"]  # the temporary file was removed
        else:
            assert process.returncode == -signal.SIGKILL


def test_the_suffix_is_added_before_the_check_and_no_overwrite_without_force(tmp_path):
    status, _, err = ffsr("follow", EXAMPLE1, "--plot", tmp_path / "fig")
    assert status == 0, err
    figure = tmp_path / "fig.png"
    written = figure.read_bytes()
    assert written[:8] == b"\x89PNG\r\n\x1a\n"
    all_fail(
        2,
        [
            (("follow", EXAMPLE1, "--plot", tmp_path / "fig"), ("fig.png exists", "--force")),
            (("workspace", EXAMPLE1, "--plot", figure), ("fig.png exists", "--force")),
        ],
    )  # workspace had no --force
    assert figure.read_bytes() == written and sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]


def test_the_name_is_claimed_when_the_file_is_written(tmp_path):
    # A file that appears while a run computes (another run racing for the name) is not overwritten.
    from ffsr_pin.cli.output import destination, write_bytes
    from ffsr_pin.errors import InputValueError

    target = destination(tmp_path / "race", (".png",), "--plot", force=False)
    target.write_bytes(b"the other run's figure")
    with pytest.raises(InputValueError, match="race.png exists"):
        write_bytes(target, b"ours", force=False, flag="--plot")
    assert target.read_bytes() == b"the other run's figure" and len(list(tmp_path.iterdir())) == 1


# -- 5. nothing invalid is accepted silently ----------------------------------------------------------------------

URDF_CASES = [
    ('<mass value="40.0"/>', '<mass value="heavy"/>', ("link 'link1'", "<mass>", "value='heavy'")),
    ('ixx="1.665"', 'ixx="inf"', ("link 'link1'", "ixx='inf'")),
    ('<mass value="40.0"/>', '<mass value="-3"/>', ("link 'link1'", "mass -3")),
    ('ixx="1.665"', 'ixx="-2"', ("link 'link1'", "not positive semi-definite")),
    ('<axis xyz="0.0 0.0 1.0"/>', '<axis xyz="0 0 0"/>', ("joint 'joint1'", "<axis>", "zero")),
    ('<axis xyz="0.0 0.0 1.0"/>', '<axis xyz="0 0 1"/><mimic joint="joint2"/>', ("joint 'joint1'", "<mimic>")),
    ('<origin xyz="0.0 0.0 0.0"', '<origin xyz="0 nan 0"', ("<origin>", "xyz='0 nan 0'")),
]


def test_urdf_numbers_are_read_strictly(tmp_path):
    text = PLANAR_URDF.read_text()
    cases = []
    for i, (old, new, texts) in enumerate(URDF_CASES):
        assert old in text
        (tmp_path / f"bad{i}.urdf").write_text(text.replace(old, new, 1))
        cases.append((("info", tmp_path / f"bad{i}.urdf"), (f"bad{i}.urdf",) + texts))
    all_fail(2, cases)


def test_robot_names_are_literal():
    fails(2, "info", "example-robot-data:*", texts=("'example-robot-data:*'", "no such example-robot-data robot"))


def test_a_start_out_of_reach_has_one_answer_in_every_command(tmp_path):
    far = config(tmp_path, path__start=[10.0, 0.0])
    messages = all_fail(
        2, [((command, far), ("out of reach", "path.start")) for command in ("plan", "follow", "scan", "torques")]
    )
    assert len(set(messages)) == 1


def test_a_flag_the_run_does_not_use_is_refused(tmp_path):
    cases = [
        (("torques", EXAMPLE1, "--no-trajectory"), "--no-trajectory"),
        (("workspace", EXAMPLE1, "--force"), "--force"),
        (("viz", EXAMPLE1, "--html", "x.html", "--port", "7001"), "--port"),
    ]
    all_fail(2, [(args, (flag, "not used")) for args, flag in cases], cwd=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_a_permission_error_is_reported_as_such():
    fails(2, "follow", EXAMPLE1, "--plot", "/sys/fig.png", texts=("/sys/fig.png", "permission denied"))


def test_an_interrupt_a_library_turned_into_its_own_error_is_still_an_interrupt(monkeypatch, capsys):
    """numpy's import turns a Ctrl-C inside its C extension into an ImportError ('IMPORTANT: PLEASE READ
    THIS ...'); the command still says it was interrupted, with status 130, not 'internal error'."""
    import ffsr_pin.cli as cli

    def numpy_like_import():
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt as interrupt:
            raise ImportError("IMPORTANT: PLEASE READ THIS FOR ADVICE ON HOW TO SOLVE THIS ISSUE!") from interrupt

    monkeypatch.setattr(cli, "build_parser", numpy_like_import)
    assert cli.main(["info", str(EXAMPLE1)]) == 130
    assert capsys.readouterr().err == "ffsr: interrupted\n"


def test_a_stop_signal_is_held_until_the_temporary_file_is_known():
    # The CI run that failed: SIGTERM arrived between mkstemp and the ``try`` that removes its file. Another thread
    # runs meanwhile, as under pytest-xdist (the one that failed a signal mask: the kernel gave it the signal).
    import threading

    from ffsr_pin.processes import Interrupted, signals_held, stop_on_signals

    done = threading.Event()
    other = threading.Thread(target=done.wait, daemon=True)
    other.start()
    restore = stop_on_signals()
    try:
        reached = []
        with pytest.raises(Interrupted):
            with signals_held():
                for _ in range(3):
                    os.kill(os.getpid(), signal.SIGTERM)
                    time.sleep(0.01)
                reached.append("end of the block")
        assert reached == ["end of the block"]
        with pytest.raises(Interrupted):  # outside a hold, at once
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)
    finally:
        restore()
        done.set()


def test_a_signal_held_while_the_block_fails_wins_and_leaves_nothing_for_the_next_command():
    # Review: the held signal was lost when the block raised (a mkstemp that failed), then raised by the next hold.
    from ffsr_pin.processes import Interrupted, signals_held, stop_on_signals

    restore = stop_on_signals()
    try:
        with pytest.raises(Interrupted) as stopped:
            with signals_held():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.01)
                raise PermissionError("the folder cannot be written")
        assert stopped.value.signum == signal.SIGTERM
    finally:
        restore()
    restore = stop_on_signals()
    try:
        with signals_held():
            pass
    finally:
        restore()


def test_a_signal_a_library_swallowed_stops_the_command_before_its_output(capsys):
    # A SIGTERM during the import of a Cython extension (lxml's, numpy.random's) raised inside its bare `except:`
    # and was lost: `ffsr plan` then printed its plan and ended with 0 (test_faults_startup, 2 runs in 300).
    import argparse

    from ffsr_pin.cli.printing import emit
    from ffsr_pin.processes import Interrupted, raise_if_interrupted, stop_on_signals

    restore = stop_on_signals()
    try:
        raise_if_interrupted()  # nothing arrived: nothing raised
        try:  # what the library does
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1.0)
        except:  # noqa: E722
            pass
        with pytest.raises(Interrupted) as stopped:
            emit(argparse.Namespace(json=True), {"a": 1}, str)
        assert stopped.value.signum == signal.SIGTERM and capsys.readouterr().out == ""
    finally:
        restore()


def test_without_hard_links_the_output_is_claimed_and_a_failed_move_leaves_no_empty_file(tmp_path, monkeypatch):
    # A file system without hard links (some network and FAT mounts): the name is claimed empty, then the full
    # file moved onto it; a move that fails must not leave the empty claim (the next run would refuse it).
    import errno as errors

    from ffsr_pin.cli import output

    def no_link(source, target):
        raise OSError(errors.EPERM, "Operation not permitted")

    monkeypatch.setattr(output.os, "link", no_link)
    written = tmp_path / "t.csv"
    assert output.write_bytes(written, b"a,b\n", force=False) == 4
    umask = os.umask(0)
    os.umask(umask)
    assert written.read_bytes() == b"a,b\n" and written.stat().st_mode & 0o777 == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]

    def no_replace(source, target):
        raise OSError(errors.EIO, "Input/output error")

    monkeypatch.setattr(output.os, "replace", no_replace)
    with pytest.raises(OSError):
        output.write_bytes(tmp_path / "u.csv", b"x\n", force=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv"]

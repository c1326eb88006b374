"""Faults and hostile input, each through the ``ffsr`` command as a subprocess (issue 13).

Every case checks the exit status, one line on stderr and no traceback, that no process is left behind, and
that files are unchanged or complete. Memory and file-size limits come from ``resource.setrlimit`` in the
child, signals are real signals, and a full disk is ``/dev/full``.
"""

from __future__ import annotations

import copy
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
EXAMPLE1 = REPO / "configs" / "example1.yaml"
EXAMPLE2 = REPO / "configs" / "example2.yaml"
PLANAR_URDF = REPO / "robots" / "planar_2dof.urdf"
ENV = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
ENV.pop("FFSR_TRACEBACK", None)


def _limits(memory: int | None = None, file_size: int | None = None):
    def apply() -> None:
        if memory is not None:
            resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        if file_size is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (file_size, file_size))

    return apply


def start(
    *args, memory: int | None = None, file_size: int | None = None, stdout=subprocess.PIPE, cwd=None
) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "ffsr_pin", *map(str, args)],
        stdout=stdout,
        stderr=subprocess.PIPE,
        env=ENV,
        cwd=cwd,
        preexec_fn=_limits(memory, file_size),
        start_new_session=True,
    )


def ffsr(*args, timeout: float = 120, **kwargs) -> tuple[int, str, str]:
    process = start(*args, **kwargs)
    out, err = process.communicate(timeout=timeout)
    return process.returncode, (out or b"").decode(), err.decode()


def one_line(status: int, err: str, expected_status: int, *texts: str, prefix: str = "ffsr: error: ") -> str:
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if not line.startswith("ffsr: warning: ")]
    assert status == expected_status, f"status {status}, stderr {err!r}"
    assert len(lines) == 1 and lines[0].startswith(prefix), f"not one {prefix!r} line: {err!r}"
    for text in texts:
        assert text in lines[0], f"{text!r} not in {lines[0]!r}"
    return lines[0]


def fails(expected_status: int, *args, texts: tuple[str, ...] = (), **kwargs) -> str:
    status, _, err = ffsr(*args, **kwargs)
    return one_line(status, err, expected_status, *texts)


def all_fail(expected_status: int, cases: list[tuple[tuple, tuple[str, ...]]], **kwargs) -> list[str]:
    """Run every (args, texts) case at once (the machine's cores are shared) and check each like :func:`fails`."""
    processes = [start(*args, **kwargs) for args, _ in cases]
    messages = []
    for process, (_args, texts) in zip(processes, cases):
        _, err = process.communicate(timeout=180)
        messages.append(one_line(process.returncode, err.decode(), expected_status, *texts))
    return messages


def config(tmp_path: Path, name: str = "c.yaml", source: Path = EXAMPLE1, **edits) -> Path:
    """``source`` with dotted-key edits (``path__start=[...]``), its robot path made absolute."""
    data = yaml.safe_load(source.read_text())
    data["robot"]["urdf"] = str((source.parent / data["robot"]["urdf"]).resolve())
    data = copy.deepcopy(data)
    for dotted, value in edits.items():
        *parents, last = dotted.split("__")
        node = data
        for key in parents:
            node = node.setdefault(key, {})
        node[last] = value
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def no_survivors(pids: list[int], within: float = 5.0) -> None:
    deadline = time.monotonic() + within
    alive = pids
    while time.monotonic() < deadline:
        alive = [pid for pid in pids if psutil.pid_exists(pid) and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE]
        if not alive:
            return
        time.sleep(0.05)
    raise AssertionError(f"processes left behind: {alive}")


def wait_for_workers(process: subprocess.Popen, count: int, timeout: float = 60.0) -> list[int]:
    parent = psutil.Process(process.pid)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        children = parent.children(recursive=True)
        if len(children) >= count:
            return [child.pid for child in children]
        assert process.poll() is None, process.stderr.read().decode()
        time.sleep(0.02)
    raise AssertionError("the scan did not start its workers")


# -- 1. a traceback is never the answer -----------------------------------------------------------------------


def test_workers_out_of_range_is_one_line():
    for workers in ["-1", "3000", str(10**30), "two"]:
        fails(
            2,
            "scan",
            EXAMPLE1,
            "--workers",
            workers,
            "--no-progress",
            texts=("--workers must be an integer from 0 to",),
        )


def test_huge_sample_counts_are_refused_before_anything_is_allocated():
    # 2 GB of address space: the old code died with numpy's MemoryError; now the bound refuses it up front
    cases = [
        (("scan", EXAMPLE1, "--samples", samples, "--no-progress"), ("--samples", "too many"))
        for samples in (10**30, 10**9)
    ]
    cases.append((("torques", EXAMPLE1, "--samples", 10**9), ("--samples", "too many")))
    all_fail(2, cases, memory=2 * 2**30)


def test_json_to_a_full_disk_is_one_line_and_status_1():
    for args in (("follow", EXAMPLE1, "--json"), ("--help",)):  # argparse alone ignored a failed write of --help
        with open("/dev/full", "wb") as full:
            process = start(*args, stdout=full)
            _, err = process.communicate(timeout=120)
        one_line(process.returncode, err.decode(), 1, "standard output", "disk full?")


def test_file_size_limit_on_plot_and_html_leaves_no_file(tmp_path):
    cases = [
        (("follow", EXAMPLE1, "--plot", tmp_path / "f.png"), ("f.png", "ulimit -f")),
        (("viz", EXAMPLE1, "--html", tmp_path / "v.html"), ("v.html", "ulimit -f")),
    ]
    all_fail(1, cases, file_size=16_000)
    assert list(tmp_path.iterdir()) == []  # neither a truncated output nor a temporary file


def test_ctrl_c_while_the_command_is_still_importing():
    process = start("scan", EXAMPLE1, "--samples", "5000", "--no-progress")
    maps = Path(f"/proc/{process.pid}/maps")
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:  # numpy is loaded: our code runs; Pinocchio and the rest are still to come
        text = maps.read_text() if maps.exists() else ""
        if "_multiarray_umath" in text:
            break
        time.sleep(0.002)
    assert "libpinocchio" not in text, "too late: the imports were over"
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    one_line(process.returncode, err.decode(), 130, prefix="ffsr: interrupted")


# A Ctrl-C that lands while the command loads the standard library, before cli.main installs its handlers:
# here an import hook raises it as argparse (imported by ffsr_pin.cli) is loaded.
INTERRUPT_AT_ARGPARSE = """
import sys, importlib.abc
class Interrupt(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name == "argparse":
            raise KeyboardInterrupt
sys.modules.pop("argparse", None)
sys.meta_path.insert(0, Interrupt())
from ffsr_pin.program import main
sys.exit(main())
"""


def test_ctrl_c_while_python_loads_the_command_line_module_is_one_line():
    process = subprocess.run(
        [sys.executable, "-c", INTERRUPT_AT_ARGPARSE, "plan", str(EXAMPLE1)],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=60,
    )
    one_line(process.returncode, process.stderr, 130, prefix="ffsr: interrupted")


def test_the_console_script_is_the_program_entry_point():
    """The installed ``ffsr`` imports ffsr_pin.program first (ffsr_pin.cli would load the standard library
    before anything could catch a Ctrl-C)."""
    import tomllib

    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"ffsr": "ffsr_pin.program:run"}


LEAVING = """
import atexit, sys, threading, time
import ffsr_pin.program as program
atexit.register(lambda: print("atexit ran", flush=True))
if sys.argv[1] == "thread":
    threading.Thread(target=lambda: (time.sleep(0.3), print("the thread ended", flush=True))).start()
print("output", end="")  # left in the buffer: leave() flushes it
program.leave(int(sys.argv[2]))
"""


@pytest.mark.parametrize("case", ["alone", "thread"])
def test_the_program_leaves_with_its_status_its_output_and_its_exit_handlers(case):
    """program.leave skips the interpreter's teardown only: the buffered output arrives, the atexit handlers run,
    the status is the command's; a thread still running is waited for (the interpreter's usual exit)."""
    done = subprocess.run(
        [sys.executable, "-c", LEAVING, case, "3"], capture_output=True, text=True, env=ENV, timeout=60
    )
    assert done.returncode == 3, done.stderr
    ended = "the thread ended\n" if case == "thread" else ""
    assert done.stdout == f"output{ended}atexit ran\n" and done.stderr == ""


def test_alias_bomb_is_refused_fast_with_bounded_memory(tmp_path):
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for previous, name in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{name}: &{name} [{','.join([f'*{previous}'] * 9)}]")
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines + ["robot: {urdf: *i, end_effector: ee}", "path: {start: *i, end: [0, 1]}"]) + "\n")
    assert bomb.stat().st_size < 800  # 9^9 = 387 million strings once expanded
    started = time.monotonic()
    message = fails(2, "follow", bomb, memory=2 * 2**30, texts=("bomb.yaml", "aliases", "expand"))
    assert time.monotonic() - started < 30 and len(message) < 300


def test_echoed_values_are_cut(tmp_path):
    huge = "x" * 200_000
    message = fails(
        2, "follow", config(tmp_path, path__start=[huge, 0.0]), texts=("path.start[0] must be a number", "...")
    )
    assert len(message) < 400
    message = fails(2, "scan", EXAMPLE1, "--samples", "9" * 5000, texts=("--samples",))
    assert len(message) < 500


def test_a_duplicate_key_is_refused(tmp_path):
    text = EXAMPLE1.read_text().replace("../robots", str(REPO / "robots")) + "path:\n  start: [1.0, 0.0]\n"
    (tmp_path / "dup.yaml").write_text(text)
    fails(2, "follow", tmp_path / "dup.yaml", texts=("dup.yaml", "'path' appears twice", "first at line"))


# -- 2. bounded resources ---------------------------------------------------------------------------------------


def test_ports_are_bounded():
    for port in ["65536", "-1", "1e30"]:
        fails(2, "viz", EXAMPLE1, "--serve", "--port", port, texts=("--port must be an integer from 0 to 65535",))


def test_numbers_in_the_configuration_have_sane_ranges(tmp_path):
    cases = [
        ({"path__start": [1e308, 0.0]}, ("path.start[0]", "1000 m")),
        ({"path__duration": 1e308}, ("path.duration", "1e+09")),
        ({"path__duration": 1e-300}, ("path.duration",)),
        ({"momentum": [1e300, 0.0, 0.0]}, ("momentum[0]",)),
        ({"singularity__margin": 1e200}, ("singularity.margin",)),
        ({"scan__workers": 3000}, ("scan.workers", "cores")),
    ]
    all_fail(
        2, [(("torques", config(tmp_path, f"c{i}.yaml", **edits)), texts) for i, (edits, texts) in enumerate(cases)]
    )


def test_a_scan_that_would_run_for_hours_asks_for_yes(tmp_path):
    from ffsr_pin.cli import _memory_for_results
    from ffsr_pin.cli.scan import SCAN_BYTES_PER_SAMPLE

    samples = 2_000_000  # a spatial sample takes milliseconds: hours on two cores
    expected = "--yes" if samples * SCAN_BYTES_PER_SAMPLE <= _memory_for_results() else "too many"
    message = fails(2, "scan", EXAMPLE2, "--samples", samples, "--no-progress", texts=("--samples", expected))
    if expected == "--yes":
        assert "would take about" in message and "measured" in message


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

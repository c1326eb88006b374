"""Faults and hostile input, each through the ``ffsr`` command as a subprocess (issue 13).

Every case checks the exit status, one line on stderr and no traceback, that no process is left behind, and
that files are unchanged or complete. Memory and file-size limits come from ``resource.setrlimit`` in the
child, signals are real signals, and a full disk is ``/dev/full``.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.faults_support import (
    ENV,
    EXAMPLE1,
    EXAMPLE2,
    REPO,
    all_fail,
    config,
    fails,
    one_line,
    start,
)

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
program.exit_without_teardown()  # as the program's run() does first
atexit.register(lambda: print("atexit ran", flush=True))
class Torn:
    def __del__(self):
        print("torn down", flush=True)  # the interpreter's teardown, which leave() skips
kept = Torn()
if sys.argv[1] == "thread":
    threading.Thread(target=lambda: (time.sleep(0.3), print("the thread ended", flush=True))).start()
print("output", end="")  # left in the buffer: leave() flushes it
program.leave(int(sys.argv[2]))
"""


@pytest.mark.parametrize("case", ["alone", "thread"])
def test_the_program_leaves_with_its_status_its_output_and_its_exit_handlers(case):
    """program.leave skips the interpreter's teardown only (no object is torn down): the buffered output arrives,
    the atexit handlers run, the status is the command's; a thread still running is waited for first."""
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

"""A stop signal while ``ffsr`` starts (it loads the standard library, numpy, scipy, Pinocchio) ends it like
any other: one line, ``ffsr: stopped by SIGTERM`` (or SIGHUP, or ``ffsr: interrupted``), status 128 + the
signal, no traceback, nothing on stdout, no process left (see :mod:`ffsr_pin.program`).

The instants are keyed to the import Python is doing (``-X importtime`` writes each module's line on stderr
as its import ends), so that the signal lands where it must, whatever the machine's load: inside the import
of :mod:`ffsr_pin.cli` (before its own handlers existed, the fault) and inside numpy's import (a library may
turn the interrupt into an ImportError of its own). Fixed instants after the start are checked too; there, a
signal may still land while the interpreter itself starts, before any line of ``ffsr`` runs, and only then may
the default action end the process.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

REPO = Path(__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
ENV.pop("FFSR_TRACEBACK", None)
COMMAND = ["-m", "ffsr_pin", "plan", str(REPO / "configs" / "example1.yaml")]
LINES = {
    signal.SIGINT: "ffsr: interrupted",
    signal.SIGTERM: "ffsr: stopped by SIGTERM",
    signal.SIGHUP: "ffsr: stopped by SIGHUP",
}
UNRAISABLE_IN_IMPORT = "Exception ignored in: <function _get_module_lock.<locals>.cb"
"""How Python's default unraisable hook begins where a KeyboardInterrupt hit an import's module-lock callback."""
OURS_AFTER_THE_ENTRY = ("ffsr_pin.errors", "ffsr_pin.bounds", "ffsr_pin.cli")
"""Modules imported only after :func:`ffsr_pin.program.main` began: a line of one proves the program ran."""


def start() -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-X", "importtime", *COMMAND],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=ENV,
        cwd=REPO,
        start_new_session=True,
    )


def imported(line: str) -> str | None:
    """The module of a ``-X importtime`` line (``import time: self | cumulative | name``), else None."""
    return line.rsplit("|", 1)[1].strip() if line.startswith("import time:") else None


def finish(process: subprocess.Popen, err_so_far: bytes = b"") -> tuple[bytes, list[str], list[str]]:
    """Wait for the end; stdout, the modules imported and the program's own stderr lines."""
    sid = process.pid
    out, err = process.communicate(timeout=120)
    lines = (err_so_far + err).decode(errors="replace").splitlines()
    left = [p.pid for p in psutil.process_iter() if _session(p.pid) == sid]
    assert not left, f"processes left behind: {left}"
    return out, [m for m in map(imported, lines) if m], [line for line in lines if imported(line) is None]


def _session(pid: int) -> int | None:
    try:
        return os.getsid(pid)
    except OSError:
        return None


def check_stopped(process: subprocess.Popen, signum: int, out: bytes, said: list[str]) -> None:
    assert "Traceback" not in "\n".join(said), said
    assert process.returncode == 128 + signum and said == [LINES[signum]], (process.returncode, said)
    assert out == b""


MARKERS = {
    "in ffsr_pin.cli": lambda module: module == "dataclasses",  # imported by ffsr_pin.bounds, under ffsr_pin.cli
    "after ffsr_pin.bounds": lambda module: module == "ffsr_pin.bounds",
    "in numpy": lambda module: module.startswith("numpy."),
    "in numpy._core": lambda module: module.startswith("numpy._core.") or module.startswith("numpy.core."),
    "in pinocchio": lambda module: module.startswith("pinocchio"),
    "in scipy": lambda module: module.startswith("scipy."),
}


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=lambda s: s.name)
@pytest.mark.parametrize("where", list(MARKERS))
def test_a_stop_signal_while_the_command_loads_is_one_line(where, signum):
    process = start()
    seen = b""
    assert process.stderr is not None
    for raw in process.stderr:  # each module's line, as its import ends
        seen += raw
        module = imported(raw.decode(errors="replace"))
        if module and MARKERS[where](module):
            process.send_signal(signum)
            break
    else:
        pytest.fail(f"no import {where}: {seen[-500:]!r}")
    out, _, said = finish(process, seen)
    check_stopped(process, signum, out, said)


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT], ids=lambda s: s.name)
def test_a_stop_signal_at_fixed_instants_after_the_start(signum):
    for delay in (0.02, 0.05, 0.1, 0.2, 0.3):
        process = start()
        time.sleep(delay)
        process.send_signal(signum)
        out, modules, said = finish(process)
        if process.returncode != 128 + signum and not any(m.startswith(OURS_AFTER_THE_ENTRY) for m in modules):
            continue  # the interpreter itself was starting: no line of ffsr had run
        if signum == signal.SIGINT and before_the_handler(said):
            # Python's own SIGINT handler, before ffsr's first line, raised into an import's lock callback: the
            # command then ran, and must have ended as without the signal
            assert process.returncode == 0 and out, (process.returncode, said)
            continue
        check_stopped(process, signum, out, said)


def before_the_handler(said: list[str]) -> bool:
    """Whether stderr shows the KeyboardInterrupt of Python's default SIGINT handler (``KeyboardInterrupt: ``,
    no signal name: ffsr's handlers end the process at once, or raise ``Interrupted('SIGINT')``) said unraisable by
    Python's default hook, which ffsr's replaces: the signal came while the interpreter was starting, it was
    swallowed there, and the command then ran (about 1 run in 40 of this test under load)."""
    return bool(said) and said[0].startswith(UNRAISABLE_IN_IMPORT) and "KeyboardInterrupt: " in said


def test_the_line_is_the_one_cli_main_says():
    """The handler of the start and the exit says the same line as :func:`ffsr_pin.cli.exits.interrupted`."""
    from ffsr_pin.cli.exits import interrupted
    from ffsr_pin.stopping import stop_line

    assert {signum: stop_line(signum) for signum in LINES} == LINES
    assert interrupted(signal.SIGTERM, []) == 143

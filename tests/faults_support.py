"""What the fault tests share (tests/test_faults.py, tests/test_faults_files.py): ``ffsr`` run as a subprocess under
memory and file-size limits, the one-line check of a refusal, a configuration edited in a scratch folder, and
the checks that no process survives."""

from __future__ import annotations

import copy
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import psutil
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

"""processes.CallBeside: one call in a forked child while the caller works; the same value, warnings and errors as
the call made here, and no child left behind."""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
import warnings

import pytest

from ffsr_pin.errors import InputValueError
from ffsr_pin.processes import CallBeside


def where(value: int) -> tuple[int, int]:
    return os.getpid(), value * 2


def warns(text: str) -> str:
    warnings.warn(text, UserWarning, stacklevel=1)
    return text


def fails(marker_file: str) -> None:
    with open(marker_file, "a") as file:  # one line per call: in the child, then here
        file.write(f"{os.getpid()}\n")
    raise InputValueError("no such thing; give another")


def sleeps(pid_file: str) -> None:
    with open(pid_file, "w") as file:
        file.write(str(os.getpid()))
    time.sleep(120)


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def without_seconds(payload):
    """A JSON payload without its ``seconds`` (the time a computation took), to compare two runs."""
    if isinstance(payload, dict):
        return {k: without_seconds(v) for k, v in payload.items() if k != "seconds"}
    if isinstance(payload, list):
        return [without_seconds(v) for v in payload]
    return payload


def ran_in_a_fresh_process(request: pytest.FixtureRequest) -> bool:
    """Run this test again in a new interpreter when threads run here, and say whether it did.

    CallBeside forks only a single-threaded process (a fork copies one thread and whatever locks the others held;
    see test_nothing_is_forked_while_other_threads_run), and a test process that earlier tests left with a thread
    (a pytest-xdist worker, a viewer, a progress bar) would compute the call here: the test of the fork itself is
    then made where no other thread runs, and must pass there.
    """
    if threading.active_count() == 1 or os.environ.get("FFSR_CALL_BESIDE_FRESH"):
        return False
    node = f"{request.node.path}::{request.node.name}"
    env = {**os.environ, "FFSR_CALL_BESIDE_FRESH": "1"}
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:xdist", node],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return True


def test_the_value_comes_from_another_process(request):
    if ran_in_a_fresh_process(request):
        return
    with CallBeside(where, 21) as call:
        pid, value = call.result()
    assert value == 42 and pid != os.getpid()


def test_without_parallel_it_is_computed_here_when_asked():
    with CallBeside(where, 21, parallel=False) as call:
        assert call.pid is None
        assert call.result() == (os.getpid(), 42)


def test_warnings_of_the_child_reach_the_caller(request):
    if ran_in_a_fresh_process(request):
        return
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with CallBeside(warns, "the model is odd") as call:
            assert call.result() == "the model is odd"
    assert [str(w.message) for w in caught] == ["the model is odd"]


def test_an_error_in_the_child_is_the_error_of_the_call_made_here(tmp_path, request):
    if ran_in_a_fresh_process(request):
        return
    marker = tmp_path / "calls"
    with CallBeside(fails, str(marker)) as call, pytest.raises(InputValueError, match="no such thing"):
        call.result()
    pids = marker.read_text().split()
    assert len(pids) == 2 and pids[1] == str(os.getpid()) and pids[0] != pids[1]


def test_leaving_the_block_stops_a_child_still_running(tmp_path, request):
    if ran_in_a_fresh_process(request):
        return
    pid_file = tmp_path / "pid"
    with pytest.raises(KeyError), CallBeside(sleeps, str(pid_file)) as call:
        for _ in range(500):
            if pid_file.exists() and pid_file.read_text():
                break
            time.sleep(0.01)
        raise KeyError("the caller's own work failed")
    assert call.pid is None and not alive(int(pid_file.read_text()))


def test_plan_on_two_cores_is_the_plan_made_one_after_the_other(example1):
    """The tangency method in a child while the edge finder runs here: the same plan as with one process."""
    from dataclasses import replace

    from ffsr_pin.planners import plan
    from ffsr_pin.problem import Problem

    one_process = replace(example1.config, scan=replace(example1.config.scan, workers=1))
    sequential = plan(Problem.from_config(one_process))
    parallel = plan(example1)
    assert without_seconds(parallel.to_json()) == without_seconds(sequential.to_json())


def test_nothing_is_forked_while_other_threads_run():
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        with CallBeside(where, 21) as call:
            assert call.pid is None
            assert call.result() == (os.getpid(), 42)
    finally:
        release.set()
        other.join()


def test_ready_says_whether_the_answer_is_in(tmp_path, request):
    if ran_in_a_fresh_process(request):
        return
    gate = tmp_path / "gate"
    with CallBeside(waits_for, str(gate)) as call:
        assert call.pid is not None and not call.ready()  # the child waits for the gate
        (tmp_path / "gate.tmp").write_text("open")
        os.replace(tmp_path / "gate.tmp", gate)  # at once: the child polls for the name, then reads it whole
        import select

        select.select([call._pipe], [], [])  # until the child writes (no clock: a loaded machine only waits longer)
        assert call.ready() and call.result() == "open"
    with CallBeside(where, 21, parallel=False) as call:
        assert call.ready()  # no child: result() computes it here, without waiting for anyone


def waits_for(gate: str) -> str:
    for _ in range(6000):
        if os.path.exists(gate):
            return open(gate).read()
        time.sleep(0.01)
    return "timed out"

"""Shared fixtures: the paper's robots and problems, loaded once per test session."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# The tests send SIGINT and SIGHUP to ffsr processes and check that they stop; ffsr keeps a signal it was started
# with ignored (``nohup``), and a child inherits an ignored signal, so a suite run under nohup or as a background
# job would see its children survive. Its processes get the terminal's dispositions.
if signal.getsignal(signal.SIGHUP) == signal.SIG_IGN:
    signal.signal(signal.SIGHUP, signal.SIG_DFL)
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def needs_compiled(compiled, path_description: str) -> pytest.MarkDecorator:
    """Skip a test of a compiled loop (``compiled``, None when the extension lacks it) only where the loop is not
    required: under FFSR_REQUIRE_COMPILED=1 (.ci/run) the test runs, and the missing extension fails it."""
    return pytest.mark.skipif(
        compiled is None and os.environ.get("FFSR_REQUIRE_COMPILED") != "1",
        reason=f"the engine takes the {path_description}",
    )


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def example1():
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem

    return Problem.from_config(load_config(ROOT / "configs" / "example1.yaml"))


@pytest.fixture(scope="session")
def example2():
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem

    return Problem.from_config(load_config(ROOT / "configs" / "example2.yaml"))


@pytest.fixture(scope="session")
def plan_json(tmp_path_factory, worker_id):
    """``ffsr plan configs/NAME.yaml --json`` as a fresh process prints it, run once per test session for each NAME:
    the planar plan takes about 10 s and the spatial one longer, and five test files read the same two payloads.
    Under pytest-xdist the workers share it through a file in their common temporary folder: the first worker
    that needs a payload computes it while holding that file's lock, the others wait for the lock and read it
    (pytest-xdist's documented way to run a session fixture once)."""
    import fcntl
    import json
    import subprocess
    import sys

    shared = tmp_path_factory.getbasetemp() if worker_id == "master" else tmp_path_factory.getbasetemp().parent
    payloads: dict[str, dict] = {}

    def computed(name: str) -> str:
        done = subprocess.run(
            [sys.executable, "-m", "ffsr_pin", "plan", str(ROOT / "configs" / f"{name}.yaml"), "--json"],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr
        return done.stdout

    def payload(name: str) -> dict:
        if name not in payloads:
            stored = shared / f"plan_json_{name}.json"
            with open(shared / f"plan_json_{name}.lock", "w") as lock:
                fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, also if computed() fails
                if not stored.exists():
                    text = computed(name)
                    partial = stored.with_suffix(".partial")
                    partial.write_text(text)
                    partial.replace(stored)
                text = stored.read_text()
            payloads[name] = json.loads(text)
        return payloads[name]

    return payload


# -- the order and grouping of the tests under pytest-xdist (the README's `-n 2 --dist loadgroup`) -------------

SLOW_MODULES_FIRST = (
    "test_campaign.py",
    "test_reorient.py",
    "test_campaign_faults.py",
    "test_engine.py",
    "test_registries.py",
    "test_report.py",
    "test_campaign_robustness.py",
    "test_pointing.py",
    "test_search.py",
    "test_mission.py",
    "test_examples.py",
    "test_edges_any_path.py",
    "test_least_travel.py",
    "test_redundancy.py",
    "test_spatial.py",
)
"""The modules that take longest (``--durations`` of full runs on two loaded cores), longest first. xdist hands out
its work units in collection order, one at a time to the worker that becomes free: a long module collected last
(alphabetically) left the other worker idle for minutes at the end of the run."""


def _uses_a_module_fixture(item: pytest.Item) -> bool:
    definitions = getattr(getattr(item, "_fixtureinfo", None), "name2fixturedefs", {})
    return any(defs and defs[-1].scope in ("module", "class") for defs in definitions.values())


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under ``--dist loadgroup``, every test that uses a module-scoped fixture goes to one xdist group per module:
    xdist otherwise deals the tests out one by one, so both workers computed each module's expensive fixture (a
    campaign run, a reorientation, a plan) once each. A test that names its own group (the browser tests' one
    "chromium" group) keeps it. Then the slowest modules come first (:data:`SLOW_MODULES_FIRST`); the order within
    a module is kept, so its module fixtures are still set up once."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None and _uses_a_module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(f"module:{item.path.name}"))
    rank = {name: i for i, name in enumerate(SLOW_MODULES_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: collection order otherwise

"""Shared fixtures: the paper's robots and problems, loaded once per test session."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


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
def plan_json():
    """``ffsr plan configs/NAME.yaml --json`` as a fresh process prints it, run once per test session (per xdist
    worker) for each NAME: the planar plan takes about 10 s and the spatial one longer, and five test files
    read the same two payloads."""
    import json
    import subprocess
    import sys

    payloads: dict[str, dict] = {}

    def payload(name: str) -> dict:
        if name not in payloads:
            done = subprocess.run(
                [sys.executable, "-m", "ffsr_pin", "plan", str(ROOT / "configs" / f"{name}.yaml"), "--json"],
                capture_output=True,
                text=True,
                cwd=ROOT,
                timeout=600,
            )
            assert done.returncode == 0, done.stderr
            payloads[name] = json.loads(done.stdout)
        return payloads[name]

    return payload

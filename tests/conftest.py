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

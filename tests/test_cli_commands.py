"""The command table of :mod:`ffsr_pin.cli.commands`: it agrees with what the modules register, and a command
imports what it uses and nothing else (``ffsr info`` loads neither scipy nor the planners, cma, Dask or
matplotlib; ``ffsr --help`` not even numpy)."""

from __future__ import annotations

import argparse
import importlib
import json
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import ffsr_pin.cli
from ffsr_pin.cli.commands import COMMANDS, build_parser, subcommand_parser

REPO = Path(__file__).resolve().parent.parent

LOADED = """
import json, sys
sys.argv = ["ffsr", *sys.argv[1:]]
from ffsr_pin.program import main
try:
    status = main()
except SystemExit as stop:  # --help
    status = stop.code
print(json.dumps({"status": status, "modules": sorted(sys.modules)}))
"""
"""Run the program as the console script does, then print the modules it loaded."""


def loaded_modules(*argv: str) -> set[str]:
    process = subprocess.run(
        [sys.executable, "-c", LOADED, *argv], capture_output=True, text=True, cwd=REPO, timeout=120
    )
    result = json.loads(process.stdout.splitlines()[-1])
    assert result["status"] == 0, process.stderr
    return set(result["modules"])


def loaded(modules: set[str], *packages: str) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in packages or m.startswith(packages))


def test_every_module_that_registers_commands_registers_exactly_those_of_the_table():
    registered: dict[str, str] = {}
    for info in pkgutil.iter_modules(ffsr_pin.cli.__path__):
        module = importlib.import_module(f"ffsr_pin.cli.{info.name}")
        if not hasattr(module, "register"):
            continue
        subparsers = argparse.ArgumentParser().add_subparsers()
        module.register(subparsers)
        registered.update({name: info.name for name in subparsers.choices})
    assert registered == {name: command.module for name, command in COMMANDS.items()}


@pytest.mark.parametrize("name", list(COMMANDS))
def test_each_command_parses_its_help(name, capsys):
    parser = build_parser()
    with pytest.raises(SystemExit) as stopped:
        parser.parse_args([name, "--help"])
    assert stopped.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: ffsr {name} ")
    assert subcommand_parser(parser, name).prog == f"ffsr {name}"


def test_the_listing_shows_each_command_with_its_line_of_the_table(capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args(["--help"])
    listing = " ".join(capsys.readouterr().out.split())
    for name, command in COMMANDS.items():
        assert f"{name} {' '.join(command.help.split())}" in listing


def test_info_loads_neither_scipy_nor_what_other_commands_use():
    modules = loaded_modules("info", "configs/example1.yaml", "--json")
    assert "pinocchio" in modules  # the probe sees what the command did load
    assert loaded(modules, "scipy", "cma", "dask", "distributed", "matplotlib", "meshcat") == []
    others = ("ffsr_pin.planners", "ffsr_pin.manoeuvre", "ffsr_pin.analysis", "ffsr_pin.campaign", "ffsr_pin.plots")
    assert loaded(modules, *others) == []
    assert loaded(modules, "ffsr_pin.cli.") == sorted(
        f"ffsr_pin.cli.{name}" for name in ("arguments", "commands", "core", "exits", "output", "printing")
    )


def test_the_listing_loads_no_numpy():
    modules = loaded_modules("--help")
    assert loaded(modules, "numpy", "pinocchio", "yaml") == []


def test_a_command_missing_from_the_table_still_runs(monkeypatch, capsys):
    """A module with ``register`` whose command has no entry (a merge that forgot one) is registered at once."""
    from ffsr_pin.cli import commands

    monkeypatch.delitem(commands.COMMANDS, "workspace")
    parser = build_parser()
    assert "ffsr_pin.cli.workspace" in sys.modules
    with pytest.raises(SystemExit) as stopped:
        parser.parse_args(["workspace", "--help"])
    assert stopped.value.code == 0 and capsys.readouterr().out.startswith("usage: ffsr workspace ")


def test_plan_loads_neither_the_search_nor_cma_dask_or_matplotlib():
    modules = loaded_modules("plan", "configs/example1.yaml", "--json")
    assert "ffsr_pin.planners.planar" in modules
    assert loaded(modules, "cma", "dask", "distributed", "matplotlib", "ffsr_pin.planners.search") == []
    assert "ffsr_pin.planners.spatial" not in modules  # a planar plan's estimate needs no spatial grid


def test_a_spatial_plan_loads_no_scipy_in_its_own_process():
    """Section V's child imports scipy (its root finder, and solve_ivp for the recommended start's follow); the
    plan's own process times the engine for its estimate and drives the pool (ffsr_pin.planners.beside)."""
    modules = loaded_modules("plan", "configs/example2.yaml", "--json")
    assert "ffsr_pin.planners.beside" in modules and loaded(modules, "scipy") == []


def test_a_scan_loads_no_scipy():
    """The reach check settles Example 2's path in its sampled shell and the IK seed table needs no k-d tree."""
    modules = loaded_modules("scan", "configs/example2.yaml", "--samples", "64", "--json")
    assert "ffsr_pin.analysis.scan" in modules and loaded(modules, "scipy") == []


def test_a_reorientation_loads_neither_the_mission_nor_the_replay():
    modules = loaded_modules("reorient", "configs/example1.yaml", "--from-theta0", "150", "--json", "--no-progress")
    assert "ffsr_pin.manoeuvre.planner" in modules
    replay = ("ffsr_pin.manoeuvre.mission", "ffsr_pin.dynamics.forward", "ffsr_pin.dynamics.torques")
    assert loaded(modules, *replay, "scipy.interpolate") == []


@pytest.mark.parametrize("package", ["ffsr_pin.dynamics", "ffsr_pin.manoeuvre"])
def test_a_package_that_imports_its_names_on_first_use_gives_every_one(package):
    module = importlib.import_module(package)
    assert set(module.__all__) <= set(dir(module))
    for name in module.__all__:
        value = getattr(module, name)
        origin = getattr(value, "__module__", None)
        assert origin is None or getattr(importlib.import_module(origin), name) is value, name
    with pytest.raises(AttributeError, match="no attribute 'missing'"):
        module.missing  # noqa: B018

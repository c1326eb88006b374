"""``ffsr examples DIR`` and the wheel: the example configurations and robots run outside the checkout."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from pathlib import Path

import pytest
import yaml

from ffsr_pin import __version__
from ffsr_pin.cli import main
from ffsr_pin.model.robot import EXAMPLE_ROBOT_DATA_PREFIX

ROOT = Path(__file__).resolve().parents[1]


def _urdf_references(node) -> list[str]:
    """Every ``urdf:`` value of a configuration (``robot:``, and ``base:`` / ``arm:`` of a mount)."""
    if isinstance(node, dict):
        return [v for k, v in node.items() if k == "urdf"] + [u for v in node.values() for u in _urdf_references(v)]
    if isinstance(node, list):
        return [u for v in node for u in _urdf_references(v)]
    return []


def _timeless(payload):
    """A JSON payload without its ``seconds`` (wall-clock times differ from run to run)."""
    if isinstance(payload, dict):
        return {k: _timeless(v) for k, v in payload.items() if k != "seconds"}
    if isinstance(payload, list):
        return [_timeless(v) for v in payload]
    return payload


def test_version_is_printed_by_ffsr_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"ffsr_pin {__version__}"
    assert __version__.count(".") == 2 and all(part.isdigit() for part in __version__.split("."))


def test_examples_writes_every_configuration_and_robot_with_paths_that_resolve_in_dir(tmp_path, capsys):
    folder = tmp_path / "examples"
    assert main(["examples", str(folder), "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    shipped = sorted(p.name for p in (ROOT / "configs").glob("*.yaml"))
    assert payload["configurations"] == shipped
    assert payload["robots"] == sorted(f"robots/{p.name}" for p in (ROOT / "robots").glob("*.urdf"))
    for name in shipped:  # the same text, but for the robots' folder
        text = (folder / name).read_text()
        assert text == (ROOT / "configs" / name).read_text().replace("urdf: ../robots/", "urdf: robots/")
        assert "../" not in text
        for urdf in _urdf_references(yaml.safe_load(text)):
            if not urdf.startswith(EXAMPLE_ROBOT_DATA_PREFIX):
                assert (folder / urdf).read_bytes() == (ROOT / "robots" / Path(urdf).name).read_bytes(), (name, urdf)
    campaign = yaml.safe_load((folder / "campaign_example2.yaml").read_text())
    assert (folder / campaign["configuration"]).is_file()  # the campaign's base configuration is its neighbour


def test_examples_refuses_a_folder_that_is_not_empty_unless_force(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "notes.txt").write_text("keep me")
    assert main(["examples", str(folder)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.count("\n") == 0 and "is not empty" in error and "--force" in error
    assert sorted(p.name for p in folder.iterdir()) == ["notes.txt"]  # nothing written

    (folder / "example1.yaml").write_text("old")
    assert main(["examples", str(folder), "--force"]) == 0
    assert (folder / "notes.txt").read_text() == "keep me"  # other files are left alone
    assert "urdf: robots/planar_2dof.urdf" in (folder / "example1.yaml").read_text()
    assert not list(folder.glob(".*.tmp")) and not list((folder / "robots").glob(".*.tmp"))


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda d: d.write_text("a file"), "is a file"),
        (lambda d: None, "does not exist"),
    ],
    ids=["file", "missing-parent"],
)
def test_examples_refuses_a_file_or_a_missing_parent_on_one_line(tmp_path, capsys, make, message):
    target = tmp_path / "target"
    make(target)
    folder = target if target.exists() else tmp_path / "no" / "such"
    assert main(["examples", str(folder)]) == 2
    error = capsys.readouterr().err
    assert error.startswith("ffsr: error: DIR ") and message in error and error.count("\n") == 1


NO_COMPILER = "/nonexistent/c++"
EXTENSION_SOURCE = "ffsr_pin/model/_pinocchio_pass.cpp"


def _build(hook: str, folder: Path, out: Path, env: dict | None = None) -> tuple[Path, str]:
    """Run setuptools' PEP 517 ``hook`` (``build_sdist`` or ``build_wheel``) in ``folder`` with this Python: pip's
    build isolation would fetch setuptools, pin and cmeel-eigen from PyPI, and the tests have no network. Returns
    the file built and the build's output."""
    done = subprocess.run(
        [
            sys.executable,
            "-c",
            f"import sys; from setuptools import build_meta; print(build_meta.{hook}(sys.argv[1]))",
            out,
        ],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return out / done.stdout.strip().splitlines()[-1], done.stdout + done.stderr


def _sdist(tmp_path: Path) -> Path:
    """The sdist of a copy of the checkout's sources as a fresh clone has them (no build/, egg-info or built .so)."""
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, source / name)
    for name in ("ffsr_pin", "configs", "robots"):
        ignored = shutil.ignore_patterns("__pycache__", "*.so", "*.egg-info")
        shutil.copytree(ROOT / name, source / name, symlinks=True, ignore=ignored)
    (tmp_path / "dist").mkdir()
    sdist, _ = _build("build_sdist", source, tmp_path / "dist")
    return sdist


def _without_a_compiler(tmp_path: Path) -> dict:
    """The environment of a build whose pip fetched pin's and Eigen's headers (cmeel prefixes, where setup.py looks
    for them; empty files suffice, as nothing gets to read them) on a machine without a C++ compiler."""
    prefix = tmp_path / "headers" / "cmeel.prefix"
    for name in ("include/pinocchio/config.hpp", "include/eigen3/Eigen/Core", "lib/libpinocchio_default.so"):
        (prefix / name).parent.mkdir(parents=True, exist_ok=True)
        (prefix / name).touch()
    path = os.pathsep.join(filter(None, [str(prefix.parent), os.environ.get("PYTHONPATH")]))
    compilers = dict.fromkeys(("CC", "CXX", "LDSHARED", "LDCXXSHARED"), NO_COMPILER)
    return dict(os.environ, PYTHONPATH=path, **compilers)


def _wheel(tmp_path: Path) -> Path:
    """The wheel a user gets from the sdist (``pip install ffsr_pin-….tar.gz``) on a machine without a C++ compiler:
    setup.py tries the extension of the Pinocchio pass from the sdist's source, fails, and goes on without it."""
    sdist = _sdist(tmp_path)
    with tarfile.open(sdist) as archive:
        names = {name.split("/", 1)[1] for name in archive.getnames() if "/" in name}
        archive.extractall(tmp_path / "unpacked", filter="data")
    for name in ("setup.py", "pyproject.toml", "LICENSE", "README.md", EXTENSION_SOURCE):
        assert name in names, f"{name} not in the sdist"
    assert "ffsr_pin/examples/configs/example1.yaml" in names and "ffsr_pin/examples/robots/planar_2dof.urdf" in names
    (tmp_path / "wheels").mkdir()
    wheel, log = _build(
        "build_wheel",
        tmp_path / "unpacked" / sdist.name.removesuffix(".tar.gz"),
        tmp_path / "wheels",
        _without_a_compiler(tmp_path),
    )
    assert f"-c {EXTENSION_SOURCE}" in log and NO_COMPILER in log  # the compile was tried, with the sdist's source
    assert 'building extension "ffsr_pin.model._pinocchio_pass" failed' in log
    return wheel


def test_the_wheel_installed_in_a_fresh_venv_runs_the_examples_from_any_folder(tmp_path, plan_json):
    """The wheel carries the examples; a fresh venv (the project's dependencies reached through a .pth, nothing
    downloaded, the wheel installed with --no-deps) writes them with ``ffsr examples`` and plans Example 1 from
    a folder outside the checkout, with the same JSON as the checkout's configuration."""
    wheel = _wheel(tmp_path)
    names = zipfile.ZipFile(wheel).namelist()
    assert "ffsr_pin/examples/configs/example1.yaml" in names and "ffsr_pin/examples/robots/planar_2dof.urdf" in names
    assert f"ffsr_pin-{__version__}.dist-info/licenses/LICENSE" in names
    assert "ffsr_pin/model/pinocchio_pass.py" in names  # the Python loop, the engine's pass without the extension
    assert not [name for name in names if "_pinocchio_pass" in name]  # no compiler: no extension (nor its source)

    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    python = venv / "bin" / "python"
    site = subprocess.run(
        [python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    ours = dict.fromkeys([sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]])
    Path(site, "ffsr_dependencies.pth").write_text("".join(f"import site; site.addsitedir({d!r})\n" for d in ours))
    subprocess.run(
        [python, "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True, timeout=300
    )

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    located = subprocess.run(
        [python, "-c", "import ffsr_pin; print(ffsr_pin.__file__)"],
        cwd=elsewhere,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    assert Path(located).is_relative_to(venv), located  # the wheel's package, not the checkout's

    ffsr = venv / "bin" / "ffsr"
    version = subprocess.run([ffsr, "--version"], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert version.stdout.strip() == f"ffsr_pin {__version__}"
    written = subprocess.run([ffsr, "examples", "mine"], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert written.returncode == 0, written.stderr
    info = subprocess.run(
        [ffsr, "info", str(elsewhere / "mine" / "example1.yaml")],
        cwd=elsewhere,
        env=env,
        capture_output=True,
        text=True,
    )
    assert info.returncode == 0, info.stderr
    assert (
        "engine pass Python loop (the extension is not built; reinstall with a C++ compiler to build it)" in info.stdout
    )
    planned = subprocess.run(
        [ffsr, "plan", str(elsewhere / "mine" / "example1.yaml"), "--json"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert planned.returncode == 0, planned.stderr
    plan = json.loads(planned.stdout)
    assert _timeless(plan) == _timeless(plan_json("example1"))  # the checkout's plan, to the last digit
    (band,) = plan["inadmissible_deg"]
    assert band == pytest.approx([80.45, 270.96], abs=0.01)  # the README's band (Fig. 4b)


def test_examples_refuses_an_empty_name_on_one_line(capsys):
    with pytest.raises(SystemExit) as stop:  # argparse's usage error, status 2
        main(["examples", " "])
    assert stop.value.code == 2
    error = capsys.readouterr().err
    assert error.startswith("ffsr: error: DIR must be a folder name") and error.count("\n") == 1

"""The Python API (ffsr_pin.api): the README's snippet runs as written, and each method gives what the CLI prints."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ffsr_pin
from ffsr_pin.errors import ConfigError

REPO = Path(__file__).resolve().parents[1]


def readme_snippet() -> str:
    text = (REPO / "README.md").read_text()
    section = text.split("## Python API", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1
    return blocks[0]


def test_the_readme_snippet_runs_as_written(monkeypatch):
    monkeypatch.chdir(REPO)
    namespace: dict = {}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(readme_snippet(), "README.md (Python API)", "exec"), namespace)  # noqa: S102
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("False [0.725")  # the printed values are the ones the comments promise
    assert lines[1].startswith("[[80.44") and "270.96" in lines[1]
    assert lines[2] == "True"
    assert lines[3].startswith("355.70") and lines[3].endswith(" 84.5")
    assert len(namespace["scan"].samples) == 36
    assert namespace["torques"].to_json(trajectory=False)["replay_max_error"] < 1e-3


def cli_json(*args: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    done = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", *args, "--json"],
        capture_output=True,
        text=True,
        cwd=REPO,
        env=env,
        check=True,
    )
    return json.loads(done.stdout)


def test_follow_gives_the_object_the_cli_prints(monkeypatch):
    monkeypatch.chdir(REPO)
    study = ffsr_pin.load("configs/example1.yaml")
    mine = study.follow(theta0_deg=150.0).to_json()
    printed = cli_json("follow", "configs/example1.yaml", "--theta0", "150")
    for key in ("reached", "admissible", "stop_reason", "measure", "margin"):
        assert mine[key] == printed[key]
    for key in ("min_abs_measure", "stop_fraction"):
        assert mine[key] == pytest.approx(printed[key], rel=1e-9, abs=1e-12)
    np.testing.assert_allclose(mine["singular_point"], printed["singular_point"], rtol=1e-9)


def test_load_from_a_dict_is_validated_like_a_file(example1):
    raw = dict(example1.config.raw)
    study = ffsr_pin.load(raw, folder=example1.config.folder)
    start = study.follow(theta0_deg=10.0)
    assert start.admissible
    with pytest.raises(ConfigError, match="unknown top-level key 'output'"):
        ffsr_pin.load({**raw, "output": {}}, folder=example1.config.folder)
    # A state on the path, as `follow --q`: integrate back to the start.
    back = study.follow(theta0_deg=float(np.degrees(start.end.theta0)), q=start.end.joint_angles, to="start")
    assert back.reached and back.end.theta0 == pytest.approx(np.radians(10.0), abs=1e-6)


def test_search_gives_what_the_cli_prints(monkeypatch):
    """Study.search and `ffsr search --json` run the same seeded CMA-ES: the same path, margin and verdict."""
    from ffsr_pin.planners.search import SearchSettings

    monkeypatch.chdir(REPO)
    study = ffsr_pin.load("configs/example1.yaml")
    mine = study.search(theta0_deg=150.0, settings=SearchSettings(evaluations=48, workers=1)).to_json()
    printed = cli_json(
        "search", "configs/example1.yaml", "--theta0", "150", "--evaluations", "48", "--workers", "1", "--no-progress"
    )
    assert mine["admissible"] == printed["admissible"] and mine["evaluations"] == printed["evaluations"] == 48
    np.testing.assert_allclose(mine["path"]["points"], printed["path"]["points"], rtol=1e-12)
    assert mine["min_abs_measure"] == pytest.approx(printed["min_abs_measure"], rel=1e-9)
    with pytest.raises(ffsr_pin.FfsrError, match="not both"):
        study.search(theta0_deg=150.0, any_attitude=True)

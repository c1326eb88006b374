"""``ffsr mission`` (ffsr_pin.manoeuvre.mission): the reorientation then the path, as one trajectory.

Example 1 from θ0 = 150° (a start that meets the DS at C): the reorientation to the plan's recommended start, then
the path. 401 samples per phase keep each run under a minute here; the replay's error bound is the brief's 1 mm.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import ffsr_pin
from ffsr_pin.cli import main

SAMPLES = "401"


def run(capsys, *argv) -> tuple[int, str, str]:
    try:
        status = main(list(argv))
    except SystemExit as exit_:
        status = exit_.code
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def read_csv(path) -> tuple[list[str], dict[str, np.ndarray], list[str]]:
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    header = rows[0]
    phase = [row[-1] for row in rows[1:]]
    values = np.array([row[:-1] for row in rows[1:]], dtype=float)
    return header, {name: values[:, i] for i, name in enumerate(header[:-1])}, phase


@pytest.fixture(scope="module")
def mission(root):
    """The API's result (one run for the module)."""
    return ffsr_pin.load(root / "configs/example1.yaml").mission(from_theta0_deg=150.0, samples=int(SAMPLES))


@pytest.fixture(scope="module")
def cli_run(root, tmp_path_factory):
    """The command's JSON and its three files (one run for the module)."""
    import contextlib
    import io

    folder = tmp_path_factory.mktemp("mission")
    files = {"csv": folder / "m.csv", "plot": folder / "m.png", "html": folder / "m.html"}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(
            [
                "mission",
                str(root / "configs/example1.yaml"),
                "--from-theta0",
                "150",
                "--samples",
                SAMPLES,
                "--json",
                "--no-progress",
                "--csv",
                str(files["csv"]),
                "--plot",
                str(files["plot"]),
                "--html",
                str(files["html"]),
            ]
        )
    assert status == 0
    return json.loads(out.getvalue()), files


def test_the_timeline_is_the_reorientation_then_an_admissible_path(mission):
    payload = mission.to_json()
    for key in (
        "reorient",
        "path",
        "duration",
        "join_time",
        "max_abs_torque",
        "replay_max_error",
        "momentum_drift",
        "admissible",
    ):
        assert key in payload
    assert payload["admissible"] and payload["path"]["reached"]
    assert payload["join_time"] == pytest.approx(mission.reorient.duration)
    assert payload["duration"] == pytest.approx(mission.reorient.duration + mission.path.duration)
    times = mission.trajectory.times
    assert np.all(np.diff(times) > 0.0)  # one time axis, the join sample once
    assert (
        list(mission.phase).count("reorient") == int(SAMPLES) and list(mission.phase).count("path") == int(SAMPLES) - 1
    )
    # the path starts where the reorientation ends: same joints, same attitude
    k = int(SAMPLES) - 1
    np.testing.assert_allclose(mission.trajectory.joint_angles[k], mission.path.trajectory.joint_angles[0], atol=1e-12)
    assert abs(mission.trajectory.quaternions[k] @ mission.path.trajectory.quaternions[0]) == pytest.approx(
        1.0, abs=1e-12
    )
    assert (
        np.max(
            np.abs(mission.max_abs_torque - np.maximum(mission.reorient.max_abs_torque, mission.path.max_abs_torque))
        )
        < 1e-9
    )
    # the timeline's effort is its phases' (trapezoids on one time axis split at the join sample)
    from ffsr_pin.manoeuvre.result import effort

    path = effort(mission.path.trajectory, mission.path.torques)
    for key, value in payload["effort"].items():
        assert value == pytest.approx(payload["reorient"]["effort"][key] + path[key], rel=1e-9)


def test_torques_and_rates_are_zero_on_both_sides_of_the_join(mission):
    # each phase is rest-to-rest: its RNEA torques and joint rates vanish at the join, so τ(t) is continuous there
    scale = float(np.max(np.abs(mission.torques)))
    assert np.max(np.abs(mission.reorient.torques[-1])) < 1e-9 * scale
    assert np.max(np.abs(mission.path.torques[0])) < 1e-9 * scale
    # the reorientation's end rate is its end state's, 0 by construction (JointTrajectory gives it at τ = 1)
    assert np.max(np.abs(mission.reorient.trajectory.joint_rates[-1])) < 1e-12
    assert np.max(np.abs(mission.path.trajectory.joint_rates[0])) < 1e-12
    assert np.max(np.abs(mission.reorient.trajectory.base_angular_velocity[-1])) < 1e-12  # −D⁻¹ Dq q̇, as q̇
    # and no jump: on either side the last step into the join sample is no more than twice the step before it (a
    # jump would dwarf it). Not a fraction of the peak: the least-travel manoeuvre ends steeply but linearly (τ ∝ q̈
    # → 0 at rest with q⃛ ≠ 0), 3.84 N m in its last sample before the join at 401 samples, 4.1 % of its 94 N m peak,
    # after a step of 3.65 N m; the path's first step is 0.14 N m
    k = int(SAMPLES) - 1
    steps = np.max(np.abs(np.diff(mission.torques, axis=0)), axis=1)  # steps[i]: from sample i to i + 1
    tiny = 1e-9 * scale
    assert steps[k - 1] <= 2.0 * steps[k - 2] + tiny and steps[k] <= 2.0 * steps[k + 1] + tiny


def test_the_aba_replay_of_the_whole_timeline_follows_the_path(mission):
    replay = mission.replay
    assert replay.times[0] == 0.0 and replay.times[-1] == pytest.approx(mission.duration)
    assert replay.max_path_error <= 1e-3  # [m], during the path phase
    assert replay.angular_momentum_drift <= 1e-9 * mission.angular_momentum_scale
    assert replay.linear_momentum_drift <= 1e-9 * mission.linear_momentum_scale
    assert mission.to_json()["replay_max_error"] == replay.max_path_error


def test_the_command_writes_the_csv_with_phases_the_plot_and_the_page(cli_run, mission):
    payload, files = cli_run
    assert payload["join_time"] == pytest.approx(mission.join_time, rel=1e-9)
    assert payload["replay_max_error"] <= 1e-3 and payload["admissible"]
    header, table, phase = read_csv(files["csv"])
    assert header[-1] == "phase" and header[0] == "time_s" and "tau1_Nm" in header
    assert set(phase) == {"reorient", "path"} and phase.index("path") == int(SAMPLES)
    join = phase.index("path") - 1
    assert table["time_s"][join] == pytest.approx(payload["join_time"])
    assert abs(table["tau1_Nm"][join]) < 1e-6 and abs(table["qdot1_rad_s"][join]) < 1e-9
    assert files["plot"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    html = files["html"].read_text()
    assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:200].lower()
    runs = payload["scene"]["runs"]
    assert [r["label"] for r in runs] == ["reorientation (arm only)", "path"]
    assert runs[0]["phase_color"] != runs[1]["phase_color"]  # the marker changes at the join
    assert runs[1]["plays_from_s"] > runs[0]["plays_from_s"] + runs[0]["plays_for_s"]


def test_existing_files_need_force(cli_run, capsys, root):
    _, files = cli_run
    status, out, err = run(
        capsys,
        "mission",
        str(root / "configs/example1.yaml"),
        "--from-theta0",
        "150",
        "--csv",
        str(files["csv"]),
        "--no-progress",
    )
    assert status == 2 and out == "" and "--force" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "args, words",
    [
        ([], "--from-theta0"),
        (["--from-theta0", "150", "--tolerance-deg", "0"], "positive"),
        (["--from-theta0", "150", "--force"], "--force"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, root, args, words):
    status, out, err = run(capsys, "mission", str(root / "configs/example1.yaml"), *args, "--no-progress")
    assert status == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ffsr: error:") and words in lines[0], err


def test_the_report_has_the_mission_section(capsys, root, tmp_path):
    page = tmp_path / "r.html"
    status, out, err = run(
        capsys,
        "report",
        str(root / "configs/example1.yaml"),
        "--html",
        str(page),
        "--samples",
        "36",
        "--no-animation",
        "--from-theta0",
        "150",
        "--json",
    )
    assert status == 0, err
    payload = json.loads(out)
    assert payload["mission"]["admissible"] and payload["mission"]["replay_max_error"] <= 1e-3
    html = page.read_text()
    assert (
        'id="figure-mission"' in html
        and 'id="mission-numbers"' in html
        and "Mission: reorientation, then the path" in html
    )
    assert html.index('id="figure-mission"') > html.index('id="figure-torques"')  # after the path's own torques

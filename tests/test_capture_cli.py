"""``ffsr capture`` as a user runs it: the JSON contract, the timeline CSV, the files, and bad input in one line."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from capture_cases import PLANAR, SPATIAL, write

from ffsr_pin.cli import main

QUICK = {"capture__window": [5.0, 8.0], "capture__samples": 4}


def run(capsys, *argv):
    status = main(list(map(str, argv)))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def refused(capsys, config, *flags) -> str:
    status, out, err = run(capsys, "capture", config, "--no-progress", *flags)
    assert status == 2, err
    assert out == "" and err.count("\n") == 1 and "Traceback" not in err
    return err


@pytest.mark.parametrize(
    "window, words",
    [
        ([0.0, 5.0], "T_min ≥ 0.001 s"),
        ([-1.0, 5.0], "T_min ≥ 0.001 s"),
        ([6.0, 6.0], "T_min < T_max"),
        ([8.0, 6.0], "T_min < T_max"),
    ],
)
def test_a_bad_window_is_one_line(capsys, tmp_path, window, words):
    err = refused(capsys, write(tmp_path, PLANAR, capture__window=window))
    assert "capture.window" in err and words in err and "capture.yaml" in err


def test_a_grasp_point_never_within_reach_says_when_it_comes_closest(capsys, tmp_path):
    far = write(
        tmp_path,
        PLANAR,
        target__position=[6.0, 6.0],
        target__velocity=[-0.1, -0.1],
        target__angular_velocity_deg_s=[0.0, 0.0, 0.0],
        capture__window=[1.0, 10.0],
    )
    err = refused(capsys, far)
    assert "never comes within the arm's reach" in err and "comes closest at t = 10 s" in err
    # closest at the window's end: the CM at (5, 5) and the grasp 0.6 m below it, |(5, 4.4)| − 3.181 m beyond
    assert f"{np.hypot(5.0, 4.4):.4g} m from the CM" in err


def test_a_pose_task_on_a_three_joint_arm_is_one_line(capsys, tmp_path):
    err = refused(capsys, write(tmp_path, SPATIAL, capture__task="pose"))
    assert "capture.task pose" in err and "3 joints" in err and "at least 6" in err


def test_a_missing_target_and_unknown_keys_are_one_line(capsys, tmp_path):
    assert "target:" in refused(capsys, write(tmp_path, PLANAR, target=None))
    assert "capture.objective" in refused(capsys, write(tmp_path, PLANAR, capture__objective="fastest"))
    assert "capture.speed" in refused(capsys, write(tmp_path, PLANAR, capture__speed=1.0))


def test_a_window_where_no_T_works_is_a_verdict(capsys, tmp_path):
    hopeless = write(tmp_path, PLANAR, singularity__margin=149.0, **QUICK)  # max S of Example 1 is 149.26
    status, out, err = run(capsys, "capture", hopeless, "--theta0", "60", "--no-progress", "--json")
    assert status == 0, err
    payload = json.loads(out)
    assert payload["capture_time"] is None and payload["contact"] is None and payload["after"] is None
    assert payload["approach"]["admissible"] is False
    assert len(payload["window"]) == 4
    assert all(not r["admissible"] and r["reason"] for r in payload["window"])
    status, out, _ = run(capsys, "capture", hopeless, "--theta0", "60", "--no-progress")
    assert status == 0 and "NO CAPTURE" in out and "margin" in out


def test_json_csv_plot_and_force(capsys, tmp_path):
    config = write(tmp_path, PLANAR, **QUICK)
    table, figure = tmp_path / "timeline.csv", tmp_path / "window.png"
    flags = ["--theta0", "60", "--samples", "101", "--csv", table, "--plot", figure, "--no-progress"]
    status, out, err = run(capsys, "capture", config, *flags, "--json")
    assert status == 0, err
    payload = json.loads(out)
    assert payload["capture_time"] in [r["T"] for r in payload["window"] if r["admissible"]]
    assert set(payload["approach"]) >= {"admissible", "min_abs_measure", "stop_reason", "pointing"}
    assert set(payload["contact"]) >= {"relative_velocity", "impulse", "momentum_before", "momentum_after"}
    assert set(payload["after"]) >= {
        "braking_duration",
        "max_abs_torque",
        "base_angular_velocity_deg_s",
        "stack_angular_velocity_deg_s",
    }
    assert all(set(r) >= {"T", "admissible", "min_abs_measure", "base_rate"} for r in payload["window"])
    assert payload["objective"] == "margin" and payload["replay_max_error"] < 1e-3
    assert np.linalg.norm(payload["contact"]["relative_velocity"][:2]) < 1e-6  # the linear rows: met
    with table.open() as stream:
        rows = list(csv.reader(stream))
    header, body = rows[0], np.array([[float(x) for x in row[:-1]] for row in rows[1:]])
    assert header[:3] == ["time_s", "q1_rad", "q2_rad"]
    assert header[-8:] == [
        "target_x",
        "target_y",
        "target_z",
        "target_e1",
        "target_e2",
        "target_e3",
        "target_n",
        "phase",
    ]
    torques_columns = 1 + 3 * 2 + 4 + 3 + 2 + 3
    assert len(header) == torques_columns + 8
    assert np.count_nonzero(body[:, 0] == payload["capture_time"]) == 2  # before and after the impulse
    np.testing.assert_allclose(body[-1, 3:5], 0.0, atol=1e-9)  # qdot: the joints end at rest
    assert {row[-1] for row in rows[1:]} == {"approach", "braking"}
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    err = refused(capsys, config, *flags)  # the files exist: --force is needed
    assert "--force" in err
    status, _, err = run(capsys, "capture", config, *flags, "--force")
    assert status == 0, err


def test_the_api_gives_the_command_s_json(capsys, tmp_path):
    from ffsr_pin.api import load

    config = write(tmp_path, PLANAR, **QUICK)
    run = load(config).capture(theta0_deg=60.0, samples=101)
    status, out, err = run_cli_json(capsys, config)
    assert status == 0, err
    payload = json.loads(out)
    assert run.to_json()["capture_time"] == payload["capture_time"]
    rows = [(r["T"], r["admissible"]) for r in run.to_json()["window"]]
    assert rows == [(r["T"], r["admissible"]) for r in payload["window"]]
    assert run.replay_error < 1e-3 and run.timeline.times[-1] > payload["capture_time"]


def run_cli_json(capsys, config):
    return run(capsys, "capture", config, "--theta0", "60", "--samples", "101", "--no-progress", "--json")


def test_the_reorientation_comes_first_and_the_target_moves_meanwhile(capsys, tmp_path):
    config = write(tmp_path, PLANAR, capture__window=[12.0, 16.0], capture__samples=4)
    table = tmp_path / "timeline.csv"
    flags = ["--from-theta0", "200", "--attitudes", "4", "--samples", "101", "--csv", table, "--no-progress", "--json"]
    status, out, err = run(capsys, "capture", config, *flags)
    assert status == 0, err
    payload = json.loads(out)
    start = payload["reorient"]["duration"]
    assert payload["approach"]["start_time"] == start > 0.0
    assert all(r["T"] >= start for r in payload["window"])
    assert payload["capture_time"] > start and payload["replay_max_error"] < 1e-3
    with table.open() as stream:
        phases = [row[-1] for row in list(csv.reader(stream))[1:]]
    assert phases[0] == "reorient" and "approach" in phases and phases[-1] == "braking"
    late = write(tmp_path, PLANAR, name="late.yaml", capture__window=[1.0, 2.0], capture__samples=4)
    status, out, err = run(
        capsys, "capture", late, "--from-theta0", "200", "--attitudes", "4", "--no-progress", "--json"
    )
    assert status == 0, err  # a verdict: the reorientation ends after the window
    payload = json.loads(out)
    assert payload["capture_time"] is None and "after the window" in payload["approach"]["stop_reason"]


def test_html_is_a_self_contained_meshcat_page_with_the_target(capsys, tmp_path):
    config = write(tmp_path, PLANAR, **QUICK)
    page = tmp_path / "capture.html"
    status, out, err = run(
        capsys, "capture", config, "--theta0", "60", "--samples", "101", "--html", page, "--no-progress", "--json"
    )
    assert status == 0, err
    payload = json.loads(out)
    text = page.read_text()
    assert payload["html"] == str(page) and payload["html_bytes"] == len(text.encode())
    assert "<html" in text.lower() and len(text) > 100_000  # the viewer and the scene are inside (commands encoded)
    assert payload["scene"]["target"] == "client" and payload["scene"]["frames"] > 2


def test_rate_and_torque_limits_decide_each_T(capsys, tmp_path):
    config = write(tmp_path, PLANAR, **QUICK)
    base = ["capture", config, "--theta0", "60", "--samples", "101", "--no-progress", "--json"]
    status, out, err = run(capsys, *base)
    assert status == 0, err
    before = json.loads(out)["window"]
    rates = [r["best"]["max_joint_rate"] for r in before if r["admissible"]]
    limit = 0.5 * (min(rates) + max(rates))
    status, out, err = run(capsys, *base, "--max-rate", limit)
    assert status == 0, err
    window = json.loads(out)["window"]
    for old, new in zip(before, window):
        expected = old["admissible"] and old["best"]["max_joint_rate"] <= limit
        assert new["admissible"] == expected
        if old["admissible"] and not expected:
            assert new["reason"] == "max_rate"
    assert any(r["reason"] == "max_rate" for r in window) and any(r["admissible"] for r in window)
    torque = 0.9 * max(json.loads(run(capsys, *base)[1])["approach"]["max_abs_torque"])
    status, out, err = run(capsys, *base, "--max-torque", torque)
    assert status == 0, err
    payload = json.loads(out)
    if payload["capture_time"] is not None:  # the chosen approach keeps the limit, or it was not chosen
        assert max(payload["approach"]["max_abs_torque"]) <= torque * (1 + 1e-6)
    assert any(not r["admissible"] for r in payload["window"]) or payload["capture_time"] is not None


def test_the_impulse_objective_takes_the_least_jump_of_the_base_rate(capsys, tmp_path):
    config = write(tmp_path, PLANAR, capture__objective="impulse", **QUICK)
    status, out, err = run(capsys, "capture", config, "--attitudes", "4", "--samples", "101", "--no-progress", "--json")
    assert status == 0, err
    payload = json.loads(out)
    jumps = [r["best"]["base_rate_jump_deg_s"] for r in payload["window"] if r["admissible"]]
    chosen = np.linalg.norm(payload["contact"]["base_angular_velocity_jump_deg_s"])
    assert chosen == pytest.approx(min(jumps), rel=1e-3)  # the window: its end state at scan tolerances

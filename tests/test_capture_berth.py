"""The berthing after the braking (ffsr_pin.capture.berthing, capture.berth): the path in the base frame, the
stack's momentum, eq (3) and its ABA replay, the accurate follower's check, and ``ffsr capture`` with a berth."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from capture_cases import PLANAR, write

from ffsr_pin.capture.berthing import START_TOLERANCE, berth
from ffsr_pin.capture.replay import aba_replay
from ffsr_pin.cli import main
from ffsr_pin.config.path import PathConfig
from ffsr_pin.errors import ConfigError
from ffsr_pin.model.robot import ARM_V
from ffsr_pin.paths import PATH_TYPES
from tests.test_braking import LIMIT, capture

QUICK = {"capture__window": [5.0, 8.0], "capture__samples": 4}
ROOT = Path(__file__).resolve().parents[1]


def relative_positions(stack, configurations: np.ndarray) -> np.ndarray:
    """R0ᵀ (r_E − r_0) [m] at each configuration, from Pinocchio's placements of the base joint and the
    end-effector frame (the base frame is the root free-flyer's, joint 1)."""
    data = stack.model.createData()
    out = []
    for q in configurations:
        pin.forwardKinematics(stack.model, data, q)
        pin.updateFramePlacements(stack.model, data)
        base, ee = data.oMi[1], data.oMf[stack.ee_frame_id]
        out.append(base.rotation.T @ (ee.translation - base.translation))
    return np.array(out)


def body_momentum(model: pin.Model, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(p, h about the CM) summed body by body: each body's inertia and twist moved to the world frame."""
    data = model.createData()
    pin.forwardKinematics(model, data, q, v)
    total, mass, moment = pin.Force.Zero(), 0.0, np.zeros(3)
    for i in range(1, model.njoints):
        inertia = data.oMi[i].act(model.inertias[i])
        total += inertia * data.oMi[i].act(data.v[i])
        mass += inertia.mass
        moment += inertia.mass * inertia.lever
    centre = moment / mass
    return total.linear, total.angular - np.cross(centre, total.linear)


@pytest.fixture(scope="module", params=[True, False], ids=["planar-arc", "ur5-line"])
def berthed(request):
    """A grasped and braked stack (tests/test_braking.py), then a berthing from where the braking left the
    end-effector: an arc for the planar arm, a line for the UR5 (a redundant arm for a position task)."""
    planar = request.param
    robot, after = capture(planar)
    braking = after.braking
    q0, v0 = braking.configurations[-1], braking.velocities[-1]
    d = 2 if planar else 3
    start = relative_positions(after.stack, q0[None])[0][:d]
    if planar:
        points = [start, start + [-0.1, -0.05], start + [-0.25, 0.0]]
        kind = "arc"
    else:
        points = [start, start + [-0.1, 0.05, 0.08]]
        kind = "line"
    config = PathConfig(points=[list(map(float, p)) for p in points], type=kind, duration=8.0)
    measure = "augmented" if planar else "manipulability"
    result = berth(after.stack, q0, v0, config, margin=0.0, measure=measure, max_torque=LIMIT)
    return after, result, PATH_TYPES[kind].from_points(config.points, config.duration), planar


def test_the_end_effector_follows_the_asked_path_in_the_base_frame(berthed):
    """At every sample the end-effector's position relative to the base, in the base frame (Pinocchio's
    placements), is the asked path at σ(t) of its time law; the stack turns meanwhile (the same path in the
    inertial frame would not be), and the berthing ends at rest on the berthing point."""
    after, result, path, planar = berthed
    motion = result.motion
    d = path.dimension
    relative = relative_positions(after.stack, motion.configurations)
    expected = path.position(path.time_law.fraction(motion.times))
    error = float(np.linalg.norm(relative[:, :d] - expected, axis=1).max())
    print(f"base-frame path error {error:.3g} m over {motion.times.size} samples")
    assert error < 1e-6
    if planar:
        assert np.abs(relative[:, 2] - relative[0, 2]).max() < 1e-12  # in the base's plane
    assert np.linalg.norm(relative[-1, :d] - path.end) < 1e-6
    np.testing.assert_allclose(motion.velocities[-1, ARM_V], 0.0, atol=1e-9)
    turn = np.degrees(np.arccos(np.clip(abs(motion.configurations[0, 3:7] @ motion.configurations[-1, 3:7]), 0, 1)))
    assert 2.0 * turn > 1e-3  # the base turned: the path is not a fixed inertial one
    assert result.admissible and result.stop_reason == "reached" and result.start_offset < 1e-12


def test_the_stack_keeps_the_momentum_the_braking_left_along_the_berthing(berthed):
    """p and h about the CM, summed body by body at every sample, are the braking's (the contact's) within 1e-9
    of scale: no external force acts, and the base is what momentum conservation makes it."""
    after, result, _, _ = berthed
    momentum = after.braking.momentum
    scale = max(np.linalg.norm(momentum.linear), np.linalg.norm(momentum.angular), 1.0)
    worst = 0.0
    for q, v in zip(result.motion.configurations, result.motion.velocities):
        p, h = body_momentum(after.stack.model, q, v)
        worst = max(worst, np.linalg.norm(p - momentum.linear), np.linalg.norm(h - momentum.angular))
    print(f"momentum drift along the berthing {worst / scale:.3g} of scale")
    assert worst < 1e-9 * scale
    assert np.linalg.norm(momentum.angular) > 1e-3  # h ≠ 0: the post-capture regime


def test_berthing_torques_are_eq3_and_replay_through_aba_within_1_mm(berthed):
    """RNEA's base wrench is ≈ 0 (the motion is free-floating), and the torques replayed open loop by ABA on the
    stack from the berthing's start give its end-effector within 1 mm."""
    after, result, _, _ = berthed
    motion = result.motion
    assert motion.base_wrench_max < 1e-9
    assert float(np.max(motion.max_abs_torque)) <= LIMIT
    joints = np.arange(6, 6 + after.stack.dof)
    replayed, _ = aba_replay(
        after.stack.model, motion.configurations[0], motion.velocities[0], motion.times, motion.torques, joints
    )
    data = after.stack.model.createData()
    ee = []
    for q in replayed:
        pin.framesForwardKinematics(after.stack.model, data, q)
        ee.append(data.oMf[after.stack.ee_frame_id].translation.copy())
    error = float(np.linalg.norm(np.array(ee) - motion.ee, axis=1).max())
    print(f"berthing through ABA: end-effector within {error:.3g} m")
    assert error < 1e-3


def test_the_accurate_follower_on_the_inertial_trace_finds_the_same_motion(berthed):
    """For the square planar arm, the accurate follower (eq 8 with the stack's h) along the inertial path the
    berthing traces, from its start, gives the berthing's joint angles and attitude, and the same verdict and
    min |measure|; for the redundant UR5 the motions differ in the null space, and no check is claimed."""
    _, result, _, planar = berthed
    check = result.follower
    if not planar:
        assert check is None and result.to_json()["follower"] is None
        return
    print(f"follower: joints within {check.joint_deviation:.3g} rad, attitude {check.attitude_deviation_deg:.3g}°")
    assert check.joint_deviation < 1e-6 and check.attitude_deviation_deg < 1e-5
    assert check.admissible == result.admissible and check.stop_reason == "reached"
    assert abs(check.min_abs_measure - result.motion.min_abs_measure) < 1e-4 * result.motion.min_abs_measure


def test_a_berthing_through_a_ds_is_said_so_by_both_formulations():
    """An arc of the planar stack's base frame on which det A changes sign: the berthing's sampled measure and the
    follower's DS event both say ``singularity`` (the base-frame task itself goes on: its Jacobian is the arm's)."""
    _, after = capture(True)
    braking = after.braking
    q0, v0 = braking.configurations[-1], braking.velocities[-1]
    start = relative_positions(after.stack, q0[None])[0][:2]
    points = [list(map(float, p)) for p in (start, start + [-0.1, 0.15], start + [-0.25, 0.1])]
    result = berth(after.stack, q0, v0, PathConfig(points=points, type="arc", duration=8.0), 0.0)
    assert result.stop_reason == "singularity" and not result.admissible
    assert result.follower.stop_reason == "singularity" and not result.follower.admissible
    assert result.duration == 8.0 and result.path_error_max < 1e-6


def test_a_path_the_arm_cannot_follow_in_the_base_frame_stops_where_its_jacobian_loses_rank():
    """An arc that takes the planar arm to its stretched (or folded) posture: ⁰J loses rank, and the berthing stops
    there with ``arm_singularity``, before the path's end (and no follower check is claimed)."""
    _, after = capture(True)
    braking = after.braking
    q0, v0 = braking.configurations[-1], braking.velocities[-1]
    start = relative_positions(after.stack, q0[None])[0][:2]
    points = [list(map(float, p)) for p in (start, start + [0.05, -0.1], start + [0.0, -0.25])]
    result = berth(after.stack, q0, v0, PathConfig(points=points, type="arc", duration=8.0), 0.0)
    assert result.stop_reason == "arm_singularity" and not result.admissible and result.follower is None
    assert 0.0 < result.duration < 8.0
    J = pin.computeFrameJacobian(
        after.stack.model,
        after.stack.model.createData(),
        result.motion.configurations[-1],
        after.stack.ee_frame_id,
        pin.LOCAL,
    )[:2, ARM_V]
    assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-5  # the arm's own (base-frame) Jacobian, at the stop


def test_a_start_a_little_off_is_blended_out_and_one_far_off_is_refused(berthed):
    after, _, path, planar = berthed
    braking = after.braking
    q0, v0 = braking.configurations[-1], braking.velocities[-1]
    d = path.dimension
    nudge = np.zeros(d)
    nudge[0] = 0.5 * START_TOLERANCE
    points = [list(map(float, path.start + nudge)), list(map(float, path.end))]
    measure = "augmented" if planar else "manipulability"
    near = berth(after.stack, q0, v0, PathConfig(points=points, duration=4.0), 0.0, measure, check=False)
    relative = relative_positions(after.stack, near.motion.configurations)
    assert np.linalg.norm(relative[0, :d] - path.start) < 1e-9  # starts where the end-effector is
    assert np.linalg.norm(relative[-1, :d] - path.end) < 1e-6  # ends on the asked point
    assert abs(near.start_offset - 0.5 * START_TOLERANCE) < 1e-9
    far = [list(map(float, path.start + 100 * nudge)), list(map(float, path.end))]
    with pytest.raises(ConfigError, match=r"0\.05 m from the end-effector after the braking, at \["):
        berth(after.stack, q0, v0, PathConfig(points=far, duration=4.0), 0.0, source="c.yaml")


def run(capsys, *argv):
    status = main(list(map(str, argv)))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.parametrize(
    "berth_section, words",
    [
        ({"path": {"start": [1, 0], "end": [1, 1]}, "duration_s": 3}, "unknown key capture.berth.duration_s"),
        ({"path": {"start": [1, 0], "end": [1, 1], "speed": 1}}, "unknown key capture.berth.path.speed"),
        ({"path": {"start": [1, 0]}}, "missing capture.berth.path.end"),
        ({"path": {"start": [1, 0], "end": [1, 1], "orientation": "hold"}}, "capture.berth.path.orientation"),
        ({"path": {"type": "arc", "points": [[1, 0], [1, 1], [1, 2]]}}, "capture.berth.path"),
        ({}, "capture.berth needs path:"),
        ([1, 2], "capture.berth must be a mapping"),
    ],
)
def test_a_bad_berth_section_is_one_line(capsys, tmp_path, berth_section, words):
    config = write(tmp_path, PLANAR, capture__berth=berth_section, **QUICK)
    status, out, err = run(capsys, "capture", config, "--theta0", "60", "--no-progress")
    assert status == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err, err
    assert words in err, err


def test_capture_with_a_berth_from_the_cli(capsys, tmp_path):
    """A user's way: a berth that starts away is refused in one line that says how far and where the end-effector
    is; started there, the JSON has ``berth`` and the CSV's timeline goes on through it (one row at the junction,
    the target carried rigidly by the end-effector), and the whole timeline replays through ABA within 1 mm."""
    flags = ["--theta0", "60", "--samples", "101", "--no-progress"]
    away = {"path": {"start": [0.0, 0.0], "end": [0.5, 0.5], "duration": 6.0}}
    status, out, err = run(capsys, "capture", write(tmp_path, PLANAR, capture__berth=away, **QUICK), *flags)
    assert status == 2 and out == "" and err.count("\n") == 1, err
    found = re.search(
        r"starts at \[0\.0000, 0\.0000\], ([\d.]+) m from .* at \[([-\d.]+), ([-\d.]+)\] in the base", err
    )
    assert found, err
    here = [float(found.group(2)), float(found.group(3))]
    assert abs(float(found.group(1)) - np.hypot(*here)) < 1e-3
    section = {"path": {"start": here, "end": [here[0] - 0.2, here[1] + 0.15], "duration": 6.0}}
    config = write(tmp_path, PLANAR, capture__berth=section, **QUICK)
    table = tmp_path / "timeline.csv"
    status, out, err = run(capsys, "capture", config, *flags, "--json", "--csv", table)
    assert status == 0, err
    payload = json.loads(out)
    b = payload["berth"]
    assert set(b) >= {"admissible", "min_abs_measure", "stop_reason", "duration", "max_abs_torque"}
    assert b["start_time"] == pytest.approx(payload["grasp_time"] + payload["after"]["braking_duration"])
    assert b["duration"] == 6.0 and b["stop_reason"] in ("reached", "margin", "singularity", "joint_limit")
    assert 0.0 < b["start_offset"] <= START_TOLERANCE and b["path_error_max"] < 1e-6
    assert b["follower"]["joint_deviation"] < 1e-6
    assert payload["replay_max_error"] < 1e-3
    with table.open() as stream:
        rows = list(csv.reader(stream))
    header, body = rows[0], np.array([[float(x) for x in row[:-1]] for row in rows[1:]])
    phases = np.array([row[-1] for row in rows[1:]])
    assert list(dict.fromkeys(phases)) == ["approach", "braking", "berth"]
    berthing = body[phases == "berth"]
    braking_end = body[phases == "braking"][-1, 0]
    assert berthing[0, 0] > braking_end and np.count_nonzero(body[:, 0] == braking_end) == 1
    np.testing.assert_allclose(berthing[-1, 3:5], 0.0, atol=1e-9)  # the joints end at rest
    column = {name: k for k, name in enumerate(header)}
    ee = berthing[:, [column["ee_x_m"], column["ee_y_m"]]]
    target = berthing[:, [column["target_x"], column["target_y"]]]
    reach = np.linalg.norm(target - ee, axis=1)
    assert np.ptp(reach) < 1e-9 and np.ptp(ee[:, 0]) > 1e-3  # carried rigidly, while it moves
    status, out, err = run(capsys, "capture", config, *flags)
    assert status == 0 and "berth       6 s along capture.berth.path (base frame)" in out, err
    for section in (  # start: braking, in a line's start or as a polyline's first point: no point to paste
        {"path": {"start": "braking", "end": [here[0] - 0.2, here[1] + 0.15], "duration": 6.0}},
        {
            "path": {
                "type": "polyline",
                "points": ["braking", [here[0] - 0.1, here[1]], [here[0] - 0.2, here[1] + 0.15]],
            }
        },
    ):
        status, out, err = run(
            capsys, "capture", write(tmp_path, PLANAR, capture__berth=section, **QUICK), *flags, "--json"
        )
        assert status == 0, err
        b = json.loads(out)["berth"]
        start = b["path"]["start"] if "start" in b["path"] else b["path"]["points"][0]
        assert b["start_offset"] < 1e-12 and start == pytest.approx(here, abs=1e-4), b


@pytest.mark.parametrize("attitudes", [None, "2"])
def test_the_shipped_berth_configuration_starts_where_its_braking_ends(capsys, attitudes):
    """configs/example1_berth_capture.yaml as a user runs it (default window and attitudes, or another grid, which
    chooses another capture and so another end of the braking): its berth starts with ``start: braking``, exactly
    on the end-effector, reaches the berthing point, and the whole timeline replays within 1 mm."""
    config = ROOT / "configs" / "example1_berth_capture.yaml"
    grid = [] if attitudes is None else ["--attitudes", attitudes]
    status, out, err = run(capsys, "capture", config, "--json", "--no-progress", "--samples", "201", *grid)
    assert status == 0, err
    payload = json.loads(out)
    b = payload["berth"]
    assert b["start_offset"] < 1e-12 and b["admissible"] and b["stop_reason"] == "reached", b
    assert b["path"]["end"] == [1.5, 1.0] and b["path_error_max"] < 1e-6
    assert payload["replay_max_error"] < 1e-3

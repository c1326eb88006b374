"""The target's torque-free motion (ffsr_pin.capture.target) and its configuration section (config/target.py)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from ffsr_pin.capture.target import TargetMotion, TargetSpec
from ffsr_pin.config.target import check_planar_target, parse_target
from ffsr_pin.errors import ConfigError
from ffsr_pin.model import attitude as att


def spec(rates_deg_s, inertia=(120.0, 100.0, 80.0), quaternion=(0.1, -0.2, 0.3, 0.9), products=(0.0, 0.0, 0.0)):
    ixy, ixz, iyz = products
    ixx, iyy, izz = inertia
    return TargetSpec(
        name="client",
        mass=400.0,
        inertia=np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]),
        position=np.array([2.6, 0.4, 0.1]),
        quaternion=att.normalised(np.array(quaternion)),
        velocity=np.array([0.01, -0.02, 0.005]),
        angular_velocity=np.radians(rates_deg_s),
        grasp_position=np.array([0.0, 0.0, -0.6]),
        grasp_rotation=Rotation.from_euler("xyz", [0.1, 0.2, 0.3]).as_matrix(),
    )


def inertial_frame_reference(target: TargetSpec, times: np.ndarray) -> np.ndarray:
    """An independent integration: R(t) from Ṙ = [ω×] R with ω = I_world⁻¹ h, I_world = R I Rᵀ, h constant in
    the inertial frame (no Euler's equations, no quaternion)."""
    R0 = Rotation.from_quat(target.quaternion).as_matrix()  # scipy's order is (x, y, z, w), as ours
    h = R0 @ target.inertia @ target.angular_velocity
    inverse = np.linalg.inv(target.inertia)

    def rates(_t, y):
        R = y.reshape(3, 3)
        omega = R @ inverse @ R.T @ h
        return (att.skew(omega) @ R).reshape(-1)

    solution = solve_ivp(rates, (0.0, times[-1]), R0.reshape(-1), method="Radau", rtol=1e-12, atol=1e-13, t_eval=times)
    return solution.y.T.reshape(-1, 3, 3)


@pytest.mark.parametrize(
    "rates, products",
    [
        ([0.5, 1.0, 4.0], (0.0, 0.0, 0.0)),  # the issue's tumble
        ([0.5, 30.0, 0.5], (0.0, 0.0, 0.0)),  # near the intermediate axis: it flips
        ([3.0, -2.0, 5.0], (4.0, -3.0, 2.0)),  # products of inertia
    ],
)
def test_motion_conserves_invariants_and_matches_inertial_frame_integration(rates, products):
    target = spec(rates, products=products)
    horizon = 120.0
    motion = TargetMotion(target, horizon)
    times = np.linspace(0.0, horizon, 241)
    states = motion.state(times)
    I = target.inertia
    body_momentum = np.einsum("ij,nj->ni", I, states.angular_velocity)
    magnitude0 = np.linalg.norm(I @ target.angular_velocity)
    energy0 = 0.5 * target.angular_velocity @ I @ target.angular_velocity
    assert np.allclose(np.linalg.norm(body_momentum, axis=1), magnitude0, rtol=1e-9, atol=0)
    assert np.allclose(0.5 * np.einsum("ni,ni->n", states.angular_velocity, body_momentum), energy0, rtol=1e-9, atol=0)

    reference = inertial_frame_reference(target, times)
    rotations = np.array([att.rotation_matrix(q) for q in states.quaternion])
    assert np.abs(rotations - reference).max() < 1e-7
    # the inertial angular momentum R I ω stays at its start value
    h = np.einsum("nij,nj->ni", rotations, body_momentum)
    assert np.abs(h - h[0]).max() < 1e-8 * magnitude0
    for k in (0, 97, 240):
        grasp = motion.grasp(times[k])
        expected = target.position + target.velocity * times[k] + reference[k] @ target.grasp_position
        assert np.linalg.norm(grasp.position - expected) < 1e-7
        assert np.allclose(grasp.rotation, reference[k] @ target.grasp_rotation, atol=1e-7)
    if rates[1] == 30.0:
        assert states.angular_velocity[0, 1] > 0 and states.angular_velocity[:, 1].min() < -0.9 * np.radians(30.0)


def test_grasp_velocity_and_acceleration_are_the_derivatives_of_its_position():
    motion = TargetMotion(spec([2.0, -5.0, 8.0]), 20.0)
    t, dt = 7.3, 1e-4
    grasp = motion.grasp(t)
    before, after = motion.grasp(t - dt), motion.grasp(t + dt)
    assert np.allclose(grasp.velocity, (after.position - before.position) / (2 * dt), atol=1e-9)
    assert np.allclose(grasp.acceleration, (after.velocity - before.velocity) / (2 * dt), atol=1e-9)
    assert np.allclose(
        grasp.angular_acceleration, (after.angular_velocity - before.angular_velocity) / (2 * dt), atol=1e-9
    )
    spin = (after.rotation - before.rotation) / (2 * dt) @ grasp.rotation.T
    assert np.allclose(spin, att.skew(grasp.angular_velocity), atol=1e-8)
    assert np.allclose(motion.grasp_positions(np.array([t]))[0], grasp.position, atol=1e-12)
    with pytest.raises(ValueError, match="known on"):
        motion.state(21.0)


ISSUE_TARGET = {
    "name": "client",
    "mass": 400.0,
    "inertia": [120, 0, 0, 100, 0, 80],
    "position": [2.6, 0.4, 0.1],
    "quaternion": [0, 0, 0, 1],
    "velocity": [0, 0, 0],
    "angular_velocity_deg_s": [0.5, 1.0, 4.0],
    "grasp": {"position": [0, 0, -0.6], "rpy": [0, 0, 0]},
}


def parsed(**changes):
    section = {**ISSUE_TARGET, **changes}
    return parse_target({"target": section}, "c.yaml", __import__("pathlib").Path("."))


def test_the_issue_section_parses():
    target = parsed()
    assert target.mass == 400.0 and target.inertia[1, 1] == 100.0
    assert np.allclose(target.angular_velocity, np.radians([0.5, 1.0, 4.0]))
    assert np.allclose(target.grasp_rotation, np.eye(3))
    assert parse_target({}, "c.yaml", __import__("pathlib").Path(".")) is None


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"mass": 0.0}, "target.mass must be positive"),
        ({"mass": -3}, "target.mass must be positive"),
        ({"inertia": [1, 0, 0, -1, 0, 1]}, "target.inertia is not positive definite"),
        ({"inertia": [1, 2, 0, 1, 0, 1]}, "target.inertia is not positive definite"),
        ({"spin": 1}, "unknown key target.spin"),
        ({"grasp": {"xyz": [0, 0, 0]}}, "unknown key target.grasp.xyz"),
        ({"quaternion": [0, 0, 0, 2]}, "target.quaternion"),
        ({"position": [1, 2, 3, 4]}, "target.position must have 2 or 3 entries"),
    ],
)
def test_bad_target_is_one_line_naming_the_key(changes, message):
    with pytest.raises(ConfigError, match=message) as caught:
        parsed(**changes)
    assert "\n" not in str(caught.value)


def test_missing_mass_and_triangle_inequality():
    with pytest.raises(ConfigError, match="missing target.mass"):
        parse_target({"target": {"inertia": [1, 1, 1], "position": [1, 0, 0]}}, "c.yaml", None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parsed(inertia=[1, 0, 0, 1, 0, 5])
    assert any("triangle inequality" in str(w.message) for w in caught)


@pytest.mark.parametrize(
    "changes, key",
    [
        ({"angular_velocity_deg_s": [0.5, 0.0, 4.0]}, "angular_velocity_deg_s[0]"),
        ({"position": [2.6, 0.4, 0.1]}, "position[2]"),
        ({"velocity": [0.0, 0.0, 0.1]}, "velocity[2]"),
        ({"inertia": [120, 0, 3, 100, 0, 80]}, "inertia ixz"),
        ({"grasp": {"position": [0.6, 0, 0], "rpy": [0.2, 0, 0]}}, "grasp.rpy"),
    ],
)
def test_planar_target_refuses_out_of_plane_motion(changes, key):
    planar = {"position": [2.6, 0.4], "angular_velocity_deg_s": [0, 0, 4.0], "grasp": {"position": [0.6, 0, 0]}}
    check_planar_target(parsed(**planar), "c.yaml")
    with pytest.raises(ConfigError, match=key.replace("[", r"\[").replace("]", r"\]")) as caught:
        check_planar_target(parsed(**{**planar, **changes}), "c.yaml")
    assert "planar" in str(caught.value)


ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent


def _capture_config(tmp_path, **target_changes):
    import yaml

    data = yaml.safe_load((ROOT / "configs" / "example1_capture.yaml").read_text())
    data["robot"]["urdf"] = str(ROOT / "robots" / "planar_2dof.urdf")
    data["target"].update(target_changes)
    path = tmp_path / "capture.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    "changes, message",
    [
        ({"angular_velocity_deg_s": [1.0, 0.0, 2.0]}, "target.angular_velocity_deg_s[0] is 1, but the robot is planar"),
        ({"mass": 0}, "target.mass must be positive"),
        ({"inertia": [1, 0, 0, 1, 0, -1]}, "target.inertia is not positive definite"),
    ],
)
def test_bad_target_through_the_cli_is_one_line_and_exit_2(tmp_path, capsys, changes, message):
    from ffsr_pin.cli import main

    assert (
        main(["info", str(_capture_config(tmp_path, **changes)), "--urdf", str(tmp_path / "s.urdf"), "--with-target"])
        == 2
    )
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_with_target_needs_urdf_and_a_target(tmp_path, capsys):
    from ffsr_pin.cli import main

    assert main(["info", str(ROOT / "configs" / "example1_capture.yaml"), "--with-target"]) == 2
    assert "--with-target is not used without --urdf" in capsys.readouterr().err
    assert (
        main(["info", str(ROOT / "configs" / "example1.yaml"), "--urdf", str(tmp_path / "a.urdf"), "--with-target"])
        == 2
    )
    assert "has no target: section" in capsys.readouterr().err
    assert not (tmp_path / "a.urdf").exists()


@pytest.mark.parametrize("name", ["example1_capture", "ur5_capture", "xarm7_capture"])
def test_capture_configurations_put_the_grasp_within_reach_in_their_window(name):
    """The capture configurations' grasp points pass within the arm's reach between t = 20 s and 40 s (the window
    their comments name), and a planar one stays in the plane."""
    from ffsr_pin.config import load_config
    from ffsr_pin.model.reach import arm_reach
    from ffsr_pin.problem import Problem

    config = load_config(ROOT / "configs" / f"{name}.yaml")
    problem = Problem.from_config(config)
    reach = arm_reach(problem.follower.mm)
    motion = TargetMotion(config.target, 40.0)
    distances = np.linalg.norm(motion.grasp_positions(np.linspace(20.0, 40.0, 41)), axis=1)
    assert reach.inner < distances.min() and distances.max() < 0.95 * reach.outer


def test_visual_is_relative_to_the_configuration_and_goes_into_the_stack_urdf(tmp_path, capsys):
    from ffsr_pin.cli import main

    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "client.stl").write_text("solid client\nendsolid client\n")
    config = _capture_config(tmp_path, visual="meshes/client.stl")
    assert main(["info", str(config), "--urdf", str(tmp_path / "stack.urdf"), "--with-target"]) == 0
    text = (tmp_path / "stack.urdf").read_text()
    assert f'filename="{(tmp_path / "meshes" / "client.stl").resolve()}"' in text
    assert '<joint name="client_fixed" type="fixed">' in text and '<link name="client_grasp"' in text
    missing = _capture_config(tmp_path, visual="nowhere.stl")
    assert main(["info", str(missing), "--urdf", str(tmp_path / "other.urdf"), "--with-target"]) == 2
    assert "target.visual 'nowhere.stl' is not a file" in capsys.readouterr().err

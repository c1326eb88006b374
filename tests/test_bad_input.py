"""A catalogue of bad input a user will hit, each run through the ``ffsr`` command.

Every case must exit with status 2 and print one line, ``ffsr: error: ...``, that names the bad file, key or
value (and says what to do), with no traceback. The bad files are written into pytest's tmp_path.
"""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from ffsr_pin.cli import main

REPO = Path(__file__).resolve().parents[1]
EXAMPLE1 = REPO / "configs" / "example1.yaml"  # planar 2-dof
EXAMPLE2 = REPO / "configs" / "example2.yaml"  # spatial 3-dof
UR5 = REPO / "configs" / "ur5_spacecraft.yaml"  # an arm mounted on a base

GOOD_LINK = (
    '<inertial><mass value="{mass}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'
)


def two_link_urdf(mass: float = 1.0, ixx: float = 0.1, joint: str = "revolute", mesh: str | None = None) -> str:
    """A spatial 2-joint arm on a base; knobs for the bad values."""
    visual = f'<visual><geometry><mesh filename="{mesh}"/></geometry></visual>' if mesh else ""
    limit = '<limit lower="-3" upper="3" effort="1" velocity="1"/>' if joint == "revolute" else ""
    return f"""<?xml version="1.0"?>
<robot name="two_link">
  <link name="base">{GOOD_LINK.format(mass=100.0, ixx=10.0)}{visual}</link>
  <joint name="j1" type="{joint}"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>{limit}</joint>
  <link name="l1">{GOOD_LINK.format(mass=mass, ixx=ixx)}</link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <link name="l2">{GOOD_LINK.format(mass=1.0, ixx=0.1)}</link>
  <joint name="tip_joint" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="1 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


def load_yaml(path: Path) -> dict:
    data = yaml.safe_load(path.read_text())
    if "robot" in data and "urdf" in data["robot"]:
        data["robot"]["urdf"] = str((path.parent / data["robot"]["urdf"]).resolve())
    return data


def edited(source: Path, edits: dict) -> dict:
    """The configuration of ``source`` with dotted-key edits; a value of ``DELETE`` removes the key."""
    data = copy.deepcopy(load_yaml(source))
    for dotted, value in edits.items():
        *parents, last = dotted.split(".")
        node = data
        for key in parents:
            node = node.setdefault(key, {})
        if value is DELETE:
            node.pop(last, None)
        else:
            node[last] = value
    return data


DELETE = object()


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def config_file(folder: Path, source: Path, name: str = "bad.yaml", **edits) -> Path:
    """Write the edited configuration; keys are dotted with '__' (path__start -> path.start)."""
    data = edited(source, {key.replace("__", "."): value for key, value in edits.items()})
    return write(folder, name, yaml.safe_dump(data, sort_keys=False))


def robot_config(folder: Path, urdf_text: str, **edits) -> Path:
    urdf = write(folder, "robot.urdf", urdf_text)
    defaults = {
        "robot__urdf": str(urdf),
        "robot__end_effector": "tip",
        "path__start": [1.2, 0.3, 0.2],
        "path__end": [1.0, 0.5, 0.3],
    }
    defaults.update(edits)
    return config_file(folder, EXAMPLE2, **defaults)


def fails_cleanly(capsys, argv: list[str], *expected: str) -> str:
    """Run ``ffsr argv``; assert exit status 2 and one clean line that contains every ``expected`` text."""
    try:
        status = main(argv)
    except SystemExit as exit_:  # argparse's usage errors leave through SystemExit
        status = exit_.code
    captured = capsys.readouterr()
    message = captured.err.strip()
    assert status == 2, f"exit status {status}; stderr: {captured.err}"
    assert "Traceback" not in captured.err
    assert len(message.splitlines()) == 1, f"not one line: {captured.err!r}"
    assert message.startswith("ffsr: error: ")
    for text in expected:
        assert text in message, f"{text!r} not in {message!r}"
    return message


# -- files --------------------------------------------------------------------------------------------------------


def test_missing_config_file(capsys, tmp_path):
    missing = tmp_path / "nope.yaml"
    fails_cleanly(capsys, ["follow", str(missing)], "configuration file not found", str(missing))


def test_malformed_yaml(capsys, tmp_path):
    bad = write(tmp_path, "bad.yaml", "robot:\n  urdf: [unclosed\npath:\n  start: [1, 2]\n")
    fails_cleanly(capsys, ["follow", str(bad)], str(bad), "not valid YAML", "line")


def test_yaml_that_is_not_a_mapping(capsys, tmp_path):
    bad = write(tmp_path, "list.yaml", "- robot\n- path\n")
    fails_cleanly(capsys, ["info", str(bad)], str(bad), "mapping")


def test_empty_config_file(capsys, tmp_path):
    bad = write(tmp_path, "empty.yaml", "")
    fails_cleanly(capsys, ["follow", str(bad)], str(bad), "mapping")


def test_missing_urdf_file(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, robot__urdf=str(tmp_path / "gone.urdf"))
    fails_cleanly(capsys, ["follow", str(bad)], "URDF file not found", "gone.urdf")


def test_malformed_urdf(capsys, tmp_path):
    bad = robot_config(tmp_path, '<robot name="x"><link name="base"></robot')
    fails_cleanly(capsys, ["follow", str(bad)], "robot.urdf", "not a valid URDF")


def test_malformed_urdf_given_to_info(capsys, tmp_path):
    bad = write(tmp_path, "broken.urdf", "<robot><link name=")
    fails_cleanly(capsys, ["info", str(bad)], "broken.urdf", "not a valid URDF")


def test_missing_mesh_of_a_mounted_arm(capsys, tmp_path):
    arm = write(tmp_path, "arm.urdf", two_link_urdf(mesh="meshes/base.stl"))
    bad = config_file(tmp_path, UR5, arm__urdf=str(arm), arm__end_effector="tip", arm__root_link=DELETE)
    fails_cleanly(capsys, ["follow", str(bad)], "meshes/base.stl", "does not exist", "link 'base'")


def test_missing_package_mesh_of_a_mounted_arm(capsys, tmp_path):
    arm = write(tmp_path, "arm.urdf", two_link_urdf(mesh="package://no_such_package/meshes/base.stl"))
    bad = config_file(tmp_path, UR5, arm__urdf=str(arm), arm__end_effector="tip", arm__root_link=DELETE)
    fails_cleanly(capsys, ["info", str(bad)], "package://no_such_package/meshes/base.stl", "not in any package folder")


def test_config_that_is_not_text(capsys, tmp_path):
    bad = tmp_path / "binary.yaml"
    bad.write_bytes(b"\x00\xff\xfe binary")
    fails_cleanly(capsys, ["follow", str(bad)], str(bad), "not a text file")


def test_missing_mesh_when_the_visuals_are_loaded(capsys, tmp_path):
    bad = robot_config(tmp_path, two_link_urdf(mesh="meshes/none.stl"))
    html = tmp_path / "scene.html"
    fails_cleanly(capsys, ["viz", str(bad), "--html", str(html)], "robot.urdf", "meshes/none.stl", "visual geometry")
    assert not html.exists()


# -- the robot ------------------------------------------------------------------------------------------------------


def test_missing_end_effector_frame_lists_the_frames(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, robot__end_effector="gripper")
    fails_cleanly(capsys, ["follow", str(bad)], "'gripper'", "frames that exist", "ee", "robot.end_effector")


def test_missing_end_effector_frame_of_a_mounted_arm(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, arm__end_effector="flange")
    fails_cleanly(capsys, ["info", str(bad)], "arm.end_effector 'flange'", "frames that exist", "tool0")


def test_negative_link_mass(capsys, tmp_path):
    bad = robot_config(tmp_path, two_link_urdf(mass=-2.0))
    fails_cleanly(capsys, ["info", str(bad)], "robot.urdf", "'j1'", "mass -2")


def test_non_positive_base_mass(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, base__mass=0.0)
    fails_cleanly(capsys, ["info", str(bad)], "base.mass must be positive", str(bad))


def test_non_positive_definite_link_inertia(capsys, tmp_path):
    bad = robot_config(tmp_path, two_link_urdf(ixx=-0.5))
    fails_cleanly(capsys, ["info", str(bad)], "'j1'", "not positive semi-definite", "-0.5")


def test_non_positive_definite_base_inertia(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, base__inertia=[25.0, -1.0, 25.0])
    fails_cleanly(capsys, ["info", str(bad)], "base.inertia", "not positive definite", "-1.0")


def test_impossible_base_inertia_warns_as_a_urdf_does(capsys, tmp_path):
    """No rigid body has moments that break the triangle inequality, but the paper's Table II does: a base's, a
    URDF link's and a target's are all used as given, with one warning line (config/inertia.py)."""
    odd = config_file(tmp_path, UR5, base__inertia=[1.0, 1.0, 25.0])
    assert main(["info", str(odd)]) == 0
    err = capsys.readouterr().err
    assert [line for line in err.splitlines() if "base.inertia" in line and "triangle inequality" in line]


def test_prismatic_joint_in_a_mounted_arm_names_locked_joints(capsys, tmp_path):
    bad = config_file(tmp_path, REPO / "configs" / "panda_spacecraft.yaml", arm__locked_joints=DELETE)
    fails_cleanly(capsys, ["info", str(bad)], "panda_finger_joint1", "prismatic", "arm.locked_joints")


def test_unknown_example_robot_data_name(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, arm__urdf="example-robot-data:ur55")
    fails_cleanly(capsys, ["info", str(bad)], "arm.urdf", "'example-robot-data:ur55'", "known names", "ur5")


def test_missing_arm_urdf_file(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, arm__urdf="arms/missing.urdf")
    fails_cleanly(capsys, ["follow", str(bad)], str(bad), "arm.urdf", "URDF file not found", "missing.urdf")


def test_arm_without_a_base(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, base=DELETE)
    fails_cleanly(capsys, ["info", str(bad)], "needs a base: section")


def test_mount_position_with_the_wrong_size(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, base__mount__xyz=[0.0, 0.5])
    fails_cleanly(capsys, ["info", str(bad)], "base.mount.xyz must be a list of 3 numbers", "[0.0, 0.5]")


def test_the_retired_composed_urdf_key_is_refused(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, arm__composed_urdf="mine.urdf")
    fails_cleanly(capsys, ["info", str(bad)], "arm.composed_urdf", "built in memory", "remove the key")
    assert not (tmp_path / "mine.urdf").exists()


def test_planar_flag_on_a_non_planar_robot(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, robot__planar=True)
    fails_cleanly(capsys, ["follow", str(bad)], "robot.planar is true", "not every joint axis")


def test_continuous_joint_in_a_plain_urdf(capsys, tmp_path):
    bad = robot_config(tmp_path, two_link_urdf(joint="continuous"))
    fails_cleanly(capsys, ["info", str(bad)], "'j1'", "continuous", "revolute")


def test_urdf_without_a_movable_joint(capsys, tmp_path):
    urdf = write(
        tmp_path,
        "rock.urdf",
        f'<robot name="rock"><link name="base">{GOOD_LINK.format(mass=10.0, ixx=1.0)}</link></robot>',
    )
    fails_cleanly(capsys, ["info", str(urdf)], "rock.urdf", "no movable joint")


def test_urdf_path_that_is_not_a_string(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, robot__urdf=42)
    fails_cleanly(capsys, ["follow", str(bad)], "robot.urdf must be given as a string")


# -- the configuration's keys and values ------------------------------------------------------------------------


def test_unknown_top_level_key(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, pathh={"start": [0, 0]})
    fails_cleanly(capsys, ["follow", str(bad)], "unknown top-level key 'pathh'", "known keys")


def test_unknown_nested_key(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, singularity__treshold=3.0)
    fails_cleanly(capsys, ["follow", str(bad)], "singularity.treshold", "known keys")


def test_unknown_base_key(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, base__colour="gold")
    fails_cleanly(capsys, ["info", str(bad)], "base.colour", "known keys")


def test_string_where_a_number_is_needed(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, path__duration="ten")
    fails_cleanly(capsys, ["follow", str(bad)], "path.duration must be a number", "'ten'")


def test_string_base_mass(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, base__mass="heavy")
    fails_cleanly(capsys, ["info", str(bad)], "base.mass must be a number", "'heavy'")


def test_unknown_measure_name(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, singularity__measure="determinant")
    fails_cleanly(capsys, ["follow", str(bad)], "'determinant' is unknown", "augmented")


def test_measure_that_needs_a_square_matrix_on_a_redundant_arm(capsys, tmp_path):
    bad = config_file(tmp_path, UR5, singularity__measure="generalized_jacobian")
    fails_cleanly(capsys, ["follow", str(bad)], "square S", "6 joints", "manipulability")


def test_string_in_the_momentum(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, momentum=[0.0, 0.0, "x"])
    fails_cleanly(capsys, ["follow", str(bad)], "momentum[2] must be a number", "'x'")


def test_nan_in_path(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, path__start=[float("nan"), 0.0])
    fails_cleanly(capsys, ["follow", str(bad)], "path.start[0]", "nan", "finite")


def test_infinite_value(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, singularity__margin=float("inf"))
    fails_cleanly(capsys, ["follow", str(bad)], "singularity.margin", "inf", "finite")


@pytest.mark.parametrize("written", ["1.0e+400", "-2.5E+999", "9" * 400 + ".0"])
def test_an_overflowing_number_is_echoed_as_written(capsys, tmp_path, written):
    """A float the YAML reader parses to ±inf is named as the file spells it, not as ``inf``."""
    text = (EXAMPLE1.read_text()).replace("margin: 5.0", f"margin: {written}")
    assert written in text
    bad = write(tmp_path, "bad.yaml", text.replace("../robots/", f"{EXAMPLE1.parent.parent / 'robots'}/"))
    line = fails_cleanly(capsys, ["follow", str(bad)], "singularity.margin", "finite")
    assert "inf" not in line.split("singularity.margin")[1].split(";")[0]
    assert (written if len(written) < 100 else written[:90]) in line


@pytest.mark.parametrize(
    "argv",
    [
        ["follow", str(EXAMPLE2), "--quat", "1e400", "0", "0", "1"],
        ["follow", str(EXAMPLE1), "--q", "1e999", "2"],
        ["reorient", str(EXAMPLE2), "--from-quat", "1e400", "0", "0", "1"],
        ["search", str(EXAMPLE2), "--quat", "1e400", "0", "0", "1"],
        ["reorient", str(EXAMPLE2), "--to-quat", "0", "1e400", "0", "1"],
        ["reorient", str(EXAMPLE1), "--from-theta0", "150", "--from-q", "1e999", "1"],
    ],
)
def test_an_overflowing_flag_is_echoed_as_typed(capsys, argv):
    """A flag's number that parses to ±inf is refused by its argparse type, named as typed."""
    typed = next(a for a in argv if a.startswith("1e"))
    line = fails_cleanly(capsys, argv, typed, "finite number")
    assert "inf" not in line


def test_zero_length_path(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, path__end=[2.0, 0.0])
    fails_cleanly(capsys, ["follow", str(bad)], "zero length", "[2.0, 0.0]")


def test_negative_duration(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, path__duration=-5)
    fails_cleanly(capsys, ["follow", str(bad)], "path.duration must be positive", "-5")


def test_wrong_number_of_path_coordinates_for_the_robot(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, path__start=[1.0, 0.0], path__end=[-0.5, 0.8])
    fails_cleanly(capsys, ["follow", str(bad)], "path.start has 2 coordinates", "spatial", "give 3")


def test_path_ends_of_different_sizes(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, path__end=[-0.5, 0.8])
    fails_cleanly(capsys, ["follow", str(bad)], "path.start has 3 coordinates but path.end has 2")


def test_four_path_coordinates(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, path__start=[1.0, 0.0, 0.0, 0.0])
    fails_cleanly(capsys, ["follow", str(bad)], "path.start must have 2 or 3 entries", "got 4")


def test_path_point_out_of_reach_says_by_how_much(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, path__start=[5.0, 0.0, 0.0])
    message = fails_cleanly(capsys, ["follow", str(bad)], "[5.0, 0.0, 0.0]", "out of reach by", "path.start")
    by = float(message.split("out of reach by ")[1].split()[0])
    assert 1.0 < by < 5.0  # the spatial 3-dof arm reaches about 2 m from the CM


@pytest.mark.parametrize("command", ["follow", "plan", "scan"])
def test_a_line_whose_end_is_out_of_reach_is_refused_by_every_command(command, capsys, tmp_path):
    """Example 1's arm reaches 3.181 m from the CM; B = (-3, 1.5) lies 3.354 m away (it used to be followed
    into a 'dynamic singularity' at the edge of the workspace)."""
    bad = config_file(tmp_path, EXAMPLE1, path__end=[-3.0, 1.5])
    message = fails_cleanly(capsys, [command, str(bad)], "path.end [-3.0, 1.5]", "out of reach by 0.1733 m")
    assert "3.181" in message


def test_a_line_through_the_hole_of_the_reach_is_refused_where_it_leaves(capsys, tmp_path):
    """The arm cannot bring the end-effector within 0.394 m of the CM; a line from (1, 0.2) to (-1, 0.2)
    passes 0.2 m from it."""
    bad = config_file(tmp_path, EXAMPLE1, path__start=[1.0, 0.2], path__end=[-1.0, 0.2])
    fails_cleanly(capsys, ["follow", str(bad)], "leaves the arm's reach between path.start and path.end", "0.3936")


def test_a_missing_relative_urdf_says_what_it_was_relative_to(tmp_path):
    """A configuration given as a dict (the Python API) has no file: its relative paths start from the current
    folder, and the message says which folder that was."""
    import ffsr_pin
    from ffsr_pin.errors import RobotError

    with pytest.raises(RobotError) as error:
        ffsr_pin.load(
            {
                "robot": {"urdf": "../robots/gone.urdf", "end_effector": "ee"},
                "path": {"start": [2.0, 0.0], "end": [-1.0, 1.5], "duration": 10.0},
            }
        )
    assert "'../robots/gone.urdf' is relative to" in str(error.value) and str(Path.cwd()) in str(error.value)


def test_branch_condition_that_cannot_be_read(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, initial__branch=["q2 >> 0 )"])
    fails_cleanly(capsys, ["follow", str(bad)], "initial.branch", "q2 >> 0 )")


def test_branch_condition_naming_a_missing_joint(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, initial__branch=["q5 > 0"])
    fails_cleanly(capsys, ["follow", str(bad)], "initial.branch", "'q5'", "q1 … q2")


def test_branch_that_no_solution_satisfies(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, initial__branch=["q2 > 0", "q2 < 0"])
    fails_cleanly(capsys, ["follow", str(bad)], "no inverse-kinematics branch satisfies", "initial.branch")


# -- the attitude and the start state -----------------------------------------------------------------------------


def test_quaternion_far_from_unit_is_refused(capsys):
    fails_cleanly(
        capsys,
        ["follow", str(EXAMPLE2), "--quat", "0.2", "0.5", "0.3", "-0.9"],
        "norm 1.09087",
        "not 1",
        "[e1, e2, e3, n]",
    )


def test_quaternion_in_the_config_far_from_unit_is_refused(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE2, initial__quaternion=[0.0, 0.0, 0.0, 2.0])
    fails_cleanly(capsys, ["follow", str(bad)], "norm 2", "not 1")


def test_quaternion_within_tolerance_is_normalised_silently(capsys):
    # The paper's four-digit attitude has norm 0.99995: accepted, normalised, no warning.
    status = main(["follow", str(EXAMPLE2), "--quat", "0.0431", "-0.3657", "-0.3598", "-0.8573", "--json"])
    captured = capsys.readouterr()
    # the only warning: Table II's link 3 breaks the triangle inequality (paper-facts.md), said on every load
    assert status == 0 and [line for line in captured.err.splitlines() if "triangle inequality" not in line] == []
    import json

    quaternion = json.loads(captured.out)["start"]["quaternion"]
    assert abs(sum(x * x for x in quaternion) - 1.0) < 1e-12


def test_nan_quaternion(capsys):
    fails_cleanly(capsys, ["follow", str(EXAMPLE2), "--quat", "nan", "0", "0", "1"], "finite number", "got nan")


def test_theta0_on_a_spatial_robot(capsys):
    fails_cleanly(capsys, ["follow", str(EXAMPLE2), "--theta0", "30"], "theta0 applies to planar systems", "quaternion")


def test_out_of_plane_quaternion_on_a_planar_robot(capsys):
    fails_cleanly(capsys, ["follow", str(EXAMPLE1), "--quat", "0.6", "0", "0", "0.8"], "planar base out of its plane")


def test_q_off_the_path_gives_the_distance(capsys):
    message = fails_cleanly(capsys, ["follow", str(EXAMPLE1), "--theta0", "10", "--q", "0.3", "1.0"], "m off the path")
    distance = float(message.split(", ")[-1].split(" m off")[0]) if ", " in message else None
    assert distance is not None and distance > 1e-3


def test_q_with_the_wrong_number_of_angles(capsys):
    fails_cleanly(
        capsys,
        ["follow", str(EXAMPLE1), "--theta0", "10", "--q", "0.3", "1.0", "2.0"],
        "--q needs 2",
        "[0.3, 1.0, 2.0]",
    )


def test_singular_start(capsys, tmp_path):
    # The planar arm stretched out (q2 = 0) is at a dynamic singularity; the path starts at its end-effector.
    bad = config_file(tmp_path, EXAMPLE1, path__start=[3.18085106, 0.0], path__end=[2.0, 1.0])
    fails_cleanly(
        capsys, ["follow", str(bad), "--theta0", "0", "--q", "0", "0"], "already at a dynamic singularity", "[0.0, 0.0]"
    )


# -- command-line flags ----------------------------------------------------------------------------------------


def test_non_numeric_flag(capsys):
    fails_cleanly(capsys, ["follow", str(EXAMPLE1), "--theta0", "ten"], "--theta0", "'ten'")


def test_both_attitude_flags(capsys):
    fails_cleanly(capsys, ["follow", str(EXAMPLE1), "--theta0", "10", "--quat", "0", "0", "0", "1"], "not allowed with")


def test_invalid_choice_of_flag(capsys):
    fails_cleanly(capsys, ["follow", str(EXAMPLE2), "--to", "sideways"], "--to", "'sideways'", "end", "start")


def test_negative_samples_in_the_config(capsys, tmp_path):
    bad = config_file(tmp_path, EXAMPLE1, scan__samples=-3)
    fails_cleanly(capsys, ["scan", str(bad)], "scan.samples must be a positive integer", "-3")


def test_scan_with_no_samples(capsys):
    fails_cleanly(capsys, ["scan", str(EXAMPLE1), "--samples", "0"], "--samples must be a positive integer", "0")


@pytest.mark.parametrize(
    "flag, value", [("--max-rate", "1e13"), ("--max-torque", "-1"), ("--duration", "0"), ("--tolerance-deg", "nan")]
)
def test_a_positive_flag_says_it_must_be_positive_not_from_minus_1e12(capsys, flag, value):
    message = fails_cleanly(
        capsys,
        ["reorient", str(EXAMPLE1), "--from-theta0", "150", flag, value],
        f"{flag} must be a positive number of at most 1e+12 (",
    )
    assert "-1e+12" not in message


def test_a_bound_above_its_low_end_refuses_the_low_end_only():
    from ffsr_pin.bounds import positive
    from ffsr_pin.errors import InputValueError

    bound = positive("a duration in seconds")
    assert bound.check(1e-300) == 1e-300 and bound.check(1e12) == 1e12
    for bad in (0, 0.0, -0.0, 1.0000001e12, float("inf")):
        with pytest.raises(InputValueError, match="must be a positive number of at most 1e"):
            bound.check(bad, "duration")


def test_unknown_subcommand(capsys):
    fails_cleanly(capsys, ["fly", str(EXAMPLE1)], "'fly'")


# -- as a separate process: the console script itself --------------------------------------------------------


@pytest.mark.parametrize(
    "make, expected",
    [
        (lambda tmp: ["follow", str(write(tmp, "bad.yaml", "robot: {urdf: [\n"))], "not valid YAML"),
        (lambda tmp: ["info", str(config_file(tmp, UR5, base__inertia=[1.0, 1.0]))], "base.inertia"),
    ],
)
def test_the_console_script_exits_2_without_a_traceback(tmp_path, make, expected):
    process = subprocess.run(
        [sys.executable, "-m", "ffsr_pin", *make(tmp_path)], capture_output=True, text=True, timeout=120
    )
    assert process.returncode == 2, process.stderr
    assert "Traceback" not in process.stderr and process.stdout == ""
    lines = process.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ffsr: error: ") and expected in lines[0]


# -- one place parses the whole schema (issue 10): plan:, scan:, base:/arm:, no output: ------------------------
@pytest.mark.parametrize(
    "edits, expected",
    [
        ({"plan__samples": "many"}, ("plan.samples must be a positive integer", "'many'")),
        ({"plan__samples": 0}, ("plan.samples must be a positive integer", "0")),
        ({"plan__edge_samples": 3}, ("plan.edge_samples must be an integer ≥ 8", "3")),
        ({"plan__q1": ["x"]}, ("plan.q1 must be a number", "'x'")),
        ({"plan__colour": 1}, ("unknown key plan.colour", "edge_samples")),
        ({"scan__colour": 1}, ("unknown key scan.colour", "samples")),
        ({"output": {"folder": "out"}}, ("unknown top-level key 'output'",)),
        ({"base": {"mass": 10.0}}, ("base: describes the spacecraft an arm: is mounted on",)),
    ],
)
def test_plan_scan_and_mount_sections_are_validated_where_the_configuration_is_read(capsys, tmp_path, edits, expected):
    bad = config_file(tmp_path, EXAMPLE1, **edits)
    fails_cleanly(capsys, ["plan", str(bad)], str(bad), *expected)


def test_library_messages_name_no_flag_and_the_cli_adds_it(capsys, tmp_path):
    from ffsr_pin.config import load_config
    from ffsr_pin.errors import InputValueError
    from ffsr_pin.problem import Problem

    problem = Problem.from_config(load_config(EXAMPLE1))
    with pytest.raises(InputValueError) as caught:
        problem.attitude(10.0, [0.0, 0.0, 0.0, 1.0])
    assert "--" not in str(caught.value) and caught.value.option == "attitude"
    # The CLI names the flags (torques refuses a start that meets a DS: set the attitude with a flag).
    fails_cleanly(
        capsys, ["torques", str(EXAMPLE1), "--theta0", "150"], "dynamic singularity", "--theta0 DEG or --quat"
    )


def test_no_library_module_names_a_command_line_flag():
    """Flags belong to the CLI (ffsr_pin/cli/); the library names the input (``FfsrError.option``)."""
    import re

    offenders = [
        f"{path.relative_to(REPO)}:{number}"
        for path in sorted((REPO / "ffsr_pin").rglob("*.py"))
        if "cli" not in path.relative_to(REPO / "ffsr_pin").parts
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if re.search(r"(?<![-\w])--[a-z]", line)
    ]
    assert offenders == []

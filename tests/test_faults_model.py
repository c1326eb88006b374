"""Faults of issue 24 in the model, the reach, the follower's budget, the branch conditions and ``plan:``.

Each test failed before its fix. Every case is a user error: one clear message naming the file, key, link or
joint, never a traceback or a silent difference.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from ffsr_pin.errors import FfsrError, RobotError
from ffsr_pin.model.robot import robot_from_urdf_text
from test_bad_input import EXAMPLE1, EXAMPLE2, config_file, fails_cleanly, robot_config, two_link_urdf


def refused(text: str, *expected: str) -> str:
    with pytest.raises(RobotError) as caught:
        robot_from_urdf_text(text, "tip")
    message = str(caught.value)
    assert "\n" not in message
    for part in expected:
        assert part in message, message
    return message


# -- 1. the URDF's numbers are read as urdfdom reads them ---------------------------------------------------

@pytest.mark.parametrize("mass", ["4_0", "٤٠", "４０", " 40 ", "40\n"])
def test_a_number_urdfdom_reads_as_zero_is_refused(mass):
    refused(two_link_urdf(mass=mass), "'l1'", "<mass>", "ASCII")


@pytest.mark.parametrize("xyz", ["1_0 0 0", "1 0 ٠", "1,0,0"])
def test_an_origin_urdfdom_cannot_read_is_refused(xyz):
    text = two_link_urdf().replace('<origin xyz="1 0 0"/><axis', f'<origin xyz="{xyz}"/><axis')
    refused(text, "joint 'j2'", "<origin>")


def test_character_references_load_what_the_check_read():
    """lxml and urdfdom's TinyXML both resolve ``&#52;&#48;`` to 40: the check and the model agree on it."""
    robot = robot_from_urdf_text(two_link_urdf(mass="&#52;&#48;"), "tip")
    assert robot.model.inertias[2].mass == pytest.approx(40.0)


def test_what_pinocchio_loaded_is_compared_with_what_was_read():
    from ffsr_pin.model.urdf_check import check_loaded, check_urdf_text

    read = check_urdf_text(two_link_urdf(mass=2.0), "a.urdf")
    other = robot_from_urdf_text(two_link_urdf(mass=1.0), "tip").model
    with pytest.raises(RobotError, match="joint 'j1'.*link 'l1'.*mass 1 kg, not the 2 kg"):
        check_loaded(read, other, "a.urdf")
    moved = robot_from_urdf_text(two_link_urdf().replace('<origin xyz="1 0 0"/><axis', '<origin xyz="2 0 0"/><axis'), "tip").model
    with pytest.raises(RobotError, match="joint 'j2' was loaded by Pinocchio at"):
        check_loaded(check_urdf_text(two_link_urdf(), "a.urdf"), moved, "a.urdf")
    check_loaded(read, robot_from_urdf_text(two_link_urdf(mass=2.0), "tip").model, "a.urdf")


# -- 2. absurd magnitudes ---------------------------------------------------------------------------------

def test_an_absurd_mass_is_refused():
    refused(two_link_urdf(mass="1e308"), "'l1'", "1e308", "±1e+09 kg")


def test_an_absurd_inertia_is_refused():
    refused(two_link_urdf(ixx="1e300"), "'l1'", "ixx='1e300'", "kg m²")


def test_an_absurd_origin_is_refused():
    text = two_link_urdf().replace('<origin xyz="1 0 0"/><axis', '<origin xyz="1e200 0 0"/><axis')
    refused(text, "joint 'j2'", "1e200", "±10000 m")


# -- 3. joints that are not a tree ------------------------------------------------------------------------

def test_a_link_with_two_parent_joints_is_not_a_tree():
    text = two_link_urdf().replace(
        "</robot>", '<joint name="j3" type="revolute"><parent link="base"/><child link="l2"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint></robot>'
    )
    refused(text, "not form a tree", "link 'l2'", "'j2'", "'j3'")


def test_a_cycle_of_joints_is_not_a_tree():
    text = two_link_urdf().replace(
        '<parent link="base"/><child link="l1"/>', '<parent link="l2"/><child link="l1"/>'
    )
    refused(text, "not form a tree", "link 'l1'")


def test_a_loop_through_the_cli_is_one_line(capsys, tmp_path):
    text = two_link_urdf().replace('<parent link="base"/><child link="l1"/>', '<parent link="l2"/><child link="l1"/>')
    fails_cleanly(capsys, ["info", str(robot_config(tmp_path, text))], "not form a tree")

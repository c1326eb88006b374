"""``ffsr info CONFIG --urdf F``: the robot as one self-contained URDF, which plain Pinocchio loads (with a
free-flyer root) into the same model as this toolkit: same joints, placements, masses and inertias."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from ffsr_pin.cli import main
from ffsr_pin.config import load_config
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parent.parent


def exported(tmp_path: Path, name: str) -> tuple[Path, pin.Model]:
    target = tmp_path / f"{name}.urdf"
    assert main(["info", str(ROOT / "configs" / f"{name}.yaml"), "--urdf", str(target)]) == 0
    ours = Problem.from_config(load_config(ROOT / "configs" / f"{name}.yaml"), check_reach=False).robot.model
    return target, ours


@pytest.mark.parametrize("name", ["example2", "ur5_spacecraft", "panda_spacecraft"])
def test_plain_pinocchio_loads_the_exported_robot_as_ours(tmp_path, name, capsys):
    target, ours = exported(tmp_path, name)
    theirs = pin.buildModelFromUrdf(str(target), pin.JointModelFreeFlyer())  # no package folders: paths are absolute
    assert [theirs.names[i] for i in range(1, theirs.njoints)][1:] == [ours.names[i] for i in range(1, ours.njoints)][
        1:
    ]
    assert (theirs.nq, theirs.nv) == (ours.nq, ours.nv)
    for i in range(1, ours.njoints):
        assert theirs.joints[i].shortname() == ours.joints[i].shortname()
        assert np.allclose(theirs.jointPlacements[i].homogeneous, ours.jointPlacements[i].homogeneous, atol=1e-12)
        a, b = theirs.inertias[i], ours.inertias[i]
        assert abs(a.mass - b.mass) <= 1e-12 * max(1.0, b.mass)
        assert np.allclose(a.lever, b.lever, atol=1e-12) and np.allclose(a.inertia, b.inertia, atol=1e-12)
    assert np.allclose(theirs.lowerPositionLimit[7:], ours.lowerPositionLimit[7:])
    assert np.allclose(theirs.upperPositionLimit[7:], ours.upperPositionLimit[7:])


def test_every_mesh_path_of_the_export_is_an_existing_absolute_file(tmp_path, capsys):
    from lxml import etree

    target, _ = exported(tmp_path, "ur5_spacecraft")
    meshes = [m.get("filename") for m in etree.parse(str(target)).iter("mesh")]
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes), meshes
    # the meshes load without package folders: the visual model has every geometry
    geometry = pin.buildGeomFromUrdf(
        pin.buildModelFromUrdf(str(target), pin.JointModelFreeFlyer()), str(target), pin.GeometryType.VISUAL
    )
    assert geometry.ngeoms == len([m for m in etree.parse(str(target)).iter("visual")])


def test_an_existing_export_needs_force_and_a_urdf_argument_is_refused(tmp_path, capsys):
    target, _ = exported(tmp_path, "example2")
    before = target.read_bytes()
    assert main(["info", str(ROOT / "configs" / "example2.yaml"), "--urdf", str(target)]) == 2
    assert "--force" in capsys.readouterr().err and target.read_bytes() == before
    assert main(["info", str(ROOT / "robots" / "planar_2dof.urdf"), "--urdf", str(tmp_path / "x.urdf")]) == 2
    assert "--urdf" in capsys.readouterr().err and not (tmp_path / "x.urdf").exists()

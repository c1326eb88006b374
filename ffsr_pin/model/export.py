"""The free-floating robot as one self-contained URDF file, for other engines (MuJoCo, Gazebo, Drake).

The configuration's robot is a URDF file, or an arm composed on a spacecraft base in memory
(:mod:`ffsr_pin.model.mount`). Either way its text is re-written by yourdfpy with every mesh path made absolute:
``package://PKG/...`` resolved against the package folders the robot was loaded with, a relative path against
the URDF's folder. The file has no free-flyer joint (URDF has none): load it with one, e.g.
``pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer())``, and it gives the masses, inertias
and joints this toolkit uses (tested).
"""

from __future__ import annotations

import io
from pathlib import Path

from ffsr_pin.errors import RobotError
from ffsr_pin.files import file_problem
from ffsr_pin.quoting import shortened

EXPORT_MARKER = "written by ffsr info (a self-contained free-floating robot: load it with a free-flyer root)"


def _absolute_mesh(filename: str, urdf_dir: Path, package_dirs: list[str], link: str) -> str:
    if filename.startswith("package://"):
        relative = filename[len("package://") :]
        for folder in package_dirs:
            candidate = Path(folder) / relative
            if candidate.is_file():
                return str(candidate.resolve())
            # ROS's package://PKG/... also resolves with PKG as the folder's own name
            parts = Path(relative).parts
            if len(parts) > 1 and Path(folder).name == parts[0] and (Path(folder).joinpath(*parts[1:])).is_file():
                return str(Path(folder).joinpath(*parts[1:]).resolve())
        raise RobotError(
            f"link {link!r}: the mesh {filename} is in none of the package folders ({', '.join(package_dirs)})"
        )
    plain = filename[len("file://") :] if filename.startswith("file://") else filename
    resolved = (urdf_dir / plain).resolve()
    problem = file_problem(resolved)
    if problem is not None:  # an export naming a missing mesh would load nowhere (ffsr viz refuses the robot too)
        where = "" if str(resolved) == filename else f" (resolved to {shortened(str(resolved))})"
        raise RobotError(
            f"link {link!r}: the mesh {shortened(filename)}{where} {problem}; check the mesh files it names"
        )
    return str(resolved)


def self_contained_urdf(text: str, urdf_dir: Path, package_dirs: list[str]) -> str:
    """The URDF ``text`` with every visual and collision mesh path absolute (see the module docstring)."""
    import yourdfpy
    from lxml import etree

    robot = yourdfpy.URDF.load(
        io.BytesIO(text.encode("utf-8")),
        build_scene_graph=False,
        load_meshes=False,
        load_collision_meshes=False,
        filename_handler=lambda name: name,
    )
    for link in robot.robot.links:
        for element in list(link.visuals) + list(link.collisions):
            mesh = element.geometry.mesh if element.geometry is not None else None
            if mesh is not None:
                mesh.filename = _absolute_mesh(mesh.filename, urdf_dir, package_dirs, link.name)
    tree = robot.write_xml()
    tree.getroot().addprevious(etree.Comment(f" {EXPORT_MARKER} "))
    return etree.tostring(tree, xml_declaration=True, encoding="utf-8", pretty_print=True).decode()

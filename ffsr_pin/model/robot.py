"""Free-floating robots from URDF (paper section II, Fig. 2).

A URDF describes the spacecraft base (its root link) and the manipulator. It is loaded into Pinocchio with a
free-flyer root joint, so the model has N + 6 degrees of freedom: the base's position and attitude and the N
joint angles. The end-effector is a frame chosen by name. A robot is *planar* when every joint axis is
parallel to the base z axis: it then moves in the base xy-plane and the toolkit uses the planar slices of
the spatial matrices (section IV).
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from ffsr_pin.errors import FrameNotFound, RobotError
from ffsr_pin.files import NOT_FOUND, file_problem
from ffsr_pin.model.urdf_check import check_loaded, check_urdf_file, check_urdf_text
from ffsr_pin.quoting import quoted

EXAMPLE_ROBOT_DATA_PREFIX = "example-robot-data:"

# Short names of example-robot-data robots: name -> URDF path inside its robots/ folder.
EXAMPLE_ROBOT_DATA_URDFS = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "z1": "z1_description/urdf/z1.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
}


def example_robot_data_dir() -> Path:
    """The folder that holds example-robot-data's ``robots/`` (version 6 ships files only, no module)."""
    import sysconfig

    candidates = [Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data"]
    candidates += [
        Path(p) / "share" / "example-robot-data" for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(":") if p
    ]
    for candidate in candidates:
        if (candidate / "robots").is_dir():
            return candidate
    raise RobotError("example-robot-data is not installed: pip install example-robot-data")


def resolve_urdf(spec: str, relative_to: Path | None = None) -> tuple[Path, list[str]]:
    """A URDF path (or ``example-robot-data:NAME``) -> (absolute path, package directories)."""
    if spec.startswith(EXAMPLE_ROBOT_DATA_PREFIX):
        name = spec[len(EXAMPLE_ROBOT_DATA_PREFIX) :]
        root = example_robot_data_dir()
        if name in EXAMPLE_ROBOT_DATA_URDFS:
            path = root / "robots" / EXAMPLE_ROBOT_DATA_URDFS[name]
        else:  # the name is taken literally: compared with the files' names, never used as a pattern
            files = {p.stem: p for p in sorted((root / "robots").glob("*/urdf/*.urdf"), reverse=True)}
            if name not in files:
                known = sorted(set(EXAMPLE_ROBOT_DATA_URDFS) | set(files))
                raise RobotError(f"{quoted(spec)}: no such example-robot-data robot; known names: {', '.join(known)}")
            path = files[name]
        return path, [str(root.parent), str(root / "robots")]
    path = Path(spec)
    relative = not path.is_absolute()
    if relative and relative_to is not None:
        path = relative_to / path
    problem = file_problem(path)  # before resolve(), which raises on a symbolic link that loops
    if problem is not None:
        base = (
            ""
            if not relative
            else f" ({quoted(spec)} is relative to {'the current folder' if relative_to is None else quoted(str(relative_to))})"
        )
        if problem == NOT_FOUND:
            raise RobotError(f"URDF file not found: {quoted(str(path.resolve()))}{base}")
        raise RobotError(f"URDF {quoted(str(path.absolute()))} {problem}{base}; give the robot's URDF file")
    path = path.resolve()
    if not os.access(path, os.R_OK):
        raise RobotError(f"{path}: permission denied; make the URDF readable (chmod u+r)")
    return path, [str(path.parent), str(path.parent.parent)]


# -- Pinocchio's free-flyer coordinates: q = [base position (3), base quaternion (x, y, z, w)], joint angles (N)];
#    v = [base linear (3), base angular (3) velocity, both in the base frame, joint rates (N)] ---------------------
BASE_POSITION = slice(0, 3)
"""q[BASE_POSITION]: the base position [m] (inertial frame)."""
BASE_QUATERNION = slice(3, 7)
"""q[BASE_QUATERNION]: the base attitude (x, y, z, w) = the paper's [e1, e2, e3, n]."""
ARM_Q = slice(7, None)
"""q[ARM_Q]: the manipulator's joint angles [rad]."""
BASE_V = slice(0, 6)
"""v[BASE_V]: the base twist (linear [m/s], angular [rad/s]), base frame; also the base's rows/columns of H."""
BASE_LINEAR_V = slice(0, 3)
BASE_ANGULAR_V = slice(3, 6)
ARM_V = slice(6, None)
"""v[ARM_V]: the joint rates [rad/s]; also the joints' columns of a Jacobian or of the centroidal map."""


def arm_dof(model: pin.Model) -> int:
    """N, the manipulator joints of a free-flyer model (nv = 6 + N)."""
    return model.nv - 6


def base_linear_velocity(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """v0 [m/s] (base frame), the base's linear velocity for zero linear momentum (the CM fixed), given the angular
    and joint entries ``v[3:]`` of the free-flyer velocity: the linear rows of the centroidal map (eq 1) solved for
    it. Fills ``data`` as ``pin.computeCentroidalMap`` does."""
    Ag = pin.computeCentroidalMap(model, data, q)
    return -np.linalg.solve(Ag[:3, :3], Ag[:3, 3:] @ v[3:])


def beyond_joint_limits(model: pin.Model, joint_angles: np.ndarray) -> np.ndarray:
    """How far [rad] each joint angle of ``joint_angles`` (..., N) lies beyond the URDF's limits, entry by entry:
    positive outside, minus the distance to the nearer limit inside."""
    return np.maximum(model.lowerPositionLimit[ARM_Q] - joint_angles, joint_angles - model.upperPositionLimit[ARM_Q])


@dataclass
class FreeFloatingRobot:
    """A Pinocchio model with a free-flyer root (the spacecraft base) and a named end-effector frame.

    Attributes:
        model, data: Pinocchio model and its data (nq = 7 + N, nv = 6 + N).
        visual_model: visual geometry for meshcat (may be None).
        end_effector: name of the end-effector frame; ``ee_frame_id`` its index.
        planar: whether the robot moves in the base xy-plane (section IV).
        source: where the model came from, for messages.
    """

    model: pin.Model
    data: pin.Data
    end_effector: str
    ee_frame_id: int
    planar: bool
    source: str
    visual_model: pin.GeometryModel | None = None
    collision_model: pin.GeometryModel | None = None
    joint_names: list[str] = field(default_factory=list)

    @property
    def dof(self) -> int:
        """N, the number of manipulator joints."""
        return arm_dof(self.model)

    @property
    def total_mass(self) -> float:
        """M [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def serial_arm(self) -> bool:
        """Whether the arm is one chain, each joint carried by the previous one (not a tree of branches)."""
        return all(self.model.parents[j] == j - 1 for j in range(2, 2 + self.dof))

    @property
    def task_dimension(self) -> int:
        """2 for a planar system (x, y), 3 for a spatial one."""
        return 2 if self.planar else 3

    def pinocchio_configuration(
        self, joint_angles: np.ndarray, quaternion: np.ndarray, base_position=None
    ) -> np.ndarray:
        """Pinocchio's q = [base position, (x, y, z, w), joint angles]."""
        q = np.empty(self.model.nq)
        q[BASE_POSITION] = 0.0 if base_position is None else base_position
        q[BASE_QUATERNION] = quaternion
        q[ARM_Q] = joint_angles
        return q

    def base_position_for_fixed_cm(self, joint_angles: np.ndarray, quaternion: np.ndarray) -> np.ndarray:
        """Base position [m] that puts the system CM at the inertial origin."""
        q = self.pinocchio_configuration(joint_angles, quaternion)
        return -pin.centerOfMass(self.model, self.data, q)

    def joint_axes_in_base(self, joint_angles: np.ndarray) -> np.ndarray:
        """Unit axis of each manipulator joint in the base frame, at the given joint angles (N×3)."""
        q = self.pinocchio_configuration(joint_angles, np.array([0.0, 0.0, 0.0, 1.0]))
        J = pin.computeJointJacobians(self.model, self.data, q)
        return np.array([J[3:6, 6 + k] for k in range(self.dof)])


def _arm_joint_checks(model: pin.Model, source: str) -> list[str]:
    names = []
    for joint_id in range(2, model.njoints):
        joint = model.joints[joint_id]
        if (
            joint.nq != 1
            or joint.nv != 1
            or "Revolute" not in joint.shortname()
            and not joint.shortname().startswith("JointModelR")
        ):
            raise RobotError(
                f"{source}: joint {model.names[joint_id]!r} is a {joint.shortname()}; the toolkit handles "
                "revolute joints with limits only (a 'continuous' joint has two coordinates in Pinocchio: "
                "declare it 'revolute' with wide limits)"
            )
        names.append(model.names[joint_id])
    if not names:
        raise RobotError(f"{source}: the URDF has no movable joint, so there is no manipulator")
    return names


def _check_inertias(model: pin.Model, source: str) -> None:
    for body_id in range(1, model.njoints):
        inertia = model.inertias[body_id]
        if inertia.mass < 0 or not np.isfinite(inertia.mass):
            raise RobotError(
                f"{source}: body of joint {model.names[body_id]!r} has mass {inertia.mass}; masses must be ≥ 0"
            )
        eigenvalues = np.linalg.eigvalsh(inertia.inertia)
        if eigenvalues.min() < -1e-12 or not np.all(np.isfinite(eigenvalues)):
            raise RobotError(
                f"{source}: body of joint {model.names[body_id]!r} has an inertia that is not positive "
                f"semi-definite (eigenvalues {np.round(eigenvalues, 6).tolist()})"
            )
    if model.inertias[1].mass <= 0:
        raise RobotError(f"{source}: the base (root link) has no mass; a free-floating base needs a positive mass")


def is_planar(robot_model: pin.Model, data: pin.Data, dof: int, tolerance: float = 1e-9) -> bool:
    """True when every joint axis is parallel to the base z axis, at two different configurations."""
    rng = np.random.default_rng(0)
    for joint_angles in (np.zeros(dof), rng.uniform(-np.pi, np.pi, dof)):
        q = np.concatenate([[0, 0, 0, 0, 0, 0, 1], joint_angles])
        J = pin.computeJointJacobians(robot_model, data, q)
        axes = J[BASE_ANGULAR_V, ARM_V]
        if np.max(np.abs(axes[:2])) > tolerance:
            return False
    return True


class _quiet_stderr:
    """Silence file descriptor 2 for a block (C++ libraries write there directly)."""

    def __enter__(self):
        import sys

        sys.stderr.flush()
        self._saved = os.dup(2)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
        return self

    def __exit__(self, *exc) -> None:
        os.dup2(self._saved, 2)
        os.close(self._saved)


def load_robot(
    urdf: str | Path,
    end_effector: str,
    planar: bool | None = None,
    relative_to: Path | None = None,
    load_visuals: bool = True,
) -> FreeFloatingRobot:
    """Load a URDF as a free-floating robot.

    Args:
        urdf: path to the URDF, or ``example-robot-data:NAME``.
        end_effector: name of the end-effector frame.
        planar: declare the system planar (True) or spatial (False); None detects it from the joint axes.
        relative_to: folder that a relative ``urdf`` path is relative to (the configuration file's).
        load_visuals: also load the visual geometry (needed by meshcat only).
    """
    path, package_dirs = resolve_urdf(str(urdf), relative_to)
    source = str(path)
    read = check_urdf_file(path, source)  # urdfdom reads a bad number as 0: every number is checked first
    model = _build_model(lambda: pin.buildModelFromUrdf(str(path), root_joint=pin.JointModelFreeFlyer()), source)
    check_loaded(read, model, source)  # and what Pinocchio loaded is what was checked
    visual_model = None
    if load_visuals:
        try:
            visual_model = pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL, package_dirs=package_dirs)
        except (RuntimeError, ValueError) as error:
            raise RobotError(
                f"{source}: cannot load its visual geometry ({str(error).strip().splitlines()[0]}); check the mesh files it names"
            ) from None
    return _free_floating(model, end_effector, planar, source, visual_model)


def robot_from_urdf_text(
    text: str, end_effector: str, planar: bool | None = None, source: str = "URDF text"
) -> FreeFloatingRobot:
    """A free-floating robot from the URDF's XML text (no file: what a campaign's worker receives).

    ``source`` names the model in messages. Visual geometry is not loaded (its meshes are files).
    """
    read = check_urdf_text(text, source)
    model = _build_model(lambda: pin.buildModelFromXML(text, root_joint=pin.JointModelFreeFlyer()), source)
    check_loaded(read, model, source)
    return _free_floating(model, end_effector, planar, source, None)


def _build_model(build, source: str) -> pin.Model:
    """Run a Pinocchio model builder quietly; a parse failure becomes a :class:`RobotError` naming ``source``."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with _quiet_stderr():  # urdfdom prints its own parse errors on the C++ stderr
                model = build()
    except (RuntimeError, ValueError) as error:
        first_line = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise RobotError(f"{source}: not a valid URDF ({first_line})") from None
    model.gravity = pin.Motion.Zero()  # in orbit: free fall, no gravity in the equations of motion (eq 3)
    return model


def _free_floating(
    model: pin.Model, end_effector: str, planar: bool | None, source: str, visual_model: pin.GeometryModel | None
) -> FreeFloatingRobot:
    """Check the model (revolute arm joints, inertias, the end-effector frame) and decide planarity."""
    data = model.createData()
    joint_names = _arm_joint_checks(model, source)
    _check_inertias(model, source)
    frames = [frame.name for frame in model.frames if frame.name not in ("universe", "root_joint")]
    if not model.existFrame(end_effector):
        raise FrameNotFound(end_effector, frames, source)
    dof = arm_dof(model)
    detected = is_planar(model, data, dof)
    if planar is None:
        planar = detected
    elif planar and not detected:
        raise RobotError(
            f"{source}: robot.planar is true but not every joint axis is parallel to the base z axis; "
            "remove robot.planar to detect it, or set it to false"
        )
    return FreeFloatingRobot(
        model=model,
        data=data,
        end_effector=end_effector,
        ee_frame_id=model.getFrameId(end_effector),
        planar=bool(planar),
        source=source,
        visual_model=visual_model,
        joint_names=joint_names,
    )


def robot_summary(robot: FreeFloatingRobot) -> dict:
    """``ffsr info``'s summary: source, dof, planar, total mass, end-effector, joints, bodies (joint, type, mass [kg],
    CM in the joint frame [m], inertia diagonal [kg m²]) and frames."""
    model = robot.model
    bodies = []
    for joint_id in range(1, model.njoints):
        inertia = model.inertias[joint_id]
        bodies.append(
            {
                "joint": model.names[joint_id],
                "type": model.joints[joint_id].shortname().replace("JointModel", ""),
                "mass": float(inertia.mass),
                "com": [float(x) for x in inertia.lever],
                "inertia_diagonal": [float(x) for x in np.diag(inertia.inertia)],
            }
        )
    frames = [f.name for f in model.frames if f.name not in ("universe", "root_joint")]
    return {
        "source": robot.source,
        "dof": robot.dof,
        "planar": robot.planar,
        "total_mass": robot.total_mass,
        "end_effector": robot.end_effector,
        "joints": robot.joint_names,
        "bodies": bodies,
        "frames": frames,
    }

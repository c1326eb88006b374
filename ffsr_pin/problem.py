"""A planning problem: the robot, the path and the follower built from one configuration.

This is the glue between a :class:`~ffsr_pin.config.Config` and the paper's layers: it loads the robot,
builds the path (any type of :data:`~ffsr_pin.paths.PATH_TYPES`), checks that it stays within the arm's reach,
and finds the start state (inverse kinematics at p(0) on the configured branch).

:class:`ProblemSpec` is the immutable, picklable description a problem is built from. A :class:`Problem`
pickles as its description: a worker process that receives one builds its model and data once, from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ffsr_pin.config import Config
from ffsr_pin.config.pointing import check_planar
from ffsr_pin.errors import ConfigError, InputValueError, OutOfReachError
from ffsr_pin.follow.accurate import ACCURATE, FollowResult, PathFollower
from ffsr_pin.follow.ik import start as ik_start
from ffsr_pin.follow.ik.per_sample import BranchCondition, IKSolution
from ffsr_pin.follow.nullspace import configured_climb
from ffsr_pin.model import attitude as att
from ffsr_pin.model.reach import check_path_in_arm_reach
from ffsr_pin.model.robot import FreeFloatingRobot, load_robot, robot_from_urdf_text
from ffsr_pin.paths import PATH_TYPES, Path

if TYPE_CHECKING:
    from ffsr_pin.follow.engine import BatchFollower
    from ffsr_pin.follow.engine.rates import BatchModel
    from ffsr_pin.follow.ik.seed_table import SeedTable

RETRY_STARTS = ik_start.RETRY_STARTS


def build_path(config: Config) -> Path:
    """The configured path, its geometric errors (too few points, repeated points, ...) named by file and key."""
    kind = PATH_TYPES[config.path.type]
    where = (
        "path start and end"
        if config.path.type == "line" and "points" not in (config.raw.get("path") or {})
        else "path.points"
    )
    try:
        return kind.from_points(config.path.points, config.path.duration, where=where)
    except InputValueError as error:
        raise ConfigError(f"{config.source}: {error}") from None


@dataclass(frozen=True)
class ProblemSpec:
    """What a problem is built from (immutable, picklable): the configuration and the follower's options."""

    config: Config
    tolerances: dict | None = None
    load_visuals: bool = False
    follower_options: dict = field(default_factory=dict)
    urdf_text: str | None = None
    """The robot's URDF text (composed, for a mounted arm); when given, the robot is built from it and no file
    is read: what a campaign's worker on another machine receives."""
    check_reach: bool = True
    """Refuse a path that leaves the arm's reach (:mod:`~ffsr_pin.model.reach`); off for a model summary."""

    def build(self) -> Problem:
        return Problem.build(self)


@dataclass
class FollowCaches:
    """What the follow layer builds once per problem, on first use, and keeps on it (a copy of the problem, as
    :meth:`Problem.variant`, starts with none: its follower may differ)."""

    batch_follower: BatchFollower | None = None
    """The batched engine of the problem's follower (:func:`ffsr_pin.follow.engine.engine_for`)."""
    ik_seed_table: SeedTable | None = None
    """The table of IK seeds over the target sphere (:func:`ffsr_pin.follow.ik.batched.seed_table_for`)."""
    redundant_ik_model: BatchModel | None = None
    """A redundant arm's batched position model (:func:`ffsr_pin.follow.ik.redundant.position_model`)."""
    shoulder_reach: tuple[np.ndarray, float] | None = None
    """A redundant arm's shoulder and its reach (:func:`ffsr_pin.follow.ik.redundant.shoulder_reach`)."""
    scan_variant: Problem | None = None
    """The problem's scan variant (:func:`ffsr_pin.analysis.classify.scan_problem`), with its own caches: a scan's
    probe and its forked workers share one engine and IK seed table."""


@dataclass
class Problem:
    config: Config
    robot: FreeFloatingRobot
    path: Path
    follower: PathFollower
    branch: list[BranchCondition]
    spec: ProblemSpec | None = field(default=None, repr=False)
    caches: FollowCaches = field(default_factory=FollowCaches, init=False, repr=False, compare=False)
    """Built by the follow layer on first use (see :class:`FollowCaches`); not an argument, so a copy made by
    ``dataclasses.replace`` (a variant) starts with empty caches."""

    def __reduce__(self):  # pickles as its description; unpickling builds model and data again, once
        if self.spec is None:
            raise TypeError("this Problem was not built from a ProblemSpec and cannot be pickled")
        return (ProblemSpec.build, (self.spec,))

    @classmethod
    def from_config(
        cls,
        config: Config,
        tolerances: dict | None = None,
        load_visuals: bool = False,
        urdf_text: str | None = None,
        check_reach: bool = True,
        **follower_options,
    ) -> Problem:
        """Build the problem; ``follower_options`` go to :class:`PathFollower` (e.g. ``substeps``, ``diagnostics``).

        ``urdf_text``: the robot's URDF text, to build it from instead of the files the configuration names.
        ``check_reach``: refuse a path that leaves the arm's reach at every attitude (a straight line too: its
        ends, and its middle against the reach's inner radius), with one answer for every command.
        """
        return cls.build(ProblemSpec(config, tolerances, load_visuals, dict(follower_options), urdf_text, check_reach))

    @classmethod
    def build(cls, spec: ProblemSpec) -> Problem:
        config, tolerances, follower_options = spec.config, spec.tolerances, spec.follower_options
        if spec.urdf_text is None:
            robot = build_robot(config, load_visuals=spec.load_visuals)
        else:
            robot = robot_from_urdf_text(
                spec.urdf_text, robot_end_effector(config), planar=config.robot.planar, source=config.source
            )
        path = build_path(config)
        if path.dimension != robot.task_dimension:
            kind = "planar" if robot.planar else "spatial"
            key = "path.start" if config.path.point_names()[0] == "path.start" else "path.points"
            raise ConfigError(
                f"{config.source}: {key} has {path.dimension} coordinates but {robot.source} is {kind}: "
                f"give {robot.task_dimension} coordinates"
            )
        if robot.planar:
            check_planar(config.pointing, config.source)
            if config.target is not None:
                from ffsr_pin.config.target import check_planar_target

                check_planar_target(config.target, config.source)
        try:
            follower = build_follower(config, robot, path, tolerances, follower_options)
        except InputValueError as error:  # a key of the configuration (path.orientation for this arm)
            raise ConfigError(f"{config.source}: {error}") from None
        if spec.check_reach:
            try:
                check_path_in_arm_reach(path, follower.mm, config.path.point_names())
            except OutOfReachError as error:
                raise ConfigError(f"{config.source}: {error}") from None
        try:
            branch = [BranchCondition.parse(text, robot.dof) for text in config.initial.branch]
        except ConfigError as error:
            raise ConfigError(f"{config.source}: {error}") from None
        if config.initial.q is not None and len(config.initial.q) != robot.dof:
            raise ConfigError(
                f"{config.source}: initial.q has {len(config.initial.q)} angles but the arm has {robot.dof} joints"
            )
        return cls(config=config, robot=robot, path=path, follower=follower, branch=branch, spec=spec)

    def variant(self, tolerances: dict | None = None, **follower_options) -> Problem:
        """This problem followed with other tolerances or follower options (a scan's, the edge finder's): the same
        robot, path and branch, without loading the robot or checking the reach again."""
        follower_options = {"pointing": self.follower.pointing, **follower_options}  # a variant keeps its limits
        spec = (
            None
            if self.spec is None
            else replace(self.spec, tolerances=tolerances, follower_options=dict(follower_options))
        )
        follower = build_follower(self.config, self.robot, self.path, tolerances, follower_options)
        return replace(self, follower=follower, spec=spec)

    def without_pointing(self) -> Problem:
        """This problem with the same tolerances and options but no pointing limits (itself when it has none):
        the motion the planners judge against the singularities alone, before intersecting with the cones."""
        if not self.follower.pointing:
            return self
        tolerances = None if self.spec is None else self.spec.tolerances
        options = {} if self.spec is None else dict(self.spec.follower_options)
        return self.variant(tolerances, **{**options, "pointing": ()})

    # -- attitudes -----------------------------------------------------------------------------------------
    def attitude(self, theta0_deg: float | None = None, quaternion=None) -> np.ndarray:
        """The start attitude: from the arguments if given, else from the configuration's ``initial``."""
        if theta0_deg is not None and quaternion is not None:
            raise InputValueError("give either a base angle θ0 or a quaternion, not both", option="attitude")
        if theta0_deg is None and quaternion is None:
            theta0_deg, quaternion = self.config.initial.theta0_deg, self.config.initial.quaternion
        if theta0_deg is not None:
            if not self.robot.planar:
                raise InputValueError(
                    "theta0 applies to planar systems; this robot is spatial: give a quaternion [e1, e2, e3, n]"
                )
            if not np.isfinite(theta0_deg):
                raise InputValueError(f"theta0 is {theta0_deg}; give a finite angle in degrees")
            return att.planar_quaternion(np.radians(theta0_deg))
        if quaternion is not None:
            quaternion = att.check_quaternion(quaternion, "quaternion")
            if self.robot.planar and np.linalg.norm(quaternion[:2]) > 1e-9:
                raise InputValueError(
                    f"quaternion {quaternion.tolist()} turns a planar base out of its plane: only [0, 0, sin(θ0/2), cos(θ0/2)] is allowed"
                )
            return quaternion
        return np.array([0.0, 0.0, 0.0, 1.0])

    # -- inverse kinematics (its one entry point: ffsr_pin.follow.ik.start) --------------------------------------
    def branches_at(
        self,
        quaternion: np.ndarray,
        fraction: float = 0.0,
        starts: int | None = None,
        posture: np.ndarray | None = None,
    ) -> list[IKSolution]:
        """Every inverse-kinematics solution with the end-effector at the path point of ``fraction``."""
        return ik_start.branches_at(self, quaternion, fraction, starts, posture)

    def start_joint_angles(self, quaternion: np.ndarray, fraction: float = 0.0) -> np.ndarray:
        """The start state at the path point of ``fraction`` (:func:`ffsr_pin.follow.ik.start.start_joint_angles`:
        a redundant arm's by ``redundancy.start``, else the configured branch by the multi-start search)."""
        return ik_start.start_joint_angles(self, quaternion, fraction)

    def searched_joint_angles(self, quaternion: np.ndarray, fraction: float = 0.0) -> np.ndarray:
        """The configured branch at the path point of ``fraction``, by the multi-start search (with its retry)."""
        return ik_start.searched_joint_angles(self, quaternion, fraction)

    def follow_from_attitude(self, quaternion: np.ndarray, stop_at_margin: bool = False) -> FollowResult:
        """Inverse kinematics at A on the configured branch, then follow to B."""
        return self.follower.follow(self.start_joint_angles(quaternion), quaternion, stop_at_margin=stop_at_margin)


def build_follower(
    config: Config, robot: FreeFloatingRobot, path: Path, tolerances: dict | None, follower_options: dict
) -> PathFollower:
    """The configured follower of ``path`` (measure, margin, h_CM, damping, orientation, pointing limits, the
    null-space climb of ``redundancy:``) with these tolerances; ``follower_options`` may override any of them (``pointing=()``: the motion without its limits)."""
    options = {"pointing": config.pointing, "null_space": configured_climb(config.redundancy), **follower_options}
    waypoint_rotations = None if config.path.rpy is None else [pin.rpy.rpyToMatrix(*rpy) for rpy in config.path.rpy]
    return PathFollower(
        robot,
        path,
        measure=config.singularity.measure,
        margin=config.singularity.margin,
        h_cm=np.array(config.momentum),
        tolerances=tolerances or ACCURATE,
        damping=config.singularity.damping,
        orientation=config.path.orientation,
        end_rotation=None if config.path.end_rpy is None else pin.rpy.rpyToMatrix(*config.path.end_rpy),
        waypoint_rotations=waypoint_rotations,
        **options,
    )


def build_robot(config: Config, load_visuals: bool = False) -> FreeFloatingRobot:
    """The configuration's robot (a URDF, or an arm mounted on a spacecraft base: see ``mount``)."""
    if config.arm is not None:
        from ffsr_pin.config.mount import robot_from_config  # composed robots (issue: any URDF)

        return robot_from_config(config, load_visuals=load_visuals)
    return load_robot(
        config.robot.urdf,
        config.robot.end_effector,
        planar=config.robot.planar,
        relative_to=config.folder,
        load_visuals=load_visuals,
    )


def robot_end_effector(config: Config) -> str:
    """The end-effector frame's name: ``arm.end_effector`` for a mounted arm, else ``robot.end_effector``."""
    return config.arm.end_effector if config.arm is not None else config.robot.end_effector


def robot_urdf_text(config: Config) -> str:
    """The URDF text of the configuration's robot: the file's text, or the arm composed on its base in memory."""
    if config.arm is not None:
        from ffsr_pin.config.mount import composed_text

        return composed_text(config)[0]
    from ffsr_pin.model.robot import resolve_urdf

    path, _ = resolve_urdf(config.robot.urdf, config.folder)
    return path.read_text()

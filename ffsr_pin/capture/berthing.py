"""Berthing after the braking: the stack carries the target along a path fixed in the chaser's base frame.

Once the braking has stopped the joints (:mod:`ffsr_pin.capture.braking`), the stack (the chaser with the target
fixed on its end-effector, :mod:`ffsr_pin.capture.locked`) keeps the target's momentum: its CM drifts at p / M and
it turns with h ≠ 0 (Nanos & Papadopoulos, Front. Robot. AI, 2017: the post-capture regime). The operator now
brings the target to a berthing point, a fixture *on the chaser*. A point on the chaser moves with the base, and
the inertial frame of the approach (its origin the chaser's CM at t = 0) means nothing to it any more; so the
berthing path ``capture.berth.path`` is given in the base frame: its points are the end-effector's position
relative to the base, in base coordinates,

    ⁰r_E/0(t) = R0(t)ᵀ (r_E(t) − r_0(t)) = p(σ(t)),                                   [m]

any path type of the toolkit with its own rest-to-rest time law σ(t) (eqs 29–32). This is what a user of the field
means by "bring the target to the berthing point": the path is what a camera on the base sees, and it ends on the
fixture however the stack has turned meanwhile. A frozen copy of the base frame at the start would not: with h ≠ 0
the base keeps turning, and the end point would miss the fixture by the turn.

**The motion.** ⁰r_E/0 depends on the joint angles only (the arm's forward kinematics from its base), so the
joints follow the fixed-base inverse kinematics of the path, with ⁰J_E/0 = ∂ ⁰r_E/0 / ∂q the arm's Jacobian in the
base frame (Pinocchio's frame Jacobian with the base at the identity; 2 rows for a planar arm). It is integrated
as closed-loop inverse kinematics (Sciavicco & Siciliano, *Modelling and Control of Robot Manipulators*, 2000,
§3.7):

    q̇ = ⁰J⁺ (ṗ + K (p − ⁰r_E/0(q))),    q̈ = dq̇/dt (a central difference along the motion),

with ⁰J⁺ the inverse of a square arm's Jacobian and the minimum-norm one of a redundant arm's, by DOP853 at the
follower's tolerances (rtol 1e-11: the path is then held to ~1e-12 m; the feedback K only keeps it there).
The path starts at rest, so q̇(0) = 0 where the braking left the joints. The base then follows from the stack's conserved momentum, and eq (3)
by RNEA on the stack gives the joint torques, as for the braking (:class:`~ffsr_pin.capture.braking.BrakingPlanner`,
whose machinery this reuses with the berthing's joint law). The singularity measure of the stack (its DS, eq 8
with h ≠ 0) is reported along it: the base-frame task does not stop at a DS (its Jacobian is the fixed-base one),
but near one the end-effector could not be steered in the inertial frame, so the berthing is admissible only with
|measure| ≥ |S0| and no change of sign, within the joint limits and the torque limit. Where ⁰J loses rank the arm
cannot follow the path (``arm_singularity``). The base's pointing cones (``pointing:``, :mod:`ffsr_pin.model.pointing`)
hold along the berthing as along every motion of the toolkit: each cone's margin [deg] is sampled at the base
attitudes R0(t) of the berthing, its smallest value reported with the fraction of the berthing's duration where it
is (as the followers report theirs), and a margin below 0 makes the berthing inadmissible (``pointing``); the
base-frame task does not stop there (the base's attitude is the stack's momentum's, not the arm's to choose).

**Where it starts.** The path must start where the braking left the end-effector (in the base frame); an offset
δ up to :data:`START_TOLERANCE` (the path's start printed with four decimals) is blended out along the time law,
p(σ) + (1 − σ) δ, so the motion starts on the end-effector and ends on the asked berthing point; a larger one is
refused, saying how far and where the end-effector is.

**The check** (:meth:`BerthResult.inertial_path`): the inertial path the berthing traces, r_E(t) relative to the
stack's drifting CM, is an ordinary time-parametrised path; the accurate follower (:mod:`ffsr_pin.follow.accurate`,
eq 8 with the stack's h) follows it from the berthing's start and must find the same joint motion
(``follower_agreement``), its min |measure| and stop reason the berthing's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from ffsr_pin.capture.berth_check import FollowerCheck, follower_check
from ffsr_pin.capture.braking import DEFAULT_SAMPLES, BrakingPlanner, BrakingResult, pointing_along
from ffsr_pin.errors import ConfigError, InputValueError
from ffsr_pin.follow.budgets import ACCURATE
from ffsr_pin.follow.results import PointingMargin
from ffsr_pin.model.pointing import PointingConstraint
from ffsr_pin.model.robot import ARM_Q, ARM_V, FreeFloatingRobot
from ffsr_pin.paths import PATH_TYPES, Path

START_TOLERANCE = 1e-3
"""[m] the berthing path may start this far from the end-effector after the braking (blended out, module doc)."""
FEEDBACK = 10.0
"""K [1/s] of the closed-loop inverse kinematics."""
ARM_SINGULAR = 1e-6
"""The smallest singular value of ⁰J [m/rad] below which the arm is at a singularity of the base-frame task."""
DIFFERENCE = 1e-6
"""[s] the step of the central difference that gives q̈."""


@dataclass(frozen=True)
class BaseFramePath:
    """The asked path ``path`` (base frame, d coordinates) with the start offset ``offset`` (d) blended out."""

    path: Path
    offset: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.path.duration)

    def motion(self, t: float, order: int = 2) -> list[np.ndarray]:
        """[p, ṗ, p̈] [m, m/s, m/s²] at t [s] (the first ``order`` + 1 of them): p(σ) + (1 − σ) δ and its
        derivatives, ṗ = p′ σ̇ − δ σ̇, p̈ = p″ σ̇² + p′ σ̈ − δ σ̈."""
        law, path = self.path.time_law, self.path
        sigma = float(law.fraction(t))
        out = [path.position(sigma) + (1.0 - sigma) * self.offset]
        if order >= 1:
            rate, tangent = float(law.rate(t)), path.tangent(sigma) - self.offset
            out.append(tangent * rate)
        if order >= 2:
            out.append(path.second_derivative(sigma) * rate**2 + tangent * float(law.acceleration(t)))
        return out


class BaseFrameKinematics:
    """⁰r_E/0(q) and ⁰J_E/0(q) of the stack's arm (its first ``d`` rows: 2 for a planar arm)."""

    def __init__(self, stack: FreeFloatingRobot, template: np.ndarray) -> None:
        self.model, self.data, self.frame = stack.model, stack.model.createData(), stack.ee_frame_id
        self.d = stack.task_dimension
        self.q = np.asarray(template, dtype=float).copy()
        self.q[:7] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]  # the base at the identity: world = base frame

    def position(self, joints: np.ndarray) -> np.ndarray:
        self.q[ARM_Q] = joints
        pin.framesForwardKinematics(self.model, self.data, self.q)
        return self.data.oMf[self.frame].translation[: self.d].copy()

    def jacobian(self, joints: np.ndarray) -> np.ndarray:
        self.q[ARM_Q] = joints
        J = pin.computeFrameJacobian(self.model, self.data, self.q, self.frame, pin.LOCAL_WORLD_ALIGNED)
        return J[: self.d, ARM_V]


class BerthingPlanner(BrakingPlanner):
    """The stack from its state after the braking (q0, v0: joints at rest) along ``path`` (module doc): the
    braking's base motion, torques and measure with the berthing's joint law (:meth:`joints`)."""

    def __init__(
        self, stack: FreeFloatingRobot, q0: np.ndarray, v0: np.ndarray, path: BaseFramePath, measure: str
    ) -> None:
        super().__init__(stack, q0, v0, measure)
        self.path = path
        self.kinematics = BaseFrameKinematics(stack, self.q0)
        self.stopped: float | None = None
        """[s] where ⁰J lost rank (the arm cannot follow the path), or None."""
        self._joints = self._integrate()

    def rates(self, t: float, joints: np.ndarray) -> np.ndarray:
        """q̇ = ⁰J⁺ (ṗ + K (p − ⁰r_E/0(q))) [rad/s] at t [s]."""
        p, v = self.path.motion(t, order=1)
        target = v + FEEDBACK * (p - self.kinematics.position(joints))
        return np.linalg.lstsq(self.kinematics.jacobian(joints), target, rcond=None)[0]

    def _integrate(self):
        def singular(t: float, joints: np.ndarray) -> float:
            return float(np.linalg.svd(self.kinematics.jacobian(joints), compute_uv=False)[-1]) - ARM_SINGULAR

        singular.terminal = True
        solution = solve_ivp(
            self.rates,
            (0.0, self.path.duration),
            self.q0[ARM_Q],
            dense_output=True,
            events=singular,
            **ACCURATE,
        )
        if solution.status == 1 or solution.status < 0:
            self.stopped = float(solution.t[-1])
        return solution.sol

    def joints(self, t, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) of the joints at t [s] (``duration`` is the path's)."""
        t = float(t)
        q = self._joints(t)
        qdot = self.rates(t, q)
        h = DIFFERENCE
        qddot = (self.rates(t + h, q + h * qdot) - self.rates(t - h, q - h * qdot)) / (2.0 * h)
        return q, qdot, qddot


@dataclass(frozen=True)
class BerthResult:
    """A berthing of the stack (times from its start [s]; the samples in ``motion``).

    Attributes:
        motion: the stack's trajectory, torques (eq 3), measure and end-effector (a braking's result type).
        path: the asked path (base frame); start_offset: |δ| [m] blended out at the start.
        margin: S0; max_torque: the limit [N m] or None.
        stop_reason: ``reached``, or the first of ``arm_singularity``, ``singularity`` (the measure changes sign),
        ``margin``, ``pointing`` (a cone's margin below 0), ``joint_limit``, ``max_torque``.
        path_error_max: largest distance [m] of the end-effector, in the base frame, from the path asked.
        joint_law: q(t) [rad] of the joints at any t [s] of the berthing (the integration's dense output).
        follower: the accurate follower's check (:mod:`~ffsr_pin.capture.berth_check`), None for a redundant arm.
        pointing: each pointing cone's smallest margin [deg] along the berthing (``fraction_at_min``: of its
        duration); empty without cones.
    """

    motion: BrakingResult
    path: BaseFramePath
    start_offset: float
    margin: float
    max_torque: float | None
    stop_reason: str
    path_error_max: float
    joint_law: Callable[[float], np.ndarray] = field(repr=False, compare=False, default=None)
    follower: FollowerCheck | None = None
    pointing: list[PointingMargin] = field(default_factory=list)

    @property
    def admissible(self) -> bool:
        return self.stop_reason == "reached"

    @property
    def duration(self) -> float:
        return float(self.motion.times[-1])

    def to_json(self) -> dict:
        """The ``berth`` key of ``ffsr capture``'s JSON."""
        motion = self.motion
        return {
            "admissible": self.admissible,
            "min_abs_measure": motion.min_abs_measure,
            "stop_reason": self.stop_reason,
            "duration": self.duration,
            "max_abs_torque": [float(x) for x in motion.max_abs_torque],
            "max_torque": self.max_torque,
            "measure": motion.measure_name,
            "margin": self.margin,
            "start_offset": self.start_offset,
            "path_error_max": self.path_error_max,
            "path": self.path.path.to_json(),
            "within_joint_limits": motion.within_joint_limits,
            "base_wrench_max": motion.base_wrench_max,
            "final_q": [float(x) for x in motion.configurations[-1, ARM_Q]],
            "stack_angular_velocity_deg_s": [float(x) for x in np.degrees(motion.stack_angular_velocity)],
            "follower": None if self.follower is None else self.follower.to_json(),
            "pointing": [p.to_json() for p in self.pointing],
        }


def berth_path(config, dimension: int, source: str) -> Path:
    """The ``capture.berth.path`` section (a :class:`~ffsr_pin.config.path.PathConfig`) as a path of the arm's task
    dimension, its geometric errors named by key."""
    check_dimension(config.points, dimension, source)
    try:
        return PATH_TYPES[config.type].from_points(config.points, config.duration, where="capture.berth.path")
    except InputValueError as error:
        raise ConfigError(f"{source}: {error}") from None


def check_dimension(points, dimension: int, source: str) -> None:
    """Every point of ``capture.berth.path`` has the arm's base-frame task dimension (2 planar, 3 spatial)."""
    wrong = next((len(p) for p in points if len(p) != dimension), None)
    if wrong is not None:
        raise ConfigError(
            f"{source}: capture.berth.path has points of {wrong} coordinates; this arm's base-frame task has "
            f"{dimension}: give each point {dimension}"
        )


def verdict(
    motion: BrakingResult,
    margin: float,
    max_torque: float | None,
    stopped: bool,
    pointing: Sequence[PointingMargin] = (),
) -> str:
    """The berthing's stop reason (:class:`BerthResult`); ``pointing``: the cones' smallest margins."""
    measure = motion.measure
    if stopped:
        return "arm_singularity"
    if np.any(np.sign(measure[1:]) != np.sign(measure[:-1])) or np.any(measure == 0.0):
        return "singularity"
    if motion.min_abs_measure < abs(margin):
        return "margin"
    if any(p.min_margin_deg < 0.0 for p in pointing):
        return "pointing"
    if not motion.within_joint_limits:
        return "joint_limit"
    if max_torque is not None and float(np.max(motion.max_abs_torque)) > max_torque * (1.0 + 1e-6):
        return "max_torque"
    return "reached"


def berth(
    stack: FreeFloatingRobot,
    q0: np.ndarray,
    v0: np.ndarray,
    config,
    margin: float,
    measure: str = "augmented",
    max_torque: float | None = None,
    samples: int = DEFAULT_SAMPLES,
    source: str = "capture.berth",
    check: bool = True,
    from_braking: bool = False,
    pointing: Sequence[PointingConstraint] = (),
) -> BerthResult:
    """The berthing of ``stack`` from (q0, v0), the state after the braking, along ``config`` (the parsed
    ``capture.berth.path``, base frame), judged against the margin S0 ``margin`` of ``measure`` and ``max_torque``
    [N m]. A path that starts more than :data:`START_TOLERANCE` from the end-effector is a ConfigError. ``check``:
    follow the berthing's inertial trace with the accurate follower too (:func:`~.berth_check.follower_check`).
    ``from_braking``: the path's first point is a stand-in for where the braking leaves the end-effector (``start:
    braking``), put there. ``pointing``: the base's pointing cones, checked along the berthing (module doc)."""
    q0 = np.asarray(q0, dtype=float)
    here = BaseFrameKinematics(stack, q0).position(q0[ARM_Q])
    check_dimension(config.points[1:] if from_braking else config.points, stack.task_dimension, source)
    if from_braking:
        config = replace(config, points=[[float(x) for x in here], *config.points[1:]])
    path = berth_path(config, stack.task_dimension, source)
    offset = here - path.start
    if np.linalg.norm(offset) > START_TOLERANCE:
        raise ConfigError(
            f"{source}: capture.berth.path starts at {_point(path.start)}, {np.linalg.norm(offset):.4g} m from the "
            f"end-effector after the braking, at {_point(here)} in the base frame [m]; start the path there, or at "
            "braking (start: braking) to begin wherever the braking ends"
        )
    planner = BerthingPlanner(stack, q0, v0, BaseFramePath(path, offset), measure)
    duration = path.duration if planner.stopped is None else planner.stopped
    motion = planner.plan(duration, samples)
    errors = _base_frame_errors(stack, motion, planner.path)
    cones = pointing_along(pointing, motion)
    result = BerthResult(
        motion=motion,
        path=planner.path,
        start_offset=float(np.linalg.norm(offset)),
        margin=float(margin),
        max_torque=max_torque,
        stop_reason=verdict(motion, margin, max_torque, planner.stopped is not None, cones),
        path_error_max=errors,
        joint_law=planner._joints,
        pointing=cones,
    )
    if not check or planner.stopped is not None:
        return result
    return replace(result, follower=follower_check(stack, result, measure, margin))


def berth_after(plan, after, max_torque: float | None = None) -> BerthResult | None:
    """The berthing of a planned capture (:class:`~ffsr_pin.intercept.plan.CapturePlan` ``plan``, its grasp and
    braking ``after``) along its configuration's ``capture.berth.path``, or None when it has none."""
    settings, config = plan.setup.settings, plan.setup.problem.config
    if settings.berth is None:
        return None
    braking = after.braking
    return berth(
        after.stack,
        braking.configurations[-1],
        braking.velocities[-1],
        settings.berth,
        config.singularity.margin,
        config.singularity.measure,
        max_torque,
        source=config.source,
        from_braking=settings.berth_from_braking,
        pointing=plan.setup.problem.follower.pointing,
    )


def _base_frame_errors(stack: FreeFloatingRobot, motion: BrakingResult, path: BaseFramePath) -> float:
    """Largest |R0ᵀ (r_E − r_0) − p(t)| [m] over the samples, from the stack's frame placements."""
    data, d = stack.model.createData(), stack.task_dimension
    worst = 0.0
    for t, q in zip(motion.times, motion.configurations):
        pin.framesForwardKinematics(stack.model, data, q)
        relative = data.oMi[1].actInv(data.oMf[stack.ee_frame_id].translation)[:d]
        worst = max(worst, float(np.linalg.norm(relative - path.motion(float(t))[0])))
    return worst


def _point(x: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.4f}" for v in x) + "]"


__all__ = [
    "BaseFramePath",
    "BerthResult",
    "BerthingPlanner",
    "START_TOLERANCE",
    "berth",
    "berth_after",
    "berth_path",
]

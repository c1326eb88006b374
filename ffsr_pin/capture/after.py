"""After the approach: the grasp's impulse, the stack, and the braking, in one call.

:func:`grasp_and_brake` is the whole after-grasp phase of a capture (issue 29, items 4 and 5). Given the chaser's
state when its end-effector meets the grasp point at the capture time T (Aghili, IEEE T-RO 28(3), 2012: same
position and velocity), it

1. builds the chaser and the target at T as one model with two free-flyers (:mod:`ffsr_pin.capture.stack`);
2. closes the grasp as an impulse (:mod:`ffsr_pin.capture.contact`; Flores-Abad et al., Prog. Aerosp. Sci. 68,
   2014): a ``weld`` at once, or a ``point`` contact followed by the weld that closes the grasp, both momentum
   conserving;
3. locks the target on the end-effector where the grasp found it (:mod:`ffsr_pin.capture.locked`), and
4. brakes the joints to rest within the torque limit (:mod:`ffsr_pin.capture.braking`), reporting the torques,
   the singularity measure along it and the rotation the stack keeps, ω = I_locked⁻¹ h (Nanos & Papadopoulos,
   Front. Robot. AI, 2017: the post-capture regime has h ≠ 0).

Usage (``robot`` a :class:`~ffsr_pin.model.robot.FreeFloatingRobot`, ``q``/``v`` its Pinocchio state at T)::

    from ffsr_pin.capture.after import grasp_and_brake
    after = grasp_and_brake(robot, TargetMotion(spec, horizon), T, q, v, max_torque=5.0)
    after.to_json()      # {"contact": {...}, "after": {...}}: the issue's keys
    after.timeline()     # the braking's samples from T on, with the target's pose, for a CSV or an animation
    replay_capture(after, times, torques, q0, v0, motion)   # the whole timeline through ABA (approach, impulse, braking)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ffsr_pin.capture.braking import DEFAULT_SAMPLES, BrakingResult, brake
from ffsr_pin.capture.contact import ContactResult, impact
from ffsr_pin.capture.locked import frame_poses, locked_stack
from ffsr_pin.capture.stack import TwoBodyModel, two_body_model
from ffsr_pin.capture.target import TargetMotion, planar_problem
from ffsr_pin.errors import InputValueError
from ffsr_pin.model.robot import ARM_Q, ARM_V, FreeFloatingRobot

MEETING_TOLERANCE = 1e-3
"""The end-effector must be this close [m] to the grasp point at the capture time (the approach meets it to 1e-6)."""


@dataclass(frozen=True)
class CaptureAfter:
    """The after-grasp phase of one capture (see the module docstring).

    Attributes:
        capture_time: T [s]; contact: the grasp's impulse; closing: for a point grasp, the weld that follows it.
        braking: the braking of the stack (times from T); stack: the locked stack; two_body: the model at contact;
        configuration: the two-body configuration at T.
    """

    capture_time: float
    contact: ContactResult
    closing: ContactResult | None
    braking: BrakingResult
    stack: FreeFloatingRobot
    two_body: TwoBodyModel
    configuration: np.ndarray

    def to_json(self) -> dict:
        """``contact`` and ``after``, with the issue's keys (and a ``closing`` impulse for a point grasp)."""
        contact = self.contact.to_json()
        if self.closing is not None:
            contact["closing_impulse"] = [float(x) for x in self.closing.impulse]
        return {"contact": contact, "after": self.braking.to_json()}

    def timeline(self) -> dict[str, np.ndarray]:
        """The braking's samples: ``time_s`` (from t = 0, so starting at T), ``q``, ``qdot``, ``tau`` (K×N),
        ``quaternion`` (K×4, the base's [e1 e2 e3 n]), ``omega0`` (K×3, base frame), ``ee`` (K×3),
        ``target_position`` (K×3, the target's CM) and ``target_quaternion`` (K×4), inertial frame."""
        braking = self.braking
        positions, quaternions = frame_poses(
            self.stack.model, self.stack.model.getFrameId(self.two_body.spec.name), braking.configurations
        )
        return {
            "time_s": self.capture_time + braking.times,
            "q": braking.configurations[:, ARM_Q],
            "qdot": braking.velocities[:, ARM_V],
            "tau": braking.torques,
            "quaternion": braking.configurations[:, 3:7],
            "omega0": braking.velocities[:, 3:6],
            "ee": braking.ee,
            "target_position": positions,
            "target_quaternion": quaternions,
        }


def grasp_and_brake(
    robot: FreeFloatingRobot,
    motion: TargetMotion,
    capture_time: float,
    chaser_q: np.ndarray,
    chaser_v: np.ndarray,
    max_torque: float | None = None,
    duration: float | None = None,
    grasp: str = "weld",
    measure: str = "augmented",
    orientation_task: bool = False,
    samples: int = DEFAULT_SAMPLES,
    torque_bounds: np.ndarray | None = None,
) -> CaptureAfter:
    """The grasp at ``capture_time`` T [s] and the braking that follows.

    Args:
        robot: the chaser; motion: the target's motion (its horizon must reach T).
        chaser_q, chaser_v: the chaser's Pinocchio configuration (nq) and velocity (nv) at T, inertial frame.
        max_torque: the limit on every |τ_i| [N m]; the braking is the shortest within it. Or ``duration`` [s].
        grasp: ``weld`` (rigid at once) or ``point`` (a point contact, then the weld closes).
        measure, orientation_task: the singularity measure reported along the braking, and the task it is of.
        samples: time samples of the braking.
        torque_bounds: each joint's URDF effort [N m] a braking of a given ``duration`` is judged against
            (:func:`~ffsr_pin.capture.braking.brake`).
    """
    spec = motion.spec
    problem = planar_problem(spec) if robot.planar else None
    if problem is not None:
        raise InputValueError(problem)
    two = two_body_model(robot, spec)
    target = motion.state(float(capture_time))
    q = two.configuration(np.asarray(chaser_q, dtype=float), target)
    v = two.velocity(np.asarray(chaser_v, dtype=float), target)
    contact = impact(two, q, v, grasp)
    if contact.offset > MEETING_TOLERANCE:
        raise InputValueError(
            f"at the capture time {capture_time:g} s the end-effector is {contact.offset:.3g} m from the grasp point "
            f"(at most {MEETING_TOLERANCE:g} m): the approach must end on it"
        )
    closing = impact(two, q, contact.v_after, "weld") if grasp == "point" else None
    v_after = (closing or contact).v_after
    stack = locked_stack(robot, spec, two.attachment(q))
    braking = brake(
        stack,
        q[two.chaser_q],
        v_after[two.chaser_v],
        max_torque=max_torque,
        duration=duration,
        measure=measure,
        orientation_task=orientation_task,
        samples=samples,
        torque_bounds=torque_bounds,
    )
    return CaptureAfter(
        capture_time=float(capture_time),
        contact=contact,
        closing=closing,
        braking=braking,
        stack=stack,
        two_body=two,
        configuration=q,
    )


@dataclass(frozen=True)
class CaptureReplay:
    """A capture replayed through ABA: the approach on the two-body model, the impulse on the replayed state, the
    braking on the stack (see :func:`replay_capture`).

    Attributes:
        approach: two-body configurations (K×nq) at the approach's times; braking: stack configurations at the
        braking's; ee_approach, ee_braking: the end-effector [m] along each (inertial).
        meeting_offset: |end-effector − grasp point| [m] of the replayed state at T.
        braking_error: largest |replayed − planned| end-effector [m] along the braking.
        berth, ee_berth, berth_error: the same along the berthing, when there is one (else None, None, 0).
    """

    approach: np.ndarray
    braking: np.ndarray
    ee_approach: np.ndarray
    ee_braking: np.ndarray
    meeting_offset: float
    braking_error: float
    berth: np.ndarray | None = None
    ee_berth: np.ndarray | None = None
    berth_error: float = 0.0


def replay_capture(
    after: CaptureAfter,
    times: np.ndarray,
    torques: np.ndarray,
    chaser_q0: np.ndarray,
    chaser_v0: np.ndarray,
    motion: TargetMotion,
    berth=None,
) -> CaptureReplay:
    """Replay a whole capture through ABA, open loop: the approach's joint ``torques`` (K×N at ``times``, ending at
    T) on the two-body model from the chaser's start state and the target's state at ``times[0]`` (the target moves
    torque-free under ABA, a check of :class:`TargetMotion`), then the grasp's impulse on the state reached, then
    the braking's torques on the stack from the state the impulse leaves, and the ``berth``'s
    (a :class:`~ffsr_pin.capture.berthing.BerthResult`, if any) from the state the braking's replay reached."""
    from ffsr_pin.capture.replay import aba_replay

    two, stack, braking = after.two_body, after.stack, after.braking
    dof = stack.dof
    start = motion.state(float(times[0]))
    q0, v0 = two.configuration(chaser_q0, start), two.velocity(chaser_v0, start)
    joints = np.arange(6, 6 + dof)
    approach, velocities = aba_replay(two.model, q0, v0, np.asarray(times, dtype=float), torques, joints)
    contact = impact(two, approach[-1], velocities[-1], after.contact.kind)
    if after.closing is not None:
        contact = impact(two, approach[-1], contact.v_after, "weld")
    chaser_q, chaser_v = approach[-1][two.chaser_q], contact.v_after[two.chaser_v]
    if braking.times.size > 1:
        locked, locked_v = aba_replay(stack.model, chaser_q, chaser_v, braking.times, braking.torques, joints)
    else:
        locked, locked_v = chaser_q[None, :], chaser_v[None, :]
    berthed = berth_ee = None
    berth_error = 0.0
    if berth is not None and berth.motion.times.size > 1:
        planned = berth.motion
        berthed, _ = aba_replay(stack.model, locked[-1], locked_v[-1], planned.times, planned.torques, joints)
        berth_ee = _frame_positions(stack.model, stack.ee_frame_id, berthed)
        berth_error = float(np.linalg.norm(berth_ee - planned.ee, axis=1).max())
    return CaptureReplay(
        approach=approach,
        braking=locked,
        ee_approach=_frame_positions(two.model, two.ee_frame, approach),
        ee_braking=(ee := _frame_positions(stack.model, stack.ee_frame_id, locked)),
        meeting_offset=contact.offset,
        braking_error=float(np.linalg.norm(ee - braking.ee, axis=1).max()),
        berth=berthed,
        ee_berth=berth_ee,
        berth_error=berth_error,
    )


def _frame_positions(model: pin.Model, frame: int, configurations: np.ndarray) -> np.ndarray:
    data = model.createData()
    out = []
    for q in configurations:
        pin.framesForwardKinematics(model, data, q)
        out.append(data.oMf[frame].translation.copy())
    return np.array(out)


__all__ = ["CaptureAfter", "CaptureReplay", "MEETING_TOLERANCE", "grasp_and_brake", "replay_capture"]

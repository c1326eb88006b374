"""What ``ffsr capture`` reports: the JSON (and so the table).

The JSON's keys: ``capture_time`` T [s] (null when no (T, attitude) works), ``grasp_time`` T + track_s, ``attitude``
(the chosen start's ``theta0_deg`` or ``quaternion``), ``approach`` (``admissible``, ``min_abs_measure``,
``stop_reason``, ``pointing``, its rates and torques), ``contact`` (``relative_velocity``, ``impulse``,
``momentum_before``, ``momentum_after``), ``after`` (``braking_duration``, ``max_abs_torque``,
``base_angular_velocity_deg_s``, ``stack_angular_velocity_deg_s``, ``pointing``: each cone's smallest margin along
the braking), ``window`` (one row per T: ``T``,
``admissible``, ``min_abs_measure``, ``base_rate``, ``reason``), ``berth`` (with ``capture.berth``: ``admissible``,
``min_abs_measure``, ``stop_reason``, ``duration``, ``max_abs_torque``, ..., see
:meth:`~ffsr_pin.capture.berthing.BerthResult.to_json`; else null), ``replay_max_error`` [m] (the whole
timeline replayed in forward dynamics, :func:`~ffsr_pin.capture.timeline.replay_timeline`), ``replay_tolerance``
[m], ``limits`` (what bounded each joint's |q̇| and |τ| along the approach: ``max_joint_rate`` [rad/s] and
``max_joint_torque`` [N m] per joint, null where nothing did, with ``rate_source`` and ``torque_source``: ``flag``,
``urdf`` or ``none``, see :mod:`~ffsr_pin.model.actuators`) and ``replay_holds`` (the replay within it: a plan its own replay leaves by more does not fly as planned, and no
verdict may say otherwise).
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.model import attitude as att


def _attitude(quaternion: np.ndarray, planar: bool) -> dict:
    if planar:
        return {"theta0_deg": float(np.degrees(att.planar_angle(quaternion)))}
    return {"quaternion": [float(x) for x in quaternion]}


def capture_payload(plan, after=None, replay_error: float | None = None, berth=None) -> dict:
    """The JSON of one planned capture (``after``: its :class:`~ffsr_pin.capture.after.CaptureAfter`, or None;
    ``berth``: its :class:`~ffsr_pin.capture.berthing.BerthResult`, or None)."""
    setup, config = plan.setup, plan.setup.problem.config
    payload = {
        "objective": setup.settings.objective,
        "measure": config.singularity.measure,
        "margin": config.singularity.margin,
        "capture_time": plan.capture_time,
        "grasp_time": None if plan.best is None else plan.grasp_time,
        "track_s": setup.settings.track_s,
        "task": setup.settings.task,
        "attitude": None if plan.best is None else _attitude(plan.best.quaternion, setup.problem.robot.planar),
        "approach": plan.approach_json(),
        "contact": None,
        "after": None,
        "window": plan.window.to_json(),
        "window_admissible_fraction": plan.window.admissible_fraction,
        "attitudes": int(len(plan.window.quaternions)),
        "limits": None if plan.limits is None else plan.limits.to_json(),
        "target": {"name": config.target.name, "mass": config.target.mass},
    }
    if after is not None:
        from ffsr_pin.capture.braking import pointing_along
        from ffsr_pin.dynamics.forward import REPLAY_TOLERANCE, replay_holds

        payload.update(after.to_json())
        cones = pointing_along(setup.problem.follower.pointing, after.braking)
        payload["after"]["pointing"] = [p.to_json() for p in cones]  # the base's cones along the braking
        payload["replay_max_error"] = replay_error
        payload["replay_tolerance"] = REPLAY_TOLERANCE
        payload["replay_holds"] = None if replay_error is None else replay_holds(replay_error)
    if setup.settings.berth is not None:
        payload["berth"] = None if berth is None else berth.to_json()
        if berth is not None:  # on the target's clock, as the timeline: the braking's end
            payload["berth"]["start_time"] = float(after.capture_time + after.braking.times[-1])
    if plan.reorient is not None:
        payload["reorient"] = {
            "from": _attitude(plan.reorient.from_quaternion, setup.problem.robot.planar),
            "duration": plan.offset,
            "turn_deg": plan.reorient.turn_deg,
            "end": _attitude(plan.reorient.end_quaternion, setup.problem.robot.planar),
            "attitude_error_deg": plan.reorient.attitude_error_deg,
        }
    return payload

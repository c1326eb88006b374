"""One capture from start to end, as ``ffsr capture`` and ``Study.capture()`` run it: the window and the approach
(:func:`~ffsr_pin.intercept.plan.plan_capture`), the grasp and the braking (:func:`~ffsr_pin.intercept.plan.after_grasp`),
the berthing (:func:`~ffsr_pin.capture.berthing.berth_after`, with ``capture.berth``), the timeline and its
forward-dynamics replay (:mod:`ffsr_pin.capture.timeline`), and the JSON
(:func:`~ffsr_pin.capture.report.capture_payload`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem


@dataclass
class CaptureRun:
    """``plan`` (window, best (T, attitude), approach), ``after`` (contact, stack, braking) and ``timeline``, None
    when no (T, attitude) works; ``replay_error`` [m]; ``payload`` the JSON; ``berth`` the berthing
    (``capture.berth``) or None."""

    plan: Any
    after: Any
    timeline: Any
    replay_error: float | None
    payload: dict
    berth: Any = None

    def to_json(self) -> dict:
        return self.payload


def run_capture(
    problem: Problem,
    quaternion: np.ndarray | None = None,
    attitudes: int = 32,
    max_rate: float | None = None,
    max_torque: float | None = None,
    samples: int = 801,
    engine: bool = True,
    reorient: dict | None = None,
    progress=None,
    replay: bool = True,
) -> CaptureRun:
    """Plan the capture of the configuration's target: from ``quaternion`` (one attitude) or ``attitudes`` of a grid;
    ``reorient``: the reorientation first (``from_theta0_deg`` / ``from_quaternion``); limits ``max_rate`` [rad/s] and
    ``max_torque`` [N m]; ``samples`` time samples of the approach; ``replay``: replay the timeline in ABA."""
    quaternion, attitudes, max_rate, max_torque, samples, reorient = checked_arguments(
        quaternion, attitudes, max_rate, max_torque, samples, reorient
    )
    from ffsr_pin.capture.berthing import berth_after
    from ffsr_pin.capture.report import capture_payload
    from ffsr_pin.capture.timeline import capture_timeline, replay_timeline
    from ffsr_pin.intercept.plan import after_grasp, plan_capture

    quaternions = None if quaternion is None else np.asarray(quaternion, dtype=float).reshape(1, 4)
    plan = plan_capture(
        problem,
        quaternions=quaternions,
        attitudes=attitudes,
        max_rate=max_rate,
        max_torque=max_torque,
        samples=samples,
        engine=engine,
        reorient=reorient,
        progress=progress,
    )
    after = timeline = error = berth = None
    if plan.best is not None:
        after = after_grasp(plan, max_torque)
        berth = berth_after(plan, after, max_torque)
        timeline = capture_timeline(plan, after, berth)
        error = replay_timeline(plan, after, berth) if replay else None
    return CaptureRun(plan, after, timeline, error, capture_payload(plan, after, error, berth), berth)


def checked_arguments(quaternion, attitudes, max_rate, max_torque, samples, reorient):
    """:func:`run_capture`'s arguments within ``ffsr capture``'s bounds (:mod:`ffsr_pin.bounds`), or an
    InputValueError naming the argument: the Python API takes the command's bounds."""
    from ffsr_pin import bounds

    attitudes = bounds.CAPTURE_ATTITUDES.check(attitudes, "attitudes", option="attitudes")
    samples = bounds.CAPTURE_SAMPLES.check(samples, "samples", option="samples")
    bounds.check_sample_memory(samples, 2 * bounds.TORQUE_BYTES_PER_SAMPLE, "samples", option="samples")
    if max_rate is not None:
        max_rate = bounds.MAX_RATE.check(max_rate, "max_rate", option="limits")
    if max_torque is not None:
        max_torque = bounds.MAX_TORQUE.check(max_torque, "max_torque", option="limits")
    if quaternion is not None:
        quaternion = np.asarray(bounds.check_numbers(quaternion, 4, "quaternion", "Euler parameters"), dtype=float)
    if reorient is not None:
        reorient = dict(reorient)
        if reorient.get("from_theta0_deg") is not None:
            reorient["from_theta0_deg"] = bounds.ANGLE_DEG.check(
                reorient["from_theta0_deg"], "from_theta0_deg", option="from"
            )
        if reorient.get("from_quaternion") is not None:
            reorient["from_quaternion"] = bounds.check_numbers(
                reorient["from_quaternion"], 4, "from_quaternion", "Euler parameters [e1, e2, e3, n]", option="from"
            )
    return quaternion, attitudes, max_rate, max_torque, samples, reorient

"""A long braking replays through ABA as closely as a short one: its samples (the knots of the torque spline the
replay integrates) are at most ``KNOT_SPACING`` seconds apart, not a fixed 401 over any duration.

The fault: a 300-s braking planned on 401 samples (0.75 s apart) replayed from its own post-contact state 2.1e-4 m
off its plan, where a 5-s braking replays within 2e-11 m; the spline's error grows with the interval in seconds.
The replay (``pin.aba`` under the splined torques, open loop) is the independent formulation checked against the
plan (momentum conservation for the base, RNEA for the torques).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from capture_cases import PLANAR

from ffsr_pin.api import load
from ffsr_pin.capture.after import _frame_positions, grasp_and_brake
from ffsr_pin.capture.braking import DEFAULT_SAMPLES, KNOT_SPACING, MAX_SAMPLES, braking_samples
from ffsr_pin.capture.replay import aba_replay
from ffsr_pin.intercept.plan import plan_capture
from ffsr_pin.model import attitude as att


@pytest.fixture(scope="module")
def grasped():
    """The planar case's approach from θ0 = 60°: its setup and the chaser's state at the grasp."""
    data = copy.deepcopy(PLANAR)
    data["capture"] = {"window": [5.0, 8.0], "samples": 4}
    study = load(data)
    plan = plan_capture(study.problem, quaternions=att.planar_quaternion(np.radians(60.0)).reshape(1, 4), samples=101)
    trajectory = plan.torques.trajectory
    return plan, trajectory.configurations[-1], trajectory.velocities[-1]


def replay_error(grasped, duration: float) -> tuple[float, int]:
    """(largest |replayed − planned| end-effector [m], samples) of a braking of ``duration`` [s], replayed from
    the plan's own post-contact state."""
    plan, q, v = grasped
    setup = plan.setup
    after = grasp_and_brake(setup.problem.robot, setup.motion, plan.grasp_time, q, v, duration=duration)
    braking, stack = after.braking, after.stack
    joints = np.arange(6, 6 + stack.dof)
    replayed, _ = aba_replay(
        stack.model, braking.configurations[0], braking.velocities[0], braking.times, braking.torques, joints
    )
    ee = _frame_positions(stack.model, stack.ee_frame_id, replayed)
    return float(np.linalg.norm(ee - braking.ee, axis=1).max()), braking.times.size


def test_a_300_s_braking_replays_within_a_micrometre(grasped):
    short, samples = replay_error(grasped, 5.0)
    assert samples == DEFAULT_SAMPLES and short < 1e-9  # the spacing was never the problem here
    error, samples = replay_error(grasped, 300.0)
    assert 300.0 / (samples - 1) <= KNOT_SPACING
    assert error < 1e-6, f"the 300-s braking replays {error:.3g} m off its plan on {samples} samples"


def test_the_samples_of_a_braking_scale_with_its_duration_and_are_bounded():
    assert braking_samples(5.0) == DEFAULT_SAMPLES  # the default braking: unchanged
    assert braking_samples(0.0) == braking_samples(float("nan")) == DEFAULT_SAMPLES
    assert braking_samples(300.0) == 1201
    assert braking_samples(1000.0) == MAX_SAMPLES == 4001  # the longest capture.braking_s
    assert braking_samples(1e9) == MAX_SAMPLES
    assert braking_samples(300.0, 2001) == 2001  # never fewer than asked

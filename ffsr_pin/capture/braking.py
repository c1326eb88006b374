"""Braking after the grasp: the arm brings its joint rates to rest within a torque limit.

The contact leaves the stack (:mod:`ffsr_pin.capture.locked`) with joint rates q̇₀ ≠ 0, and with the target's
momentum. Virgili-Llop & Romano (Front. Robot. AI 6:14, 2019) end a capture with the stack's momentum as a terminal
constraint; here the momentum is what it is, and the arm stops its own motion along a smooth law:

    q̇(t) = q̇₀ s(u),   q(t) = q₀ + q̇₀ T S(u),   q̈(t) = q̇₀ s′(u) / T,   u = t / T ∈ [0, 1]
    s(u) = 1 − 10u³ + 15u⁴ − 6u⁵,   S(u) = ∫₀ᵘ s = u − 5u⁴/2 + 3u⁵ − u⁶

(the quintic of eq (31) turned over: s′ and s″ vanish at both ends, so the torques start and end without a jump
beyond the one of the impact itself). The joints travel q̇₀ T / 2.

The base follows from momentum conservation: no external wrench acts, so the centroidal momentum [p; h] stays at
its post-contact value and, with Pinocchio's centroidal map A_g = [A_b, A_q] (:mod:`ffsr_pin.model.momentum`),

    v_b = A_b⁻¹ ([p; h] − A_q q̇),      a_b = −A_b⁻¹ (A_q q̈ + Ȧ_g v),

the second from d/dt (A_g v) = 0 (Pinocchio's ``computeCentroidalMomentumTimeVariation``). The base pose is
integrated from v_b (DOP853, the torque grid's tolerances), and eq (3) on the stack gives the joint torques by
RNEA on [v_b, q̇], [a_b, q̈]: its six base components, the base wrench, are ≈ 0, a check of the whole.

The duration T is the shortest within ``max_torque`` on every joint: the peak |τ| is evaluated on a halving or
doubling grid of T from 1 s, then the boundary between the last T over the limit and the first within is bisected
(the peak is not monotone in T everywhere: the joints travel further in a longer braking). For short T
the inertial torques grow as 1/T; with the stack spinning, the joints also need a holding torque even at rest
(the centrifugal loads of ω = I_locked⁻¹ h), so a limit below that is met by no T: the result then says so.
The singularity measure of the stack (the configuration's, e.g. det A of eq 5) is reported along the braking.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from ffsr_pin.capture.locked import StackMomentum, locked_angular_velocity, stack_momentum
from ffsr_pin.dynamics.inverse import reduced_dynamics
from ffsr_pin.dynamics.state import TIME_INTEGRATION
from ffsr_pin.errors import InputValueError
from ffsr_pin.follow.results import PointingMargin, pointing_summary
from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import MomentumModel
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.model.robot import ARM_Q, ARM_V, BASE_V, FreeFloatingRobot

DEFAULT_SAMPLES = 401
"""Time samples of a braking (and knots of its torque spline), at least: see :func:`braking_samples`."""
KNOT_SPACING = 0.25
"""[s] the largest interval between a braking's samples. The replay splines the torques through them (as ``ffsr
torques`` does), and the spline's error, fed to the open-loop motion of the spinning stack, grows with the interval
in seconds, not as a fraction of the braking: 401 samples replay a 5-s braking within 2e-11 m, a 100-s one within
7e-8 m, but a 300-s one only within 2e-4 m (0.75 s apart), 0.25 s apart within 1e-7 m."""
MAX_SAMPLES = 4001
"""The most samples of a braking (1000 s, the longest ``capture.braking_s``, at :data:`KNOT_SPACING`): memory and
time stay bounded. Past a few hundred seconds the open-loop replay of the spinning stack diverges whatever the
spacing (1000 s: 3.9 m 2.5 s apart, 5 cm 0.1 s apart), and the capture's ``replay_holds`` says so."""
SHORTEST, LONGEST = 1e-3, 1e5
"""The range of braking durations searched [s]."""
BRACKET = 1e-5
"""The bracket [T over the limit, T within] is halved down to this relative width."""
SEARCH_SAMPLES = 101
"""Time samples of each braking tried by the search for the shortest duration."""
SEARCH_TOLERANCES = dict(method="DOP853", rtol=1e-9, atol=1e-11)
"""The base-pose integration's tolerances during that search (torques to ~1e-9 relative)."""
AT_REST = 1e-12
"""Joint rates below this [rad/s] are at rest already: no braking."""


def braking_samples(duration: float, samples: int = DEFAULT_SAMPLES) -> int:
    """The time samples of a braking of ``duration`` [s]: ``samples``, or more so that they are at most
    :data:`KNOT_SPACING` apart, up to :data:`MAX_SAMPLES` (never fewer than ``samples``)."""
    if not np.isfinite(duration) or duration <= 0.0:
        return samples
    return max(samples, min(int(np.ceil(duration / KNOT_SPACING)) + 1, MAX_SAMPLES))


def braking_profile(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s, S, s′) of the braking law at u = t / T (see the module docstring)."""
    u = np.clip(u, 0.0, 1.0)
    s = 1.0 - 10.0 * u**3 + 15.0 * u**4 - 6.0 * u**5
    S = u - 2.5 * u**4 + 3.0 * u**5 - u**6
    ds = -30.0 * u**2 + 60.0 * u**3 - 30.0 * u**4
    return s, S, ds


@dataclass(frozen=True)
class BrakingResult:
    """A braking of the stack (K samples, N joints; times from the grasp [s]).

    Attributes:
        duration: T [s] (0 when the joints were at rest), or None when no T meets ``max_torque``.
        times, configurations (K×nq), velocities, accelerations (K×nv): the stack's Pinocchio state.
        torques: K×N joint torques [N m] (eq 3 by RNEA); base_wrench_max: largest base force or moment RNEA asks.
        measure_name, measure: the singularity measure along it (K).
        momentum: the stack's p and h (inertial, about its CM), unchanged along it.
        stack_angular_velocity: ω = I_locked(q_end)⁻¹ h [rad/s], inertial.
        ee: K×3 end-effector positions [m], inertial.
        max_torque: the limit [N m] or None; reason: why no duration works, or why the braking of a given
        duration breaks a joint's ``torque_bounds``, or "".
        within_joint_limits: whether q stays within the model's position limits.
        torque_bounds: each joint's URDF effort bound [N m] (inf: none) a braking of a given duration was judged
        against, or None.
    """

    duration: float | None
    times: np.ndarray
    configurations: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    torques: np.ndarray
    base_wrench_max: float
    measure_name: str
    measure: np.ndarray
    momentum: StackMomentum
    stack_angular_velocity: np.ndarray
    ee: np.ndarray
    max_torque: float | None
    reason: str
    within_joint_limits: bool
    torque_bounds: np.ndarray | None = None

    @property
    def max_abs_torque(self) -> np.ndarray:
        """Per joint [N m]."""
        return np.abs(self.torques).max(axis=0)

    @property
    def min_abs_measure(self) -> float:
        return float(np.abs(self.measure).min())

    @property
    def base_angular_velocity(self) -> np.ndarray:
        """The base's angular velocity at the end [rad/s], inertial frame: R0 ⁰ω0 (with the joints at rest, the
        stack's ω)."""
        return att.rotation_matrix(self.configurations[-1, 3:7]) @ self.velocities[-1, 3:6]

    def to_json(self) -> dict:
        """The issue's ``after`` keys, and what else says how the braking went."""
        return {
            "braking_duration": self.duration,
            "max_abs_torque": [float(x) for x in self.max_abs_torque],
            "max_torque": self.max_torque,
            **(
                {}
                if self.torque_bounds is None
                else {"torque_bounds": [float(x) if np.isfinite(x) else None for x in self.torque_bounds]}
            ),
            "within_torque_limit": self.reason == "",
            "reason": self.reason or None,
            "base_angular_velocity_deg_s": [float(x) for x in np.degrees(self.base_angular_velocity)],
            "stack_angular_velocity_deg_s": [float(x) for x in np.degrees(self.stack_angular_velocity)],
            "stack_momentum": {
                "linear": [float(x) for x in self.momentum.linear],
                "angular": [float(x) for x in self.momentum.angular],
            },
            "measure": self.measure_name,
            "min_abs_measure": self.min_abs_measure,
            "base_wrench_max": self.base_wrench_max,
            "final_q": [float(x) for x in self.configurations[-1, ARM_Q]],
            "within_joint_limits": self.within_joint_limits,
        }


class BrakingPlanner:
    """Brakings of ``stack`` from its post-contact state (q0 (nq), v0 (nv)), for any duration.

    Args:
        stack: the locked stack (:func:`ffsr_pin.capture.locked.locked_stack`).
        measure: the singularity measure reported; orientation_task: whether the task holds the orientation too.
    """

    def __init__(
        self,
        stack: FreeFloatingRobot,
        q0: np.ndarray,
        v0: np.ndarray,
        measure: str = "augmented",
        orientation_task: bool = False,
    ) -> None:
        self.stack = stack
        self.model = stack.model
        self.data = stack.model.createData()
        self.q0 = np.asarray(q0, dtype=float).copy()
        self.v0 = np.asarray(v0, dtype=float).copy()
        self.rates0 = self.v0[ARM_V].copy()
        self.momentum = stack_momentum(self.model, self.q0, self.v0)
        self._target = np.concatenate([self.momentum.linear, self.momentum.angular])
        self.measure_name = measure
        self.momentum_model = MomentumModel(stack, orientation_task=orientation_task)

    def joints(self, t: np.ndarray | float, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) of the joints at t [s] of a braking of ``duration`` T [s]."""
        if duration == 0.0:
            zeros = np.zeros_like(self.rates0)
            return self.q0[ARM_Q].copy(), zeros, zeros
        s, S, ds = braking_profile(np.asarray(t) / duration)
        return self.q0[ARM_Q] + self.rates0 * duration * S, self.rates0 * s, self.rates0 * ds / duration

    def base_velocity(self, q: np.ndarray, joint_rates: np.ndarray) -> np.ndarray:
        """v_b = A_b⁻¹ ([p; h] − A_q q̇): the base twist (base frame) that keeps the stack's momentum."""
        Ag = pin.computeCentroidalMap(self.model, self.data, q)
        return np.linalg.solve(Ag[:, BASE_V], self._target - Ag[:, ARM_V] @ joint_rates)

    def _base_poses(self, times: np.ndarray, duration: float, tolerances: dict) -> np.ndarray:
        q = self.q0.copy()

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            q[:7] = y
            q[3:7] /= np.linalg.norm(y[3:7])
            q[ARM_Q], rates, _ = self.joints(t, duration)
            v = self.base_velocity(q, rates)
            return np.concatenate([att.rotation_matrix(q[3:7]) @ v[:3], att.quaternion_rate(q[3:7], v[3:])])

        if times[-1] == 0.0:
            return self.q0[None, :7].copy()
        solution = solve_ivp(rhs, (0.0, times[-1]), self.q0[:7], t_eval=times, **tolerances)
        poses = solution.y.T.copy()
        poses[:, 3:7] /= np.linalg.norm(poses[:, 3:7], axis=1)[:, None]
        return poses

    def plan(
        self, duration: float, samples: int = DEFAULT_SAMPLES, measures: bool = True, tolerances: dict | None = None
    ) -> BrakingResult:
        """The braking of ``duration`` T [s] on ``samples`` times (with its torques and, if asked, its measure)."""
        times = np.linspace(0.0, duration, samples if duration > 0.0 else 1)
        poses = self._base_poses(times, duration, tolerances or TIME_INTEGRATION)
        model, data = self.model, self.data
        K, nq, nv = times.size, model.nq, model.nv
        configurations, velocities, accelerations = np.empty((K, nq)), np.empty((K, nv)), np.empty((K, nv))
        torques, ee, wrench = np.empty((K, self.stack.dof)), np.empty((K, 3)), 0.0
        for k, t in enumerate(times):
            q, v, a = configurations[k], velocities[k], accelerations[k]
            q[:7] = poses[k]
            q[ARM_Q], v[ARM_V], a[ARM_V] = self.joints(t, duration)
            v[BASE_V] = self.base_velocity(q, v[ARM_V])
            a[BASE_V] = 0.0
            rate_of_momentum = pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a).np
            a[BASE_V] = -np.linalg.solve(data.Ag[:, BASE_V], rate_of_momentum)
            tau = pin.rnea(model, data, q, v, a)
            wrench = max(wrench, float(np.abs(tau[BASE_V]).max()))
            torques[k] = tau[ARM_V]
            pin.updateFramePlacement(model, data, self.stack.ee_frame_id)
            ee[k] = data.oMf[self.stack.ee_frame_id].translation
        measure = (
            np.array([self.momentum_model.measure(self.measure_name, q[ARM_Q]) for q in configurations])
            if measures
            else np.full(K, np.nan)
        )
        lower, upper = model.lowerPositionLimit[ARM_Q], model.upperPositionLimit[ARM_Q]
        arm = configurations[:, ARM_Q]
        return BrakingResult(
            duration=duration,
            times=times,
            configurations=configurations,
            velocities=velocities,
            accelerations=accelerations,
            torques=torques,
            base_wrench_max=wrench,
            measure_name=self.measure_name,
            measure=measure,
            momentum=self.momentum,
            stack_angular_velocity=locked_angular_velocity(model, configurations[-1], self.momentum),
            ee=ee,
            max_torque=None,
            reason="",
            within_joint_limits=bool(np.all(arm >= lower - 1e-9) and np.all(arm <= upper + 1e-9)),
        )

    def peak_torque(self, duration: float, samples: int = SEARCH_SAMPLES) -> float:
        """max over the joints and samples of |τ| [N m] for a braking of ``duration``."""
        return float(np.abs(self.plan(duration, samples, measures=False, tolerances=SEARCH_TOLERANCES).torques).max())

    def shortest(self, max_torque: float, samples: int = DEFAULT_SAMPLES) -> tuple[float, str]:
        """(T, "") the shortest duration within ``max_torque`` (see the module docstring), or (T, reason) with the
        duration tried that needs the least torque, and why none is within the limit.

        The law has q̈(0) = 0, so τ(0) = c_h(q₀, v₀) of eq (3) whatever T: above the limit, no T works. Otherwise the
        search starts from the inertial estimate T ≈ max|s′| |H q̇₀|∞ / τ_max (max|s′| = 15/8) and runs on
        :data:`SEARCH_SAMPLES` samples at looser tolerances; the T found is then lengthened, if need be, until the
        braking on ``samples`` samples at full accuracy is within the limit too."""
        H, c_h = reduced_dynamics(self.model, self.q0, self.v0)
        if np.abs(c_h).max() > max_torque:
            return 1.0, (
                f"at the grasp the joints already need {np.abs(c_h).max():.4g} N m (the stack's Coriolis and "
                f"centrifugal loads at the post-impact rates), more than {max_torque:g} N m, whatever the duration"
            )
        T = float(np.clip(1.875 * np.abs(H @ self.rates0).max() / max_torque, SHORTEST, LONGEST))
        tried: dict[float, float] = {}

        def within_limit(duration: float) -> bool:
            tried[duration] = self.peak_torque(duration)
            return tried[duration] <= max_torque

        if within_limit(T):
            while T / 2.0 >= SHORTEST and within_limit(T / 2.0):
                T /= 2.0
            over, within = T / 2.0, T
        else:
            while T < LONGEST and not within_limit(2.0 * T):
                T *= 2.0
            if T >= LONGEST:
                best = min(tried, key=lambda d: tried[d])
                return best, (
                    f"no braking up to {LONGEST:g} s stays within {max_torque:g} N m; the least peak, "
                    f"{tried[best]:.4g} N m, is that of a {best:.4g} s braking (the joints must hold the spinning stack)"
                )
            over, within = T, 2.0 * T
        while within - over > BRACKET * within:
            middle = 0.5 * (over + within)
            if within_limit(middle):
                within = middle
            else:
                over = middle
        for _ in range(8):  # the full grid may find a peak the search's grid stepped over
            peak = self.peak_torque(within, braking_samples(within, samples))
            if peak <= max_torque:
                break
            within *= max(1.0 + BRACKET, peak / max_torque)
        return within, ""


def pointing_margins(constraints, motion: BrakingResult) -> np.ndarray:
    """Margins [deg] of each cone (columns) at each sample's base attitude R0 (rows) of ``motion``."""
    rotations = np.array([att.rotation_matrix(q[3:7]) for q in motion.configurations])
    return margins_deg(constraints, rotations)


def pointing_along(constraints, motion: BrakingResult) -> list[PointingMargin]:
    """Each cone's smallest margin [deg] along a motion of the stack (a braking or a berthing), and the fraction of
    its duration where it is."""
    times = motion.times
    fractions = times / times[-1] if times[-1] > 0.0 else np.zeros_like(times)
    return pointing_summary(constraints, pointing_margins(constraints, motion), fractions)


def brake(
    stack: FreeFloatingRobot,
    q0: np.ndarray,
    v0: np.ndarray,
    max_torque: float | None = None,
    duration: float | None = None,
    measure: str = "augmented",
    orientation_task: bool = False,
    samples: int = DEFAULT_SAMPLES,
    torque_bounds: np.ndarray | None = None,
) -> BrakingResult:
    """Brake the stack from (q0, v0): for ``duration`` [s] if given, else the shortest within ``max_torque`` [N m],
    on ``samples`` times or more (:func:`braking_samples`: at most :data:`KNOT_SPACING` apart).

    With neither, an InputValueError (option ``max_torque``). A limit no duration meets gives a result whose
    ``duration`` is None, ``reason`` says why, and the trajectory is the one tried with the least peak torque (a
    verdict, not an error). ``torque_bounds``: each joint's URDF effort [N m] (inf: none,
    :mod:`~ffsr_pin.model.actuators`); a braking of a given ``duration`` whose peak |τ_i| breaks one keeps its
    duration, and ``reason`` names the joint (a verdict too: ``within_torque_limit`` false).
    """
    planner = BrakingPlanner(stack, q0, v0, measure, orientation_task)
    reason = ""
    if duration is None:
        if max_torque is None:
            raise InputValueError("the braking after the grasp needs a torque limit or a duration", option="max_torque")
        if not np.isfinite(max_torque) or max_torque <= 0.0:
            raise InputValueError(
                f"the torque limit must be a positive number [N m], got {max_torque}", option="max_torque"
            )
        if np.abs(planner.rates0).max() <= AT_REST:
            duration = 0.0
        else:
            duration, reason = planner.shortest(max_torque, samples)
    given = duration is not None and max_torque is None
    result = planner.plan(duration, braking_samples(duration, samples))
    result = replace(result, duration=None if reason else duration, max_torque=max_torque, reason=reason)
    if torque_bounds is None:
        return result
    bounds = np.asarray(torque_bounds, dtype=float)
    over = result.max_abs_torque / bounds
    if given and not reason and np.max(over) > 1.0 + 1e-6:
        j = int(np.argmax(over))
        name = stack.joint_names[j] if j < len(stack.joint_names) else f"joint {j + 1}"
        reason = (
            f"the braking in {duration:g} s needs |τ| of {name} up to {result.max_abs_torque[j]:.4g} N m > "
            f"{bounds[j]:g} N m (its URDF <limit effort>): brake for longer (capture.braking_s), or within a torque "
            "limit (the braking is then the shortest within it)"
        )
    return replace(result, reason=reason, torque_bounds=bounds)


__all__ = [
    "BrakingPlanner",
    "BrakingResult",
    "brake",
    "braking_profile",
    "braking_samples",
    "pointing_along",
    "pointing_margins",
]

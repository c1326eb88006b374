"""Path following by integrating eqs (8)–(9), with dynamic-singularity (DS) detection (paper section III).

Along any path r_E = p(σ) (:class:`~ffsr_pin.paths.Path`), eq (8) gives the joint rates and the base angular
velocity for the end-effector velocity ṙ_E = p′(σ) σ̇, and eq (9) the rate of the Euler parameters. With zero
angular momentum the configuration-space path depends on the geometry only, so the integration runs in the
path fraction σ (ṙ_E per unit σ is p′(σ)); with h_CM ≠ 0 it runs in time t under the path's time law
(eq 31, generalised: ṙ_E = p′(σ(t)) σ̇(t)).

The integration runs span by span between the path's rest fractions (and a 6-D task's orientation waypoints):
p′ may jump there (a polyline's corners), and each span's integration ends exactly on it.

Near a DS the rates grow like 1/det S, so the integration is *regularised*: with the independent variable λ,

    dσ/dλ = r(q) / r(q_start),   d(q, ε, n)/dλ = (r(q) / r(q_start)) · d(q, ε, n)/dσ

where r = det S (or det(S Sᵀ) for a wide S). r·S⁻¹ is the adjugate of S, smooth through the singularity, so
the integrator steps right up to r = 0 and locates the singular point precisely: there dσ/dλ = 0 and the
end-effector cannot advance along the path any further.

The follower's parts, one module each: its tolerances and budget (:mod:`.budgets`), the independent variable and
the end-effector's motion per unit of it (:mod:`.motion`), one span's integration (:mod:`.span`), its checks
(:mod:`.diagnostics`), its results (:mod:`.results`) and why it stops (:mod:`.stop`). Their names are importable
from here as before.

Speed. The right-hand side runs thousands of times per follow on 1×1 to 6×7 matrices, where numpy's per-call
overhead (about 1 µs), not the arithmetic, is the cost. So it makes few numpy calls, each giving the same numbers
bit for bit as the formulation it replaced (checked on the plan's and follow's JSON):

- one Pinocchio pass per state, shared by the rates, the DS event and the measure (``terms``, keyed by q), and
  the momentum terms read off Pinocchio's Jacobian without products by its exact identity blocks
  (:meth:`~ffsr_pin.model.momentum.MomentumModel.terms`);
- r and r·S⁺ computed once per state (:meth:`~ffsr_pin.model.momentum.MomentumTerms.regularised`) for both the
  rates and the DS event; with h_CM = 0 the terms in D⁻¹ R0ᵀ h, exactly zero, are skipped
  (:func:`~ffsr_pin.model.momentum.scaled_rates_in_base`);
- the state's normalisation, R0ᵀ ṙ_E (Eigen's rotation-matrix formula, no matrix built) and the quaternion rate of
  eq (9) on Python floats (:func:`~ffsr_pin.model.attitude.unit_values`, :func:`~ffsr_pin.model.attitude.to_base`,
  :func:`~ffsr_pin.model.attitude.quaternion_rate_values`), as are the small determinants and adjugates
  (:mod:`ffsr_pin.model.linalg`); the span's index by :func:`bisect.bisect_left` on a list.
"""

from __future__ import annotations

import bisect

import numpy as np

from ffsr_pin.errors import (
    FfsrError,
    InputValueError,
    SingularStartError,
)
from ffsr_pin.follow import budgets
from ffsr_pin.follow.budgets import (
    ACCURATE,
    FAST,
    SINGULAR_START_RATIO,
    WIDE_SINGULAR_RATIO,
    evaluation_budget,
    path_spans,
)
from ffsr_pin.follow.diagnostics import FollowDiagnostics
from ffsr_pin.follow.motion import PathMotion
from ffsr_pin.follow.nullspace import NullSpaceClimb, gradient_configurations, log_gradient
from ffsr_pin.follow.results import FollowResult, PointingMargin, State, pointing_summary
from ffsr_pin.follow.span import integrate_span
from ffsr_pin.follow.stop import StopReason
from ffsr_pin.model import attitude as att
from ffsr_pin.model.measures import Measure, get_measure
from ffsr_pin.model.momentum import NO_POSITION, MomentumModel, MomentumTerms, scaled_rates_in_base
from ffsr_pin.model.pointing import PointingConstraint
from ffsr_pin.model.robot import FreeFloatingRobot
from ffsr_pin.paths import Path
from ffsr_pin.paths.orientation import FREE, OrientationProfile, orientation_task


class PathFollower(PathMotion, FollowDiagnostics):
    """Follows a path with a robot, for a measure and margin S0, and angular momentum h_CM.

    The follower keeps no state between calls: each :meth:`follow` builds its own orientation profile from its
    start state and passes it down (see :mod:`ffsr_pin.paths.orientation`).

    Args:
        robot: the free-floating robot.
        path: any :class:`~ffsr_pin.paths.Path` (inertial frame, origin at the CM).
        measure: name of the singularity measure reported against ``margin``.
        margin: S0, on that measure's scale.
        h_cm: angular momentum [N m s] in the inertial frame (3 entries).
        tolerances: ``ACCURATE`` (default) or ``FAST``.
        substeps: points per integrator step at which the measure is sampled for min |measure|.
        diagnostics: compute the momentum drift and path error of each result (a scan, which only classifies,
            skips them: NaN).
        orientation: ``free`` (a 3-D position task), ``hold`` (keep the end-effector's start orientation),
            ``slerp`` (turn it at a constant rate to ``end_rotation`` at B) or ``waypoints`` (turn to
            ``waypoint_rotations[k]`` at the path's k-th waypoint after the start, slerp per segment): a 6-D
            task, 6×N S.
        end_rotation: the end-effector's orientation at B (inertial frame), for ``slerp``.
        waypoint_rotations: one orientation (inertial frame) per waypoint after the start, for ``waypoints``.
        damping: λ > 0 replaces S⁺ by damped least squares Sᵀ(S Sᵀ + λ² I)⁻¹ (reference [7]): the motion
            passes near a DS without stopping, and the end-effector leaves the path; ``path_error_max`` says
            by how much.
        pointing: the base's pointing limits (:mod:`ffsr_pin.model.pointing`): their margins [deg] are sampled
            with the measure, and the motion stops where one falls through 0 (stop reason ``pointing``).
        null_space: the null-space climb of a redundant arm (:mod:`ffsr_pin.follow.nullspace`), added to the
            rates wherever they are computed; ignored for a square arm (None: the minimum-norm rates).
    """

    def __init__(
        self,
        robot: FreeFloatingRobot,
        path: Path,
        measure: str = "generalized_jacobian",
        margin: float = 0.0,
        h_cm: np.ndarray | None = None,
        tolerances: dict | None = None,
        damping: float = 0.0,
        orientation: str = FREE,
        end_rotation: np.ndarray | None = None,
        substeps: int | None = None,
        diagnostics: bool = True,
        waypoint_rotations: list[np.ndarray] | None = None,
        pointing: tuple[PointingConstraint, ...] | list[PointingConstraint] = (),
        null_space: NullSpaceClimb | None = None,
    ) -> None:
        task = orientation_task(orientation, end_rotation, waypoint_rotations, path.waypoint_fractions[1:])
        if not (np.isfinite(damping) and damping >= 0.0):
            raise InputValueError(f"damping must be a non-negative number, got {damping}")
        self.robot = robot
        self.pointing = tuple(pointing)
        self.orientation = orientation
        self.end_rotation = None if end_rotation is None else np.asarray(end_rotation, dtype=float)
        self.orientation_task = task
        """The 6-D task's registered orientation profile and what it was configured with (None: a position task)."""
        self.damping = float(damping)
        self.mm = MomentumModel(robot, orientation_task=task is not None)
        if self.mm.orientation_task and robot.dof < self.mm.task_rows:  # S would have rank < its rows everywhere
            rows, what = self.mm.task_rows, "x, y and the angle" if robot.planar else "position and orientation"
            raise InputValueError(
                f"path.orientation {orientation} is a {rows}-D task ({what} of the end-effector), but the arm has "
                f"{robot.dof} joints: it needs at least {rows}; use path.orientation: free (the position only), "
                f"or an arm with {rows} joints or more"
            )
        self.climb = null_space if robot.dof > self.mm.task_rows else None
        self.path = path
        self.measure_name = measure
        self.margin = float(margin)
        self.h_cm = np.zeros(3) if h_cm is None else np.asarray(h_cm, dtype=float)
        self.tolerances = dict(tolerances or ACCURATE)
        self.timed = bool(np.any(self.h_cm != 0.0))
        self._h_values = self.h_cm.tolist()
        if path.dimension != robot.task_dimension:
            raise InputValueError(
                f"path points have {path.dimension} coordinates but the robot is "
                f"{'planar (give 2)' if robot.planar else 'spatial (give 3)'}"
            )
        self.substeps = substeps or (8 if self.tolerances.get("rtol", 1e-7) < 1e-9 else 3)
        self.diagnostics = diagnostics
        self._cache_key: bytes | None = None
        self._cache_terms: MomentumTerms | None = None
        try:  # fail early on a measure that does not apply to this robot
            self.measure_object.applies_to(self.mm)
        except FfsrError as error:
            raise FfsrError(f"singularity.measure {measure!r}: {error}") from None

    # -- kinematics helpers ---------------------------------------------------------------------------------
    def terms(self, joint_angles: np.ndarray, positions: bool = True) -> MomentumTerms:
        """The momentum model's terms at q, kept for the next call at q (:meth:`ee_inertial`'s, the measure's, a
        caller's); ``positions``: with the end-effector's pose too."""
        key = joint_angles.tobytes()
        terms = self._cache_terms
        if terms is None or key != self._cache_key or (positions and terms.ee is NO_POSITION):
            terms = self._cache_terms = self.mm.terms(joint_angles, positions)
            self._cache_key = key
        return terms

    def ee_inertial(self, joint_angles: np.ndarray, quaternion: np.ndarray) -> np.ndarray:
        """End-effector position [m] relative to the CM in the inertial frame: R0 p(q)."""
        return att.rotation_matrix(att.normalised(quaternion)) @ self.terms(joint_angles).ee

    @property
    def measure_object(self) -> Measure:
        """The registered measure named ``measure_name`` (its value, its DS event)."""
        return get_measure(self.measure_name)

    def measure(self, joint_angles: np.ndarray) -> float:
        return self.measure_object.value(self.mm, joint_angles, self.terms(joint_angles, positions=False))

    def ee_rotation_inertial(self, joint_angles: np.ndarray, quaternion: np.ndarray) -> np.ndarray:
        """The end-effector's orientation in the inertial frame: R0 R_E⁰(q)."""
        return att.rotation_matrix(att.normalised(quaternion)) @ self.terms(joint_angles).ee_rotation

    def scaled_rates(
        self,
        p: float,
        joint_angles: np.ndarray,
        quaternion: np.ndarray,
        span: tuple[float, float] = (0.0, 1.0),
        orientation: OrientationProfile | None = None,
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """(r, r·q̇, r·⁰ω0): eq (8) multiplied by the regulariser r, so smooth through a DS (see :meth:`ee_motion`)."""
        terms = self.terms(joint_angles, positions=False)
        r, r_qdot, kept = self._kept_rates(p, terms, att.unit_values(quaternion), span, orientation)
        r_omega = np.zeros(3)
        r_omega[self.mm.w_cols] = kept
        if self.climb is not None:
            r_qdot, r_omega = self._add_climb(joint_angles, terms, r, r_qdot, r_omega)
        return r, r_qdot, r_omega

    def _kept_rates(
        self,
        p: float,
        terms: MomentumTerms,
        unit: list[float],
        span: tuple[float, float],
        orientation: OrientationProfile | None,
    ) -> tuple[float, np.ndarray, np.ndarray]:
        """(r, r·q̇, r·⁰ω0 on the kept columns) without the climb, for unit Euler parameters ``unit`` (4 floats)."""
        b_v = self.task_velocity_in_base(p, unit, span, orientation)
        b_h = np.array(att.to_base(unit, self._h_values))[self.mm.h_rows] if self.timed else None
        return scaled_rates_in_base(terms, b_v, b_h, self.damping)

    def _add_climb(
        self, joint_angles: np.ndarray, terms: MomentumTerms, r: float, r_qdot: np.ndarray, r_omega: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The rates with the null-space climb added (:mod:`ffsr_pin.follow.nullspace`): r·q̇ + r·q̇_N and the base
        rate that keeps the momentum, r·ω0 − D⁻¹ Dq (r·q̇_N)."""
        value = self.measure_object.value
        moved = gradient_configurations(np.asarray(joint_angles, dtype=float)[None])[1:]
        measures = [self.measure(joint_angles)] + [value(self.mm, q, self.mm.terms(q)) for q in moved]
        gradient = log_gradient(np.array(measures), 1)
        term = self.climb.scaled_rates(terms.generalized_jacobian[None], np.array([r]), r_qdot[None], gradient)[0]
        r_omega = r_omega.copy()
        r_omega[self.mm.w_cols] -= terms.D_inverse @ (terms.Dq @ term)
        return r_qdot + term, r_omega

    def rates(
        self,
        p: float,
        joint_angles: np.ndarray,
        quaternion: np.ndarray,
        span: tuple[float, float] = (0.0, 1.0),
        orientation: OrientationProfile | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(q̇, ⁰ω0) of eq (8) per unit of the independent variable p."""
        r, r_qdot, r_omega = self.scaled_rates(p, joint_angles, quaternion, span, orientation)
        return r_qdot / r, r_omega / r

    def orientation_profile(
        self, joint_angles: np.ndarray, quaternion: np.ndarray, start_fraction: float, to: str = "end"
    ) -> OrientationProfile | None:
        """The 6-D task's orientation profile anchored at this start state (None for a position task)."""
        if self.orientation_task is None:
            return None
        return self.orientation_task.profile(self.ee_rotation_inertial(joint_angles, quaternion), start_fraction, to)

    # -- the integration ------------------------------------------------------------------------------------
    def follow(
        self,
        joint_angles: np.ndarray,
        quaternion: np.ndarray,
        start_fraction: float = 0.0,
        to: str = "end",
        stop_at_margin: bool = False,
        max_steps_hint: float = 1e7,
        stop_at_pointing: bool = True,
    ) -> FollowResult:
        """Integrate eqs (8)–(9) from a state at ``start_fraction`` to the path's ``to`` end ('end' or 'start').

        With ``stop_at_margin`` it stops as soon as |measure| falls to |margin| (enough to classify a start).
        With ``stop_at_pointing`` (default) it stops where a pointing margin falls through 0, located by an
        event; without, it goes on, and ``pointing`` says by how much the motion breaks each cone.
        """
        joint_angles = np.asarray(joint_angles, dtype=float)
        quaternion = att.check_quaternion(quaternion, "initial quaternion")
        if not np.all(np.isfinite(joint_angles)) or joint_angles.size != self.robot.dof:
            raise InputValueError(f"joint angles {joint_angles.tolist()} must be {self.robot.dof} finite numbers")
        if to not in ("end", "start"):
            raise InputValueError(f"the target end must be 'end' or 'start', got {to!r}", option="to")
        direction = 1.0 if to == "end" else -1.0
        if not -1e-9 <= start_fraction <= 1.0 + 1e-9:
            raise InputValueError(f"start fraction {start_fraction} must lie in [0, 1]")
        start_fraction = float(np.clip(start_fraction, 0.0, 1.0))
        orientation = self.orientation_profile(joint_angles, quaternion, start_fraction, to)
        spans = self.spans(start_fraction, to, orientation)
        p0 = self.parameter(start_fraction)

        r0, _, _ = self.scaled_rates(p0, joint_angles, quaternion, spans[0], orientation)
        S = self.terms(joint_angles, positions=False).generalized_jacobian
        hadamard = float(np.prod(np.linalg.norm(S, axis=0)))
        if S.shape[0] != S.shape[1]:
            hadamard = hadamard**2
        if abs(r0) <= SINGULAR_START_RATIO * max(hadamard, 1e-300):
            raise SingularStartError(
                f"the start q = {np.round(joint_angles, 4).tolist()} is already at a dynamic singularity "
                f"(det = {r0:.3g}); choose another start attitude or branch"
            )
        n = self.robot.dof
        scale = direction / r0
        start_measure = self.measure(joint_angles)
        budget = evaluation_budget(self.path)
        knots = np.union1d(self.path.rest_fractions, self.path.waypoint_fractions)
        knot_parameters = np.asarray(self.path.time_law.time(knots), dtype=float) if self.timed else knots
        knot_list = knot_parameters.tolist()
        evaluations = [0, 0, int(np.searchsorted(knot_parameters, p0))]  # all; when a span end was crossed; its index
        span = spans[0]
        full_omega = self.mm.w_cols == slice(0, 3)  # spatial: ω0 has 3 entries; planar: ω_z only

        def rhs(_lam: float, y: np.ndarray) -> np.ndarray:
            evaluations[0] += 1
            values = y.tolist()
            index = bisect.bisect_left(knot_list, values[0])  # np.searchsorted's index, on a list
            if index != evaluations[2]:
                evaluations[1], evaluations[2] = evaluations[0], index
            if evaluations[0] > budget:
                raise budgets.out_of_budget(self.path, float(self.fraction(values[0])), evaluations[0] - evaluations[1])
            quaternion = values[1 + n :]
            if self.climb is None:
                r, r_qdot, kept = self._kept_rates(
                    values[0], self.terms(y[1 : 1 + n], False), att.unit_values(quaternion), span, orientation
                )
                omega = kept.tolist() if full_omega else [0.0, 0.0] + kept.tolist()
            else:
                r, r_qdot, r_omega = self.scaled_rates(values[0], y[1 : 1 + n], y[1 + n :], span, orientation)
                omega = r_omega.tolist()
            out = [r] + r_qdot.tolist() + att.quaternion_rate_values(quaternion, omega)
            return np.array([scale * v for v in out])

        p_target = [0.0]

        def reached(_lam: float, y: np.ndarray) -> float:
            return y[0] - p_target[0]

        reached.terminal, reached.direction = True, direction  # type: ignore[attr-defined]  # solve_ivp reads these

        measure_object = self.measure_object

        default_event = type(measure_object).singular_event is Measure.singular_event  # r: the rates' own

        def singular(_lam: float, y: np.ndarray) -> float:  # the measure's DS event (r of eq 8, see measures/base.py)
            terms = self.terms(y[1 : 1 + n])
            r = (
                terms.regularised(self.damping)[0]
                if default_event
                else measure_object.singular_event(terms, self.damping)
            )
            return r / r0 if S.shape[0] == S.shape[1] or self.damping > 0.0 else r / r0 - WIDE_SINGULAR_RATIO

        singular.terminal, singular.direction = True, -1  # type: ignore[attr-defined]  # solve_ivp reads these

        events = [reached, singular]
        labels: list[StopReason | int] = [StopReason.REACHED, StopReason.SINGULARITY]
        if stop_at_margin and self.margin != 0.0:
            start_sign = 1.0 if start_measure >= 0 else -1.0

            def margin_met(_lam: float, y: np.ndarray) -> float:
                # Smooth (no |·|): a step that carries the measure across zero still shows the crossing.
                return start_sign * self.measure(y[1 : 1 + n]) - abs(self.margin)

            margin_met.terminal, margin_met.direction = True, -1  # type: ignore[attr-defined]  # solve_ivp reads these
            margin_met.between_steps = True  # type: ignore[attr-defined]  # a dip inside one step stops too (.interior)
            events.append(margin_met)
            labels.append(StopReason.MARGIN)
        if stop_at_pointing:
            for c in range(len(self.pointing)):
                events.append(self._pointing_event(c, n))
                labels.append(c)  # a pointing constraint's index

        y0 = np.concatenate([[p0], joint_angles, quaternion])
        pieces: list[np.ndarray] = []
        outside = np.flatnonzero(self.pointing_margins(quaternion) < 0.0) if stop_at_pointing else []
        if stop_at_margin and self.margin != 0.0 and abs(start_measure) <= abs(self.margin):
            pieces, status_event = [y0[:, None]], StopReason.MARGIN  # already inside the margin: the outcome is known
        elif len(outside):
            pieces, status_event = [y0[:, None]], int(outside[0])  # the start already breaks a pointing limit
        else:
            for span in spans:  # ``rhs`` reads the current span
                p_target[0] = self.parameter(span[1])
                piece, index = integrate_span(
                    rhs, events, y0, p_target[0], max_steps_hint, self.tolerances, self.substeps
                )
                status_event = None if index is None else labels[index]
                if status_event == StopReason.REACHED:
                    piece[0, -1] = p_target[0]  # exactly on the rest fraction (the event is found to ~1e-16)
                pieces.append(piece if not pieces else piece[:, 1:])
                if status_event != StopReason.REACHED:
                    break
                y0 = piece[:, -1].copy()
        sol_y = np.concatenate(pieces, axis=1)
        return self._result(sol_y, status_event, start_measure, orientation)

    def _pointing_event(self, c: int, n: int):
        """The event of pointing constraint ``c``: its margin [deg] at the state y, terminal as it falls through 0."""
        constraint = self.pointing[c]

        def pointing_left(_lam: float, y: np.ndarray) -> float:
            quaternion = y[1 + n :]
            return float(constraint.margin_deg(att.rotation_matrix(quaternion / np.sqrt(quaternion @ quaternion))))

        pointing_left.terminal, pointing_left.direction = True, -1  # type: ignore[attr-defined]  # solve_ivp reads these
        return pointing_left

    def _result(
        self,
        ys: np.ndarray,
        status_event: StopReason | int | None,
        start_measure: float,
        orientation: OrientationProfile | None,
    ) -> FollowResult:
        """The result of the samples ``ys``; ``status_event``: ``reached``, ``singularity``, ``margin``, the index of
        the pointing constraint that stopped the motion, or None (stalled)."""
        n = self.robot.dof
        p, qs, quats = ys[0], ys[1 : 1 + n].T, ys[1 + n :].T
        law = self.path.time_law
        if self.timed:
            times = p.copy()
            fractions = law.fraction(p)
        else:
            fractions = np.clip(p, 0.0, 1.0)
            times = law.time(fractions)
        measures = np.array([self.measure(q) for q in qs])
        reached = status_event == StopReason.REACHED
        sign_changed = bool(np.any(np.sign(measures) != np.sign(start_measure)))
        singular_hit = status_event == StopReason.SINGULARITY
        min_abs = float(np.min(np.abs(measures)))
        if singular_hit and self.mm.task_rows == self.robot.dof and self.damping == 0.0:
            min_abs = 0.0  # a square S: the measure crossed zero exactly there
        limit_violation = self.joint_limit_violation(qs)
        norms = np.linalg.norm(quats, axis=1)
        pointing_margins = self.pointing_margins(quats)
        if isinstance(status_event, int):  # the event's own root: 0 up to the integrator's round-off
            pointing_margins[-1, status_event] = min(pointing_margins[-1, status_event], 0.0)
        pointing_ok = bool(np.all(pointing_margins >= 0.0))
        admissible = bool(
            reached and not sign_changed and min_abs >= abs(self.margin) and limit_violation == 0.0 and pointing_ok
        )
        if self.diagnostics:
            ee = np.array([self.ee_inertial(q, e) for q, e in zip(qs, quats)])
            d = self.path.dimension
            path_error = np.linalg.norm(ee[:, :d] - self.path.position(fractions), axis=1)
        else:
            path_error = np.array([np.nan])
        start = self.state(qs[0], quats[0], fractions[0])
        end = self.state(qs[-1], quats[-1], fractions[-1])
        reason = StopReason.POINTING if isinstance(status_event, int) else (status_event or StopReason.STALLED)
        result = FollowResult(
            measure=self.measure_name,
            margin=self.margin,
            reached=reached,
            admissible=admissible,
            min_abs_measure=min_abs,
            singular_point=end.ee.copy() if singular_hit else None,
            stop_fraction=float(fractions[-1]),
            stop_reason=reason,
            start=start,
            end=end,
            fractions=fractions,
            times=times,
            joint_angles=qs,
            quaternions=quats / norms[:, None],
            measures=measures,
            quaternion_norm_drift=float(np.max(np.abs(norms - 1.0))),
            path_error_max=float(np.max(path_error)),
            sign_changed=sign_changed,
            joint_limit_violation=limit_violation,
            orientation=orientation,
            pointing=pointing_summary(self.pointing, pointing_margins, fractions),
            pointing_margins=pointing_margins,
        )
        if isinstance(status_event, int):
            constraint = self.pointing[status_event]
            result.pointing_stop = {
                "name": constraint.name,
                "kind": constraint.kind,
                "fraction": float(fractions[-1]),
                "ee": end.to_json()["ee"],
                "angle_deg": float(constraint.angle_deg(att.rotation_matrix(end.quaternion))),
                "limit_deg": float(constraint.limit_deg),
            }
        result.momentum_drift = self.momentum_drift(result) if self.diagnostics else float("nan")
        if self.orientation_task is not None:
            result.extras["orientation_error_max"] = float(
                np.max(self.orientation_errors(orientation, fractions, qs, quats / norms[:, None]))
            )
        return result


__all__ = [
    "ACCURATE",
    "FAST",
    "SINGULAR_START_RATIO",
    "WIDE_SINGULAR_RATIO",
    "evaluation_budget",
    "path_spans",
    "FollowResult",
    "PointingMargin",
    "State",
    "pointing_summary",
    "PathFollower",
]

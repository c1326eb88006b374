"""The least-squares search for the free coefficients of an arm-only manoeuvre (Tortopidis & Papadopoulos 2007, ref. [5]).

The coefficients c of the joint family (:mod:`~ffsr_pin.manoeuvre.trajectory`) are found by least squares (from
each start the constrained approach, then ``scipy.optimize.least_squares``, Levenberg–Marquardt, on the penalised
residual where the economy cannot take over) so that the final attitude meets the target: the residual is
the rotation vector of R_targetᵀ R_end (3 entries; for a planar system its z entry, the error in θ0), plus a penalty
on the joint angles within :data:`LIMIT_BUFFER` of (or beyond) their limits, a penalty on each pointing cone's
shortfall below :data:`POINTING_BUFFER_DEG` (its margin, :mod:`ffsr_pin.model.pointing`, at each step time) and a
small regulariser on c.

- During the search eq (9) is integrated for many coefficient vectors at once by the fixed-step RK4 of
  :mod:`~ffsr_pin.manoeuvre.batched_attitude` (one pass of Pinocchio's centroidal map), and the Jacobian passed to
  least_squares as ``jac`` is exact: the variational equation of eq (9) along that integration
  (:mod:`~ffsr_pin.manoeuvre.sensitivity`, Bock's internal numerical differentiation), one integration of the
  candidate with its sensitivities where forward differences took N·K + 1.
- Warm starts from a small table, for K = 2, 4, 6 coefficients per joint in turn: c = 0, the previous duration's
  answer (``warm``), the best of the previous K padded with zeros, and the best few of a batch of seeded random
  vectors, all ranked by their residual (multi-start with a cheap screening, :mod:`~ffsr_pin.manoeuvre.screening`;
  large loops turn the base most, the ranking sees which of them keep the limits).
  Each start is tried towards its nearer target first (planar: θ_target + 2πk), the other way round after all.
- A run from a start is the constrained approach of :mod:`~ffsr_pin.manoeuvre.approach` (SLSQP, the limits as
  constraints, where Levenberg–Marquardt crawled along the penalties' hinges); it ends within :data:`HANDOVER`
  times the coarse tolerance inside every limit; among the first
  :data:`CANDIDATES` that do, the one of least effort (the ``objective``) is kept and handed to the economy
  (:mod:`~ffsr_pin.manoeuvre.economy`: SLSQP with the attitude error as an equality, which converges on the target
  and lowers the effort), or, when the economy cannot hold it, run on to :data:`SEARCH_GOAL` and refined without the
  regulariser. It is then polished by Gauss–Newton steps whose error comes from the accurate integrator
  (:mod:`~ffsr_pin.manoeuvre.polish`), holding the active cone margins and joint limits to first order.
- A search that has not succeeded within :data:`SEARCH_BUDGET_S` stops and reports its best with the limit that
  binds.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.follow.engine.rates import BatchModel, rotation_matrices
from ffsr_pin.manoeuvre import polish as polishing
from ffsr_pin.manoeuvre.approach import approach
from ffsr_pin.manoeuvre.attitude import (
    AttitudeTooCostly,
    attitude_error,
    integrate_attitude,
    joint_limit_excess,
    pointing_margins_along,
    pointing_shortfall,
)
from ffsr_pin.manoeuvre.batched_attitude import AttitudeBatch, BatchedAttitude
from ffsr_pin.manoeuvre.candidates import COEFFICIENT_BOUND, LIMIT_BUFFER, POINTING_BUFFER_DEG, Candidates, padded
from ffsr_pin.manoeuvre.economy import DEFAULT_OBJECTIVE, economise, effort_of
from ffsr_pin.manoeuvre.screening import ranked
from ffsr_pin.manoeuvre.sensitivity import Gradients, VariationalAttitude, gradients_of
from ffsr_pin.manoeuvre.trajectory import EndState, JointTrajectory
from ffsr_pin.model import attitude as att
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.model.robot import beyond_joint_limits

BASIS_COUNTS = (2, 4, 6)
"""Shape coefficients per joint tried in turn (N·K unknowns)."""
CANDIDATES = 1
"""Runs that reach the target, per basis size, among which the one of least effort is kept (then economised). One:
with the constrained approach the runs after the first that reached never reached it on Examples 1, 2 and the UR5,
and cost 15-20 % of the search; the economy does the choosing."""
HANDOVER = 5.0
"""A least-squares run hands over to the economy at this multiple of the coarse tolerance (its SLSQP, with the
attitude error as an equality and exact Jacobians, converges on the target faster than the penalised runs)."""
ALTERNATIVE_ITERATIONS = 10
"""SLSQP iterations of a run after one has reached the target: an alternative that does not reach it quickly is not
worth the full :data:`~ffsr_pin.manoeuvre.approach.APPROACH_ITERATIONS`."""
REGULARISER = 1e-3
"""Weight of ‖c‖ [rad] in the residual, against the attitude error [rad]."""
LIMIT_WEIGHT = 10.0
"""Weight of the joint-limit excursion [rad] in the residual."""
POINTING_WEIGHT = 10.0
"""Weight of a pointing cone's shortfall [rad] (the negative part of its smallest margin) in the residual."""
MAX_EVALUATIONS = 20
"""Residual evaluations per least-squares run, per unknown + 1 (Levenberg–Marquardt's count)."""
SEARCH_GOAL = 0.5
"""A least-squares run stops at this fraction of the tolerance inside every limit (the fixed-step integrator's
error is far below it); the polish then drives the error down at the accurate tolerances."""
COARSE_TOLERANCE_DEG = 0.01
"""[deg] The least-squares runs aim at no tighter tolerance than this (:attr:`Search.coarse_tolerance`)."""
STALL_TOLERANCE = 1e-6
"""least_squares' ftol and xtol: a run whose relative progress falls below this has stalled in a local minimum
(a run that succeeds ends earlier, at its goal) and gives way to the next start."""
SEARCH_BUDGET_S = 240.0
"""Wall-clock budget [s] of one search: past it, the best manoeuvre found is checked and reported as not found."""
REFINE_GOAL = 1e-7
"""Attitude error [rad] the regulariser-free run aims at on the fixed-step integrator (its error is ~1e-9 rad)."""
REFINE_EVALUATIONS = 10
"""Residual evaluations of that run, per unknown + 1: the polish finishes what it leaves."""
KEPT_MOTIONS = 4
"""Accurate integrations the search keeps (:meth:`Search.motion`)."""
WILD_COEFFICIENT = 4.0 * COEFFICIENT_BOUND
"""[rad] A candidate with a larger coefficient fails without being integrated (the penalty keeps the search's
answers near :data:`COEFFICIENT_BOUND`)."""


class _Converged(Exception):
    """Raised inside a residual evaluation to end a least-squares run that is good enough."""

    def __init__(self, coefficients: np.ndarray) -> None:
        super().__init__()
        self.coefficients = coefficients


class _OutOfTime(Exception):
    """Raised inside an evaluation once the search has used its budget (:data:`SEARCH_BUDGET_S`)."""


@dataclass
class Search:
    follower: PathFollower
    q_from: np.ndarray
    end: EndState
    """The state the manoeuvre ends in (:meth:`anchor` moves it)."""
    quaternion: np.ndarray
    target: np.ndarray
    h_cm: np.ndarray
    tolerance: float  # [rad]
    progress: Callable[[str], None] | None
    evaluations: int = 0
    started: float = field(default_factory=time.monotonic)
    wrap: float | None = None
    """Planar: the unwrapped target angle θ_target + 2πk [rad] of the current least-squares run (None: spatial)."""
    out_of_time: bool = False
    """The search stopped at :data:`SEARCH_BUDGET_S`."""
    objective: str = DEFAULT_OBJECTIVE
    """What the manoeuvre is chosen by among those that reach the target (:mod:`~ffsr_pin.manoeuvre.economy`)."""
    _batches: dict = field(default_factory=dict)
    _batch_model: BatchModel | None = None
    _variational: VariationalAttitude | None = None
    _motions: dict = field(default_factory=dict)

    @property
    def planar(self) -> bool:
        return self.follower.robot.planar

    def joints(self, c: np.ndarray, duration: float) -> JointTrajectory:
        return JointTrajectory.make(self.q_from, self.end, c, duration)

    def anchor(self, end: EndState) -> None:
        """End the manoeuvres in ``end`` from now on (the batched integrators of the old end state are dropped)."""
        self.end = end
        self._batches.clear()

    @property
    def pointed(self) -> bool:
        return bool(self.follower.pointing)

    def motion(self, joints: JointTrajectory, tolerances: dict | None = None):
        """One accurate integration of eq (9) along ``joints``, dense (the cones are sampled on it, and the reported
        trajectory); the last :data:`KEPT_MOTIONS` at the default tolerances are kept (the polish, the anchoring and
        the sampling ask again for the manoeuvre just checked)."""
        key = (joints.coefficients.tobytes(), joints.duration, joints.end.as_vector(1.0).tobytes())
        if tolerances is None and key in self._motions:
            return self._motions[key]
        self.evaluations += 1
        solution = integrate_attitude(
            self.follower, joints, self.quaternion, self.h_cm, dense=True, tolerances=tolerances
        )
        if tolerances is None:
            self._motions[key] = solution
            while len(self._motions) > KEPT_MOTIONS:
                self._motions.pop(next(iter(self._motions)))
        return solution

    def shortfall(self, joints: JointTrajectory, solution, buffer_deg: float) -> np.ndarray:
        """Per pointing cone, its shortfall [rad] below ``buffer_deg`` along the motion (empty without cones)."""
        if not self.pointed:
            return np.zeros(0)
        return pointing_shortfall(pointing_margins_along(self.follower, solution, joints.duration), buffer_deg)

    def end_attitude(self, joints: JointTrajectory, tolerances: dict | None = None) -> np.ndarray:
        return att.normalised(self.motion(joints, tolerances).y[:, -1])

    # -- the batched evaluations of the search (batched_attitude.py) ------------------------------------------
    def batch(self, count: int, duration: float) -> BatchedAttitude:
        """The fixed-step eq-(9) integrator of the K = ``count`` family at T = ``duration`` (one per family)."""
        key = (count, duration)
        if key not in self._batches:
            self._batches.clear()
            self._batches[key] = BatchedAttitude(
                self.follower.robot,
                self.q_from,
                self.end,
                count,
                duration,
                self.quaternion,
                self.h_cm,
                batch_model=self._batch_model,
            )
            self._batch_model = self._batches[key].bm
        return self._batches[key]

    def evaluate(self, C: np.ndarray, duration: float) -> Candidates:
        """Eq (9) by the fixed-step integrator for each row of C (P × N·K), and what the residual needs."""
        C = np.atleast_2d(C)
        self.evaluations += C.shape[0]
        return self.candidates(self.batch(C.shape[1] // self.q_from.size, duration).solve(C))

    def candidates(self, result: AttitudeBatch) -> Candidates:
        """What the residual needs of integrated candidates: attitude errors, joint-limit gaps, cone margins."""
        if self.planar:
            theta = np.unwrap(2.0 * np.arctan2(result.quaternions[..., 2], result.quaternions[..., 3]), axis=1)[:, -1]
            errors = (
                (theta - self.wrap)[:, None]
                if self.wrap is not None
                else np.array([attitude_error(self.target, e, True) for e in result.end])
            )
        else:
            theta = None
            errors = np.array([attitude_error(self.target, e, False) for e in result.end])
        gap = np.max(beyond_joint_limits(self.follower.robot.model, result.joint_angles), axis=1)
        if self.pointed:
            P, G = result.quaternions.shape[:2]
            margins = margins_deg(self.follower.pointing, rotation_matrices(result.quaternions.reshape(-1, 4))).reshape(
                P, G, -1
            )
        else:
            margins = np.zeros(result.quaternions.shape[:2] + (0,))
        return Candidates(errors, gap, margins, theta)

    def gradients(self, c: np.ndarray, duration: float) -> tuple[Candidates, Gradients]:
        """The candidate c (its :class:`Candidates` row) and the exact gradients of what the residual is made of,
        from one integration of eq (9) with its variational equation (:mod:`~ffsr_pin.manoeuvre.sensitivity`)."""
        self.evaluations += 1
        count = c.size // self.q_from.size
        batch = self.batch(count, duration)
        if self._variational is None or self._variational.batch is not batch:
            self._variational = VariationalAttitude(batch)
        found = self._variational.solve(c)
        candidate = self.candidates(AttitudeBatch(batch.times, found.quaternions[None], found.joint_angles[None]))
        return candidate, gradients_of(found, self.follower, att.rotation_matrix(self.target))

    def residual_rows(self, C: np.ndarray, duration: float, regulariser: float) -> tuple[np.ndarray, Candidates]:
        """The residual (P × m) of each row of C: attitude error [rad], weighted joint-limit excursions beyond
        :data:`LIMIT_BUFFER` inside the limits, the pointing penalty, regularised c. The pointing penalty is each cone's shortfall [rad] below
        :data:`POINTING_BUFFER_DEG` at every step time, over √steps, so that its sum of squares is the mean squared
        shortfall: unlike the worst sample alone, it changes smoothly as a violation spreads or shrinks, which
        Levenberg–Marquardt needs. Coefficients beyond :data:`COEFFICIENT_BOUND` are penalised like a joint-limit
        excursion (a smooth hinge, so that the finite differences stay meaningful at the bound)."""
        C = np.atleast_2d(C)
        found = self.evaluate(C, duration)
        return self.rows(C, found, regulariser), found

    def rows(self, C: np.ndarray, found: Candidates, regulariser: float) -> np.ndarray:
        """:meth:`residual_rows` of candidates already integrated."""
        hinge = np.radians(np.maximum(0.0, POINTING_BUFFER_DEG - found.margins))  # (P, G, cones)
        short = np.swapaxes(hinge, 1, 2).reshape(C.shape[0], -1) / np.sqrt(max(hinge.shape[1], 1))
        beyond = LIMIT_WEIGHT * np.maximum(0.0, np.abs(C) - COEFFICIENT_BOUND)
        parts = [
            found.errors,
            LIMIT_WEIGHT * np.maximum(0.0, found.gap + LIMIT_BUFFER),
            POINTING_WEIGHT * short,
            beyond,
        ]
        if regulariser:
            parts.append(regulariser * C)
        return np.concatenate(parts, axis=1)

    def residual_jacobian(self, c: np.ndarray, duration: float, regulariser: float) -> tuple[np.ndarray, np.ndarray]:
        """The residual of :meth:`residual_rows` at c and its exact Jacobian (m × N·K), row block by row block."""
        found, grad = self.gradients(c, duration)
        size = c.size
        active = (POINTING_BUFFER_DEG - found.margins[0] > 0.0)[..., None]  # (G, cones, 1)
        short = -np.radians(grad.margins) * active  # the hinge's derivative [rad per rad]
        short = np.swapaxes(short, 0, 1).reshape(-1, size) / np.sqrt(max(found.margins.shape[1], 1))
        parts = [
            grad.error,
            LIMIT_WEIGHT * grad.gap * (found.gap[0] + LIMIT_BUFFER > 0.0)[:, None],
            POINTING_WEIGHT * short,
            LIMIT_WEIGHT * np.diag(np.sign(c) * (np.abs(c) > COEFFICIENT_BOUND)),
        ]
        if regulariser:
            parts.append(regulariser * np.eye(size))
        return self.rows(c[None], found, regulariser)[0], np.concatenate(parts, axis=0)

    def fit(
        self, c0: np.ndarray, duration: float, regulariser: float, good_enough: float, evaluations: int
    ) -> np.ndarray:
        """Levenberg–Marquardt from c0 with the exact Jacobian (:meth:`residual_jacobian`); ends early (:class:`_Converged`) at an attitude error below ``good_enough`` [rad] with every limit met."""

        def residual(c: np.ndarray) -> np.ndarray:
            self.check_budget()
            rows, found = self.residual_rows(c, duration, regulariser)
            if found.met(0, good_enough):
                raise _Converged(c.copy())
            return rows[0]

        def jacobian(c: np.ndarray) -> np.ndarray:
            self.check_budget()
            return self.residual_jacobian(c, duration, regulariser)[1]

        try:
            return least_squares(
                residual,
                c0,
                jac=jacobian,
                method="lm",
                x_scale=1.0,
                xtol=STALL_TOLERANCE,
                ftol=STALL_TOLERANCE,
                gtol=1e-12,
                max_nfev=evaluations,
            ).x
        except _Converged as done:
            return done.coefficients

    @property
    def budget_s(self) -> float:
        """The wall-clock budget [s] of the search (:data:`SEARCH_BUDGET_S`)."""
        return SEARCH_BUDGET_S

    def check_budget(self) -> None:
        """:class:`_OutOfTime` once the search has run :data:`SEARCH_BUDGET_S`."""
        if time.monotonic() - self.started > self.budget_s:
            raise _OutOfTime()

    def ranked(
        self, starts: list[np.ndarray], count: int, duration: float, rng: np.random.Generator
    ) -> list[np.ndarray]:
        """:func:`~ffsr_pin.manoeuvre.screening.ranked`: ``starts`` and the best screened random starts, best first."""
        return ranked(self, starts, count, duration, rng, REGULARISER)

    def wraps(self, c0: np.ndarray, duration: float) -> list[float]:
        """Planar: the two targets θ_target + 2πk nearest to where c0 ends (the turn the other way round is the
        second); the rotation-vector residual would jump at ±π. Spatial: [None]."""
        if not self.planar:
            return [None]
        end = float(self.evaluate(c0, duration).theta[0])
        theta_t = 2.0 * np.arctan2(self.target[2], self.target[3])
        k = (end - theta_t) / (2.0 * np.pi)
        nearest = np.round(k)
        other = nearest + (1.0 if k > nearest else -1.0)
        return [theta_t + 2.0 * np.pi * nearest, theta_t + 2.0 * np.pi * other]

    def error(self, c: np.ndarray, duration: float) -> tuple[float, float]:
        """(attitude error [rad] at the accurate tolerances, excursion [rad]: the largest of the joint-limit
        excursions and of the pointing cones' shortfalls below 0) of coefficients c."""
        if float(np.max(np.abs(c))) > WILD_COEFFICIENT:
            return np.inf, np.inf  # not worth an accurate integration, which would take up to ATTITUDE_EVALUATIONS
        joints = self.joints(c, duration)
        try:
            solution = self.motion(joints)
        except AttitudeTooCostly:  # a wild candidate (huge coefficients): failed, and the search goes on
            return np.inf, np.inf
        excess = np.concatenate([joint_limit_excess(self.follower, joints), self.shortfall(joints, solution, 0.0)])
        return float(np.linalg.norm(attitude_error(self.target, solution.y[:, -1], self.planar))), float(np.max(excess))

    @property
    def coarse_tolerance(self) -> float:
        """[rad] The attitude error at which a least-squares run hands over to the refinement and the polish: the
        tolerance, but not below :data:`COARSE_TOLERANCE_DEG`. The regulariser keeps a run's optimum a little off
        the target (about 1e-5 rad), so a run asked for a tighter tolerance would never end early and would stall;
        the polish, without the regulariser and at the accurate tolerances, gets below 1e-8 rad."""
        return max(self.tolerance, float(np.radians(COARSE_TOLERANCE_DEG)))

    def say(self, message: str) -> None:
        if self.progress is not None:
            self.progress(f"[{time.monotonic() - self.started:6.1f} s] {message}")

    def solve(
        self, duration: float, warm: np.ndarray | None = None, polish: bool = True
    ) -> tuple[np.ndarray, float, float]:
        """Coefficients (N×K) that meet the tolerance inside the joint limits (polished unless ``polish`` is
        False), or the best found, with its (attitude error, limit excursion). At :data:`SEARCH_BUDGET_S` the
        search stops with the best so far (``out_of_time`` is then set)."""
        n = self.q_from.size
        rng = np.random.default_rng(20070201)
        best: tuple[float, np.ndarray, float, float] | None = None
        for count in BASIS_COUNTS:
            starts = []
            if warm is not None and warm.shape[1] <= count:
                starts.append(padded(warm, count))
            if best is not None and best[1].shape[1] <= count:  # an economised best may hold one more per joint
                starts.append(padded(best[1], count))
            starts.append(np.zeros(n * count))
            try:
                starts = self.ranked(starts, count, duration, rng)
            except _OutOfTime:
                self.out_of_time = True
                break
            try:  # each start towards its nearer target first (planar), the other way round after them all
                pairs = [(c0, self.wraps(c0, duration)) for c0 in starts]
                runs = [(c0, w[0]) for c0, w in pairs] + [(c0, x) for c0, w in pairs for x in w[1:]]
            except _OutOfTime:
                runs = []
            reached: list[tuple[np.ndarray, float]] = []
            near = HANDOVER * self.coarse_tolerance
            for index, (c0, wrap) in enumerate(runs):
                self.wrap = wrap
                try:
                    c = approach(self, c0, duration, near, REGULARISER, ALTERNATIVE_ITERATIONS if reached else None)
                except _OutOfTime:
                    self.out_of_time = True
                    break
                finally:
                    self.wrap = None
                err, excess = self.fast_error(self.evaluate(c, duration))
                self.say(
                    f"{count} coefficients per joint, start {index + 1}/{len(runs)}: attitude error "
                    f"{np.degrees(err):.4g}°, {'limit' if self.pointed else 'joint-limit'} excursion {excess:.3g} rad"
                )
                score = err + LIMIT_WEIGHT * excess
                if best is None or score < best[0]:
                    best = (score, c.reshape(n, count), err, excess)
                if err <= near and excess == 0.0:
                    reached.append((c.reshape(n, count), err))
                    if len(reached) == CANDIDATES:
                        break
            reached.sort(key=lambda r: effort_of(self, r[0], duration, self.objective))
            found = self.finish(reached[0][0], duration) if reached and best is not None else None
            if found is not None:
                c, err = found
                if not polish:
                    return c, err, 0.0
                c, err, excess = polishing.polish(self, c, duration, err)
                if err <= self.tolerance:
                    return c, err, excess
                if err < best[2] or best[3] > 0.0:  # the polished run is the best so far
                    best = (err, c, err, excess)
            if self.out_of_time or not runs:
                self.out_of_time = True
                break
        c = np.zeros((n, BASIS_COUNTS[0])) if best is None else best[1]  # out of time before a run ended: c = 0
        err, excess = self.error(c, duration)  # the runs were scored on the fixed-step integrator
        return c, err, excess

    def finish(self, c: np.ndarray, duration: float) -> tuple[np.ndarray, float] | None:
        """(c, attitude error [rad]) of the manoeuvre that a run near the target (c, N × K) leads to, within the
        coarse tolerance inside every limit at the accurate tolerances, or None. The economy (its SLSQP holds the
        error at 0, :mod:`~ffsr_pin.manoeuvre.economy`) closes the gap when it can; otherwise the run goes on to
        :data:`SEARCH_GOAL` and is refined without the regulariser."""
        if not self.out_of_time:
            c, err, economised = economise(self, c, duration, np.inf, self.objective)
            if economised:
                return c, err
        try:
            c = self.fit(
                c.ravel(), duration, REGULARISER, SEARCH_GOAL * self.coarse_tolerance, MAX_EVALUATIONS * (c.size + 1)
            ).reshape(c.shape)
        except _OutOfTime:
            self.out_of_time = True
        err, excess = self.error(c, duration)
        if err > self.coarse_tolerance or excess > 0.0:
            return None
        return self.refine(c, duration, err)

    def fast_error(self, found: Candidates) -> tuple[float, float]:
        """:meth:`error` of the first candidate of ``found`` on the fixed-step integrator (its step times)."""
        shortfall = np.radians(np.maximum(0.0, -np.min(found.margins[0], axis=0))) if found.margins.size else []
        excess = np.concatenate([found.excess[0], shortfall])
        return float(np.linalg.norm(found.errors[0])), float(np.max(excess))

    def refine(self, c: np.ndarray, duration: float, err: float) -> tuple[np.ndarray, float]:
        """(c, its attitude error [rad]) after one more least-squares run from c without the regulariser, to
        :data:`REFINE_GOAL` on the fixed-step integrator, with the limits' penalties: the regulariser's pull,
        and the limits near which a search's answer often lies, would stop the polish's unconstrained steps.
        The run's answer is kept only if, at the accurate tolerances, it is inside every limit and closer."""
        try:
            trial = self.fit(c.ravel(), duration, 0.0, REFINE_GOAL, REFINE_EVALUATIONS * (c.size + 1))
        except _OutOfTime:
            self.out_of_time = True
            return c, err
        trial_err, trial_excess = self.error(trial, duration)
        if trial_excess > 0.0 or trial_err >= err:
            return c, err
        self.say(f"refined without the regulariser: attitude error {np.degrees(trial_err):.3g}°")
        return trial.reshape(c.shape), trial_err

    def attitude_residual(self, c: np.ndarray, duration: float) -> np.ndarray:
        return attitude_error(self.target, self.end_attitude(self.joints(c, duration)), self.planar)

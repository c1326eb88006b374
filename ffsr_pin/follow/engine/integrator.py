"""Batched path following: eqs (8)–(9) for K start states in lockstep, each with its own step size, on the
follower's path or each on a path of its own (``follow(paths=...)``, :mod:`ffsr_pin.paths.batched`).

The formulation is the per-sample follower's (:mod:`ffsr_pin.follow.accurate`): the state is y = (p, q, ε, n), with p
the path fraction σ (h_CM = 0) or the time t [s] (h_CM ≠ 0, through ``path.time_law``), and the independent
variable is the regularised λ,

    dy/dλ = (direction / r(q_start)) · (r, r q̇, r ε̇, r ṅ),      r = det S (square S) or det(S Sᵀ) (wide S),

smooth through a dynamic singularity (DS), where dσ/dλ = 0.

A 6-D task adds the end-effector's angular velocity ω_E to the right-hand side, each sample's from its own
orientation profile (:mod:`.orientation`); with damped least squares (``singularity.damping`` λ > 0) r = 1 and
no DS event fires, as in the follower.

The integrator is the embedded Dormand–Prince 5(4) pair (the pair of scipy's ``RK45``) with its
fourth-order dense output. Every sample keeps its own step size, error control and mask: it drops out of
the lockstep once it is done (reached the end, met the margin, a DS, a joint limit, or the stall guard).
After each accepted step the measure is sampled at ``substeps`` points of the dense output (min |measure|
and sign changes, as the follower samples it), and the events of the follower are checked on these samples:

- reached: p − p_target changes sign (also at every intermediate rest fraction, where the integration
  stops and restarts, because p′(σ) may jump there);
- singular: r / r_start falls through 0 (square S) or through ``WIDE_SINGULAR_RATIO`` (wide S);
- margin (``stop_at_margin``): sign(measure_start) · measure − |S0| falls through 0;
- pointing (``stop_at_pointing``, default): a pointing constraint's margin [deg] falls through 0 (one event
  per constraint; their smallest margins along the motion are kept per sample, as min |measure| is);
- joint limit (``stop_at_margin`` only; otherwise the violation is recorded).

Between samples, a minimum of |measure| is estimated by the vertex of the parabola through three samples
(``interpolate_minimum``; without it min |measure| is a sampled value, never below the true one by more
than the integration error, as the follower's). The earliest event is located on the dense output by the
Illinois method (regula falsi), batched over the samples that have one (:mod:`.acceptance`).

A continuous batch (as the servers of batched neural-network inference schedule requests: Yu et al., "Orca: a
distributed serving system for transformer-based generative models", OSDI 2022, iteration-level scheduling): at most
``window`` samples are stepped in lockstep, and when finished samples leave it below ``REFILL`` of the window it is
refilled from the queue of the follow's waiting samples, each started where it stands (its first stage and initial
step). So a follow of many samples no longer runs its last steps for a handful of slow rows: only the follow's very
last samples do. Each sample's integration is its own (its step sizes, error control and events), so the batch's
make-up changes no result beyond the last bits of numpy's batched sums.

The engine's parts, one module each: the tableau (:mod:`.tableau`), the state of one follow (:mod:`.state`, as
crocoddyl's Data objects), the acceptance of steps (:mod:`.acceptance`) and the result (:mod:`.result`). The
stages are the only per-configuration Python (the Pinocchio loop of :class:`~.rates.BatchModel`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.follow.accurate import SINGULAR_START_RATIO, WIDE_SINGULAR_RATIO, PathFollower, evaluation_budget
from ffsr_pin.follow.engine.acceptance import StepAcceptance
from ffsr_pin.follow.engine.orientation import OrientationRates, followed_by_engine, orientation_rates, task_knots
from ffsr_pin.follow.engine.rates import BatchModel, BatchTerms, quaternion_rates, rotation_matrices
from ffsr_pin.follow.engine.result import BatchResult, result_of
from ffsr_pin.follow.engine.state import EVENTS, FollowState, Step
from ffsr_pin.follow.engine.tableau import MAX_FACTOR, MIN_FACTOR, SAFETY, STAGE_WEIGHTS, B, E
from ffsr_pin.follow.nullspace import gradient_configurations, log_gradient
from ffsr_pin.follow.stop import StopReason, code
from ffsr_pin.model.batched_linalg import einsum
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.paths.batched import BatchedPaths, SharedPath
from ffsr_pin.paths.line import is_straight

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

ENGINE_TOLERANCES = dict(rtol=1e-6, atol=1e-8)
"""Tolerances of a batched scan: min |measure| to about 1e-4, like the follower's scan tolerances."""
ENGINE_SUBSTEPS = 3
"""Intervals per step at which the measure is sampled from the dense output."""
WINDOW = 1024
"""Samples integrated in lockstep at most; the others of a follow wait in a queue (see the module doc). A lockstep
step costs some hundred numpy calls whatever its rows, so the window is as large as a scan's chunk
(:data:`~ffsr_pin.analysis.scan.CHUNK`): a chunk of Example 2 in one lockstep makes half the steps of a window of
256 refilled at half (961 against 1976 Pinocchio loops for 1024 attitudes, 1.49 against 1.68 ms CPU per attitude).
A row's numbers do not depend on the window (tests/test_engine.py)."""
REFILL = 0.5
"""The lockstep is refilled from the queue when fewer than this fraction of the window still run."""
EVALUATIONS_PER_STEP = 6
"""Dormand–Prince 5(4) evaluates the right-hand side six times per step (FSAL): a sample's step budget is the
follower's evaluation budget (:func:`~ffsr_pin.follow.budgets.evaluation_budget`, which grows with the path's
spans) over this."""


class BatchFollower(StepAcceptance):
    """Follows the path of a :class:`~ffsr_pin.follow.accurate.PathFollower` from K states at once.

    The follower gives the robot, path, measure, margin, h_CM, the damping of eq (8) and the 6-D task's
    orientation (each sample's profile, anchored at its start: :mod:`.orientation`).
    """

    def __init__(
        self,
        follower: PathFollower,
        tolerances: dict | None = None,
        substeps: int = ENGINE_SUBSTEPS,
        interpolate_minimum: bool = True,
        window: int = WINDOW,
    ) -> None:
        if not supports(follower):
            raise InputValueError(
                f"the batched engine does not follow path.orientation {follower.orientation!r}; follow it per sample"
            )
        self.follower = follower
        self.bm = BatchModel(follower.mm, follower.damping)
        self.task_knots = task_knots(follower)[1:-1]  # σ inside the path where a pose task's ω_E may jump
        self.turn: OrientationRates | Any | None = None  # each sample's ω_E of a pose task (set by each follow)
        self.n = follower.robot.dof
        tolerances = dict(ENGINE_TOLERANCES if tolerances is None else tolerances)
        self.rtol, self.atol = float(tolerances["rtol"]), float(tolerances["atol"])
        self.substeps = int(substeps)
        self.interpolate_minimum = interpolate_minimum
        self.window = int(window)
        """Samples stepped in lockstep at most (:data:`WINDOW`)."""
        self.path = follower.path
        self.timed = follower.timed
        self.h_cm = follower.h_cm
        self.measure_name = follower.measure_name
        self.measure = follower.measure_object
        """The registered measure (:mod:`ffsr_pin.model.measures`): its batched value and DS event."""
        self.margin = float(follower.margin)
        self.square = follower.mm.task_rows == self.n
        self.pointing = follower.pointing
        self.climb = follower.climb
        self.shared = SharedPath(self.path)
        self._use(self.shared)

    def _use(self, track: SharedPath | BatchedPaths) -> None:
        """Follow ``track``: the follower's path for every sample, or one path per sample (each call of
        :meth:`follow` sets it)."""
        self.track = track
        self.p_end: float | np.ndarray = 1.0
        """p at the path's end: 1 in σ; in time each sample's duration [s] (a scalar for one shared path)."""
        if self.timed and isinstance(track, SharedPath):
            self.p_end = float(track.time(np.ones(1), np.zeros(1, dtype=int))[0])
        elif self.timed:
            self.p_end = np.asarray(track.time(np.ones(track.count), np.arange(track.count)), dtype=float)
        single = track.single if isinstance(track, SharedPath) else track.path(0)  # a batch's paths have equal spans
        self._line_velocity = None
        """ṙ_E of a shared straight line in σ, rows of one array (its tangent is constant: :meth:`ee_velocity`)."""
        if isinstance(track, SharedPath) and not self.timed and is_straight(single):
            self._line_velocity = np.zeros((0, 3))
        self.max_steps = evaluation_budget(single) // EVALUATIONS_PER_STEP
        """Steps (accepted or rejected) per sample after which it is abandoned as stalled (the follower's guard)."""

    # -- the right-hand side ---------------------------------------------------------------------------------
    def _fraction(self, p: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return self.track.fraction(p, rows) if self.timed else p

    def ee_velocity(self, p: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """ṙ_E (K, 3) per unit of p, inside the current span [lo, hi] of p (its one-sided tangent at a knot; past the
        path's end, where the last step overshoots, the path's own continuation if it ``extends_past_end``, else the
        tangent at the end); ``rows``: the sample of each (its path).

        On a shared straight line in σ the tangent is the same everywhere: the rows of one array filled once (read
        only, laid out as the general case's), without the clamp."""
        if self._line_velocity is not None:
            if self._line_velocity.shape[0] < p.size:  # grown when a batch has more rows
                self._line_velocity = _line_rows(self.track.single.tangent(0.5), max(p.size, WINDOW))
            return self._line_velocity[: p.size]
        width = hi - lo
        upper = 1.0 - 1e-9
        if getattr(self.track, "extends_past_end", False):  # past the path's end: its smooth continuation
            upper = np.where(hi >= self._end(rows), np.inf, upper)
        p = lo + width * np.minimum(np.maximum((p - lo) / width, 1e-9), upper)  # np.clip's numbers, one call less
        sigma = self._fraction(p, rows)
        tangent = self.track.tangent(sigma, rows)
        out = np.empty((p.size, 3))  # row-major, whatever the path's layout (the einsums' sums follow it)
        if tangent.shape[1] == 3 and self.timed:  # the product straight into it (no zeros, no copy)
            return np.multiply(tangent, self.track.rate(p, rows)[:, None], out=out)
        out[:, tangent.shape[1] :] = 0.0
        out[:, : tangent.shape[1]] = tangent
        if self.timed:
            out *= self.track.rate(p, rows)[:, None]
        return out

    def ee_angular_velocity(self, p: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: np.ndarray) -> np.ndarray | None:
        """ω_E (K, 3) per unit of p of a pose task in the current span [lo, hi] of p (None for a position task)."""
        if self.turn is None:
            return None
        where = p if getattr(self.turn, "varying", False) else 0.5 * (lo + hi)  # tabulated: one value per span
        out = self.turn.at(self._fraction(where, rows), rows)
        return out * self.track.rate(p, rows)[:, None] if self.timed else out

    def rhs(
        self,
        Y: np.ndarray,
        scale: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        rows: np.ndarray,
        out: np.ndarray | None = None,
    ) -> tuple[np.ndarray, BatchTerms]:
        """dy/dλ for the states Y (M, 1 + N + 4) of the samples ``rows``, and the terms at their configurations
        (``out``: an (M, 1 + N + 4) array to write dy/dλ into, as a step's stage; a new one if None)."""
        n = self.n
        terms, gradient = self._terms_and_gradient(Y[:, 1 : 1 + n])
        quats = Y[:, 1 + n :]
        angular = self.ee_angular_velocity(Y[:, 0], lo, hi, rows)
        r, r_qdot, r_omega = self.bm.scaled_rates(
            terms, quats, self.h_cm, self.ee_velocity(Y[:, 0], lo, hi, rows), angular
        )
        if gradient is not None:
            r_qdot, r_omega = self._add_climb(terms, r, r_qdot, r_omega, gradient)
        F = np.empty_like(Y) if out is None else out
        F[:, 0] = r
        F[:, 1 : 1 + n] = r_qdot
        F[:, 1 + n :] = quaternion_rates(quats, r_omega)
        F *= scale[:, None]  # in place: the same products as F · scale
        return F, terms

    # -- the null-space climb of a redundant arm (ffsr_pin.follow.nullspace) -----------------------------------
    def _terms_and_gradient(self, Q: np.ndarray) -> tuple[BatchTerms, np.ndarray | None]:
        """The terms at the configurations Q (M, N) and, with the climb, ∇ log|w| (M, N) [1/rad] from the same
        Pinocchio pass (the M rows and their N forward-difference neighbours each)."""
        if self.climb is None:
            return self.bm.terms(Q), None
        M = Q.shape[0]
        stacked = self.bm.terms(gradient_configurations(Q))
        gradient = log_gradient(self._measure(stacked), M)
        return stacked.select(np.arange(M)), gradient

    def _add_climb(
        self, terms: BatchTerms, r: np.ndarray, r_qdot: np.ndarray, r_omega: np.ndarray, gradient: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """r·q̇ + r·q̇_N, and r·ω0 − D⁻¹ Dq (r·q̇_N), which keeps the momentum (as the follower's ``_add_climb``)."""
        term = self.climb.scaled_rates(terms.S, r, r_qdot, gradient)
        r_omega = r_omega.copy()
        r_omega[:, self.bm.mm.w_cols] -= einsum("kij,kj->ki", terms.D_inverse_Dq, term)
        return r_qdot + term, r_omega

    def _regulariser(self, terms: BatchTerms) -> np.ndarray:
        """r of eq (8) at each configuration (what the rates are scaled by)."""
        return terms.regularised(self.bm.damping)[0]

    def _measure(self, terms: BatchTerms) -> np.ndarray:
        """The measure at each configuration (K,), through the registry."""
        return self.measure.batched_value(self.bm.mm, terms)

    def pointing_margins(self, Y: np.ndarray) -> np.ndarray:
        """Margins [deg] (M, C) of the pointing constraints at the attitudes of the states Y (M, 1 + N + 4)."""
        return margins_deg(self.pointing, rotation_matrices(Y[:, 1 + self.n :]))

    def _events(
        self,
        Y: np.ndarray,
        terms: BatchTerms,
        r0: np.ndarray,
        target: np.ndarray,
        direction: float,
        sign: np.ndarray,
        singular: bool = True,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(measure, event values (M, 3 + C)): reached, singular, margin, then −margin [deg] of each pointing
        constraint — each fires as it becomes ≥ 0 (``singular`` False: the DS event's column is left NaN, for an
        event location that does not read it)."""
        measure = self._measure(terms)
        g = np.empty((Y.shape[0], EVENTS + len(self.pointing)))
        g[:, 0] = direction * (Y[:, 0] - target)
        if singular:
            ratio = self.measure.batched_singular_event(self.bm.mm, terms, self.bm.damping) / r0
            g[:, 1] = -ratio if self.square else WIDE_SINGULAR_RATIO - ratio
        else:
            g[:, 1] = np.nan
        g[:, 2] = abs(self.margin) - sign * measure
        if self.pointing:
            g[:, EVENTS:] = -self.pointing_margins(Y)
        return measure, g

    # -- the integration ---------------------------------------------------------------------------------------
    def follow(
        self,
        joint_angles: np.ndarray,
        quaternions: np.ndarray,
        start_fraction: float | np.ndarray = 0.0,
        to: str = "end",
        stop_at_margin: bool = False,
        stop_at_pointing: bool = True,
        paths: BatchedPaths | None = None,
    ) -> BatchResult:
        """Integrate eqs (8)–(9) from K states (joint angles (K, N), attitudes (K, 4)) at ``start_fraction``.

        ``stop_at_pointing``: stop where a pointing margin falls through 0 (as the follower does by default).
        ``paths``: K paths, one per sample (:mod:`ffsr_pin.paths.batched`), instead of the follower's."""
        Q0 = np.array(joint_angles, dtype=float).reshape(-1, self.n)
        E0 = np.array(quaternions, dtype=float).reshape(-1, 4)
        E0 /= np.linalg.norm(E0, axis=1)[:, None]
        K = Q0.shape[0]
        if paths is not None and paths.count != K:
            raise InputValueError(f"{paths.count} paths for {K} start states: give one path per sample")
        if paths is not None and self.task_knots.size:
            raise InputValueError(
                "path.orientation waypoints turns at the follower's waypoints: follow one path per sample without it"
            )
        self._use(self.shared if paths is None else paths)
        everyone = np.arange(K)
        direction = 1.0 if to == "end" else -1.0
        sigma0 = np.broadcast_to(np.asarray(start_fraction, dtype=float), (K,)).copy()
        p0 = self.track.time(sigma0, everyone) if self.timed else sigma0
        p_final = self._end(everyone) if direction > 0 else np.zeros(K)
        use_margin = stop_at_margin and self.margin != 0.0

        Y = np.concatenate([p0[:, None], Q0, E0], axis=1)
        self.turn = self._orientation_rates(Q0, E0, sigma0, to)
        reason = np.zeros(K, dtype=int)
        terms0 = self.bm.terms(Q0)
        r0 = self._regulariser(terms0)
        S = terms0.S
        hadamard = np.prod(np.linalg.norm(S, axis=1), axis=1)
        if not self.square:
            hadamard = hadamard**2
        singular_start = np.abs(r0) <= SINGULAR_START_RATIO * np.maximum(hadamard, 1e-300)
        r0 = np.where(singular_start, 1.0, r0)
        start_measure = self._measure(terms0)
        limit = self._limit_excess(Q0)
        reason[singular_start] = code(StopReason.SINGULAR_START)
        pointing_min = self.pointing_margins(Y)
        stopped_by = np.full(K, -1)
        if stop_at_pointing and self.pointing:  # a start that already breaks a pointing limit
            outside = (reason == 0) & np.any(pointing_min < 0.0, axis=1)
            stopped_by[outside] = np.argmax(pointing_min[outside] < 0.0, axis=1)
            reason[outside] = code(StopReason.POINTING)
        if use_margin:
            reason[(reason == 0) & (np.abs(start_measure) <= abs(self.margin))] = code(StopReason.MARGIN)
            reason[(reason == 0) & (limit > 0.0)] = code(StopReason.JOINT_LIMIT)
        reason[(reason == 0) & (direction * (p_final - p0) <= 0.0)] = code(StopReason.REACHED)
        lo, hi, target = self._span(p0, direction, everyone)
        st = FollowState(
            Y=Y,
            F0=np.zeros_like(Y),
            g0=np.zeros((K, EVENTS + len(self.pointing))),
            h=np.zeros(K),
            steps=np.zeros(K, dtype=int),
            reason=reason,
            r0=r0,
            scale=direction / r0,
            sign=np.where(start_measure >= 0, 1.0, -1.0),
            lo=lo,
            hi=hi,
            target=target,
            start_measure=start_measure,
            min_abs=np.abs(start_measure),
            m_prev=start_measure.copy(),
            sign_changed=np.zeros(K, dtype=bool),
            limit=limit,
            pointing_min=pointing_min,
            stopped_by=stopped_by,
            direction=direction,
            p_final=p_final,
            use_margin=use_margin,
            stop_at_pointing=stop_at_pointing,
        )
        self._run(st, np.flatnonzero(reason == 0))
        return self._result(st)

    def _run(self, st: FollowState, pending: np.ndarray) -> None:
        """Step the samples ``pending`` to their ends, at most ``window`` of them in lockstep: a continuous batch
        (see the module doc), refilled from the queue whenever it falls below ``REFILL`` of the window."""
        window = max(1, int(self.window))
        idx, pending = pending[:window], pending[window:]
        if idx.size:
            st.F0[idx], st.g0[idx], st.h[idx] = self._start(st, idx)
        while idx.size:
            self._step(st, idx)
            idx = idx[st.reason[idx] == 0]
            if pending.size and idx.size < REFILL * window:
                new, pending = pending[: window - idx.size], pending[window - idx.size :]
                st.F0[new], st.g0[new], st.h[new] = self._start(st, new)
                idx = np.concatenate([idx, new])
        self._conclude_deferred(st)

    def _orientation_rates(self, joint_angles: np.ndarray, quaternions: np.ndarray, start_fraction, to: str):
        """Each sample's ω_E of a pose task for one follow (None for a position task): the follower's profiles,
        anchored at each start state (:func:`.orientation.orientation_rates`)."""
        return orientation_rates(self.follower, joint_angles, quaternions, start_fraction, to)

    def _step(self, st: FollowState, idx: np.ndarray) -> None:
        """One Dormand–Prince step (:mod:`.tableau`) of each running sample ``idx``, with its error control; the
        accepted ones go on to :meth:`~.acceptance.StepAcceptance._accept`."""
        y, hk = st.Y[idx], st.h[idx]
        h_column = hk[:, None]
        sc, lo_k, hi_k = st.scale[idx], st.lo[idx], st.hi[idx]
        stages = np.empty((idx.size, 7, y.shape[1]))
        stages[:, 0] = st.F0[idx]
        for s in range(1, 6):
            dy = einsum("mjd,j->md", stages[:, :s], STAGE_WEIGHTS[s]) * h_column
            self.rhs(y + dy, sc, lo_k, hi_k, idx, out=stages[:, s])
        y_new = y + h_column * einsum("mjd,j->md", stages[:, :6], B)
        _, terms_new = self.rhs(y_new, sc, lo_k, hi_k, idx, out=stages[:, 6])
        error = h_column * einsum("mjd,j->md", stages, E)
        tol = self.atol + self.rtol * np.maximum(np.abs(y), np.abs(y_new))
        err = np.sqrt(np.add.reduce((error / tol) ** 2, axis=1) / y.shape[1])  # np.mean's sum and division
        steps = st.steps[idx] + 1
        st.steps[idx] = steps
        accepted = err <= 1.0
        factor = np.where(err == 0.0, MAX_FACTOR, SAFETY * np.maximum(err, 1e-300) ** -0.2)
        shrink = np.maximum(MIN_FACTOR, factor)  # a rejected step's factor; an accepted one's is also capped
        h_next = st.h[idx] = hk * np.where(accepted, np.minimum(MAX_FACTOR, shrink), shrink)
        stalled = (steps >= self.max_steps) | (h_next < 1e-14 * np.maximum(1.0, np.abs(y[:, 0])))
        st.reason[idx[stalled & ~accepted]] = code(StopReason.STALLED)
        if not accepted.any():
            return
        # The measure and events at the step's end from the last stage's terms (FSAL), for every row of the
        # lockstep: the few rejected rows cost less than copying the accepted rows' terms, and each row's numbers
        # are then the same whichever rows were accepted (the layout einsum's sums see does not change).
        m_end, g_end = self._events(y_new, terms_new, st.r0[idx], st.target[idx], st.direction, st.sign[idx])
        if accepted.all():  # the usual case: no copies of the rows
            rows = idx
            self._accept(st, Step(rows, y, y_new, hk, stages, m_end, g_end))
        else:
            a = np.flatnonzero(accepted)
            rows = idx[a]
            self._accept(st, Step(rows, y[a], y_new[a], hk[a], stages[a], m_end[a], g_end[a]))
        # out of steps while still advancing (the last step was accepted): the budget, not a singularity
        st.reason[rows[(st.steps[rows] >= self.max_steps) & (st.reason[rows] == 0)]] = code(StopReason.BUDGET)

    def _span(self, p: np.ndarray, direction: float, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For each p (of the samples ``rows``): the span [lo, hi] between rest points it integrates in next, and
        its target end."""
        knots = np.asarray(self.track.knots(rows), dtype=float)  # (M, r), rest points in σ
        if self.task_knots.size:  # and a pose task's knots (a span lies in one of its segments)
            knots = np.sort(
                np.concatenate(
                    [knots, np.broadcast_to(self.task_knots, (knots.shape[0], self.task_knots.size))], axis=1
                ),
                axis=1,
            )
        if self.timed:  # in t: the ends exactly 0 and p_end
            knots = self.track.time(knots.ravel(), np.repeat(rows, knots.shape[1])).reshape(knots.shape)
            knots[:, 0], knots[:, -1] = 0.0, self._end(rows)
        m = np.arange(p.size)
        if direction > 0:
            k = np.clip(np.sum(knots <= p[:, None], axis=1) - 1, 0, knots.shape[1] - 2)
            return knots[m, k], knots[m, k + 1], knots[m, k + 1]
        k = np.clip(np.sum(knots < p[:, None], axis=1), 1, knots.shape[1] - 1)
        return knots[m, k - 1], knots[m, k], knots[m, k - 1]

    def _end(self, rows: np.ndarray) -> np.ndarray:
        """p at the path's end for the samples ``rows``."""
        return self.p_end[rows] if isinstance(self.p_end, np.ndarray) else np.full(rows.size, self.p_end)

    def _start(self, st: FollowState, rows: np.ndarray):
        """First stage, event values and initial step (scipy's ``select_initial_step``) at the states of the
        samples ``rows``."""
        y, scale, lo, hi, target = st.Y[rows], st.scale[rows], st.lo[rows], st.hi[rows], st.target[rows]
        r0, direction, sign = st.r0[rows], st.direction, st.sign[rows]
        f0, terms = self.rhs(y, scale, lo, hi, rows)
        _, g = self._events(y, terms, r0, target, direction, sign)
        tol = self.atol + self.rtol * np.abs(y)
        d0 = np.sqrt(np.mean((y / tol) ** 2, axis=1))
        d1 = np.sqrt(np.mean((f0 / tol) ** 2, axis=1))
        h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / np.maximum(d1, 1e-300))
        f1, _ = self.rhs(y + h0[:, None] * f0, scale, lo, hi, rows)
        d2 = np.sqrt(np.mean(((f1 - f0) / tol) ** 2, axis=1)) / h0
        big = np.maximum(d1, d2)
        h1 = np.where(big <= 1e-15, np.maximum(1e-6, h0 * 1e-3), (0.01 / np.maximum(big, 1e-300)) ** 0.2)
        span = np.abs(target - y[:, 0])
        return f0, g, np.minimum(np.minimum(100 * h0, h1), np.maximum(span, 1e-6))

    def _limit_excess(self, Q: np.ndarray) -> np.ndarray:
        """The largest joint-limit excess [rad] of each configuration (0 inside): what
        :func:`~ffsr_pin.model.robot.beyond_joint_limits` gives, with the limits read from the model once."""
        beyond = np.maximum(self.bm.lower - Q, Q - self.bm.upper)
        return np.maximum(0.0, beyond.max(axis=-1))

    def _result(self, st: FollowState) -> BatchResult:
        """Each sample's outcome from the state where the follow ended (:func:`.result.result_of`)."""
        return result_of(self, st)


def _line_rows(tangent: np.ndarray, rows: int) -> np.ndarray:
    """``rows`` rows of ṙ_E (rows, 3) along a line's tangent (its third entry 0 in the plane), read only."""
    out = np.zeros((rows, 3))
    out[:, : tangent.size] = tangent
    out.flags.writeable = False
    return out


def supports(follower: PathFollower) -> bool:
    """Whether the batched engine can follow for this follower: a position task, or a pose task whose orientation
    turns at a constant rate between knots (a ``piecewise_constant`` profile of :mod:`ffsr_pin.paths.orientation`),
    damped or not."""
    return followed_by_engine(follower)


def engine_for(problem: Problem) -> BatchFollower | None:
    """The problem's batched follower (built once per problem), or None when the engine does not apply."""
    engine = problem.caches.batch_follower
    if engine is None and supports(problem.follower):
        engine = problem.caches.batch_follower = BatchFollower(problem.follower)
    return engine

"""What the batched engine does with the accepted steps of its samples: sample them, find and locate their events,
advance or finish each sample (see :mod:`.integrator` for the events and their order).

After each accepted step the measure is sampled at ``substeps`` points of the dense output (:mod:`.tableau`) and
the events are checked on these samples; the earliest event of a step is located on the dense output by the
Illinois method (regula falsi with the stale end's value halved: Dowell & Jarratt, BIT 11, 1971), batched over
the samples that have one, to ``LOCATE_TOLERANCE`` of the step. A minimum of |measure| between samples is the
vertex of the parabola through three samples (``interpolate_minimum``).

:class:`StepAcceptance` is a part of :class:`~.integrator.BatchFollower`: it reads and writes the
:class:`~.state.FollowState` of one follow, and calls the follower's ``_events``, ``_limit_excess``, ``_span``,
``_start`` and ``_measure``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ffsr_pin.follow.engine.state import DEFERRED, EVENTS, FollowState, Step
from ffsr_pin.follow.engine.tableau import P, dense
from ffsr_pin.follow.stop import StopReason, code
from ffsr_pin.model.batched_linalg import einsum

LOCATE_TOLERANCE = 1e-13
"""Event location: bracket width, as a fraction of the step."""


class StepAcceptance:
    """The acceptance of steps, as methods of the batched follower."""

    # Set or defined by the class this is a part of (BatchFollower); declared here for the type checker.
    substeps: Any
    pointing: Any
    n: Any
    bm: Any
    _events: Callable[..., Any]
    _limit_excess: Callable[..., Any]
    interpolate_minimum: Any
    pointing_margins: Callable[..., Any]
    _span: Callable[..., Any]
    _start: Callable[..., Any]
    _measure: Callable[..., Any]

    def _accept(self, st: FollowState, step: Step) -> None:
        """Sample the accepted steps, find and locate their events, and advance or finish each sample; a sample
        that stops at an event of this step is finished at the follow's end (:meth:`_conclude_deferred`)."""
        self._sample(st, step)
        if step.has_stop.any():
            later = self._stopping(st, step)
            if later.size:
                st.reason[step.rows[later]] = DEFERRED  # out of the lockstep now, its root located at the end
                st.deferred.append(step.take(later))
                if later.size == step.rows.size:
                    return
                keep = np.ones(step.rows.size, dtype=bool)
                keep[later] = False
                step = step.take(np.flatnonzero(keep))
        self._conclude(st, step)

    def _conclude_deferred(self, st: FollowState) -> None:
        """Locate the events of the samples that stopped at one (:data:`~.state.DEFERRED`) and finish them, all at
        once: an event's location (the Illinois iterations) then costs its numpy calls once per follow, not once
        per step with an event. Nothing of a stopped sample changes after its last step, and each row's numbers
        are its own, so every result is the one the step would have given."""
        if st.deferred:
            step = Step.concatenate(st.deferred)
            st.deferred = []
            self._conclude(st, step)

    def _sample(self, st: FollowState, step: Step) -> None:
        """The measure, event values and joint-limit excess at the samples of each accepted step, and the
        intervals where an event fires (written into ``step``)."""
        rows, y, y_new, hk, stages = step.rows, step.y, step.y_new, step.h, step.stages
        M, s = rows.size, self.substeps
        events = EVENTS + len(self.pointing)
        coefficients = einsum("msd,sj->mdj", stages, P)
        # Measure and event values at the interior samples and at the step's end (from the last stage's terms).
        values = np.empty((M, s + 1, events))
        measures = np.empty((M, s + 1))
        joints = np.empty((M, s + 1, self.n))
        values[:, 0] = st.g0[rows]
        measures[:, 0] = np.nan
        joints[:, 0] = y[:, 1 : 1 + self.n]
        if s > 1:
            theta = np.broadcast_to(np.arange(1, s) / s, (M, s - 1)).ravel()
            rep = np.repeat(np.arange(M), s - 1)
            rows_i = rows[rep]
            Yi = dense(y[rep], hk[rep], coefficients[rep], theta)
            terms_i = self.bm.terms(Yi[:, 1 : 1 + self.n])
            m_i, g_i = self._events(Yi, terms_i, st.r0[rows_i], st.target[rows_i], st.direction, st.sign[rows_i])
            values[:, 1:s] = g_i.reshape(M, s - 1, events)
            measures[:, 1:s] = m_i.reshape(M, s - 1)
            joints[:, 1:s] = Yi[:, 1 : 1 + self.n].reshape(M, s - 1, self.n)
        values[:, s], measures[:, s], joints[:, s] = step.events_end, step.measure_end, y_new[:, 1 : 1 + self.n]
        step.excess = self._limit_excess(joints)  # (M, s + 1)
        step.margins = -values[:, :, EVENTS:]  # pointing margins [deg] at the samples, before the switches below
        if not st.use_margin:
            values[:, :, 2] = -1.0  # the margin does not stop the integration
        if not st.stop_at_pointing:
            values[:, :, EVENTS:] = -1.0  # nor do the pointing limits
        step.coefficients, step.values, step.measures = coefficients, values, measures
        step.fires = (values[:, :-1] < 0) & (values[:, 1:] >= 0)  # (M, s, E): event e fires in interval j
        step.interval_fires = step.fires.any(axis=2)
        excess_stops = step.excess[:, 1:] > 0
        step.stop_interval = (step.interval_fires | excess_stops) if st.use_margin else step.interval_fires
        step.has_stop = step.stop_interval.any(axis=1)

    def _stopping(self, st: FollowState, step: Step) -> np.ndarray:
        """The samples (positions in ``step``) that stop at a located event of the step: its first interval with a
        stop has an event, and "reached" only at the path's target end (at another rest point the sample restarts
        from the located root)."""
        s, m = self.substeps, np.arange(step.rows.size)
        j = np.minimum(np.argmax(step.stop_interval, axis=1), s - 1)
        final = st.target[step.rows] == st.p_final[step.rows]
        return np.flatnonzero(step.has_stop & step.interval_fires[m, j] & (final | ~step.fires[m, j, 0]))

    def _conclude(self, st: FollowState, step: Step) -> None:
        """The statistics of each sampled step up to its end or its first event, and the sample advanced or
        finished there."""
        rows, y_new, stages = step.rows, step.y_new, step.stages
        M, s = rows.size, self.substeps
        limit_event = EVENTS + len(self.pointing)  # a joint limit met between samples (not located)
        m_end, g_end = step.measure_end, step.events_end
        measures, excess, margins, has_stop = step.measures, step.excess, step.margins, step.has_stop

        # Samples with no event: statistics over the whole step, advance (``upto`` None: every sample of every row,
        # the usual step, without the masks).
        upto = None
        event = None
        y_end, m_at_end = y_new, m_end
        if has_stop.any():
            first = np.where(has_stop, np.argmax(step.stop_interval, axis=1), s)  # the interval, s: none
            upto = np.arange(s + 1)[None, :] <= first[:, None]  # samples up to the start of the event interval
            event = np.full(M, -1)
            y_end, m_at_end = self._end_at_events(st, step, first, event)

        # Statistics: samples strictly before the event (or all), plus the end point.
        meas = measures.copy() if upto is None else np.where(upto, measures, np.nan)
        meas[:, 0] = np.nan
        flipped = np.sign(measures) != st.sign[rows][:, None]
        with np.errstate(invalid="ignore"):
            step_min = np.nanmin(np.abs(np.concatenate([meas, m_at_end[:, None]], axis=1)), axis=1)
            changed = np.any(
                (flipped if upto is None else np.where(upto, flipped, False)) & ~np.isnan(measures), axis=1
            )
        changed |= np.sign(m_at_end) != st.sign[rows]
        # A minimum of |measure| between samples: the vertex of the parabola through its three samples.
        absm = np.abs(measures)
        absm[:, 0] = np.abs(st.m_prev[rows])
        left, mid, right = absm[:, :-2], absm[:, 1:-1], absm[:, 2:]
        curvature = left - 2.0 * mid + right
        dip = (mid <= left) & (mid <= right) & (curvature > 0.0)
        if upto is not None:
            dip &= upto[:, 2:]
        if self.interpolate_minimum and dip.any():
            vertex = np.clip(mid - (right - left) ** 2 / (8.0 * np.where(dip, curvature, 1.0)), 0.0, mid)
            step_min = np.minimum(step_min, np.where(dip, vertex, np.inf).min(axis=1))
        st.min_abs[rows] = np.minimum(st.min_abs[rows], step_min)
        if self.pointing:  # the same samples, and the end point (an event's root)
            before = (margins if upto is None else np.where(upto[:, :, None], margins, np.inf)).min(axis=1)
            st.pointing_min[rows] = np.minimum(st.pointing_min[rows], np.minimum(before, self.pointing_margins(y_end)))
        st.m_prev[rows] = m_at_end
        st.sign_changed[rows] |= changed
        exc = (excess if upto is None else np.where(upto, excess, 0.0)).max(axis=1)
        st.Y[rows] = y_end
        if event is None:  # no sample ends: each continues from the step's end (FSAL)
            st.limit[rows] = np.maximum(st.limit[rows], exc)
            st.F0[rows] = stages[:, 6]
            st.g0[rows] = g_end
            return
        ended = np.flatnonzero(event >= 0)  # elsewhere y_end is y_new, whose excess is in ``excess`` already
        if ended.size:
            exc[ended] = np.maximum(exc[ended], self._limit_excess(y_end[ended, 1 : 1 + self.n]))
        st.limit[rows] = np.maximum(st.limit[rows], exc)
        self._finish(st, step, event, limit_event)

    def _end_at_events(self, st: FollowState, step: Step, first: np.ndarray, event: np.ndarray):
        """Where each sample with an event ends: the earliest located root of its first event interval, or the
        sample where a joint limit is first exceeded: (y, measure) at each sample's end (the step's end where it has
        no event), and its event written into ``event``."""
        y, hk, coefficients, values, measures = step.y, step.h, step.coefficients, step.values, step.measures
        fires, interval_fires, has_stop = step.fires, step.interval_fires, step.has_stop
        M, s = step.rows.size, self.substeps
        events = values.shape[2]
        y_end, m_at_end = step.y_new.copy(), step.measure_end.copy()
        located = has_stop & interval_fires[np.arange(M), np.minimum(first, s - 1)]
        if located.any():
            k = np.flatnonzero(located)
            which, pe = np.nonzero(fires[k, first[k]])  # the (sample, event) pairs, by sample then event
            pk = k[which]
            grid = np.linspace(0.0, 1.0, s + 1)
            a_theta, b_theta = grid[first[pk]], grid[first[pk] + 1]
            ga, gb = values[pk, first[pk], pe], values[pk, first[pk] + 1, pe]
            root, y_root, m_root = self._locate(st, step, pk, pe, a_theta, b_theta, ga, gb)
            # The earliest located event of each sample (of equal roots, the first event): a stable sort by sample,
            # then root, and each sample's first pair.
            order = np.lexsort((root, pk))
            best = order[np.r_[True, pk[order][1:] != pk[order][:-1]]]
            kk = pk[best]
            event[kk], y_end[kk], m_at_end[kk] = pe[best], y_root[best], m_root[best]
        # A joint limit met before any located event: stop at the sample where it is first exceeded.
        limit_only = has_stop & ~located
        if limit_only.any():
            k = np.flatnonzero(limit_only)
            jj = first[k] + 1
            event[k] = events
            for kk, j in zip(k, jj):
                y_end[kk] = dense(y[kk : kk + 1], hk[kk : kk + 1], coefficients[kk : kk + 1], np.array([j / s]))[0]
                m_at_end[kk] = measures[kk, j]
        return y_end, m_at_end

    def _finish(self, st: FollowState, step: Step, event: np.ndarray, limit_event: int) -> None:
        """Finish or continue each sample after a step in which some met an event (``event`` (M,), −1: none)."""
        rows, stages, g_end = step.rows, step.stages, step.events_end
        M = rows.size
        done_reason = np.zeros(M, dtype=int)
        done_reason[event == 1] = code(StopReason.SINGULARITY)
        done_reason[event == 2] = code(StopReason.MARGIN)
        done_reason[event == limit_event] = code(StopReason.JOINT_LIMIT)
        by_pointing = (event >= EVENTS) & (event < limit_event)
        done_reason[by_pointing] = code(StopReason.POINTING)
        st.stopped_by[rows[by_pointing]] = event[by_pointing] - EVENTS
        at_knot = event == 0
        if at_knot.any():
            k = np.flatnonzero(at_knot)
            st.Y[rows[k], 0] = st.target[rows[k]]  # exactly on the rest point
            final = st.target[rows[k]] == st.p_final[rows[k]]
            done_reason[k[final]] = code(StopReason.REACHED)
            restart = k[~final]
            if restart.size:
                r_ = rows[restart]
                st.lo[r_], st.hi[r_], st.target[r_] = self._span(st.Y[r_, 0] + st.direction * 1e-12, st.direction, r_)
        st.reason[rows] = np.where(done_reason > 0, done_reason, st.reason[rows])
        cont = (done_reason == 0) & (event < 0)
        st.F0[rows[cont]] = stages[cont, 6]
        st.g0[rows[cont]] = g_end[cont]
        restarted = at_knot & (done_reason == 0)
        if restarted.any():
            r_ = rows[restarted]
            st.F0[r_], st.g0[r_], h_start = self._start(st, r_)
            st.h[r_] = np.minimum(st.h[r_], h_start * 10)

    def _locate(self, st: FollowState, step: Step, pk, pe, a, b, ga, gb):
        """Illinois iterations on the dense output for each (sample, event) pair ``pk``, ``pe`` (indices into the
        step's samples, and events), from the brackets [a, b] of θ with event values ga, gb; (θ, y, measure) at
        the roots."""
        y, hk, rows, coefficients = step.y, step.h, step.rows, step.coefficients
        direction = st.direction
        r_rows = rows[pk]
        target, r0, sign = st.target[r_rows], st.r0[r_rows], st.sign[r_rows]  # each pair's, gathered once
        singular = bool((pe == 1).any())  # the DS event's value is needed only where it is located
        root = b.copy()
        side = np.zeros(pk.size)
        y_root = dense(y[pk], hk[pk], coefficients[pk], b)
        m_root = np.full(pk.size, np.nan)
        todo = np.arange(pk.size)
        for _ in range(60):
            if not todo.size:
                break
            t = todo
            at, bt, gat, gbt, pt, et = a[t], b[t], ga[t], gb[t], pk[t], pe[t]
            x = (at * gbt - bt * gat) / (gbt - gat)
            x = np.where(np.isfinite(x) & (x > at) & (x < bt), x, 0.5 * (at + bt))
            Yx = dense(y[pt], hk[pt], coefficients[pt], x)
            # "reached" is read off p alone; the other events need the terms at the configuration.
            kinematic = np.flatnonzero(et != 0)
            if kinematic.size == t.size:  # every pair's event needs the terms (no copies of the rows)
                terms = self.bm.terms(Yx[:, 1 : 1 + self.n])
                m, g = self._events(Yx, terms, r0[t], target[t], direction, sign[t], singular)
                gx = g[np.arange(t.size), et]
            else:
                gx = direction * (Yx[:, 0] - target[t])
                m = np.full(t.size, np.nan)  # the measure at a root of "reached" is evaluated once, below
                if kinematic.size:
                    tk = t[kinematic]
                    terms = self.bm.terms(Yx[kinematic, 1 : 1 + self.n])
                    m[kinematic], g = self._events(
                        Yx[kinematic], terms, r0[tk], target[tk], direction, sign[tk], singular
                    )
                    gx[kinematic] = g[np.arange(kinematic.size), et[kinematic]]
            right = gx >= 0  # the root lies in [a, x]: x is the new b (and the root so far), else the new a
            left = ~right
            moved_b, moved_a = t[right], t[left]
            # Illinois: halve the stale end's value when the same side moves twice.
            side_t = side[t]
            stale_a, stale_b = t[right & (side_t == 1.0)], t[left & (side_t == -1.0)]
            b[moved_b] = root[moved_b] = x[right]  # scatters of the rows that move, not np.where over them all
            gb[moved_b] = gx[right]
            y_root[moved_b] = Yx[right]
            m_root[moved_b] = m[right]
            a[moved_a] = x[left]
            ga[moved_a] = gx[left]
            ga[stale_a] *= 0.5
            gb[stale_b] *= 0.5
            side[moved_b], side[moved_a] = 1.0, -1.0
            done = (b[t] - a[t] <= LOCATE_TOLERANCE) | (gx == 0.0)
            todo = t[~done]
        missing = np.isnan(m_root)
        if missing.any():  # a root of "reached", or the bracket's end itself was the first point found past the event
            terms = self.bm.terms(y_root[missing][:, 1 : 1 + self.n])
            m_root[missing] = self._measure(terms)
        return root, y_root, m_root

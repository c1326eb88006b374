"""The batched engine: K attitudes integrated in lockstep, each with its own step size, error control and events.

- :mod:`.rates`: eq (8) terms and S for a batch of configurations, and the rates; its measures come from the
  registry (:meth:`ffsr_pin.model.measures.base.Measure.batched_value`);
- :mod:`.integrator`: the follower (:class:`BatchFollower`): the right-hand side, the step loop, the result;
- :mod:`.tableau`: the Dormand–Prince 5(4) pair and its dense output;
- :mod:`.state`: the state of one follow (one row per sample) and of an accepted step;
- :mod:`.acceptance`: sampling the accepted steps, locating their events, advancing or finishing each sample;
- :mod:`.result`: :class:`BatchResult`, one entry per sample;
- :mod:`.orientation`: each sample's end-effector angular velocity of a 6-D task (the profiles' registry).

Its inverse kinematics at A for a batch of attitudes is :mod:`ffsr_pin.follow.ik.batched`, through the one
entry point :mod:`ffsr_pin.follow.ik.start`. :func:`ffsr_pin.analysis.classify.classify_chunk`, the unit of
work of scans and campaigns, drives it.

The per-sample follower (:mod:`ffsr_pin.follow.accurate`) stays the accurate reference; both report the same
stop reasons (:class:`ffsr_pin.follow.stop.StopReason`).
"""

from ffsr_pin.follow.engine.integrator import BatchFollower, engine_for, supports
from ffsr_pin.follow.engine.result import BatchResult

__all__ = ["BatchFollower", "BatchResult", "engine_for", "supports"]

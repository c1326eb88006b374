"""The batched engine: K attitudes integrated in lockstep (see design.md, "engine").

- :mod:`.rates`: eq (8) terms, S, the measures and the rates for a batch of configurations;
- :mod:`.integrator`: the embedded Runge–Kutta integration with per-sample steps, masks and events.
- :mod:`.orientation`: each sample's end-effector angular velocity of a 6-D task.

Its inverse kinematics at A for a batch of attitudes is :mod:`ffsr_pin.follow.ik.batched`.

:func:`ffsr_pin.analysis.classify.classify_chunk`, the unit of work of scans and campaigns, drives it.

The per-sample follower (:mod:`ffsr_pin.follow.accurate`) stays the accurate reference.
"""

from ffsr_pin.follow.engine.integrator import BatchFollower, BatchResult, engine_for, supports

__all__ = ["BatchFollower", "BatchResult", "engine_for", "supports"]

"""The batched engine: K attitudes integrated in lockstep (see design.md, "engine").

- :mod:`.rates`: eq (8) terms, S, the measures and the rates for a batch of configurations;
- :mod:`.integrator`: the embedded Runge–Kutta integration with per-sample steps, masks and events;
- :mod:`.ik`: inverse kinematics at A for a batch of attitudes.

:func:`ffsr_pin.classify.classify_chunk`, the unit of work of scans and campaigns, drives it.

The per-sample follower (:mod:`ffsr_pin.follow`) stays the accurate reference.
"""

from ffsr_pin.engine.integrator import BatchFollower, BatchResult, engine_for, supports

__all__ = ["BatchFollower", "BatchResult", "engine_for", "supports"]

"""Following the path: integrate eqs (8)–(9) from a start state and stop at a dynamic singularity (section III).

Two followers that must agree (the tests classify the same attitudes with both):

- :mod:`.accurate`: :class:`~ffsr_pin.follow.accurate.PathFollower`, one start at a time with scipy's
  ``solve_ivp`` and exact events: the reference, and what ``ffsr follow``, ``torques`` and ``viz`` use;
- :mod:`.engine`: the batched engine, K start attitudes integrated in lockstep (scans and campaigns);
- :mod:`.ik`: the start state, inverse kinematics at a path point with the CM fixed (eq 28), per sample
  (:mod:`.ik.per_sample`, with the branch conditions) and batched (:mod:`.ik.batched`).
"""

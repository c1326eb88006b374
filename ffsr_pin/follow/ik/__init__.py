"""Inverse kinematics at a path point with the system CM fixed (eq 28), and the branch it picks.

:mod:`.start` is the one entry point (one attitude, or K at once), which decides which search runs:
:mod:`.per_sample` solves one attitude from many starts and chooses the branch by the configured conditions;
:mod:`.batched` solves K attitudes at once from the same starts (after the :mod:`.seed_table` where it applies,
by the lockstep :mod:`.descent`) and hands each to the same branch selection; :mod:`.redundant` chooses a
redundant arm's posture on its self-motion manifold.
"""

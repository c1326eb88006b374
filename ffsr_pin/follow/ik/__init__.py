"""Inverse kinematics at a path point with the system CM fixed (eq 28), and the branch it picks.

:mod:`.per_sample` solves one attitude from many starts and chooses the branch by the configured conditions;
:mod:`.batched` solves K attitudes at once from the same starts and hands each to the same branch selection.
"""

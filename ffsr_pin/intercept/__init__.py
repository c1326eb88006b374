"""Planning a capture (issue 29): the approach that meets a moving grasp point, the window of capture times, the plan.

The physics of the capture (the target's motion, the contact impulse, the stack and its braking) is the lower
package :mod:`ffsr_pin.capture`; this one plans with it, on top of the followers, the reorientation and the scans.
One concept per module; nothing heavy is imported here.

- :mod:`~ffsr_pin.intercept.approach`: the approach for one capture time T, a moving path from rest at A to the
  grasp point's position and velocity at T (Aghili 2012: meet the grasp point with zero relative velocity at a
  capture time chosen by the planner), and the checks of a window against the arm's reach.
- :mod:`~ffsr_pin.intercept.window`: every T of ``capture.window`` with every initial attitude in the batched
  engine, each T one path; the verdict and reason per (T, attitude), the ranking by ``capture.objective``.
- :mod:`~ffsr_pin.intercept.plan`: the whole plan: an optional reorientation first (as ``ffsr mission``), the
  window, the best (T, attitude) followed accurately, then the grasp and the braking.
- :mod:`~ffsr_pin.intercept.scene`: the meshcat scene with the target and the grasp.
- :mod:`~ffsr_pin.intercept.run`: ``ffsr capture`` and ``Study.capture()`` without the command line.
"""

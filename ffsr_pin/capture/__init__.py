"""Capture of a tumbling target (issue 29): predict the target, meet its grasp point, absorb its momentum, brake.

One concept per module; nothing heavy is imported here.

- :mod:`~ffsr_pin.capture.target`: ``TargetSpec`` (the ``target:`` section), ``TargetMotion`` (torque-free motion,
  dense output on [0, horizon]) and ``GraspState`` (the grasp frame's pose, velocity and acceleration at a time);
  Aghili 2012.
- :mod:`~ffsr_pin.capture.stack`: chaser and target as one Pinocchio model with two free-flyers.
- :mod:`~ffsr_pin.capture.contact`: the grasp as an impulse (``impulseDynamics``); Flores-Abad et al. 2014.
- :mod:`~ffsr_pin.capture.locked`: the stack after the grasp, its momentum and ω = I_locked⁻¹ h;
  Virgili-Llop & Romano 2019, Nanos & Papadopoulos 2017.
- :mod:`~ffsr_pin.capture.braking`: the joints braked to rest within a torque limit (eq 3 on the stack).
- :mod:`~ffsr_pin.capture.after`: ``grasp_and_brake`` (the whole after-grasp phase, ``to_json()`` gives the
  ``contact`` and ``after`` keys, ``timeline()`` the samples) and ``replay_capture`` (a whole capture through ABA).
- :mod:`~ffsr_pin.capture.replay`: ABA replay on a model with any number of free-flyers.
- the approach is judged against each joint's rate and torque bound (the flags', else the URDF's
  ``<limit velocity effort>``: :mod:`~ffsr_pin.model.actuators`, which ``reorient`` and ``mission`` share).
- :mod:`~ffsr_pin.capture.urdf`: the stack as a URDF (what ``ffsr info`` writes of a configuration with a target).
"""

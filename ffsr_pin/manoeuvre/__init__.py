"""Manoeuvres of the free-floating system that are not a Cartesian path: arm-only reorientation of the base
(:mod:`~ffsr_pin.manoeuvre.reorient`, its defaults, and :mod:`~ffsr_pin.manoeuvre.planner`, the method) on joint
trajectories with free shape coefficients (:mod:`~ffsr_pin.manoeuvre.trajectory`), and the mission, that
reorientation then the path (:mod:`~ffsr_pin.manoeuvre.mission`)."""

from ffsr_pin.errors import ManoeuvreNotFound, MissionPathStops
from ffsr_pin.manoeuvre.mission import MissionResult
from ffsr_pin.manoeuvre.planner import plan_reorientation
from ffsr_pin.manoeuvre.result import ReorientResult
from ffsr_pin.manoeuvre.trajectory import JointTrajectory

__all__ = [
    "plan_reorientation",
    "ReorientResult",
    "ManoeuvreNotFound",
    "MissionPathStops",
    "JointTrajectory",
    "MissionResult",
]

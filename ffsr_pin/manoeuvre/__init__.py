"""Manoeuvres of the free-floating system that are not a Cartesian path: arm-only reorientation of the base
(:mod:`~ffsr_pin.manoeuvre.reorient`) on rest-to-rest joint trajectories (:mod:`~ffsr_pin.manoeuvre.trajectory`), and
the mission, that reorientation then the path (:mod:`~ffsr_pin.manoeuvre.mission`)."""

from ffsr_pin.errors import ManoeuvreNotFound
from ffsr_pin.manoeuvre.mission import MissionResult
from ffsr_pin.manoeuvre.reorient import ReorientResult, plan_reorientation
from ffsr_pin.manoeuvre.trajectory import RestToRestTrajectory

__all__ = ["plan_reorientation", "ReorientResult", "ManoeuvreNotFound", "RestToRestTrajectory", "MissionResult"]

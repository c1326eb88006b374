"""The score of a candidate path: its smallest margin along the motion, in tiers (see the package docstring).

A candidate that is followed to B is scored by its smallest margins, in units of |S0| and of 10° for the pointing
cones; a candidate longer than the length limit is first shrunk onto it (:mod:`~ffsr_pin.planners.search.repair`).
Every other outcome falls in a lower, named tier (:class:`ScoreTier`), so that CMA-ES ranks a candidate that
reaches B above one that stops, and one that stops above one that cannot start.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.analysis.classify import scan_problem
from ffsr_pin.errors import InputValueError
from ffsr_pin.follow.engine import supports
from ffsr_pin.follow.ik.start import batch_start_joint_angles
from ffsr_pin.model import attitude as att
from ffsr_pin.paths.batched import BATCHED_TYPES
from ffsr_pin.planners.keepout import KeepOut, KeepOutFollower
from ffsr_pin.planners.search.repair import fit_length
from ffsr_pin.planners.search.settings import SearchSpec

if TYPE_CHECKING:
    from ffsr_pin.problem import Problem

POINTING_SCALE_DEG = 10.0
"""[deg] a pointing margin this large counts as much as a measure margin of |S0|."""
REACH_SAMPLES = 64
"""Points per candidate at which its distance from the CM is checked against the reach during the search."""
REACH_SLACK = 1e-3
"""[m] the sampled reach check keeps this far inside the shell, so the exact check of the answer passes."""
SCORING_TOLERANCES = dict(rtol=1e-4, atol=1e-6)
"""The engine's tolerances when it scores candidates: a hundred times a scan's (``ENGINE_TOLERANCES``), which
takes 2.2–2.3 times fewer steps per candidate. A score only ranks candidates for CMA-ES: on 96 random splines
about each paper example's line, min |S| moved by a median of 0.007–0.04 |S0| and at most 0.06–0.22 |S0| (the
scan's tolerances with 12 samples a step instead of 3 move it by up to 0.01–0.04 |S0| already), and no candidate
changed class. The answer is the per-sample follower's verdict with the configuration's accurate tolerances
(``run._verify``), never the score's."""


class ScoreTier:
    """The scores of candidates that are not followed to B, each tier below the next; the excess of each is
    subtracted from its tier, so that CMA-ES still sees which way is better inside a tier."""

    DEGENERATE = -10.0
    """Two consecutive waypoints coincide: no path to follow."""
    OUT_OF_REACH = -5.0
    """The curve leaves the reach: this minus how far [m] over the line's length."""
    NO_MEASURE = -3.0
    """The run gave no min |S| (no start on the configured branch, or a singular one)."""
    STOPPED = -1.0
    """At most this when the motion stops before B, minus the shortfall (1 − stop fraction)."""
    JOINT_LIMITS = -1.0
    """Added to the score (at most 0) when the motion leaves the joint limits or enters the body's keep-out
    volume, with minus the excess [m] over the line's length."""


@dataclass
class Scores:
    """The outcome of a batch of candidates (each array (B,)); ``repair``: how far [m] each candidate's waypoints
    were moved onto the length limit (:mod:`~ffsr_pin.planners.search.repair`), over the line's length;
    ``bound``: a score that no candidate can exceed (inf when none is known)."""

    score: np.ndarray
    admissible: np.ndarray
    min_abs_measure: np.ndarray
    length: np.ndarray
    repair: np.ndarray
    bound: float = np.inf

    @classmethod
    def concatenate(cls, parts: list[Scores]) -> Scores:
        return cls(
            *(
                np.concatenate([getattr(p, name) for p in parts])
                for name in ("score", "admissible", "min_abs_measure", "length", "repair")
            ),
            bound=min((p.bound for p in parts), default=np.inf),
        )


class CandidateScorer:
    """Scores candidate decision vectors (B, D) with the batched engine (one process's model and data).

    ``problem``: the search's problem, whose robot the scorer's scan problem shares (a variant, not loaded again);
    None: built from the configuration."""

    def __init__(self, spec: SearchSpec, problem: Problem | None = None) -> None:
        self.spec = spec
        self.problem = scan_problem(spec.config if problem is None else problem)
        follower = self.problem.follower
        check_engine(follower, spec.config.source)
        keep_out = None if spec.box is None else KeepOut(self.problem.robot, spec.box, spec.settings.clearance)
        self.engine = KeepOutFollower(follower, keep_out, tolerances=SCORING_TOLERANCES)
        self.margin = abs(follower.margin)
        self.duration = float(spec.config.path.duration)

    def __call__(self, X: np.ndarray) -> Scores:
        spec, settings = self.spec, self.spec.settings
        X = np.atleast_2d(np.asarray(X, dtype=float))
        B = X.shape[0]
        points, quaternions, repair = candidates(spec, X)
        score = np.full(B, ScoreTier.DEGENERATE)
        admissible = np.zeros(B, dtype=bool)
        min_abs = np.full(B, np.nan)
        length = np.full(B, np.nan)
        chords = np.linalg.norm(np.diff(points, axis=1), axis=2).min(axis=1)
        ok = chords > 1e-6 * spec.line_length
        if not ok.any():
            return Scores(score, admissible, min_abs, length, repair)
        paths = BATCHED_TYPES[settings.kind](points[ok], self.duration)
        rows = np.flatnonzero(ok)
        length[rows] = paths.lengths()
        radii = np.linalg.norm(paths.samples(REACH_SAMPLES), axis=2)
        outside = np.max(
            np.maximum(spec.reach.inner + REACH_SLACK - radii, radii - spec.reach.outer + REACH_SLACK), axis=1
        )
        outside = np.maximum(outside, 0.0)
        score[rows] = ScoreTier.OUT_OF_REACH - outside / spec.line_length
        inside = outside == 0.0
        if spec.joint_angles is not None:
            Q0 = np.tile(spec.joint_angles, (B, 1))
        else:
            found = batch_start_joint_angles(self.problem, quaternions, self.engine.bm)
            Q0 = np.array([np.full(self.engine.n, np.nan) if q is None else q for q in found])
            inside &= np.all(np.isfinite(Q0[rows]), axis=1)
        follow = rows[inside]
        if follow.size:
            result = self.engine.follow(
                Q0[follow],
                quaternions[follow],
                paths=BATCHED_TYPES[settings.kind](points[follow], self.duration),
                stop_at_margin=False,
                stop_at_pointing=False,
            )  # every margin over the whole motion
            s = (result.min_abs_measure - self.margin) / spec.scale
            s = np.where(np.isnan(s), ScoreTier.NO_MEASURE, s)
            missed = ~result.reached
            s = np.where(missed, np.minimum(s, ScoreTier.STOPPED) - (1.0 - np.nan_to_num(result.stop_fraction)), s)
            if result.pointing_min_deg.size:
                s = np.minimum(s, result.pointing_min_deg.min(axis=1) / POINTING_SCALE_DEG)
            limit = result.joint_limit_violation
            s = np.where(limit > 0.0, np.minimum(s, 0.0) + ScoreTier.JOINT_LIMITS - limit / spec.line_length, s)
            score[follow] = s  # every path is within the length limit (repaired onto it)
            admissible[follow] = result.admissible
            min_abs[follow] = result.min_abs_measure
            bound = self._bound(result, quaternions[follow[0]]) if spec.joint_angles is not None else np.inf
            return Scores(score, admissible, min_abs, length, repair, bound)
        return Scores(score, admissible, min_abs, length, repair)

    def _bound(self, result, quaternion: np.ndarray) -> float:
        """The highest score of any candidate from the one given start: min |S| along a motion is at most the
        start's |S(A)| (the engine's running minimum starts there), and each pointing margin at most the start's,
        so no path scores above min((|S(A)| − |S0|) / scale, min_c margin_c(A) / 10°)."""
        bound = (abs(float(result.start_measure[0])) - self.margin) / self.spec.scale
        if self.engine.pointing:
            at_start = self.engine.pointing_margins(np.concatenate([np.zeros(1 + self.engine.n), quaternion])[None])
            bound = min(bound, float(at_start.min()) / POINTING_SCALE_DEG)
        return bound


def check_engine(follower, source: str) -> None:
    """An InputValueError naming the configuration's key when the search cannot score its candidates: a 6-D task
    (``path.orientation``: the candidates are positions only, and their orientation profiles are not batched over
    paths) or damped least squares (``singularity.damping``: the margin is read on exact rates). Checked before
    any worker starts, so that the refusal is one line, not a broken process pool."""
    if follower.mm.orientation_task:
        key = "path.orientation (a 6-D pose task; the search moves the position only: remove it)"
    elif follower.damping:
        key = f"singularity.damping {follower.damping:g} (the search needs exact rates: set it to 0)"
    elif not supports(follower):
        key = "this configuration"
    else:
        return
    raise InputValueError(
        f"{source}: the search follows its candidates with the batched engine, which does not take {key}"
    )


def decode(spec: SearchSpec, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(waypoints (B, K + 2, d) [m], start attitudes (B, 4)) of the paths followed for decision vectors (B, D):
    within the length limit (:func:`candidates`)."""
    points, quaternions, _ = candidates(spec, X)
    return points, quaternions


def candidates(spec: SearchSpec, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`decode`'s waypoints and attitudes, and how far [m] the repair moved each candidate's waypoints onto
    the length limit (:func:`~ffsr_pin.planners.search.repair.fit_length`), over the line's length."""
    points, quaternions = _waypoints(spec, X)
    limit = spec.settings.max_length_ratio * spec.line_length
    fitted, _ = fit_length(spec.settings.kind, points, float(spec.config.path.duration), limit)
    repair = np.linalg.norm((points - fitted).reshape(len(points), -1), axis=1) / spec.line_length
    return fitted, quaternions, repair


def _waypoints(spec: SearchSpec, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(waypoints (B, K + 2, d) [m], start attitudes (B, 4)) as the decision vectors (B, D) give them."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    K, d, B = spec.settings.waypoints, spec.start.size, X.shape[0]
    interior = X[:, : K * d].reshape(B, K, d)
    points = np.concatenate(
        [np.broadcast_to(spec.start, (B, 1, d)), interior, np.broadcast_to(spec.end, (B, 1, d))], axis=1
    )
    if not spec.settings.any_attitude:
        return points, np.tile(spec.quaternion, (B, 1))
    extra = X[:, K * d :]
    if spec.planar:
        return points, np.array([att.planar_quaternion(theta) for theta in extra[:, 0]])
    from scipy.spatial.transform import Rotation  # here: only a spatial search of the attitude loads scipy.spatial

    rotations = Rotation.from_rotvec(extra) * Rotation.from_quat(spec.quaternion)
    return points, rotations.as_quat()

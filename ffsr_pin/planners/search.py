"""Search the path itself: a spline (or polyline) from A to B that is admissible from a given start.

The paper fixes the path and solves for the start; when no start works (a fixed attitude, tight pointing limits)
the dual problem is to move the path. Its references do this locally (Xu et al., ref. [7], deviate the
end-effector near a DS; Papadopoulos, ref. [6], plans point to point away from DS), and Calzolari, Lampariello
and Giordano ("Singularity maps of space robots and their application to gradient-based trajectory planning",
RSS 2020) use the singular set as a constraint of a trajectory optimisation. Here the candidates are

    p(σ) = the spline (or polyline) through A, W_1, …, W_K, B,       x = (W_1, …, W_K[, attitude])

with K free interior waypoints [m] (and, with ``any_attitude``, the start attitude: θ0 [rad] for a planar base,
a rotation vector [rad] from the configured attitude for a spatial one). Each candidate is followed from its
start (eqs 8–9, the batched engine, a whole generation in one batch per worker) and scored by its smallest margin
along the motion, in units of |S0| (of |S(A)| when S0 = 0):

    score = min( (min_σ |S| − |S0|) / |S0|,  min_c margin_c / 10° )  − 10 · max(0, L / L_line − ratio)

minus 1 and the shortfall (1 − stop fraction) when the motion does not reach B, and minus 1 plus the depth [m]
over L_line when it enters the keep-out volume around the body (:mod:`ffsr_pin.planners.keepout`) or leaves the
joint limits. A candidate whose curve leaves the reach (sampled at ``REACH_SAMPLES`` points) is not followed.
The score is maximised by CMA-ES (N. Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772; the
``cma`` package), seeded so that a run repeats. A path that stays in the PIW (:mod:`ffsr_pin.analysis.workspace`,
``workspace_spatial``: shells of radius about the CM) cannot meet a DS from any start, so CMA-ES starts from the
line's waypoints moved radially into the nearest PIW shell (:func:`piw_waypoints`; the line's own where the
shells do not apply: h_CM ≠ 0, a pose task, no PIW).

The best candidates are then followed again by the per-sample follower (the reference, accurate tolerances):
the first that it finds admissible, that stays in the reach (checked exactly) and clear of the body along its
trajectory is the answer; if none is, the best candidate is reported with ``admissible`` false.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ffsr_pin.analysis.classify import scan_problem
from ffsr_pin.errors import InputValueError
from ffsr_pin.follow.engine import supports
from ffsr_pin.follow.ik.batched import batch_start_joint_angles
from ffsr_pin.model import attitude as att
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.model.reach import Reach, arm_reach, check_path_in_reach, halton_joint_angles
from ffsr_pin.paths.batched import BATCHED_TYPES
from ffsr_pin.planners.keepout import BodyBox, KeepOut, KeepOutFollower, body_box, trajectory_clearance
from ffsr_pin.problem import build_follower, robot_urdf_text
from ffsr_pin.processes import die_with_parent, pool_size, raise_if_interrupted, terminate_pool

DEFAULT_WAYPOINTS = 2
MAX_WAYPOINTS = 12
"""More free waypoints than this only add dimensions to the search (each adds d coordinates)."""
DEFAULT_EVALUATIONS = 960
DEFAULT_POPULATION = 24
"""Candidates per CMA-ES generation: one batch of the engine (split over the workers)."""
DEFAULT_CLEARANCE = 0.05
"""[m] between the end-effector and the body's box."""
DEFAULT_LENGTH_RATIO = 2.0
POINTING_SCALE_DEG = 10.0
"""[deg] a pointing margin this large counts as much as a measure margin of |S0|."""
LENGTH_WEIGHT = 10.0
REACH_SAMPLES = 64
"""Points per candidate at which its distance from the CM is checked against the reach during the search."""
REACH_SLACK = 1e-3
"""[m] the sampled reach check keeps this far inside the shell, so the exact check of the answer passes."""
ROOM_SAMPLES = 512
"""Joint configurations (a Halton sequence) at which the end-effector is looked for outside the keep-out volume."""
VERIFIED = 8
"""Best candidates followed again by the per-sample follower, best first, until one is admissible."""
SIGMA_FRACTION = 0.3
"""CMA-ES's initial step: this fraction of the line's length for the waypoints."""
ATTITUDE_SIGMA = 1.0
"""[rad] CMA-ES's initial step of the start attitude (θ0, or the rotation vector)."""


@dataclass(frozen=True)
class SearchSettings:
    """How to search: the path ``kind`` (``spline`` or ``polyline``), free ``waypoints`` K, the budget of
    ``evaluations`` (candidate paths followed), ``max_length_ratio`` over the line's length, ``clearance`` [m]
    from the body, CMA-ES's ``population`` and ``seed``, and the processes (``workers``, 0: every core)."""

    kind: str = "spline"
    waypoints: int = DEFAULT_WAYPOINTS
    evaluations: int = DEFAULT_EVALUATIONS
    max_length_ratio: float = DEFAULT_LENGTH_RATIO
    clearance: float = DEFAULT_CLEARANCE
    population: int = DEFAULT_POPULATION
    seed: int = 1
    workers: int = 1
    any_attitude: bool = False

    def check(self) -> None:
        if self.kind not in BATCHED_TYPES:
            raise InputValueError(f"search path type {self.kind!r}: give one of {', '.join(BATCHED_TYPES)}")
        if not (isinstance(self.waypoints, int) and 1 <= self.waypoints <= MAX_WAYPOINTS):
            raise InputValueError(f"waypoints must be 1 to {MAX_WAYPOINTS} free interior points, got {self.waypoints}")
        if not (isinstance(self.evaluations, int) and self.evaluations >= 1):
            raise InputValueError(f"the budget must be at least 1 evaluation, got {self.evaluations}")
        if not (np.isfinite(self.max_length_ratio) and self.max_length_ratio >= 1.0):
            raise InputValueError(
                f"the length ratio must be at least 1 (the line's own length), got {self.max_length_ratio}"
            )
        if not (np.isfinite(self.clearance) and self.clearance >= 0.0):
            raise InputValueError(f"the clearance must be a length ≥ 0 [m], got {self.clearance}")
        if not (isinstance(self.population, int) and self.population >= 4):
            raise InputValueError(f"the population must be at least 4 candidates, got {self.population}")


@dataclass(frozen=True)
class SearchSpec:
    """What every process needs to score candidates (picklable): the configuration, the settings, A and B [m],
    the start (joint angles at A and attitude; the reference attitude when it is searched), the reach, the
    body's box, the line's length [m] and the margin's scale."""

    config: object
    settings: SearchSettings
    start: np.ndarray
    end: np.ndarray
    joint_angles: np.ndarray | None
    quaternion: np.ndarray
    reach: Reach
    box: BodyBox | None
    line_length: float
    scale: float
    planar: bool


@dataclass
class Scores:
    """The outcome of a batch of candidates (each array (B,))."""

    score: np.ndarray
    admissible: np.ndarray
    min_abs_measure: np.ndarray
    length: np.ndarray

    @classmethod
    def concatenate(cls, parts: list[Scores]) -> Scores:
        return cls(
            *(
                np.concatenate([getattr(p, name) for p in parts])
                for name in ("score", "admissible", "min_abs_measure", "length")
            )
        )


class CandidateScorer:
    """Scores candidate decision vectors (B, D) with the batched engine (one process's model and data)."""

    def __init__(self, spec: SearchSpec) -> None:
        self.spec = spec
        self.problem = scan_problem(spec.config)
        follower = self.problem.follower
        check_engine(follower, spec.config.source)
        keep_out = None if spec.box is None else KeepOut(self.problem.robot, spec.box, spec.settings.clearance)
        self.engine = KeepOutFollower(follower, keep_out)
        self.margin = abs(follower.margin)
        self.duration = float(spec.config.path.duration)

    def __call__(self, X: np.ndarray) -> Scores:
        spec, settings = self.spec, self.spec.settings
        X = np.atleast_2d(np.asarray(X, dtype=float))
        B = X.shape[0]
        points, quaternions = decode(spec, X)
        score = np.full(B, -10.0)
        admissible = np.zeros(B, dtype=bool)
        min_abs = np.full(B, np.nan)
        length = np.full(B, np.nan)
        chords = np.linalg.norm(np.diff(points, axis=1), axis=2).min(axis=1)
        ok = chords > 1e-6 * spec.line_length
        if not ok.any():
            return Scores(score, admissible, min_abs, length)
        paths = BATCHED_TYPES[settings.kind](points[ok], self.duration)
        rows = np.flatnonzero(ok)
        length[rows] = paths.lengths()
        radii = np.linalg.norm(paths.samples(REACH_SAMPLES), axis=2)
        outside = np.max(
            np.maximum(spec.reach.inner + REACH_SLACK - radii, radii - spec.reach.outer + REACH_SLACK), axis=1
        )
        outside = np.maximum(outside, 0.0)
        score[rows] = -5.0 - outside / spec.line_length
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
            s = np.where(np.isnan(s), -3.0, s)
            missed = ~result.reached
            s = np.where(missed, np.minimum(s, -1.0) - (1.0 - np.nan_to_num(result.stop_fraction)), s)
            if result.pointing_min_deg.size:
                s = np.minimum(s, result.pointing_min_deg.min(axis=1) / POINTING_SCALE_DEG)
            limit = result.joint_limit_violation
            s = np.where(limit > 0.0, np.minimum(s, 0.0) - 1.0 - limit / spec.line_length, s)
            excess = np.maximum(length[follow] / spec.line_length - settings.max_length_ratio, 0.0)
            score[follow] = s - LENGTH_WEIGHT * excess
            admissible[follow] = result.admissible & (excess == 0.0)
            min_abs[follow] = result.min_abs_measure
        return Scores(score, admissible, min_abs, length)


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


PIW_INSET = 0.1
"""A waypoint moved into a PIW shell lands this fraction of the shell's width inside it."""


def piw_shells(problem) -> list[list[float]]:
    """The PIW shells `[[r_min, r_max], …]` [m] about the system CM (planar: annuli), or [] where they do not apply."""
    from ffsr_pin.errors import FfsrError

    try:
        if problem.robot.planar:
            from ffsr_pin.analysis.workspace import planar_workspace

            return planar_workspace(problem).piw
        from ffsr_pin.analysis.workspace_spatial import check_spatial_position_task, spatial_workspace

        check_spatial_position_task(problem)
        return spatial_workspace(problem).piw
    except FfsrError:  # h_CM ≠ 0, a pose task, a robot the workspace does not describe: no shells
        return []


def piw_waypoints(problem, waypoints: np.ndarray) -> np.ndarray:
    """The waypoints (K, d) [m] of the line, each moved along its radius about the CM into the nearest PIW shell
    (:data:`PIW_INSET` of its width inside), where no start meets a DS; unchanged without shells."""
    shells = [(a, b) for a, b in piw_shells(problem) if b - a > 0.0]
    if not shells:
        return waypoints
    out = np.array(waypoints, dtype=float)
    for k, point in enumerate(out):
        radius = float(np.linalg.norm(point))
        if radius == 0.0 or any(a <= radius <= b for a, b in shells):
            continue
        targets = [(a + PIW_INSET * (b - a)) if radius < a else (b - PIW_INSET * (b - a)) for a, b in shells]
        out[k] = point * (min(targets, key=lambda r: abs(r - radius)) / radius)
    return out


def decode(spec: SearchSpec, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(waypoints (B, K + 2, d) [m], start attitudes (B, 4)) of decision vectors (B, D)."""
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
    rotations = Rotation.from_rotvec(extra) * Rotation.from_quat(spec.quaternion)
    return points, rotations.as_quat()


# -- the pool ---------------------------------------------------------------------------------------------------

_WORKER_SCORER: CandidateScorer | None = None


def _init_worker(spec: SearchSpec, parent_pid: int | None = None) -> None:
    global _WORKER_SCORER
    if parent_pid is not None:  # dies with the search; Ctrl-C is the parent's
        import warnings

        die_with_parent(parent_pid, ignore_interrupt=True)
        warnings.simplefilter("ignore", UserWarning)
    _WORKER_SCORER = CandidateScorer(spec)


def _score_in_worker(X: np.ndarray) -> Scores:
    return _WORKER_SCORER(X)


class GenerationScorer:
    """Scores a generation in one batch per process: split over a process pool as a scan's chunks are
    (:mod:`ffsr_pin.analysis.scan`), or in this process with one worker."""

    def __init__(self, spec: SearchSpec) -> None:
        self.workers = pool_size(spec.settings.workers)
        self.pool = None
        if self.workers == 1:
            _init_worker(spec)
        else:
            self.pool = ProcessPoolExecutor(
                max_workers=self.workers, initializer=_init_worker, initargs=(spec, os.getpid())
            )

    def __call__(self, X: np.ndarray) -> Scores:
        if self.pool is None:
            return _score_in_worker(X)
        parts = [part for part in np.array_split(X, self.workers) if len(part)]
        results = list(self.pool.map(_score_in_worker, parts))
        raise_if_interrupted()
        return Scores.concatenate(results)

    def __enter__(self) -> GenerationScorer:
        return self

    def __exit__(self, kind, *exc) -> None:
        if self.pool is not None:
            if kind is not None:  # an error, Ctrl-C or SIGTERM: stop the workers now
                terminate_pool(self.pool)
            else:
                self.pool.shutdown()
            self.pool = None


# -- the search -------------------------------------------------------------------------------------------------


@dataclass
class SearchResult:
    """The answer: the path found, its start, and how the per-sample follower judges it (``admissible``,
    ``min_abs_measure``, ``margin`` = min |S| − |S0|); ``engine_score`` is the search's score of it."""

    path: object
    quaternion: np.ndarray
    joint_angles: np.ndarray
    planar: bool
    measure: str
    margin_value: float
    admissible: bool
    min_abs_measure: float
    reached: bool
    stop_reason: str
    rejected: str | None
    """Why the answer is not admissible: the follower's stop reason, ``inside_margin`` (reached B inside the
    margin), ``too_long`` (beyond the length limit), ``keep_out`` (too close to the body); None if it is."""
    line_length: float
    evaluations: int
    generations: int
    seconds: float
    engine_score: float
    engine_admissible: bool
    clearance_m: float | None
    pointing_margin_deg: float | None
    baseline: dict
    settings: SearchSettings
    keep_out: str | None
    verified: int
    robustness: object = None
    stopped: str = ""
    """Why the search ended: ``budget``, or CMA-ES's own termination (e.g. the score stopped improving)."""

    @property
    def margin(self) -> float:
        return (
            float(self.min_abs_measure - abs(self.margin_value)) if np.isfinite(self.min_abs_measure) else float("nan")
        )

    def start_json(self) -> dict:
        out = {"quaternion": [float(x) for x in self.quaternion], "q": [float(x) for x in self.joint_angles]}
        if self.planar:
            out["theta0_deg"] = float(np.degrees(att.planar_angle(self.quaternion)) % 360.0)
        return out

    def to_json(self) -> dict:
        path = self.path
        out = {
            "path": {
                "type": path.kind,
                "points": path.describe()["points"],
                "duration": path.duration,
                "length": path.length,
            },
            "measure": self.measure,
            "measure_margin": self.margin_value,
            "min_abs_measure": self.min_abs_measure,
            "margin": self.margin,
            "admissible": self.admissible,
            "reached": self.reached,
            "stop_reason": self.stop_reason,
            "rejected": self.rejected,
            "length_ratio": path.length / self.line_length,
            "line_length": self.line_length,
            "evaluations": self.evaluations,
            "generations": self.generations,
            "stopped": self.stopped,
            "seconds": self.seconds,
            "start": self.start_json(),
            "baseline": self.baseline,
            "clearance_m": self.clearance_m,
            "keep_out": self.keep_out,
            "engine_score": self.engine_score,
            "verified_candidates": self.verified,
            "settings": {
                "type": self.settings.kind,
                "waypoints": self.settings.waypoints,
                "evaluations": self.settings.evaluations,
                "max_length_ratio": self.settings.max_length_ratio,
                "clearance": self.settings.clearance,
                "population": self.settings.population,
                "seed": self.settings.seed,
                "any_attitude": self.settings.any_attitude,
            },
        }
        if self.pointing_margin_deg is not None:
            out["pointing_margin_deg"] = self.pointing_margin_deg
        if self.robustness is not None:
            out.update(self.robustness.to_json())
        return out


def make_spec(problem, settings: SearchSettings, quaternion: np.ndarray) -> SearchSpec:
    """The search's description, after the checks of bad input (A and B out of reach are refused when the
    problem is built; here: the settings, a keep-out volume that leaves no room)."""
    settings.check()
    check_engine(problem.follower, problem.config.source)
    start, end = np.asarray(problem.path.start, dtype=float), np.asarray(problem.path.end, dtype=float)
    line_length = float(np.linalg.norm(end - start))  # the straight line AB, whatever path is configured
    if line_length < 1e-9:
        raise InputValueError(
            f"the path starts and ends at {np.round(start, 4).tolist()}: a search needs A and B apart"
        )
    reach = arm_reach(problem.follower.mm)
    box = body_box(problem.config, problem.robot, robot_urdf_text(problem.config))
    joint_angles = None
    if not settings.any_attitude:
        joint_angles = problem.start_joint_angles(quaternion)
        pointing = problem.follower.pointing
        margins = margins_deg(pointing, att.rotation_matrix(quaternion)[None])[0]
        if margins.size and margins.min() < 0.0:  # the attitude at A is the start of every path
            c = int(np.argmin(margins))
            raise InputValueError(
                f"the start attitude breaks the pointing limit {pointing[c].name!r} by {-margins[c]:.3g}°, so no path "
                "from it is admissible; start from another attitude, or search the attitude too",
                option="attitude",
            )
    if box is not None:
        keep_out = KeepOut(problem.robot, box, settings.clearance)
        samples = halton_joint_angles(problem.robot.dof, ROOM_SAMPLES)
        if np.all(keep_out.penetration(samples) > 0.0):
            raise InputValueError(
                f"clearance {settings.clearance:g} m leaves no room: the body's box ({box.source}) grown by it "
                f"holds the end-effector at every one of {ROOM_SAMPLES} joint configurations; give a smaller clearance"
            )
        if joint_angles is not None:
            depth = float(keep_out.penetration(joint_angles[None])[0])
            if depth > 0.0:
                raise InputValueError(
                    f"clearance {settings.clearance:g} m leaves no room at A: the end-effector starts "
                    f"{settings.clearance - depth:.4g} m from the body's box ({box.source}); give a smaller clearance"
                )
    measure_at_start = abs(problem.follower.measure(joint_angles)) if joint_angles is not None else 1.0
    scale = abs(problem.follower.margin) or measure_at_start or 1.0
    return SearchSpec(
        problem.config,
        settings,
        start,
        end,
        joint_angles,
        np.asarray(quaternion, dtype=float),
        reach,
        box,
        line_length,
        float(scale),
        problem.robot.planar,
    )


def search_path(problem, quaternion: np.ndarray, settings: SearchSettings, progress: bool = True) -> SearchResult:
    """Search a path from A to B admissible from ``quaternion`` (or from a searched start, ``any_attitude``)."""
    import cma

    started = time.perf_counter()
    spec = make_spec(problem, settings, quaternion)
    K, d = settings.waypoints, spec.start.size
    x0 = piw_waypoints(problem, spec.start + np.outer(np.arange(1, K + 1) / (K + 1), spec.end - spec.start)).ravel()
    stds = np.ones(K * d)
    if settings.any_attitude:
        extra = np.array([att.planar_angle(spec.quaternion)]) if spec.planar else np.zeros(3)
        x0 = np.concatenate([x0, extra])
        stds = np.concatenate([stds, np.full(extra.size, ATTITUDE_SIGMA / (SIGMA_FRACTION * spec.line_length))])
    sigma0 = SIGMA_FRACTION * spec.line_length
    options = {
        "seed": settings.seed,
        "popsize": settings.population,
        "verbose": -9,
        "CMA_stds": list(stds),
        "maxfevals": settings.evaluations,
        "tolfun": 1e-9,
        "tolx": 1e-9 * spec.line_length,
    }
    es = cma.CMAEvolutionStrategy(x0, sigma0, options)
    archive_x, archive = [], []
    used = generations = 0
    bar = _progress(settings.evaluations, progress)
    try:
        with GenerationScorer(spec) as scorer:
            while used < settings.evaluations and not es.stop():
                X = np.array(es.ask())
                take = min(len(X), settings.evaluations - used)
                scores = scorer(X[:take])
                used += take
                generations += 1
                archive_x.append(X[:take])
                archive.append(scores)
                if take == len(X):
                    es.tell(list(X), list(-scores.score))  # CMA-ES minimises
                best = max(float(np.max(a.score)) for a in archive)
                found = sum(int(a.admissible.sum()) for a in archive)
                bar.update(take)
                bar.set_postfix_str(f"best score {best:+.3f}, admissible candidates {found}")
        bar.close()
    except BaseException:
        bar.close()
        raise
    X = np.concatenate(archive_x)
    scores = Scores.concatenate(archive)
    result = _verify(problem, spec, X, scores, used, generations, started)
    result.stopped = "budget" if used >= settings.evaluations else "converged (" + ", ".join(es.stop()) + ")"
    if settings.any_attitude and result.admissible:
        result.robustness = start_robustness(problem, result, settings.workers)
    return result


def _verify(
    problem, spec: SearchSpec, X: np.ndarray, scores: Scores, used: int, generations: int, started: float
) -> SearchResult:
    """Follow the best candidates again with the per-sample follower; the first admissible one is the answer."""
    settings = spec.settings
    order = np.argsort(-scores.score, kind="stable")
    candidates = [k for k in order if scores.admissible[k]][:VERIFIED] or [int(order[0])]
    if int(order[0]) not in candidates:
        candidates.append(int(order[0]))
    points, quaternions = decode(spec, X)
    keep_out = None if spec.box is None else KeepOut(problem.robot, spec.box, settings.clearance)
    names = ["path.points[0]"] + [f"path.points[{k}]" for k in range(1, points.shape[1])]
    chosen = None
    for tried, k in enumerate(candidates, start=1):
        outcome = follow_candidate(problem, spec, points[k], quaternions[k], keep_out, names)
        if chosen is None or (outcome["admissible"] and not chosen[1]["admissible"]):
            chosen = (k, outcome, tried)
        if outcome["admissible"]:
            break
    k, outcome, tried = chosen
    baseline = {
        "type": problem.path.kind,
        "length": problem.path.length,
        "admissible": False,
        "min_abs_measure": float("nan"),
        "stop_reason": outcome["stop_reason"],
        "singular_point": None,
    }
    if np.all(np.isfinite(outcome["joint_angles"])):  # the configured path from the same start
        line = problem.follower.follow(outcome["joint_angles"], quaternions[k])
        baseline.update(
            admissible=bool(line.admissible),
            min_abs_measure=float(line.min_abs_measure),
            stop_reason=line.stop_reason,
            singular_point=None if line.singular_point is None else [float(v) for v in line.singular_point],
        )
    return SearchResult(
        path=outcome["path"],
        quaternion=quaternions[k],
        joint_angles=outcome["joint_angles"],
        planar=spec.planar,
        measure=problem.follower.measure_name,
        margin_value=float(problem.follower.margin),
        admissible=outcome["admissible"],
        min_abs_measure=outcome["min_abs_measure"],
        reached=outcome["reached"],
        stop_reason=outcome["stop_reason"],
        rejected=outcome["rejected"],
        line_length=spec.line_length,
        evaluations=used,
        generations=generations,
        seconds=time.perf_counter() - started,
        engine_score=float(scores.score[k]),
        engine_admissible=bool(scores.admissible[k]),
        clearance_m=outcome["clearance_m"],
        pointing_margin_deg=outcome["pointing_margin_deg"],
        baseline=baseline,
        settings=settings,
        keep_out=None if spec.box is None else spec.box.source,
        verified=tried,
    )


def follow_candidate(
    problem, spec: SearchSpec, points: np.ndarray, quaternion: np.ndarray, keep_out: KeepOut | None, names: list[str]
) -> dict:
    """One candidate followed by the per-sample follower (the configuration's accurate tolerances), with the
    exact reach check of its curve and its clearance from the body along the trajectory."""
    from ffsr_pin.errors import FfsrError

    path = BATCHED_TYPES[spec.settings.kind](points[None], float(spec.config.path.duration)).path(0)
    out = {
        "path": path,
        "admissible": False,
        "min_abs_measure": float("nan"),
        "reached": False,
        "clearance_m": None,
        "rejected": None,
        "pointing_margin_deg": None,
        "joint_angles": spec.joint_angles,
        "stop_reason": "out_of_reach",
    }
    try:
        check_path_in_reach(path, spec.reach, names)
        joint_angles = spec.joint_angles if spec.joint_angles is not None else problem.start_joint_angles(quaternion)
        out["joint_angles"] = joint_angles
        follower = build_follower(problem.config, problem.robot, path, None, {})
        result = follower.follow(joint_angles, quaternion)
    except FfsrError as error:
        out["stop_reason"] = out["rejected"] = error.reason
        if out["joint_angles"] is None:
            out["joint_angles"] = np.full(problem.robot.dof, np.nan)
        return out
    clearance = None if keep_out is None else trajectory_clearance(keep_out, result.joint_angles)
    length_ok = path.length <= spec.settings.max_length_ratio * spec.line_length * (1.0 + 1e-9)
    clear = clearance is None or clearance >= spec.settings.clearance
    rejected = (
        None
        if result.admissible and length_ok and clear
        else "inside_margin"
        if result.reached and not result.admissible
        else result.stop_reason
        if not result.admissible
        else "too_long"
        if not length_ok
        else "keep_out"
    )
    out.update(
        admissible=rejected is None,
        min_abs_measure=float(result.min_abs_measure),
        rejected=rejected,
        reached=bool(result.reached),
        clearance_m=clearance,
        stop_reason=result.stop_reason,
        pointing_margin_deg=min((p.min_margin_deg for p in result.pointing), default=None),
    )
    return out


def start_robustness(problem, result: SearchResult, workers: int = 1):
    """The robustness radius δ [deg] of the found start on the found path (:mod:`ffsr_pin.analysis.robustness`):
    every attitude within δ of it is admissible on that path (judged by the batched engine, as a scan's)."""
    from ffsr_pin.analysis.robustness import robustness_radius
    from ffsr_pin.analysis.scan import Classifier
    from ffsr_pin.config import parse_config

    raw = dict(problem.config.raw)
    raw["path"] = {
        "type": result.path.kind,
        "points": result.path.describe()["points"],
        "duration": result.path.duration,
    }
    config = parse_config(raw, problem.config.source, problem.config.folder)
    with Classifier(config, workers) as classifier:
        return robustness_radius(
            classifier.admissible, result.quaternion, problem.robot.planar, centre_admissible=result.admissible
        )


def _progress(total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc="search", unit="path", file=sys.stderr, disable=not enabled, leave=False)

"""The search itself: CMA-ES over the candidates, then the per-sample follower's verdict on the best of them."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.model import attitude as att
from ffsr_pin.model.pointing import margins_deg
from ffsr_pin.model.reach import arm_reach, halton_joint_angles
from ffsr_pin.planners.keepout import KeepOut, body_box
from ffsr_pin.planners.search.pool import GenerationScorer, scoring_workers
from ffsr_pin.planners.search.result import SearchResult
from ffsr_pin.planners.search.scorer import Scores, check_engine, decode
from ffsr_pin.planners.search.settings import SearchSettings, SearchSpec
from ffsr_pin.planners.search.shells import piw_waypoints
from ffsr_pin.planners.search.verdict import Ahead
from ffsr_pin.problem import robot_urdf_text
from ffsr_pin.processes import pool_size

if TYPE_CHECKING:
    from ffsr_pin.analysis.robustness import RobustnessRadius
    from ffsr_pin.problem import Problem

ROOM_SAMPLES = 512
"""Joint configurations (a Halton sequence) at which the end-effector is looked for outside the keep-out volume."""
VERIFIED = 8
"""Best candidates followed again by the per-sample follower, best first, until one is admissible."""
SIGMA_FRACTION = 0.3
"""CMA-ES's initial step: this fraction of the line's length for the waypoints."""
ATTITUDE_SIGMA = 1.0
"""[rad] CMA-ES's initial step of the start attitude (θ0, or the rotation vector)."""
REPAIR_WEIGHT = 1.0
"""CMA-ES is told a repaired candidate's score (:mod:`~ffsr_pin.planners.search.repair`) less this times the squared
distance of the repair (in lengths of the line), as Hansen et al. (2009) do: samples that the repair maps onto
the same path rank by how far outside the limit they lie, so the distribution does not drift out along them;
a repair of 0.1 |AB| costs 0.01, below what the scores resolve."""
STALL_GENERATIONS = 5
STALL_GAIN = 0.05
"""The search stops once an admissible candidate is known and the best score has gained less than this over the
last ``STALL_GENERATIONS`` generations: 0.05 |S0| is below what the scores resolve (the scoring tolerances move
a candidate's score by up to 0.06–0.22, :data:`~ffsr_pin.planners.search.scorer.SCORING_TOLERANCES`), so a
longer run would rank candidates on the integration's error. On Example 2's paper start (seed 1) the search
stops after 15 generations at a best score of 10.83; the whole budget of 40 generations gives 11.1."""


def make_spec(problem: Problem, settings: SearchSettings, quaternion: np.ndarray) -> SearchSpec:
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


def search_path(
    problem: Problem, quaternion: np.ndarray, settings: SearchSettings, progress: bool = True
) -> SearchResult:
    """Search a path from A to B admissible from ``quaternion`` (or from a searched start, ``any_attitude``)."""
    from ffsr_pin.planners.cmaes import load_cma

    cma = load_cma()

    started = time.perf_counter()
    spec = make_spec(problem, settings, quaternion)
    with Ahead(problem, spec, parallel=pool_size(settings.workers) > scoring_workers(settings)) as ahead:
        result, stopped = _search(problem, spec, cma, ahead, started, progress)
    result.stopped = stopped
    if settings.any_attitude and result.admissible:
        result.robustness = start_robustness(problem, result, settings.workers)
    return result


def _search(
    problem: Problem, spec: SearchSpec, cma, ahead: Ahead, started: float, progress: bool
) -> tuple[SearchResult, str]:
    """CMA-ES from the PIW guess, then the verification (the configured path's verdict from ``ahead``): (the
    result, why the search ended)."""
    settings = spec.settings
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
    bests: list[float] = []  # the best score after each generation
    bound = np.inf  # a score no candidate can exceed (from a given start: its own |S(A)|)
    stalled = certain = False
    bar = _progress(settings.evaluations, progress)
    try:
        with GenerationScorer(spec, problem) as scorer:
            while used < settings.evaluations and not es.stop():
                X = np.array(es.ask())
                take = min(len(X), settings.evaluations - used)
                scores = scorer(X[:take])
                used += take
                generations += 1
                archive_x.append(X[:take])
                archive.append(scores)
                if take == len(X):  # CMA-ES minimises; a repaired sample's score is its path's, less the penalty
                    es.tell(list(X), list(REPAIR_WEIGHT * scores.repair**2 - scores.score))
                best = max(float(np.max(a.score)) for a in archive)
                found = sum(int(a.admissible.sum()) for a in archive)
                bests.append(best)
                bar.update(take)
                bar.set_postfix_str(f"best score {best:+.3f}, admissible candidates {found}")
                bound = min(bound, scores.bound)
                best_admissible = max(
                    (float(np.max(a.score[a.admissible])) for a in archive if a.admissible.any()), default=-np.inf
                )
                certain = best_admissible >= bound  # an admissible candidate no other can beat
                stalled = (
                    found > 0 and len(bests) > STALL_GENERATIONS and best - bests[-1 - STALL_GENERATIONS] < STALL_GAIN
                )
                if certain or stalled:
                    break
        bar.close()
    except BaseException:
        bar.close()
        raise
    X = np.concatenate(archive_x)
    scores = Scores.concatenate(archive)
    result = _verify(problem, spec, X, scores, used, generations, started, ahead)
    if certain:
        return result, "converged (best score at its bound: the start's own |S|)"
    if stalled:
        return result, f"converged (best score gained < {STALL_GAIN:g} in {STALL_GENERATIONS} generations)"
    return result, "budget" if used >= settings.evaluations else "converged (" + ", ".join(es.stop()) + ")"


def _verify(
    problem: Problem,
    spec: SearchSpec,
    X: np.ndarray,
    scores: Scores,
    used: int,
    generations: int,
    started: float,
    ahead: Ahead,
) -> SearchResult:
    """Follow the best candidates again with the per-sample follower; the first admissible one is the answer."""
    settings = spec.settings
    order = np.argsort(-scores.score, kind="stable")
    candidates = [k for k in order if scores.admissible[k]][:VERIFIED] or [int(order[0])]
    if int(order[0]) not in candidates:
        candidates.append(int(order[0]))
    points, quaternions = decode(spec, X)
    chosen = None
    for tried, k in enumerate(candidates, start=1):
        outcome = ahead.candidate(points[k], quaternions[k])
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
        baseline.update(ahead.baseline(outcome["joint_angles"], quaternions[k]))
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


def start_robustness(problem: Problem, result: SearchResult, workers: int = 1) -> RobustnessRadius:
    """The robustness radius δ [deg] of the found start on the found path (:mod:`ffsr_pin.analysis.robustness`):
    every attitude within δ of it is admissible on that path (judged by the batched engine, as a scan's)."""
    from ffsr_pin.analysis.lookahead import LookaheadVerdicts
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
        verdicts = LookaheadVerdicts(classifier)  # each round on one process, its guessed successor on another
        try:
            return robustness_radius(
                verdicts,
                result.quaternion,
                problem.robot.planar,
                centre_admissible=result.admissible,
                ahead=verdicts.ahead,
            )
        finally:
            verdicts.close()


def _progress(total: int, enabled: bool):
    """The search's progress bar (:func:`ffsr_pin.progress.progress_bar`: no monitor thread, shown or not, so that
    :class:`~ffsr_pin.processes.CallBeside` forks)."""
    from ffsr_pin.progress import progress_bar

    return progress_bar(enabled, total=total, desc="search", unit="path")

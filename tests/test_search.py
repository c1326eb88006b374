"""``ffsr search`` and the engine's one path per sample: the batched follower against the per-sample one on
random candidate paths, the paper's two examples searched from a start whose line meets a DS, bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ffsr_pin.cli import main
from ffsr_pin.model import attitude as att
from ffsr_pin.paths import Spline
from ffsr_pin.paths.batched import BatchedSplines

PAPER_EPS0 = [0.2, 0.5, 0.3, -0.7874]
"""Example 2's start of section V, from which the line meets S_in = 0 at 0.568 of the way."""


def run_json(capsys, *argv) -> dict:
    status = main([*argv, "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out)


def test_batched_and_per_sample_followers_classify_random_paths_alike(example1):
    """128 random splines through two free waypoints around Example 1's line, from θ0 = 150°: the batched
    engine, each sample on its own path, classifies them as the per-sample follower (accurate.PathFollower, with
    a scan's tolerances, which classify as the accurate ones do) does."""
    from ffsr_pin.analysis.classify import SCAN_SUBSTEPS, SCAN_TOLERANCES
    from ffsr_pin.follow.engine.integrator import BatchFollower
    from ffsr_pin.model.reach import arm_reach
    from ffsr_pin.problem import build_follower

    problem = example1
    quaternion = att.planar_quaternion(np.radians(150.0))
    q0 = problem.start_joint_angles(quaternion)
    A, B = problem.path.start, problem.path.end
    rng = np.random.default_rng(7)
    interior = A + np.outer([1 / 3, 2 / 3], B - A)
    points = np.concatenate(
        [np.tile(A, (400, 1, 1)), interior + rng.normal(scale=0.7, size=(400, 2, 2)), np.tile(B, (400, 1, 1))], axis=1
    )
    reach = arm_reach(problem.follower.mm)
    radii = np.linalg.norm(BatchedSplines(points, 10.0).samples(200), axis=2)
    inside = np.all((radii > reach.inner + 1e-3) & (radii < reach.outer - 1e-3), axis=1)
    points = points[inside][:128]
    assert len(points) == 128
    engine = BatchFollower(problem.follower)
    batch = engine.follow(
        np.tile(q0, (128, 1)), np.tile(quaternion, (128, 1)), paths=BatchedSplines(points, 10.0), stop_at_margin=True
    )
    accurate = []
    for p in points:
        follower = build_follower(
            problem.config,
            problem.robot,
            Spline(p, 10.0),
            SCAN_TOLERANCES,
            dict(substeps=SCAN_SUBSTEPS, diagnostics=False),
        )
        result = follower.follow(q0, quaternion, stop_at_margin=True)
        accurate.append((result.admissible, result.min_abs_measure))
    admissible = np.array([a for a, _ in accurate])
    assert 15 <= admissible.sum() <= 113  # both classes well represented (30 to 226 of 256 before)
    disagree = np.flatnonzero(admissible != batch.admissible)
    assert disagree.size == 0, [(points[k].tolist(), accurate[k], batch.min_abs_measure[k]) for k in disagree]
    # where both go on to B (admissible), min |S| agrees to the sampling of each: the engine samples |S| 3 times
    # a step (and the vertex of a parabola through them), the follower 12 times a step of its own
    both = admissible & batch.admissible
    np.testing.assert_allclose(batch.min_abs_measure[both], [m for (a, m) in accurate if a], rtol=2e-2)


def _independent_follow(problem, out: dict) -> tuple:
    """The found path followed by the per-sample follower (accurate tolerances) from the reported start."""
    from ffsr_pin.problem import build_follower

    path = Spline(out["path"]["points"], out["path"]["duration"])
    quaternion = np.array(out["start"]["quaternion"])
    q0 = problem.start_joint_angles(quaternion)
    np.testing.assert_allclose(q0, out["start"]["q"], atol=1e-6)
    return build_follower(problem.config, problem.robot, path, None, {}).follow(q0, quaternion), path


@pytest.mark.parametrize(
    "name, attitude, evaluations, workers",
    [
        ("example1", ["--theta0", "150"], 960, "1"),
        ("example2", ["--quat", *map(str, PAPER_EPS0)], 96, "2"),  # a generation split over two processes
    ],
)
def test_search_finds_an_admissible_spline_where_the_line_meets_a_ds(
    capsys, tmp_path, root, request, name, attitude, evaluations, workers
):
    problem = request.getfixturevalue(name)
    config = root / "configs" / f"{name}.yaml"
    found, figure = tmp_path / "found.yaml", tmp_path / "found.png"
    out = run_json(
        capsys,
        "search",
        str(config),
        *attitude,
        "--no-progress",
        "--evaluations",
        str(evaluations),
        "--yaml",
        str(found),
        "--workers",
        workers,
        "--plot",
        str(figure),
    )
    assert figure.stat().st_size > 10_000 and out["plot"] == str(figure)
    assert out["baseline"]["admissible"] is False and out["baseline"]["stop_reason"] == "singularity"
    assert out["admissible"] is True and out["path"]["type"] == "spline"
    points = np.array(out["path"]["points"])
    np.testing.assert_allclose(points[0], problem.path.start)
    np.testing.assert_allclose(points[-1], problem.path.end)
    assert out["path"]["length"] <= 2.0 * problem.path.length
    assert out["evaluations"] <= evaluations and out["margin"] == pytest.approx(
        out["min_abs_measure"] - abs(problem.follower.margin)
    )
    result, path = _independent_follow(problem, out)
    assert result.admissible and result.min_abs_measure == pytest.approx(out["min_abs_measure"], rel=1e-6)
    assert path.length == pytest.approx(out["path"]["length"], rel=1e-9)
    followed = run_json(capsys, "follow", str(found))
    assert followed["admissible"] is True
    assert followed["min_abs_measure"] == pytest.approx(out["min_abs_measure"], rel=1e-6)
    scanned = run_json(
        capsys, "scan", str(found), "--samples", "4", "--workers", "1", "--no-progress", "--no-robustness"
    )
    assert scanned["path"]["type"] == "spline" and scanned["samples"] == 4


def test_no_admissible_path_within_budget_is_an_answer(capsys, root):
    """A length limit of the line's own length leaves no admissible curve from θ0 = 150°: exit 0, the best one."""
    out = run_json(
        capsys,
        "search",
        str(root / "configs/example1.yaml"),
        "--theta0",
        "150",
        "--no-progress",
        "--evaluations",
        "24",
        "--max-length-ratio",
        "1",
        "--workers",
        "1",
    )
    assert out["admissible"] is False and out["evaluations"] == 24
    assert len(out["path"]["points"]) == 4 and np.isfinite(out["engine_score"])
    assert "margin" in out and "min_abs_measure" in out


def test_any_attitude_reports_the_robustness_radius(capsys, root):
    out = run_json(
        capsys,
        "search",
        str(root / "configs/example1.yaml"),
        "--any-attitude",
        "--no-progress",
        "--evaluations",
        "48",
        "--waypoints",
        "1",
        "--workers",
        "1",
    )
    assert out["admissible"] is True
    assert out["robustness_deg"] > 0.0 and "theta0_deg" in out["start"]


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--waypoints", "0"], "--waypoints"),
        (["--waypoints", "1000"], "--waypoints"),
        (["--evaluations", "0"], "--evaluations"),
        (["--theta0", "150", "--any-attitude"], "--any-attitude"),
        (["--theta0", "150", "--clearance", "5"], "leaves no room"),
    ],
)
def test_bad_input_is_one_line_and_status_2(capsys, root, argv, words):
    try:
        status = main(["search", str(root / "configs/example1.yaml"), "--no-progress", *argv])
    except SystemExit as usage:  # argparse's usage errors leave main() this way, with their status
        status = usage.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and words in err, err


def test_a_start_out_of_reach_is_refused(capsys, tmp_path, root):
    text = (root / "configs/example1.yaml").read_text().replace("start: [2.0, 0.0]", "start: [4.0, 0.0]")
    text = text.replace("../robots/", f"{root}/robots/")
    config = tmp_path / "far.yaml"
    config.write_text(text)
    assert main(["search", str(config), "--theta0", "150", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "out of reach" in err and "path.start" in err, err


def test_a_start_outside_a_pointing_cone_is_refused(capsys, root):
    """Every path starts at that attitude, so none can keep the antenna in its cone."""
    assert (
        main(["search", str(root / "configs/example2_pointing.yaml"), "--quat", *map(str, PAPER_EPS0), "--no-progress"])
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pointing limit 'antenna'" in err[0], err


def test_the_first_guess_moves_the_lines_waypoints_into_the_piw(example1):
    """CMA-ES's mean starts in the PIW annulus of Example 1 (Fig. 4a): each waypoint of the line that lies in the
    PDW moves along its radius about the CM into the PIW, one already there stays, and directions do not change."""
    from ffsr_pin.analysis.workspace import planar_workspace
    from ffsr_pin.planners.search import piw_waypoints

    ((a, b),) = planar_workspace(example1).piw
    start, end = np.asarray(example1.path.start), np.asarray(example1.path.end)
    line = start + np.outer([0.1, 1 / 3, 2 / 3], end - start)
    moved = piw_waypoints(example1, line)
    radii, moved_radii = np.linalg.norm(line, axis=1), np.linalg.norm(moved, axis=1)
    assert a <= radii[0] <= b and np.array_equal(moved[0], line[0])  # near A, in the PIW already
    assert np.all(radii[1:] < a) and np.all((a < moved_radii) & (moved_radii < b))  # the middle: moved out of the PDW
    np.testing.assert_allclose(moved / moved_radii[:, None], line / radii[:, None], atol=1e-12)


def test_candidates_that_cannot_be_followed_fall_in_their_named_tiers(example1):
    """The scorer's tiers rank a candidate that cannot be followed below every followed one: a waypoint on A (no
        path) scores ScoreTier.DEGENERATE, one just outside the reach OUT_OF_REACH minus its excess over |AB|, and the line's
    own middle a margin, above both."""
    from ffsr_pin.planners.search import CandidateScorer, ScoreTier, SearchSettings, make_spec

    assert ScoreTier.DEGENERATE < ScoreTier.OUT_OF_REACH < ScoreTier.NO_MEASURE < ScoreTier.STOPPED
    spec = make_spec(example1, SearchSettings(waypoints=1, workers=1), att.planar_quaternion(np.radians(10.0)))
    outside = 0.1  # [m] beyond the outer radius of the reach, along A's direction
    beyond = spec.start / np.linalg.norm(spec.start) * (spec.reach.outer + outside)
    middle = (spec.start + spec.end) / 2.0  # the line's own middle: followed, its score is a margin
    scores = CandidateScorer(spec)(np.array([spec.start, beyond, middle]))
    assert scores.score[0] == ScoreTier.DEGENERATE and not scores.admissible[0]
    assert ScoreTier.DEGENERATE < scores.score[1] < ScoreTier.OUT_OF_REACH  # its excess: at least 0.1 m over |AB|
    assert scores.score[2] > ScoreTier.OUT_OF_REACH and np.isfinite(scores.min_abs_measure[2])


def test_no_candidate_from_a_given_start_scores_above_the_bound_the_search_stops_at(example1, example2):
    """The search stops once its best score reaches Scores.bound, so no candidate may exceed it: 48 random
    splines about each example's line (the scorer's own tolerances), from the start whose line meets a DS; and
    Example 1 from θ0 = 150° reaches it in two generations (min |S| on the found path is the start's own)."""
    from ffsr_pin.planners.search import CandidateScorer, SearchSettings, make_spec

    rng = np.random.default_rng(5)
    starts = {
        "example1": att.planar_quaternion(np.radians(150.0)),
        "example2": np.array(PAPER_EPS0) / np.linalg.norm(PAPER_EPS0),
    }
    for problem in (example1, example2):
        name = "example1" if problem is example1 else "example2"
        spec = make_spec(problem, SearchSettings(workers=1), starts[name])
        line = spec.start + np.outer([1 / 3, 2 / 3], spec.end - spec.start)
        X = line.ravel() + 0.3 * spec.line_length * rng.normal(size=(48, line.size))
        scores = CandidateScorer(spec, problem)(X)
        measure_at_start = abs(problem.follower.measure(spec.joint_angles))
        assert scores.bound == pytest.approx((measure_at_start - abs(problem.follower.margin)) / spec.scale, rel=1e-9)
        assert np.isfinite(scores.min_abs_measure).sum() > 24 and np.all(scores.score <= scores.bound)
    # Example 1: the PIW guess already keeps |S| above its start value, so the best is certain at once
    from ffsr_pin.planners.search import search_path

    result = search_path(example1, starts["example1"], SearchSettings(workers=1), progress=False)
    assert result.admissible and result.generations == 2 and "bound" in result.stopped
    assert result.min_abs_measure == pytest.approx(abs(example1.follower.measure(result.joint_angles)), rel=1e-6)


@pytest.mark.parametrize("kind", ["spline", "polyline"])
def test_an_over_long_candidate_is_shrunk_toward_the_line_onto_the_length_limit(kind):
    """The repair (planners/search/repair.py): each over-long path comes back to the limit, as the single path's own
    length (Path.length, the per-sample follower's path) measures it, and no further (a little more of its
    deviation from the line is beyond the limit); a path within the limit keeps its waypoints."""
    from ffsr_pin.paths.batched import BATCHED_TYPES
    from ffsr_pin.planners.search.repair import fit_length

    rng = np.random.default_rng(3)
    start, end = np.array([1.0, 0.0, 0.0]), np.array([-0.5, 0.8, 0.3317])
    line = start + np.linspace(0.0, 1.0, 4)[:, None] * (end - start)
    points = np.repeat(line[None], 32, axis=0)
    points[:, 1:-1] += rng.normal(scale=0.6, size=(32, 2, 3))
    limit = 2.0 * np.linalg.norm(end - start)
    before = BATCHED_TYPES[kind](points, 10.0).lengths()
    fitted, shrink = fit_length(kind, points, 10.0, limit)
    over = before > limit
    assert 4 <= over.sum() <= 28  # both kinds of candidate are checked
    np.testing.assert_array_equal(fitted[~over], points[~over])
    assert np.all(shrink[~over] == 1.0) and np.all((shrink[over] > 0.0) & (shrink[over] < 1.0))
    np.testing.assert_allclose(fitted[:, [0, -1]], points[:, [0, -1]])  # A and B stay
    single = np.array([BATCHED_TYPES[kind](fitted[b][None], 10.0).path(0).length for b in range(32)])
    assert np.all(single < limit)  # strictly: the answer's own length is checked against the limit
    np.testing.assert_allclose(single[over], limit, rtol=1e-6)
    further = line + np.minimum(shrink[over] + 1e-6, 1.0)[:, None, None] * (points[over] - line)
    assert np.all(BATCHED_TYPES[kind](further, 10.0).lengths() > limit)


def test_the_configured_paths_verdict_followed_ahead_on_a_spare_core_is_the_sequential_one(example2, monkeypatch):
    """With a core to spare (planners/search/verdict.py), the configured path's verdict from the given start is
    computed in a forked child while the search goes on, and the candidates' when it ends: the answer and every
    number of it are those of the search that computes them all afterwards, in the caller."""
    import ffsr_pin.processes
    from ffsr_pin.planners.search import SearchSettings, search_path
    from ffsr_pin.processes import CallBeside

    # two cores as the search counts them, whatever this machine has: on one core the child would still fork and
    # follow (only slower), so the comparison runs everywhere instead of being skipped
    monkeypatch.setattr(ffsr_pin.processes, "available_cores", lambda: 2)
    from tqdm import tqdm

    if tqdm.monitor is not None:  # an earlier test's progress bars left tqdm's thread: ffsr search runs only its own
        tqdm.monitor.exit()
        tqdm.monitor = None
    monkeypatch.setattr(tqdm, "monitor_interval", 0)
    forked: list[str] = []
    fork = CallBeside._fork
    monkeypatch.setattr(CallBeside, "_fork", lambda self: (forked.append(self.function.__name__), fork(self))[1])
    start = np.array(PAPER_EPS0) / np.linalg.norm(PAPER_EPS0)
    answers = []
    for workers in (1, 2):
        result = search_path(example2, start, SearchSettings(workers=workers, evaluations=120), progress=False)
        out = result.to_json()
        out.pop("seconds"), out["settings"].pop("workers", None)
        answers.append(out)
    assert forked == ["configured_path"]
    assert answers[0] == answers[1]
    assert answers[0]["admissible"] is True and answers[0]["baseline"]["stop_reason"] == "singularity"

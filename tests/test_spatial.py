"""Section V: margin surface (eq 34), tangency (eq 36), tangent attitudes, initial attitudes, robust start."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.errors import ConfigError
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.model import attitude as att
from ffsr_pin.model.momentum import singularity_measure
from ffsr_pin.planners import spatial

PAPER_TANGENT_Q3 = -2.9417
PAPER_TANGENT = att.normalised(np.array([0.0697, -0.4808, -0.3066, -0.8186]))
EXACT_TANGENT = att.normalised(np.array([0.0648, -0.4820, -0.3108, -0.8166]))
PAPER_INITIAL = att.normalised(np.array([0.0431, -0.3657, -0.3598, -0.8573]))


def degrees_apart(a, b) -> float:
    return float(np.degrees(att.same_attitude_distance(att.normalised(np.asarray(a)), b)))


@pytest.fixture(scope="module")
def plan(example2):
    return spatial.plan_spatial(example2, recommend=False)


@pytest.fixture(scope="module")
def paper_solution(plan):
    return min(plan.solutions, key=lambda s: degrees_apart(s.tangent.quaternion, PAPER_TANGENT))


def test_in_plane_measure_has_the_form_of_eq34(example2):
    mm = example2.follower.mm
    f0, f1, f2 = spatial.in_plane_coefficients(mm, 0.1, 2.3)
    for q1, q3 in [(0.1, -2.9417), (1.7, 0.4), (-2.5, 2.0)]:
        S = singularity_measure(mm, "in_plane", np.array([q1, 2.3, q3]))
        assert S == pytest.approx(f0 + f1 * np.sin(q3) + f2 * np.cos(q3), rel=1e-10)


def test_margin_q3_closed_form_and_numeric(example2):
    f = example2.follower
    roots = spatial.margin_q3(f, 0.1, 2.3)
    assert min(abs(r - PAPER_TANGENT_Q3) for r in roots) < 1e-3
    for r in roots:
        assert f.measure(np.array([0.1, 2.3, r])) == pytest.approx(f.margin, abs=1e-9)
    # Another measure has no closed form: solved by bracketing, with the same defining property.
    other = PathFollower(f.robot, f.path, "augmented", margin=5000.0)
    numeric = spatial.margin_q3(other, 0.1, 2.3)
    assert numeric
    for r in numeric:
        assert other.measure(np.array([0.1, 2.3, r])) == pytest.approx(5000.0, abs=1e-6)
    # The numeric route agrees with the closed form on the in_plane measure.
    np.testing.assert_allclose(sorted(spatial.margin_q3(f, 0.1, 2.3, closed_form=False)), sorted(roots), atol=1e-10)


def test_measure_gradient_against_finer_differences(example2):
    f, q = example2.follower, np.array([0.1, 2.3, -2.9417])
    g = spatial.measure_gradient(f, q)
    assert abs(g[0]) < 1e-6  # S of eq (34) does not depend on q1
    f0, f1, f2 = spatial.in_plane_coefficients(f.mm, 0.1, 2.3)
    assert g[2] == pytest.approx(f1 * np.cos(q[2]) - f2 * np.sin(q[2]), rel=1e-7)


def test_paper_tangent_solution(example2, paper_solution):
    s = paper_solution
    assert abs(s.tangent.joint_angles[2] - PAPER_TANGENT_Q3) < 1e-3
    np.testing.assert_allclose(s.tangent.joint_angles[:2], [0.1, 2.3])
    # Exact tangency, checked with a fresh gradient (a different step) and the rates of eq (8).
    f, q = example2.follower, s.tangent.joint_angles
    h = 1e-5
    gradient = np.array([(f.measure(q + h * e) - f.measure(q - h * e)) / (2 * h) for e in np.eye(3)])
    qdot, _ = f.rates(s.tangent.fraction, q, s.tangent.quaternion)
    assert abs(gradient @ qdot) / (np.linalg.norm(gradient) * np.linalg.norm(qdot)) < 1e-6
    # On the path line AB (eqs 28–29) and at the margin.
    ee = f.ee_inertial(q, s.tangent.quaternion)
    assert f.path.distance_to_line(ee) < 1e-9
    assert f.measure(q) == pytest.approx(f.margin, abs=1e-9)
    assert np.linalg.norm(ee - f.path.start) == pytest.approx(0.654, abs=1e-3)
    assert degrees_apart(PAPER_TANGENT, s.tangent.quaternion) < 1.5
    assert degrees_apart(EXACT_TANGENT, s.tangent.quaternion) < 0.05
    # Integrated back to A: the paper's initial attitude, on the configured branch, admissible.
    assert degrees_apart(PAPER_INITIAL, s.initial_quaternion) < 2.0
    assert s.on_branch and s.admissible and s.reached
    assert s.min_abs_measure == pytest.approx(5.0, abs=2e-3)
    assert f.path.distance_to_line(f.ee_inertial(s.initial_q, s.initial_quaternion)) < 1e-7


def test_every_solution_is_a_tangency_on_the_path(example2, plan):
    assert len(plan.solutions) >= 2
    for s in plan.solutions:
        assert abs(s.tangent.cosine) < 1e-9
        assert s.tangent.path_distance < 1e-9
        assert 0.0 <= s.tangent.fraction <= 1.0
    # No duplicate attitudes (q ≡ −q) at one configuration.
    for i, a in enumerate(plan.solutions):
        for b in plan.solutions[i + 1 :]:
            same_q = np.allclose(a.tangent.joint_angles, b.tangent.joint_angles)
            assert not same_q or att.same_attitude_distance(a.tangent.quaternion, b.tangent.quaternion) > 1e-6
    payload = plan.to_json()
    assert set(payload["solutions"][0]) >= {
        "tangent_q",
        "tangent_quaternion",
        "initial_q",
        "initial_quaternion",
        "admissible",
        "min_abs_measure",
    }
    assert "tangent q" in plan.table()


def test_recommended_start_is_admissible_and_beats_the_paper(example2):
    paper = example2.follow_from_attitude(PAPER_INITIAL)
    best = spatial.most_robust_attitude(example2, samples=64, starts=1, evaluations=25, workers=2)
    assert best.admissible
    assert best.min_abs_measure >= paper.min_abs_measure
    assert best.min_abs_measure >= best.scan_best - 0.05  # refinement never loses the scan's best
    check = example2.follow_from_attitude(best.initial_quaternion)
    assert check.min_abs_measure == pytest.approx(best.min_abs_measure, rel=1e-9)
    assert all(c.holds(best.initial_q) for c in example2.branch)
    # Its robustness radius: the attitude just outside it is inadmissible (test_robustness samples inside).
    radius = best.robustness
    assert radius is not None and 0.0 < radius.degrees < 180.0
    assert set(best.to_json()) >= {"robustness_deg", "robustness_directions"}


def test_the_robust_starts_radius_with_its_rounds_guessed_ahead_is_the_plain_search():
    """StartRobustness submits the k-section's first round and its guess (the round after, were every shell to
    pass) before the search runs, each round one batch for one process, and each later round's guess beside it:
    the radius, its shells and the failing attitude are those of robustness_radius asking every round itself; no
    batch is classified twice, and the rounds the search asked for whose guess was right came from that batch."""
    from types import SimpleNamespace

    from ffsr_pin.analysis.robustness import robustness_radius
    from ffsr_pin.analysis.scan import nearest_failing_deg
    from ffsr_pin.model.so3 import so3_grid
    from ffsr_pin.planners.robust_start import StartRobustness

    centre = att.normalised(np.array([0.1, -0.4, -0.3, -0.85]))
    lobe = att.normalised(np.array([0.5, 0.2, -0.1, 0.8]))  # admissible: within 50° of the centre, or of this lobe

    def verdict(q: np.ndarray) -> bool:
        return min(degrees_apart(q, centre), degrees_apart(q, lobe) + 20.0) < 50.0

    class Classifier:
        submitted: list[bytes] = []
        cancelled: list[bytes] = []

        def submit_whole(self, quaternions):  # one batch for one process
            key = np.asarray(quaternions).tobytes()
            self.submitted.append(key)
            samples = [SimpleNamespace(admissible=verdict(q)) for q in quaternions]
            return SimpleNamespace(result=lambda: samples, cancel=lambda: self.cancelled.append(key))

    scanned = [SimpleNamespace(quaternion=q, admissible=verdict(q)) for q in so3_grid(128)]
    classifier = Classifier()
    ahead = StartRobustness(classifier, scanned, centre)
    assert len(classifier.submitted) == 2  # the first round and its guess, submitted at once
    radius = ahead.radius()
    upper = nearest_failing_deg(
        np.array([s.quaternion for s in scanned]), np.array([s.admissible for s in scanned]), centre
    )
    asked: list[bytes] = []

    def plain_verdicts(quaternions):
        asked.append(np.asarray(quaternions).tobytes())
        return np.array([verdict(x) for x in quaternions])

    plain = robustness_radius(plain_verdicts, centre, planar=False, upper_deg=upper, centre_admissible=True)
    assert (radius.degrees, radius.shells, radius.outside_deg) == (plain.degrees, plain.shells, plain.outside_deg)
    assert np.array_equal(radius.outside, plain.outside)
    assert len(set(classifier.submitted)) == len(classifier.submitted)  # no batch twice
    assert set(asked) <= set(classifier.submitted)  # every round asked for was classified, by its own batch
    # the first round, and at least one guessed right; every other batch a wrong guess, cancelled
    assert ahead.verdicts.answered_ahead >= 2 and ahead.verdicts.rounds == len(classifier.submitted)
    assert set(classifier.cancelled) == set(classifier.submitted) - set(asked) and classifier.cancelled
    assert 40.0 < radius.degrees < 50.0


@pytest.mark.parametrize("beside", ["child", "thread"])
def test_the_whole_plan_integrates_section_v_beside_the_robust_start_with_the_same_results(
    plan, beside, monkeypatch, request
):
    """plan_spatial finds and integrates the tangent states in a forked child, which then follows the recommended
    start (or, where nothing can be forked, a thread, the start followed here) while the robust start drives its
    pool; the states, verdicts and min |S| are those of the section V plan alone, and the recommendation, its
    radius included, that of the robust start alone (same scan, same search)."""
    from conftest import ROOT

    import ffsr_pin.planners.beside as beside_module
    import ffsr_pin.processes
    from ffsr_pin.config import load_config
    from ffsr_pin.problem import Problem
    from ffsr_pin.processes import CallBeside

    monkeypatch.setattr(ffsr_pin.processes, "available_cores", lambda: 2)  # any machine: two processes
    made: list[CallBeside] = []

    def recorded(*call, **options) -> CallBeside:
        made.append(CallBeside(*call, **options) if beside == "child" else CallBeside(*call, parallel=False))
        return made[-1]

    monkeypatch.setattr(beside_module, "CallBeside", recorded)
    problem = Problem.from_config(load_config(ROOT / "configs" / "example2.yaml"))
    whole = spatial.plan_spatial(problem)
    assert len(made) == 1 and (made[0].forked if beside == "child" else not made[0].forked)
    assert [s.to_json() for s in whole.solutions] == [s.to_json() for s in plan.solutions]
    assert whole.skipped == plan.skipped  # the tangent states, found beside too
    alone = spatial.most_robust_attitude(
        problem,
        samples=problem.config.plan.samples,
        starts=problem.config.plan.starts,
        evaluations=problem.config.plan.evaluations,
        workers=problem.config.scan.workers,
    )
    assert whole.recommendation.to_json() == alone.to_json()


def test_plan_grid_from_configuration(example2):
    import dataclasses

    from ffsr_pin.config import parse_config

    def with_plan(raw_plan):
        raw = {**example2.config.raw, "plan": raw_plan}
        config = parse_config(raw, example2.config.source, example2.config.folder)
        return dataclasses.replace(example2, config=config)

    grid = spatial.plan_grid(example2)
    assert grid[0] == (0.1, 2.3) and len(grid) == 6  # configs/example2.yaml: the paper's point first
    without = {k: v for k, v in example2.config.raw.items() if k != "plan"}
    default = spatial.plan_grid(
        dataclasses.replace(example2, config=parse_config(without, "x.yaml", example2.config.folder))
    )
    assert len(default) == 24 and len({q1 for q1, _ in default}) == 6  # no paper numbers: a generic grid
    assert spatial.plan_grid(with_plan({"q1": [0.0, 0.5], "q2": 2.0})) == [(0.0, 2.0), (0.5, 2.0)]
    with pytest.raises(ConfigError, match="plan.q2"):
        with_plan({"q2": ["x"]})
    with pytest.raises(ConfigError, match="unknown key plan.q4"):
        with_plan({"q4": [1.0]})
    with pytest.raises(ConfigError, match="plan.samples must be a positive integer, got 'many'"):
        with_plan({"samples": "many"})


def test_tangency_with_momentum_gives_starts_on_the_boundary_of_a_local_scan(example2):
    """Section V with h_CM ≠ 0 (the rates of eq 8 include D⁻¹R0ᵀh, the path is timed by eq 31), untested before.

    Each tangent start, followed forward, touches |S| = |S0| where the tangency was found, and a local scan of
    attitudes 0.2° either side of it (rotations about random axes) has one admissible and one inadmissible end
    on every axis: the start lies on the boundary of the admissible set. The tangency computed for h = 0, followed
    with the momentum, misses the margin by far, so the check sees the momentum.
    """
    from ffsr_pin.config import parse_config
    from ffsr_pin.model.so3 import quaternion_from_rotation_vector, quaternion_product
    from ffsr_pin.problem import Problem

    config = example2.config
    raw = {**config.raw, "momentum": [0.05, -0.03, 0.04], "plan": {"q1": [0.1], "q2": [2.3]}}
    problem = Problem.from_config(parse_config(raw, "example2 with h_CM", config.folder))
    margin = abs(problem.follower.margin)
    starts = [s for s in spatial.plan_spatial(problem, recommend=False).solutions if s.reached and s.on_branch]
    assert len(starts) >= 2
    rng = np.random.default_rng(0)
    for s in starts:
        forward = problem.follower.follow(s.initial_q, s.initial_quaternion)
        k = int(np.argmin(np.abs(forward.measures)))
        assert abs(forward.measures[k]) == pytest.approx(margin, abs=1e-3)  # sampled minimum, ACCURATE substeps
        assert forward.fractions[k] == pytest.approx(s.tangent.fraction, abs=0.01)
    best = min(starts, key=lambda s: abs(s.min_abs_measure - margin))
    for axis in rng.normal(size=(4, 3)):
        gaps = []
        for sign in (1.0, -1.0):
            turned = quaternion_product(
                quaternion_from_rotation_vector(sign * np.radians(0.2) * axis / np.linalg.norm(axis)),
                best.initial_quaternion,
            )
            gaps.append(problem.follow_from_attitude(turned).min_abs_measure - margin)
        assert gaps[0] * gaps[1] < 0, gaps
    still = Problem.from_config(parse_config({**raw, "momentum": [0.0, 0.0, 0.0]}, "example2", config.folder))
    for s in spatial.plan_spatial(still, recommend=False).solutions:
        if s.reached and s.on_branch:
            assert abs(problem.follower.follow(s.initial_q, s.initial_quaternion).min_abs_measure - margin) > 0.1


def test_the_plan_says_which_grid_points_gave_no_tangent_state(example2):
    """Example 2's grid: q2 = 1.6 puts S on the margin but no attitude there makes the line tangent."""
    from ffsr_pin.planners.spatial import plan_spatial

    plan = plan_spatial(example2, recommend=False)
    skipped = plan.to_json()["skipped"]
    assert [(p["q1"], p["q2"]) for p in skipped] == [(q1, 1.6) for q1 in (0.1, 1.2, -1.0)]
    assert all(p["why"] == "no attitude makes the path tangent there" for p in skipped)
    assert {round(float(s.tangent.joint_angles[1]), 6) for s in plan.solutions} == {2.3}
    assert "(q1, q2) = (0.1, 1.6): no tangent state" in plan.table()


def test_the_start_sent_to_section_vs_child_is_small_and_never_waits_for_its_reader():
    """Only the attitude and two numbers cross the pipe (the scan's samples, 100 kB for 512, stay here): a write
    under the pipe's 64 KiB buffer returns with no reader, so a child that died cannot hang the plan."""
    import threading
    from types import SimpleNamespace

    from ffsr_pin.planners.beside import StartChannel
    from ffsr_pin.planners.robust_start import SearchedStart

    scanned = [SimpleNamespace(quaternion=np.ones(4), admissible=True, min_abs_measure=1.0) for _ in range(5000)]
    searched = SearchedStart(np.array([0.0, 0.0, 0.0, 1.0]), 250, scanned, 59.6)
    channel = StartChannel()
    sender = threading.Thread(target=channel.send, args=(searched, True), daemon=True)
    sender.start()
    sender.join(timeout=10.0)
    assert not sender.is_alive()  # no reader, yet sent
    assert channel.receive() is searched  # here (the sending process): what was sent, whole
    quaternion, evaluations, scan_best = channel._receiving.recv()  # what the child reads
    assert np.array_equal(quaternion, searched.quaternion) and (evaluations, scan_best) == (250, 59.6)
    channel.close()

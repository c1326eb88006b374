"""Section IV planner (ffsr_pin.planners.planar) against the paper's Example 1, an independent scan, and other paths.

Paper numbers appear here only. Where the exact computation and the paper's print differ, the test says why.
"""

from __future__ import annotations

import io
from contextlib import redirect_stdout

import numpy as np
import pytest

from ffsr_pin.analysis.scan import scan_theta0
from ffsr_pin.config import load_config
from ffsr_pin.errors import FfsrError
from ffsr_pin.model import attitude as att
from ffsr_pin.model.planar_singularity import level_set_loops
from ffsr_pin.planners.planar import plan_planar, singularity_function
from ffsr_pin.problem import Problem

EXACT_EDGES = (80.45, 270.96)  # reproduced by an independent implementation (paper-facts.md)
PAPER_EDGES = (80.4, 270.9)  # printed, truncated to one decimal
PAPER_TANGENTS = [(0.550, -0.585, 2.932), (2.377, -1.030, 2.864)]
REPRODUCED_TANGENTS = [(0.5413, -0.5673, 2.9356), (2.3783, -1.0316, 2.8638)]
PAPER_THIRD = (2.028, -0.386, 2.982)


def angle_gap(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)


def scan_transitions(scan) -> list[tuple[float, float]]:
    """Pairs of neighbouring θ0 samples [deg] (cyclic) whose classes differ."""
    s = scan.samples
    return [
        (s[i].theta0_deg, s[(i + 1) % len(s)].theta0_deg)
        for i in range(len(s))
        if s[i].admissible != s[(i + 1) % len(s)].admissible
    ]


def assert_plan_agrees_with_scan(plan, scan):
    """Every plan edge lies between two scan samples of different class, and every such pair holds one edge."""
    transitions = scan_transitions(scan)
    edges = plan.edges_deg
    assert len(edges) == len(transitions), (edges, transitions)
    for a, b in transitions:
        width = (b - a) % 360.0
        inside = [e for e in edges if (e - a) % 360.0 <= width]
        assert len(inside) == 1, (a, b, edges)
    # and the classes agree: a sample's class is the plan's class at its θ0
    for sample in scan.samples:
        inad = any(((sample.theta0_deg - a) % 360.0) < ((b - a) % 360.0) for a, b in plan.inadmissible_deg)
        assert inad != sample.admissible, sample.theta0_deg


@pytest.fixture(scope="module")
def plan1(example1):
    return plan_planar(example1)


@pytest.fixture(scope="module")
def scan1(root):
    return scan_theta0(load_config(root / "configs" / "example1.yaml"), 720, workers=2, progress=False)


# -- eqs (12)–(14), (21) ---------------------------------------------------------------------------------------
def test_fitted_singularity_function_is_det_A(example1):
    function = singularity_function(example1)
    rng = np.random.default_rng(7)
    for q in rng.uniform(-np.pi, np.pi, size=(20, 2)):
        assert function(*q) == pytest.approx(example1.follower.measure(q), abs=1e-8)
    s_min, s_max = function.extremes()
    assert s_max == pytest.approx(149.26, abs=0.01)  # paper: "S_max ≈ 150"
    assert s_min == pytest.approx(-149.26, abs=0.01)


def test_margin_curves_and_their_slope(example1):
    """Points of eq (14) satisfy S = S0; eq (21)'s slope matches a finite difference along the curve."""
    function = singularity_function(example1)
    loops = level_set_loops(function, 5.0)
    assert loops
    for loop in loops:
        s = np.linspace(0.05, loop.span - 0.05, 9)
        q1, q2 = loop.point(s)
        for a, b in zip(q1, q2):
            assert example1.follower.measure(np.array([a, b])) == pytest.approx(5.0, abs=1e-7)
        h = 1e-6
        (a0, b0), (a1, b1) = [loop.point(x) for x in (0.3 - h, 0.3 + h)]
        assert function.margin_slope(*loop.point(0.3)) == pytest.approx((b1 - b0) / (a1 - a0), rel=1e-5)


def test_measure_not_of_eq12_form_is_refused(root):
    problem = Problem.from_config(load_config(root / "configs" / "example1.yaml"))
    problem.follower.measure_name = "generalized_jacobian"  # det S = det A / D(q2): not of eq (12)'s form
    with pytest.raises(FfsrError, match="eq \\(12\\)"):
        singularity_function(problem)


def test_spatial_robot_is_refused(example2):
    with pytest.raises(FfsrError, match="planar robots with 2 joints"):
        plan_planar(example2)


# -- Example 1 ------------------------------------------------------------------------------------------------
def test_example1_band(plan1):
    assert len(plan1.inadmissible_deg) == 1
    low, high = plan1.inadmissible_deg[0]
    assert abs(low - EXACT_EDGES[0]) < 0.3 and abs(high - EXACT_EDGES[1]) < 0.3
    assert abs(low - EXACT_EDGES[0]) < 0.01 and abs(high - EXACT_EDGES[1]) < 0.01  # in fact to the printed digits
    # The paper prints 80.4 and 270.9: the exact values truncated (not rounded) to one decimal.
    assert 0 <= low - PAPER_EDGES[0] < 0.1 and 0 <= high - PAPER_EDGES[1] < 0.1
    assert plan1.admissible_deg == [[high, low]]  # the rest, wrapping through 0°


def test_example1_tangent_configurations(example1, plan1):
    """Two tangencies bound the band; they match the paper's print to 3 decimals.

    paper-facts.md lists a "reproduced" first tangency (0.5413, −0.5673, 2.9356) that differs from the paper's
    (0.550, −0.585, 2.932) by 0.018 rad in q1. The configuration curve is very nearly parallel to S = 5 there
    (S stays within 0.01 of 5 over ~0.03 rad of q1), so where exactly it touches is ill-conditioned, but it is
    decidable: following the path both ways from the computed tangency S rises on both sides (a true
    minimum), while backwards from the "reproduced" point S falls below its value, so that point is not the
    tangency. Both integrate back to the same edge, 80.45°. The second tangency agrees with both sources.
    """
    edges = [c for c in plan1.candidates if c.status == "edge"]
    assert len(edges) == 2
    configs = np.array(plan1.tangent_configurations)
    follower = example1.follower
    for paper, reproduced in zip(PAPER_TANGENTS, REPRODUCED_TANGENTS):
        gaps = angle_gap(configs, paper).max(axis=1)
        found = configs[np.argmin(gaps)]
        assert gaps.min() < 2e-3, (found, paper)
        assert angle_gap(found, reproduced).max() < 0.02
        q, quat = found[1:], att.planar_quaternion(found[0])
        assert follower.measure(q) == pytest.approx(5.0, abs=1e-8)
        ee = follower.ee_inertial(q, quat)[:2]
        assert example1.path.distance_to_line(ee) < 1e-9
        sigma = example1.path.fraction_of(ee)
        for to in ("end", "start"):
            run = follower.follow(q, quat, start_fraction=sigma, to=to)
            assert run.measures.min() >= 5.0 - 1e-7  # tangent from above: S ≥ S0 on both sides
    # the second reproduced tangency is within 0.01 rad as well
    assert angle_gap(configs, REPRODUCED_TANGENTS[1]).max(axis=1).min() < 0.01
    # the "reproduced" first point is not a tangency: backwards from it S dips below its own value
    q, quat = np.array(REPRODUCED_TANGENTS[0][1:]), att.planar_quaternion(REPRODUCED_TANGENTS[0][0])
    sigma = example1.path.fraction_of(follower.ee_inertial(q, quat)[:2])
    back = follower.follow(q, quat, start_fraction=sigma, to="start")
    assert back.measures.min() < follower.measure(q) - 1e-3
    assert np.degrees(back.end.theta0) == pytest.approx(EXACT_EDGES[0], abs=0.05)


def test_example1_third_paper_solution_yields_no_edge(plan1):
    """The paper's first printed solution (2.028, −0.386, 2.982) "yields no valid result": going back it meets a DS."""
    near = [c for c in plan1.candidates if angle_gap([c.theta0, *c.joint_angles], PAPER_THIRD).max() < 0.01]
    assert len(near) == 1
    assert near[0].status == "singular going back"
    assert near[0].initial_theta0_deg is None


def test_path_constraint_is_eq26_with_the_sign_corrected(plan1, example1):
    """With x = tan(θ0/2), (L + (h2 − K h1)) x² − 2 (h1 + K h2) x + (L − (h2 − K h1)) = 0 holds at every
    tangency; the paper's printed eq (26) (middle term +2(h1 + K h2)x) does not."""
    form = example1.path.slope_form()
    K, L = form["K1"], form["L1"]
    for theta0, q1, q2 in plan1.tangent_configurations:
        h1, h2 = example1.follower.mm.terms(np.array([q1, q2])).ee[:2]  # eq (25) in the base frame
        x = np.tan(theta0 / 2)
        corrected = (L + (h2 - K * h1)) * x**2 - 2 * (h1 + K * h2) * x + (L - (h2 - K * h1))
        printed = (L + (h2 - K * h1)) * x**2 + 2 * (h1 + K * h2) * x + (L - (h2 - K * h1))
        assert abs(corrected) < 1e-8 * (1 + x * x)
        assert abs(printed) > 1e-3


def test_configuration_slope_is_eq19_with_eq18a_corrected(example1, plan1):
    """λ1 = g2/g1 (eq 19) from the model's D_i and barycentric a, b, c, with eq (18a) read as
    g1 = −D2(a cθ0 + b cθ1) + c(D0 + D1) cθ2 + K[−D2(a sθ0 + b sθ1) + c(D0 + D1) sθ2], equals the slope of the
    rates of eq (8)."""
    from ffsr_pin.planners.planar import TangencySolver

    mm = example1.follower.mm
    ee = lambda q: mm.terms(np.array(q, dtype=float)).ee[0]
    total, short = ee([0, 0]), ee([0, np.pi])  # a + b + c, a + b − c
    a_plus_b, c = (total + short) / 2, (total - short) / 2
    a = (ee([np.pi, 0]) + a_plus_b + c) / 2  # a − b − c
    b = a_plus_b - a
    K = example1.path.slope_form()["K1"]
    solver = TangencySolver(example1, singularity_function(example1))
    for theta0, q1, q2 in plan1.tangent_configurations + [[0.3, -0.4, 2.0], [4.0, 1.0, -1.5]]:
        terms = mm.terms(np.array([q1, q2]))
        D2 = terms.Dq[0, 1]
        D1 = terms.Dq[0, 0] - D2
        D0 = terms.D[0, 0] - terms.Dq[0, 0]
        t0, t1, t2 = theta0, theta0 + q1, theta0 + q1 + q2
        g1 = (
            -D2 * (a * np.cos(t0) + b * np.cos(t1))
            + c * (D0 + D1) * np.cos(t2)
            + K * (-D2 * (a * np.sin(t0) + b * np.sin(t1)) + c * (D0 + D1) * np.sin(t2))
        )
        g2 = (
            a * (D1 + D2) * np.cos(t0)
            - D0 * (b * np.cos(t1) + c * np.cos(t2))
            + K * (a * (D1 + D2) * np.sin(t0) - D0 * (b * np.sin(t1) + c * np.sin(t2)))
        )
        assert solver.configuration_slope(theta0, q1, q2) == pytest.approx(g2 / g1, rel=1e-8)


def test_example1_plan_agrees_with_720_sample_scan(plan1, scan1):
    assert len(scan1.samples) == 720
    assert_plan_agrees_with_scan(plan1, scan1)


def test_plan_cli_json(root, plan_json):
    from ffsr_pin.cli import main

    payload = plan_json("example1")  # ffsr plan configs/example1.yaml --json, run once a session
    assert len(payload["inadmissible_deg"]) == 1
    low, high = payload["inadmissible_deg"][0]
    assert abs(low - EXACT_EDGES[0]) < 0.3 and abs(high - EXACT_EDGES[1]) < 0.3
    assert payload["admissible_deg"] == [[high, low]]
    assert all(len(t) == 3 for t in payload["tangent_configurations"])
    out = io.StringIO()
    with redirect_stdout(out):
        assert main(["plan", str(root / "configs" / "example1.yaml")]) == 0
    assert "inadmissible theta0 at A" in out.getvalue()


@pytest.mark.parametrize("momentum", [(0.0, 0.0, 0.0), (0.0, 0.0, 20.0)])
def test_the_loops_sample_table_in_one_batch_is_the_point_by_point_one(tmp_path, root, momentum):
    """TangencySolver._table stacks eq (8) over a loop's points (the engine's BatchModel); point by point
    (_sample, the follower's rates) it must give the same θ±, w, ρ and f± to round-off, so the same brackets."""
    from ffsr_pin.planners.planar import TangencySolver

    config = load_config(write_config(tmp_path, root, (2.0, 0.0), (-1.0, 1.5), 5.0, "q2 > 0", momentum=momentum))
    problem = Problem.from_config(config)
    function = singularity_function(problem)
    solver = TangencySolver(problem, function)
    assert solver.batch is not None
    points = [
        loop.point(np.linspace(0.0, loop.span, 41))
        for level in (5.0, -5.0)
        for loop in level_set_loops(function, level)
    ]
    q1s, q2s = (np.concatenate([np.asarray(p[i], dtype=float) for p in points]) for i in (0, 1))
    batched = solver._table(q1s, q2s)
    single = np.array([solver._sample(a, b) for a, b in zip(q1s, q2s)])
    valid = np.abs(single[:, 2]) <= 1.0
    assert valid.any()
    assert np.array_equal(np.isnan(batched), np.isnan(single))
    scale = np.nanmax(np.abs(single[:, 3:5]))
    np.testing.assert_allclose(batched[:, :3], single[:, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(batched[:, 5], single[:, 5], rtol=0, atol=1e-12)
    np.testing.assert_allclose(batched[valid, 3:5], single[valid, 3:5], rtol=0, atol=1e-12 * scale)
    assert np.array_equal(np.sign(batched[valid, 3:5]), np.sign(single[valid, 3:5]))


# -- other paths, the other branch, the other sign of S0, non-zero momentum ---------------------------------------
def write_config(tmp_path, root, start, end, margin, branch, momentum=(0.0, 0.0, 0.0)) -> str:
    text = f"""
robot:
  urdf: {root / "robots" / "planar_2dof.urdf"}
  end_effector: ee
path:
  start: {list(start)}
  end: {list(end)}
  duration: 10.0
momentum: {list(momentum)}
singularity:
  measure: augmented
  margin: {margin}
initial:
  theta0_deg: 0
  branch: ["{branch}"]
"""
    path = tmp_path / "planar.yaml"
    path.write_text(text)
    return str(path)


def test_vertical_path_other_branch_negative_margin_agrees_with_fine_scan(tmp_path, root):
    """A vertical path (no slope form y = Kx + L exists), elbow branch q2 < 0 (S < 0 at A) and S0 = −5."""
    config = load_config(write_config(tmp_path, root, (0.9, -1.5), (0.9, 1.6), -5.0, "q2 < 0"))
    problem = Problem.from_config(config)
    plan = plan_planar(problem)
    assert plan.inadmissible_deg and plan.admissible_deg
    scan = scan_theta0(config, 360, workers=2, progress=False)
    assert_plan_agrees_with_scan(plan, scan)


def test_nonzero_momentum_agrees_with_scan(tmp_path, root):
    """h_CM ≠ 0: the tangency is taken on the timed configuration curve (eq 8 with h), so the band moves."""
    config = load_config(
        write_config(tmp_path, root, (2.0, 0.0), (-1.0, 1.5), 5.0, "q2 > 0", momentum=(0.0, 0.0, 20.0))
    )
    plan = plan_planar(Problem.from_config(config))
    assert len(plan.inadmissible_deg) == 1
    low, high = plan.inadmissible_deg[0]
    assert abs(low - EXACT_EDGES[0]) > 10  # the momentum really changes the answer
    scan = scan_theta0(config, 90, workers=2, progress=False)
    assert_plan_agrees_with_scan(plan, scan)


def test_band_edges_where_the_start_leaves_the_workspace(example1):
    """A start near the inner workspace: for some θ0 the base-frame workspace does not contain A at all.

    Those θ0 are inadmissible too, and their limits are band edges: plan must agree with a scan.
    """
    import dataclasses

    from ffsr_pin.analysis.scan import scan_theta0
    from ffsr_pin.planners.planar import plan_planar
    from ffsr_pin.problem import Problem

    config = dataclasses.replace(
        example1.config, path=dataclasses.replace(example1.config.path, points=[[0.72, 0.64], example1.config.path.end])
    )
    problem = Problem.from_config(config)
    plan = plan_planar(problem).to_json()
    scan = scan_theta0(config, 90, workers=2, progress=False)
    assert any(s.stop_reason == "out_of_reach" for s in scan.samples)
    assert any(s.admissible for s in scan.samples)

    def planned_admissible(theta):
        return any(_in_interval(theta, lo, hi) for lo, hi in plan["admissible_deg"])

    edges = [x for interval in plan["inadmissible_deg"] for x in interval]
    for sample in scan.samples:
        if min(abs((sample.theta0_deg - e + 180) % 360 - 180) for e in edges) < 1.0:
            continue  # too close to an edge for a 4° scan to say
        assert planned_admissible(sample.theta0_deg) == sample.admissible, sample


def _in_interval(theta, lo, hi):
    return (theta - lo) % 360.0 <= (hi - lo) % 360.0


def test_candidates_on_the_other_branch_are_rejected(plan1):
    """Tangencies whose back-integration lands on the q2 < 0 branch at A are not edges of this branch's band."""
    other = [c for c in plan1.candidates if c.status == "other branch"]
    assert other, "expected tangencies of the other elbow branch among the candidates"
    assert all(c.initial_q is not None and c.initial_q[1] < 0 for c in other)


def test_the_integrations_half_beside_give_the_plan_made_here(example1, plan1):
    """plan_planar(beside=True) integrates half the candidates back to A, and half the interval checks, in a forked
    child: every candidate, edge and check is the one of the plan made in one process."""

    beside = plan_planar(example1, beside=True)
    assert [c.to_json() for c in beside.candidates] == [c.to_json() for c in plan1.candidates]
    assert [vars(c) for c in beside.checks] == [vars(c) for c in plan1.checks]
    assert (beside.inadmissible_deg, beside.admissible_deg) == (plan1.inadmissible_deg, plan1.admissible_deg)

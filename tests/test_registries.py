"""Every registry drives both followers (issue 28, item 1): the measures, the orientation profiles, the path types.

A measure added as the README says (one class with ``value()`` only, one registry line) must work in ``follow``,
``scan`` (the batched engine) and ``plan``, with the same verdicts from the engine and the accurate follower.
Here each registered measure gets a copy scaled by ``SCALE``, registered for the test and removed after: its
margin is scaled too, so every command must give the same verdicts as the original measure, and min |measure|
``SCALE`` times the original's. An orientation profile added in a test must likewise be followed by both
followers, and every path type gives the same verdicts in both.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

from ffsr_pin.analysis.classify import classify, classify_chunk, scan_problem
from ffsr_pin.cli import main
from ffsr_pin.config import load_config
from ffsr_pin.errors import InputValueError
from ffsr_pin.follow.accurate import FAST, PathFollower
from ffsr_pin.follow.engine import BatchFollower, supports
from ffsr_pin.follow.engine.rates import BatchModel
from ffsr_pin.model import attitude as att
from ffsr_pin.model.measures import REGISTRY, Measure
from ffsr_pin.paths import PATH_TYPES, Line, Polyline
from ffsr_pin.paths.orientation import REGISTRY as ORIENTATIONS
from ffsr_pin.paths.orientation import Slerp
from ffsr_pin.problem import Problem

ROOT = Path(__file__).resolve().parents[1]
SCALE = 3.0

SMALL_PLAN = {"plan": {"q1": [0.1], "q2": [2.3], "samples": 64, "evaluations": 20}}
MEASURE_CASES = {
    # measure: (configuration, its margin on that measure's scale, extra keys that keep the test short)
    "augmented": ("example1", 5.0, {}),
    "generalized_jacobian": ("example2", -0.01, SMALL_PLAN),  # det S of Example 2: -0.58 … 0.39, median |·| 0.14
    "in_plane": ("example2", -5.0, SMALL_PLAN),
    "manipulability": ("example2", 0.01, SMALL_PLAN),  # √det(S Sᵀ) = |det S| for Example 2's square S
}

PLANNED = {"augmented", "generalized_jacobian"}
"""The measures whose copies ``plan`` runs as well: one per planner a measure meets (section IV's tangencies
on Example 1; on Example 2 section V's, solved numerically for a measure without a closed form, which finds no
tangent start at this margin, then the robust start's scan and search with the engine)."""


class ScaledCopy(Measure):
    """A measure written as a user adds one, with ``value()`` only: ``SCALE`` times a registered measure."""

    def __init__(self, base: Measure) -> None:
        self.base = base
        self.name = f"scaled_{base.name}"

    def value(self, mm, joint_angles, terms=None) -> float:
        return SCALE * self.base.value(mm, joint_angles, terms)

    def applies_to(self, mm) -> None:
        self.base.applies_to(mm)


def test_every_measure_has_a_case():
    assert set(MEASURE_CASES) == set(REGISTRY)


def write_config(tmp_path: Path, name: str, measure: str, margin: float, extra: dict) -> Path:
    """configs/<name>.yaml with this measure and margin, on one process (a test's registration stays in it)."""
    data = yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text())
    for section in ("robot", "arm"):
        urdf = (data.get(section) or {}).get("urdf", "")
        if urdf.startswith("."):
            data[section]["urdf"] = str((ROOT / "configs" / urdf).resolve())
    data["singularity"] = {**data.get("singularity", {}), "measure": measure, "margin": margin}
    data["scan"] = {**data.get("scan", {}), "workers": 1}
    for key, value in extra.items():
        data[key] = {**data.get(key, {}), **value}
    out = tmp_path / f"{name}_{measure}.yaml"
    out.write_text(yaml.safe_dump(data))
    return out


def run(capsys, *argv) -> dict:
    status = main([*argv, "--json"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    return json.loads(captured.out)


@pytest.fixture(params=sorted(MEASURE_CASES))
def scaled(request, tmp_path, monkeypatch):
    """(base measure name, its configuration, the scaled copy's configuration), the copy registered meanwhile."""
    name = request.param
    copy = ScaledCopy(REGISTRY[name])
    monkeypatch.setitem(REGISTRY, copy.name, copy)
    config, margin, extra = MEASURE_CASES[name]
    return (
        name,
        write_config(tmp_path, config, name, margin, extra),
        write_config(tmp_path, config, copy.name, SCALE * margin, extra),
    )


def assert_scaled(copy: dict, original: dict) -> None:
    """The same verdict, and min |measure| scaled by SCALE (a null where nothing was followed)."""
    for key in ("admissible", "reached", "stop_reason"):
        assert copy[key] == original[key], key
    if original["min_abs_measure"] is None:
        assert copy["min_abs_measure"] is None
    else:
        assert copy["min_abs_measure"] == pytest.approx(SCALE * original["min_abs_measure"], rel=1e-6, abs=1e-12)
        assert copy["stop_fraction"] == pytest.approx(original["stop_fraction"], abs=1e-6)


def test_a_value_only_measure_works_in_follow_scan_and_plan(scaled, capsys):
    name, original, copy = scaled
    assert_scaled(run(capsys, "follow", str(copy)), run(capsys, "follow", str(original)))
    scan = ("scan", "--samples", "4", "--workers", "1", "--no-robustness", "--no-progress")
    a, b = run(capsys, *scan, str(copy)), run(capsys, *scan, str(original))
    assert a["measure"] == f"scaled_{name}" and len(a["results"]) == len(b["results"]) == 4
    for x, y in zip(a["results"], b["results"]):
        assert_scaled(x, y)
    if name not in PLANNED:
        return
    plan_a, plan_b = run(capsys, "plan", str(copy)), run(capsys, "plan", str(original))
    assert plan_a["measure"] == f"scaled_{name}" and plan_a["margin"] == SCALE * plan_b["margin"]
    assert plan_a["recommended"].keys() == plan_b["recommended"].keys()
    for key in ("theta0_deg", "initial_quaternion"):
        if key in plan_b["recommended"]:
            np.testing.assert_allclose(plan_a["recommended"][key], plan_b["recommended"][key], atol=1e-5)
    if "min_abs_measure" in plan_b["recommended"]:
        assert plan_a["recommended"]["min_abs_measure"] == pytest.approx(
            SCALE * plan_b["recommended"]["min_abs_measure"], rel=1e-5
        )


def attitudes(problem: Problem, count: int) -> np.ndarray:
    """A handful of start attitudes: θ0 on a grid (planar), or random unit quaternions."""
    if problem.robot.planar:
        return np.array([att.planar_quaternion(np.radians(d)) for d in np.linspace(0.0, 330.0, count)])
    q = np.random.default_rng(7).normal(size=(count, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def assert_same_verdicts(problem: Problem, quaternions: np.ndarray) -> list:
    """The engine's and the accurate follower's verdicts on these attitudes are the same; the engine's samples.

    As in tests/test_engine.py, a verdict may differ only as a near miss of the margin: followed to B without
    stopping at it, its min |measure| is within 1 % of S0 (at most one such sample here). Their min |measure|
    agree within 1 % of S0: the engine samples each step at 3 points, the scan's follower at 12.

    Their stop reasons are the same: both look for the margin at their samples inside each step, so a dip below
    |S0| within one step stops both at the ``margin`` (follow/interior.py; the follower once reported ``reached``).
    """
    batched = classify_chunk(problem, quaternions)
    S0 = abs(problem.follower.margin)
    near_misses = 0
    for b, q in zip(batched, quaternions):
        a = classify(problem, q)
        if a.admissible != b.admissible:
            through = classify(problem, q, stop_at_margin=False)
            assert abs(through.min_abs_measure - S0) < 0.01 * S0, (q, a, b, through)
            near_misses += 1
        else:
            assert a.stop_reason == b.stop_reason, (q, a, b)
        if a.admissible == b.admissible and a.reached and b.reached:
            assert abs(b.min_abs_measure - a.min_abs_measure) < 0.01 * S0
    assert near_misses <= 1
    return batched


def test_a_value_only_measure_gets_the_same_verdicts_from_both_followers(scaled):
    name, original, copy = scaled
    problem = scan_problem(load_config(copy))
    reference = classify_chunk(scan_problem(load_config(original)), attitudes(problem, 5))
    for a, b in zip(assert_same_verdicts(problem, attitudes(problem, 5)), reference):
        assert (a.admissible, a.stop_reason) == (b.admissible, b.stop_reason)


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_each_measure_batched_form_equals_its_value_row_by_row(name, example1, example2):
    """A measure's vectorised ``batched_value`` (and DS event) equals the default, ``value()`` row by row."""
    problem = example2 if name == "in_plane" else example1
    bm = BatchModel(problem.follower.mm)
    joints = np.random.default_rng(3).uniform(-np.pi, np.pi, (6, problem.robot.dof))
    terms = bm.terms(joints)
    measure = REGISTRY[name]
    np.testing.assert_allclose(
        measure.batched_value(bm.mm, terms), Measure.batched_value(measure, bm.mm, terms), rtol=1e-10, atol=1e-12
    )
    np.testing.assert_allclose(
        measure.batched_singular_event(bm.mm, terms),
        [measure.singular_event(bm.mm.terms(q)) for q in joints],
        rtol=1e-10,
        atol=1e-14,
    )


# -- orientation profiles -------------------------------------------------------------------------------------


class HalfSlerp(Slerp):
    """A profile added as a user adds one: slerp half of the way to the end orientation (``end_rotation``)."""

    mode = "half_slerp"

    @classmethod
    def anchored(cls, task, start_rotation, start_fraction, to):
        half = pin.exp3(0.5 * pin.log3(np.asarray(task.rotations[0]) @ np.asarray(start_rotation).T))
        return cls(start_rotation, start_fraction, half @ start_rotation, 1.0)


@pytest.fixture(scope="module")
def ur5():
    return Problem.from_config(load_config(ROOT / "configs" / "ur5_spacecraft_pose.yaml"))


@pytest.mark.parametrize("mode", sorted(ORIENTATIONS) + ["half_slerp"])
def test_each_orientation_profile_is_followed_alike_by_both_followers(mode, ur5, monkeypatch):
    """Every registered profile (and one added here) in the engine and in the accurate follower."""
    monkeypatch.setitem(ORIENTATIONS, "half_slerp", HalfSlerp)
    robot = ur5.robot
    start, end = ur5.path.position(0.0), ur5.path.position(1.0)
    middle = 0.5 * (start + end) + np.array([0.0, 0.03, 0.0])
    path = Polyline.from_points([start, middle, end], ur5.path.duration) if mode == "waypoints" else ur5.path
    follower = PathFollower(
        robot,
        path,
        "generalized_jacobian",
        margin=1e-4,
        tolerances=FAST,
        orientation=mode,
        end_rotation=pin.rpy.rpyToMatrix(0.05, -0.1, 0.15),
        waypoint_rotations=[pin.rpy.rpyToMatrix(0.02, 0.0, 0.05), pin.rpy.rpyToMatrix(0.05, -0.1, 0.15)],
    )
    assert supports(follower)
    quaternion = np.array([0.0, 0.0, 0.0, 1.0])
    q0 = ur5.start_joint_angles(quaternion)
    reference = follower.follow(q0, quaternion)
    assert reference.extras["orientation_error_max"] < 1e-5
    result = BatchFollower(follower).follow(q0[None], quaternion[None])
    assert result.stop_reason[0] == reference.stop_reason
    assert result.stop_fraction[0] == pytest.approx(reference.stop_fraction, abs=1e-6)
    np.testing.assert_allclose(result.end_joint_angles[0], reference.end.joint_angles, atol=1e-4)


class Swing(HalfSlerp):
    """A profile whose ω_E is not constant between the task's knots (as a user may add one)."""

    mode = "swing"
    piecewise_constant = False

    def angular_rate(self, sigma: float) -> np.ndarray:
        return 2.0 * sigma * super().angular_rate(sigma)


def test_a_profile_that_is_not_piecewise_constant_is_left_to_the_accurate_follower(ur5, monkeypatch):
    """The engine tabulates ω_E once per follow: it refuses a profile that says its ω_E varies between knots
    (``engine_for`` then gives None, and the scans' classify_chunk follows each attitude per sample)."""
    monkeypatch.setitem(ORIENTATIONS, "swing", Swing)
    follower = PathFollower(
        ur5.robot, ur5.path, "generalized_jacobian", orientation="swing", end_rotation=np.eye(3), tolerances=FAST
    )
    assert not supports(follower)
    with pytest.raises(InputValueError, match="does not follow path.orientation 'swing'"):
        BatchFollower(follower)


# -- path types ---------------------------------------------------------------------------------------------------

PATH_CASES = {"line": "example1", "polyline": "example1_polyline", "arc": "example1_arc", "spline": "example2_spline"}


def test_every_path_type_has_a_case():
    assert set(PATH_CASES) == set(PATH_TYPES)
    assert isinstance(Line.from_points([[0.0, 0.0], [1.0, 0.0]], 1.0), PATH_TYPES["line"])


@pytest.mark.parametrize("kind", sorted(PATH_CASES))
def test_each_path_type_gets_the_same_verdicts_from_both_followers(kind):
    problem = scan_problem(load_config(ROOT / "configs" / f"{PATH_CASES[kind]}.yaml"))
    assert problem.config.path.type == kind
    assert_same_verdicts(problem, attitudes(problem, 4))

"""The manoeuvre to the default target searched ahead of the target's verdict (planners.default_target.StartAhead,
cli.reorient.reorient_to_default_target), and the path from the manoeuvre's end followed beside its sampling
(manoeuvre.planner.then_follow): the same results as one after the other."""

from __future__ import annotations

import os

import numpy as np
import pytest
from test_call_beside import ran_in_a_fresh_process, without_seconds

import ffsr_pin
from ffsr_pin.cli import reorient as cli_reorient
from ffsr_pin.planners import default_target

EPS0 = ["0.2", "0.5", "0.3", "-0.7874"]
"""Example 2's start attitude that meets the DS at C (the paper's ε0)."""


def options(**given) -> dict:
    """reorient_problem's flag arguments, the default target's, from a start attitude."""
    base = dict(
        from_theta0_deg=None,
        from_quaternion=None,
        from_q=None,
        to_theta0_deg=None,
        to_quaternion=None,
        tolerance_deg=None,
        max_rate=None,
        max_torque=None,
        duration=None,
        objective=None,
    )
    return {**base, **given}


@pytest.fixture(autouse=True)
def two_cores(monkeypatch):
    """The search ahead and the follow beside on any machine (they run where two processes are available)."""
    import ffsr_pin.processes

    monkeypatch.setattr(ffsr_pin.processes, "available_cores", lambda: 2)


@pytest.fixture(scope="module")
def example2(root):
    return ffsr_pin.load(root / "configs/example2.yaml").problem


@pytest.fixture(scope="module")
def in_turn(example2):
    """Example 2 from ε0 to its default target, the target computed first (no search ahead)."""
    from ffsr_pin.manoeuvre.reorient import reorient_problem

    recommended = default_target.recommended_start(example2)
    quaternion = np.array([float(x) for x in EPS0])
    return recommended, reorient_problem(
        example2, samples=201, recommended=recommended, **options(from_quaternion=quaternion)
    )


def test_the_guess_is_the_recommended_attitude_and_the_result_the_recommended_start(example2, in_turn, request):
    if ran_in_a_fresh_process(request):  # a fork needs a process without other threads
        return
    recommended = in_turn[0]
    with default_target.StartAhead(example2) as ahead:
        assert ahead.guess is not None  # two cores: the attitude ahead, its verdict in a child
        np.testing.assert_array_equal(ahead.guess.quaternion, recommended.quaternion)
        assert ahead.guess.robustness_deg == default_target.SUFFICIENT_RADIUS_DEG
        final = ahead.result()
    np.testing.assert_array_equal(final.quaternion, recommended.quaternion)
    np.testing.assert_array_equal(final.joint_angles, recommended.joint_angles)
    assert (final.robustness_deg, final.min_abs_measure) == (recommended.robustness_deg, recommended.min_abs_measure)


def test_a_planar_target_is_computed_at_once(root):
    problem = ffsr_pin.load(root / "configs/example1.yaml").problem
    with default_target.StartAhead(problem) as ahead:
        assert ahead.guess is None and ahead.ready()
        assert ahead.result().theta0_deg == default_target.recommended_start(problem).theta0_deg


@pytest.mark.parametrize("kept", [True, False])
def test_the_manoeuvre_searched_ahead_is_the_one_searched_after_the_verdict(
    example2, in_turn, monkeypatch, kept, request
):
    if ran_in_a_fresh_process(request):  # a fork needs a process without other threads
        return
    # kept: the verdict sets the guessed target and tolerance (Example 2's); not kept: the manoeuvre is searched
    # again after the verdict (as if it had set another tolerance), and only that search's progress is shown
    from ffsr_pin.manoeuvre import reorient as manoeuvre_reorient

    if not kept:
        monkeypatch.setattr(manoeuvre_reorient, "same_target", lambda *args: False)
    guessed: list[bool] = []

    class Recorded(default_target.StartAhead):
        def __init__(self, *args, **options) -> None:
            super().__init__(*args, **options)
            guessed.append(self.guess is not None)

    monkeypatch.setattr(default_target, "StartAhead", Recorded)
    lines: list[str] = []
    quaternion = np.array([float(x) for x in EPS0])
    result = cli_reorient.reorient_to_default_target(example2, options(from_quaternion=quaternion), 201, lines.append)
    assert without_seconds(result.to_json()) == without_seconds(in_turn[1].to_json())
    assert sum("coefficients per joint, start 1/" in line for line in lines) == 1, lines
    assert guessed == [True]  # the manoeuvre was searched ahead of the verdict


class Ahead:
    """A stand-in for StartAhead: its verdict comes in after ``wait`` questions."""

    def __init__(self, wait: int, final: object) -> None:
        self.wait, self.final = wait, final

    def ready(self) -> bool:
        self.wait -= 1
        return self.wait < 0

    def result(self) -> object:
        return self.final


def test_held_progress_prints_a_kept_search_in_order_and_stops_a_superseded_one():
    shown: list[str] = []
    held = cli_reorient.HeldProgress(shown.append, Ahead(2, "same"), lambda final: final == "same")
    for line in ("a", "b", "c", "d"):
        held(line)
    assert shown == ["a", "b", "c", "d"] and held.kept is True
    shown.clear()
    held = cli_reorient.HeldProgress(shown.append, Ahead(1, "other"), lambda final: final == "same")
    held("a")
    with pytest.raises(cli_reorient._Superseded):
        held("b")
    assert shown == [] and held.settle() is False


def test_the_path_from_the_end_followed_beside_is_the_one_followed_here(root, monkeypatch, request):
    if ran_in_a_fresh_process(request):  # a fork needs a process without other threads
        return
    from ffsr_pin.manoeuvre import planner
    from ffsr_pin.processes import CallBeside

    problem = ffsr_pin.load(root / "configs/example1.yaml").problem
    args = dict(problem=problem, quaternion=problem.attitude(150.0), target=problem.attitude(10.0))
    followed_here: list[int] = []
    then_follow = planner.then_follow

    def counted(*call):
        followed_here.append(os.getpid())
        return then_follow(*call)

    monkeypatch.setattr(planner, "then_follow", counted)
    beside = planner.plan_reorientation(**args, tolerance_deg=1.0, samples=201)
    assert os.getpid() not in followed_here  # followed in the child, and its answer used
    monkeypatch.setattr(planner, "CallBeside", lambda *call, **options: CallBeside(*call, parallel=False))
    here = planner.plan_reorientation(**args, tolerance_deg=1.0, samples=201)
    assert followed_here == [os.getpid()]
    assert without_seconds(beside.to_json()) == without_seconds(here.to_json())
    assert beside.then.admissible == here.then.admissible and beside.then.min_abs_measure == here.then.min_abs_measure

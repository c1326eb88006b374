"""The measure registry: each measure's value against an independent formula, its DS event, the extension point."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.errors import MeasureError
from ffsr_pin.follow.accurate import PathFollower
from ffsr_pin.model.measures import REGISTRY, Measure, get_measure
from ffsr_pin.model.momentum import MEASURES, singularity_measure
from ffsr_pin.planners import spatial


def test_registry_names_every_measure_and_the_old_names_still_work(example2):
    assert set(MEASURES) == {"augmented", "generalized_jacobian", "in_plane", "manipulability"} == set(REGISTRY)
    q = np.array([0.3, 1.1, -0.7])
    for name in MEASURES:
        assert singularity_measure(example2.follower.mm, name, q) == get_measure(name).value(example2.follower.mm, q)
    with pytest.raises(MeasureError, match="unknown singularity measure 'det'.*augmented"):
        get_measure("det")


def test_each_measure_vanishes_with_det_S(example1, example2):
    """The follower stops on det S (eq 8's regulariser); each measure's zeros must be det S's (measures/base.py)."""
    rng = np.random.default_rng(4)
    for problem in (example1, example2):
        mm = problem.follower.mm
        for q in rng.uniform(-np.pi, np.pi, (5, mm.dof)):
            t = mm.terms(q)
            det_S, det_D = np.linalg.det(t.generalized_jacobian), np.linalg.det(t.D)
            # Schur complement: det A = det D det S, D positive definite.
            assert singularity_measure(mm, "augmented", q) == pytest.approx(det_D * det_S, rel=1e-9)
            assert singularity_measure(mm, "manipulability", q) == pytest.approx(abs(det_S), rel=1e-9)
            assert get_measure("augmented").singular_event(t) == pytest.approx(det_S, rel=1e-9)
    # in_plane (Example 2): where it is 0 (solved on the margin surface S = 0), det S is 0 as well.
    f = example2.follower
    scale = np.linalg.det(f.mm.terms(np.array([0.1, 2.3, 0.3])).generalized_jacobian)
    zeros = [
        np.array([q1, q2, q3])
        for q1, q2 in [(0.1, 2.3), (1.0, 0.5), (-2.0, 1.2)]
        for q3 in spatial.margin_q3(f, q1, q2, margin=0.0)
    ]
    assert len(zeros) == 6
    for q in zeros:
        assert abs(np.linalg.det(f.mm.terms(q).generalized_jacobian)) < 1e-12 * abs(scale)


def test_in_plane_refuses_a_planar_robot_with_a_clear_message(example1):
    with pytest.raises(MeasureError, match="spatial 3-dof arms only"):
        get_measure("in_plane").applies_to(example1.follower.mm)


class _ScaledDetS(Measure):
    """A measure written as a user would add one: 1000 det S."""

    name = "scaled_det_s"

    def value(self, mm, joint_angles, terms=None) -> float:
        return 1000.0 * float(np.linalg.det((terms or mm.terms(joint_angles)).generalized_jacobian))


def test_a_new_measure_is_one_class_and_one_registry_line(example1, monkeypatch):
    monkeypatch.setitem(REGISTRY, "scaled_det_s", _ScaledDetS())
    f = example1.follower
    new = PathFollower(f.robot, f.path, "scaled_det_s", margin=1.0)
    reference = PathFollower(f.robot, f.path, "generalized_jacobian", margin=1e-3)
    quat = example1.attitude(150.0)
    q0 = example1.start_joint_angles(quat)
    a, b = new.follow(q0, quat), reference.follow(q0, quat)
    assert a.stop_reason == b.stop_reason == "singularity"  # Example 1 at θ0 = 150° meets a DS (Fig. 5)
    assert a.stop_fraction == pytest.approx(b.stop_fraction, abs=1e-9)
    np.testing.assert_allclose(a.measures, 1000.0 * b.measures, rtol=1e-9, atol=1e-12)


def test_the_stacked_closed_form_finds_the_roots_of_the_per_sample_one(example2):
    """in_plane's batched_margin_q3 (S at q3 = 0, π/2, π from the engine's stacked terms) against margin_q3 at
    each (q1, q2) of a grid, at the paper's margin S0 = −5, at 0 and at −60 (where some have no root); and the base class's default (one
    margin_q3 per point) for a measure without a stacked form."""
    from ffsr_pin.follow.engine.rates import BatchModel

    mm = example2.follower.mm
    measure = get_measure("in_plane")
    q1, q2 = (g.ravel() for g in np.meshgrid(np.linspace(-3.0, 3.0, 7), np.linspace(-3.0, 3.0, 9)))
    counts = []
    for margin in (-5.0, 0.0, -60.0):
        stacked = measure.batched_margin_q3(mm, q1, q2, margin, BatchModel(mm).terms)
        single = [measure.margin_q3(mm, a, b, margin) for a, b in zip(q1, q2)]
        counts += [len(r) for r in single]
        assert [len(r) for r in stacked] == [len(r) for r in single]
        for a, b in zip(stacked, single):
            np.testing.assert_allclose(a, b, atol=1e-9)
    assert counts.count(0) > 5 and counts.count(2) > 20  # both cases: no root, two roots
    default = Measure.batched_margin_q3(measure, mm, q1[:3], q2[:3], -5.0, None)
    assert default == [measure.margin_q3(mm, a, b, -5.0) for a, b in zip(q1[:3], q2[:3])]

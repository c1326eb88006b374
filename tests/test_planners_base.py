"""Every plan is a :class:`~ffsr_pin.planners.base.Plan`, and its typed ``recommended`` start is the one its JSON gives."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.model import attitude as att
from ffsr_pin.planners import Plan, plan
from ffsr_pin.planners.edges import EdgePlan
from ffsr_pin.planners.planar import PlanarPlan
from ffsr_pin.planners.spatial import SpatialPlan


@pytest.fixture(scope="module")
def plan1(example1):
    return plan(example1)


def test_a_planar_plan_recommends_the_theta0_of_its_json(plan1):
    assert isinstance(plan1, PlanarPlan) and isinstance(plan1, Plan)
    shown = plan1.to_json()["recommended"]
    recommended = plan1.recommended
    assert recommended.theta0_deg == shown["theta0_deg"]
    np.testing.assert_array_equal(recommended.quaternion, att.planar_quaternion(np.radians(shown["theta0_deg"])))
    assert recommended.robustness_deg == shown["robustness_deg"]
    assert recommended.joint_angles is None and recommended.min_abs_measure is None  # left to the branch at A
    # the widest admissible interval's middle: inside it, and its radius within its half-width
    (lo, hi), width = plan1.admissible_deg[0], shown["half_width_deg"]
    assert (recommended.theta0_deg - lo) % 360.0 == pytest.approx(width) and (hi - lo) % 360.0 == pytest.approx(
        2 * width
    )
    assert 0.0 < recommended.robustness_deg <= width


def test_the_table_ends_with_the_recommendation_and_the_edge_finder_makes_none(plan1):
    assert plan1.table().splitlines()[-1].startswith(f"recommended theta0 {plan1.recommended.theta0_deg:.2f} deg")
    inner = plan1.to_json()["edge_finder"]
    assert "recommended" not in inner  # the cross-check's plan is not asked for one: its JSON has no such key


def test_a_plan_without_an_admissible_start_recommends_none(example1):
    """An EdgePlan (or any planar plan) with no admissible interval says so, and its JSON keeps the key as null."""
    from ffsr_pin.planners.recommend import planar_recommendation

    empty = EdgePlan("augmented", 5.0, 4, [], [[0.0, 360.0]], [], recommends=True)
    empty.recommendation = planar_recommendation(example1, empty.admissible_deg)
    assert empty.recommended is None and empty.to_json()["recommended"] is None


def test_a_spatial_plan_recommends_the_start_of_its_json():
    """SpatialPlan.recommended is the detailed recommendation's attitude, joint angles and min |S|."""
    from ffsr_pin.analysis.robustness import RobustnessRadius
    from ffsr_pin.planners.robust_start import Recommendation

    detailed = Recommendation(
        initial_q=np.array([0.1, 2.3, -2.9]),
        initial_quaternion=np.array([0.0697, -0.4808, -0.3066, -0.8186]),
        min_abs_measure=0.42,
        admissible=True,
        evaluations=10,
        scan_best=0.4,
        robustness=RobustnessRadius(3.5, 12, 4, None, None),
    )
    spatial = SpatialPlan("in_plane", 0.1, [], [], detailed)
    shown = spatial.to_json()["recommended"]
    recommended = spatial.recommended
    np.testing.assert_array_equal(recommended.quaternion, shown["initial_quaternion"])
    np.testing.assert_array_equal(recommended.joint_angles, shown["initial_q"])
    assert recommended.min_abs_measure == shown["min_abs_measure"]
    assert recommended.robustness_deg == shown["robustness_deg"] == 3.5
    assert recommended.theta0_deg is None
    assert SpatialPlan("in_plane", 0.1, [], [], None).recommended is None

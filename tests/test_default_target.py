"""The default target's radius (ffsr_pin.planners.default_target.sufficient_radius) against the robustness radius's
own bisection (ffsr_pin.analysis.robustness.robustness_radius), on attitudes admissible within a known angle of the
centre, and the tolerance it sets against the one the full radius sets."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.analysis.robustness import robustness_radius
from ffsr_pin.manoeuvre.reorient import DEFAULT_TOLERANCE_CAP_DEG, default_tolerance_deg
from ffsr_pin.model import attitude as att
from ffsr_pin.planners.default_target import SUFFICIENT_RADIUS_DEG, sufficient_radius

CENTRE = att.normalised(np.array([0.2, -0.4, 0.1, 0.85]))


def within(degrees: float):
    """Attitudes admissible within ``degrees`` of CENTRE (geodesic angle), as a batch classifier."""

    def admissible(quaternions: np.ndarray) -> np.ndarray:
        return np.array([np.degrees(att.same_attitude_distance(q, CENTRE)) < degrees for q in quaternions])

    return admissible


def test_the_sufficient_radius_sets_the_tolerance_cap():
    assert default_tolerance_deg(SUFFICIENT_RADIUS_DEG) == DEFAULT_TOLERANCE_CAP_DEG
    assert default_tolerance_deg(np.nextafter(SUFFICIENT_RADIUS_DEG, 0.0)) < DEFAULT_TOLERANCE_CAP_DEG


@pytest.mark.parametrize("planar", [False, True])
@pytest.mark.parametrize("true_deg", [4.0, 9.0, 11.0, 60.0])
def test_the_sufficient_radius_sets_the_tolerance_the_full_radius_sets(planar, true_deg):
    centre = att.planar_quaternion(0.7) if planar else CENTRE
    admissible = within(true_deg) if not planar else _planar_within(true_deg, centre)
    full = robustness_radius(admissible, centre, planar)
    found = sufficient_radius(admissible, centre, planar)
    assert (found is not None) == (full.degrees >= SUFFICIENT_RADIUS_DEG)
    if found is not None:
        assert found.degrees == SUFFICIENT_RADIUS_DEG <= full.degrees  # a lower bound of the full radius
        assert default_tolerance_deg(found.degrees) == default_tolerance_deg(full.degrees)
        assert found.shells == 3 and found.directions == (2 if planar else full.directions)


def _planar_within(degrees: float, centre: np.ndarray):
    theta = att.planar_angle(centre)

    def admissible(quaternions: np.ndarray) -> np.ndarray:
        off = [abs((np.degrees(att.planar_angle(q) - theta) + 180.0) % 360.0 - 180.0) for q in quaternions]
        return np.array(off) < degrees

    return admissible


@pytest.mark.parametrize("fraction", [1.0 / 3.0, 2.0 / 3.0, 1.0])
def test_an_inadmissible_band_on_a_checked_shell_leaves_the_radius_to_the_plan(fraction):
    # admissible everywhere but a thin band on one of the shells (the full bisection, whose shells lie elsewhere,
    # may miss it: both are sampled): no sufficient radius, and the caller computes the plan's own
    band = fraction * SUFFICIENT_RADIUS_DEG

    def admissible(quaternions: np.ndarray) -> np.ndarray:
        return np.array([abs(np.degrees(att.same_attitude_distance(q, CENTRE)) - band) > 0.1 for q in quaternions])

    assert sufficient_radius(admissible, CENTRE, False) is None
    assert sufficient_radius(within(180.0), CENTRE, False) is not None


def test_example1s_default_target_is_the_plans_and_falls_back_to_its_radius(root, plan_json, monkeypatch):
    import ffsr_pin
    from ffsr_pin.planners import default_target

    problem = ffsr_pin.load(root / "configs/example1.yaml").problem
    recommended = plan_json("example1")["recommended"]  # ffsr plan's (δ = 84.5°)
    quick = default_target.recommended_start(problem)
    assert quick.theta0_deg == pytest.approx(recommended["theta0_deg"])
    assert quick.robustness_deg == SUFFICIENT_RADIUS_DEG < recommended["robustness_deg"]
    # a sufficient radius beyond δ fails its shells: the plan's own radius is computed
    monkeypatch.setattr(default_target, "SUFFICIENT_RADIUS_DEG", 150.0)
    full = default_target.recommended_start(problem)
    assert full.theta0_deg == quick.theta0_deg
    assert full.robustness_deg == pytest.approx(recommended["robustness_deg"])

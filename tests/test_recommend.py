"""The planar recommendation's robustness radius, classified in one batch from the plan's intervals (recommend.py).

The radius must be the k-section's own whatever the prediction: the same δ, shells and failing attitude as the
search run on the classifier directly, and one call of the classifier when the prediction is right.
"""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.analysis.prefetch import PrefetchedVerdicts, inside
from ffsr_pin.analysis.robustness import robustness_radius
from ffsr_pin.model.attitude import planar_angle, planar_quaternion

CENTRE_DEG = 355.7


def band(lo: float, hi: float):
    """A classifier admitting θ0 in [lo, hi] (counter-clockwise, deg) that counts its calls and attitudes."""
    counts = {"calls": 0, "attitudes": 0}

    def classify(quaternions: np.ndarray) -> list[bool]:
        counts["calls"] += 1
        counts["attitudes"] += len(quaternions)
        return [inside(float(np.degrees(planar_angle(q))), [[lo, hi]]) for q in quaternions]

    return classify, counts


def test_inside_wraps_through_zero():
    assert inside(10.0, [[270.0, 80.0]]) and inside(275.0, [[270.0, 80.0]]) and not inside(100.0, [[270.0, 80.0]])
    assert inside(80.0, [[270.0, 80.0]]) and inside(123.0, [[0.0, 360.0]])


@pytest.mark.parametrize(
    "predicted",
    [
        [[270.96, 80.45]],  # what the plan says: the truth
        [[300.0, 30.0]],  # too narrow
        [[0.0, 360.0]],  # every θ0
        [[100.0, 200.0]],  # elsewhere: even the centre is predicted inadmissible
    ],
)
def test_the_radius_is_the_search_s_own_whatever_the_prediction(predicted):
    centre = planar_quaternion(np.radians(CENTRE_DEG))
    plain, plain_counts = band(270.96, 80.45)
    expected = robustness_radius(plain, centre, planar=True)
    classify, counts = band(270.96, 80.45)
    prefetched = PrefetchedVerdicts(classify)
    prefetched.prefetch(lambda verdicts: robustness_radius(verdicts, centre, planar=True), predicted)
    got = robustness_radius(prefetched, centre, planar=True)
    assert (got.degrees, got.shells, got.outside_deg) == (expected.degrees, expected.shells, expected.outside_deg)
    assert np.array_equal(got.outside, expected.outside)
    assert plain_counts["calls"] > 5  # the k-section's rounds, one call each
    if predicted == [[270.96, 80.45]]:
        assert counts["calls"] == 1 and prefetched.calls == 1
        assert counts["attitudes"] == plain_counts["attitudes"]  # the same attitudes, in one batch
    else:
        assert counts["calls"] >= 2  # a wrong prediction costs calls, never the result


def test_the_example_1_recommendation_takes_one_engine_call(example1, monkeypatch):
    """Example 1's interval, as the plan finds it: the 13 rounds of the search are one batch of the engine, and the
    radius is the one the search gets from the engine round by round."""
    from ffsr_pin.analysis.classify import classify_chunk, scan_problem
    from ffsr_pin.planners import recommend

    made = []
    original = recommend.PrefetchedVerdicts.__init__

    def spy(self, classify):
        original(self, classify)
        made.append(self)

    monkeypatch.setattr(recommend.PrefetchedVerdicts, "__init__", spy)
    result = recommend.planar_recommendation(example1, [[270.960574981, 80.445639947]])
    assert made and made[0].calls == 1
    fast = scan_problem(example1)
    centre = planar_quaternion(np.radians(result.theta0_deg))
    plain = robustness_radius(lambda q: [s.admissible for s in classify_chunk(fast, q)], centre, planar=True)
    got = result.robustness
    assert (got.degrees, got.shells, got.outside_deg) == (plain.degrees, plain.shells, plain.outside_deg)
    assert got.shells > 10  # many rounds of the k-section, in one call

"""A dip of the measure below the margin inside one integrator step stops the accurate follower (follow/interior.py).

scipy's events see sign changes at step ends only. Example 1 from theta0 = 82.5 deg dips under S0 = 5 between two
steps: the follower must stop there at ``margin``, with the measure at the stop equal to S0, as the engine does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ffsr_pin.analysis.classify import classify, scan_problem
from ffsr_pin.config import load_config
from ffsr_pin.follow.interior import first_interior_fall, stop_at_interior_fall

ROOT = Path(__file__).resolve().parents[1]


def test_a_fall_inside_one_step_is_located_on_the_dense_output():
    def dense(t):  # a state whose first component dips from 1 to -0.25 and back between t = 0 and t = 1
        return np.array([1.0 - 5.0 * t * (1.0 - t) * 1.0, t])

    def event(_t, y):
        return y[0]

    lam = np.linspace(0.0, 1.0, 5)  # samples at 0, .25, .5 (value -0.25), .75, 1
    ys = np.stack([dense(t) for t in lam], axis=1)
    root, y = first_interior_fall(event, dense, lam, ys)
    assert root == pytest.approx((1 - np.sqrt(1 - 4 / 5)) / 2, abs=1e-12)  # the smaller root of 5t² - 5t + 1
    assert y[0] == pytest.approx(0.0, abs=1e-12)
    event.between_steps = True
    cut, status = stop_at_interior_fall([lambda t, y: 1.0, event], dense, lam, ys, None)
    assert status == 1 and cut.shape[1] == 3 and cut[1, -1] == pytest.approx(root)  # samples 0, .25 then the root
    untouched, status = stop_at_interior_fall([event], lambda t: np.array([1.0, t]), lam, ys * 0 + 1, 0)
    assert status == 0 and untouched.shape == ys.shape  # an event without the mark, or with no fall, changes nothing


def test_example1_stops_at_the_margin_where_it_dips_inside_a_step():
    problem = scan_problem(load_config(ROOT / "configs" / "example1.yaml"))  # the scan's follower (its tolerances)
    t = np.radians(82.5)
    result = classify(problem, np.array([0.0, 0.0, np.sin(t / 2), np.cos(t / 2)]))
    assert (result.admissible, result.stop_reason) == (False, "margin")
    assert result.min_abs_measure == pytest.approx(abs(problem.follower.margin), rel=1e-9)
    assert 0.0 < result.stop_fraction < 1.0

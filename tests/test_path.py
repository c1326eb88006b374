"""Straight paths and the quintic time law (eqs 16, 29–32)."""

from __future__ import annotations

import numpy as np
import pytest

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths import Line, quintic_acceleration, quintic_fraction, quintic_rate, quintic_time


def test_quintic_is_rest_to_rest():
    T = 200.0
    assert quintic_fraction(0.0, T) == 0.0 and quintic_fraction(T, T) == pytest.approx(1.0)
    assert quintic_rate(0.0, T) == 0.0 and quintic_rate(T, T) == pytest.approx(0.0)
    assert quintic_acceleration(0.0, T) == 0.0 and quintic_acceleration(T, T) == pytest.approx(0.0)
    assert quintic_fraction(T / 2, T) == pytest.approx(0.5)


def test_quintic_derivatives_by_finite_differences():
    T, h = 10.0, 1e-5
    for t in (1.0, 3.3, 7.9):
        assert quintic_rate(t, T) == pytest.approx(
            (quintic_fraction(t + h, T) - quintic_fraction(t - h, T)) / (2 * h), rel=1e-7
        )
        assert quintic_acceleration(t, T) == pytest.approx(
            (quintic_rate(t + h, T) - quintic_rate(t - h, T)) / (2 * h), rel=1e-6
        )


def test_quintic_time_inverts_the_law():
    sigma = np.linspace(0, 1, 11)
    assert quintic_fraction(quintic_time(sigma, 7.0), 7.0) == pytest.approx(sigma, abs=1e-12)


def test_example_paths_in_slope_form():
    """Example 1: K = −0.5, L = 1 (eq 16a). Example 2: eq (29) through A and B."""
    planar = Line([2.0, 0.0], [-1.0, 1.5])
    assert planar.slope_form() == pytest.approx({"K1": -0.5, "L1": 1.0})
    spatial = Line([1, 0, 0], [-0.5, 0.8, 0.3317], 200)
    form = spatial.slope_form()
    for point in (spatial.start, spatial.end, spatial.point(0.37)):
        assert point[1] == pytest.approx(form["K1"] * point[0] + form["L1"])
        assert point[2] == pytest.approx(form["K2"] * point[0] + form["L2"])
    # Eq (32): ṙ_E = [ṡ, K1 ṡ, K2 ṡ].
    v = spatial.velocity(50.0)
    assert v[1] == pytest.approx(form["K1"] * v[0]) and v[2] == pytest.approx(form["K2"] * v[0])


def test_projection_and_distance():
    path = Line([1, 0, 0], [-0.5, 0.8, 0.3317])
    point = (
        path.point(0.3)
        + np.array([0, 0, 0.01])
        - 0.01 * path.displacement @ np.array([0, 0, 1]) * path.displacement / path.length**2
    )
    assert path.distance_to_line(path.point(0.654)) == pytest.approx(0.0, abs=1e-12)
    assert path.fraction_of(path.point(0.654)) == pytest.approx(0.654)
    assert path.distance_to_line(point) == pytest.approx(np.linalg.norm(point - path.point(path.fraction_of(point))))


def test_bad_paths_are_refused():
    with pytest.raises(InputValueError, match="zero length"):
        Line([1, 0], [1, 0])
    with pytest.raises(InputValueError, match="NaN"):
        Line([1, np.nan], [1, 0])
    with pytest.raises(InputValueError, match="duration"):
        Line([1, 0], [0, 1], duration=-1)
    with pytest.raises(InputValueError, match="2 or 3"):
        Line([1, 0], [0, 1, 2])

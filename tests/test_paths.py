"""Path types (line, polyline, arc, spline) against finite differences, quadrature, brute force and the time law.

Each check compares one formulation with another: p′ and p″ with central differences of p, the length with
the sum of a dense chord polygon, the closest point with a dense brute-force search, and the piecewise quintic
law with its own derivatives.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths import PATH_TYPES, Arc, Line, Path, Polyline
from ffsr_pin.paths.spline import Spline

PATHS = {
    "line": Line([2.0, 0.0], [-1.0, 1.5], 10.0),
    "line3": Line([1.0, 0.0, 0.0], [-0.5, 0.8, 0.3317], 200.0),
    "polyline": Polyline([[1.9, 0.3], [0.4, 0.6], [-0.6, 1.6]], 10.0),
    "polyline3": Polyline([[1.0, 0.0, 0.0], [0.5, 0.5, 0.1], [0.0, 0.6, 0.3], [-0.5, 0.8, 0.3317]], 200.0),
    "arc": Arc([[2.0, 0.0], [0.5, 0.5], [-1.0, 1.5]], 10.0),
    "arc3": Arc([[1.0, 0.0, 0.0], [0.2, 0.35, 0.1], [-0.5, 0.8, 0.3317]], 200.0),
    "arc_clockwise": Arc([[1.0, 1.0], [1.5, 0.2], [1.0, -1.0]], 5.0),
    "spline": Spline([[2.0, 0.0], [1.0, 1.2], [0.0, 1.0], [-1.0, 1.5]], 10.0),
    "spline3": Spline([[1.0, 0.0, 0.0], [0.6, 0.5, 0.2], [0.0, 0.9, 0.4], [-0.5, 0.8, 0.3317]], 200.0),
}
SIGMA = np.array([0.013, 0.21, 0.37, 0.5, 0.66, 0.81, 0.987])


def _interior(path: Path, sigma: np.ndarray, h: float) -> np.ndarray:
    """The fractions that are at least 2h away from every rest or waypoint fraction (p′ may jump there)."""
    knots = np.union1d(path.rest_fractions, path.waypoint_fractions)
    return np.array([s for s in sigma if np.min(np.abs(knots - s)) > 2 * h])


def test_every_type_is_registered():
    assert set(PATH_TYPES) == {"line", "polyline", "arc", "spline"}
    for kind, cls in PATH_TYPES.items():
        assert cls.kind == kind


@pytest.mark.parametrize("name", PATHS)
def test_derivatives_against_finite_differences(name):
    path, h = PATHS[name], 1e-6
    sigma = _interior(path, SIGMA, h)
    assert sigma.size >= 5
    d1 = (path.position(sigma + h) - path.position(sigma - h)) / (2 * h)
    d2 = (path.tangent(sigma + h) - path.tangent(sigma - h)) / (2 * h)
    scale = max(1.0, float(np.max(np.abs(path.tangent(sigma)))))
    assert np.max(np.abs(d1 - path.tangent(sigma))) < 1e-7 * scale
    assert np.max(np.abs(d2 - path.second_derivative(sigma))) < 1e-6 * max(scale, float(np.max(np.abs(d2))))
    # Vectorised and scalar evaluation agree.
    assert path.position(float(sigma[1])) == pytest.approx(path.position(sigma)[1], abs=1e-15)
    assert path.position(float(sigma[1])).shape == (path.dimension,)


@pytest.mark.parametrize("name", PATHS)
def test_ends_and_waypoints_are_on_the_path(name):
    path = PATHS[name]
    points = np.asarray(path.describe().get("points", [path.describe().get("start"), path.describe().get("end")]))
    assert path.start == pytest.approx(points[0], abs=1e-12) and path.end == pytest.approx(points[-1], abs=1e-12)
    assert path.position(path.waypoint_fractions) == pytest.approx(points, abs=1e-12)


@pytest.mark.parametrize("name", PATHS)
def test_length_against_a_dense_chord_polygon(name):
    path = PATHS[name]
    sigma = np.union1d(np.linspace(0.0, 1.0, 200_001), path.rest_fractions)
    chords = float(np.sum(np.linalg.norm(np.diff(path.position(sigma), axis=0), axis=1)))
    assert path.length == pytest.approx(chords, rel=1e-8)


def test_arc_geometry():
    arc = PATHS["arc"]
    description = arc.describe()
    center, radius = np.array(description["center"]), description["radius"]
    for sigma in SIGMA:  # every point on the circle through the three points
        assert np.linalg.norm(arc.position(sigma) - center) == pytest.approx(radius, rel=1e-12)
    assert 0.0 < arc.waypoint_fractions[1] < 1.0  # from start through via to end
    assert arc.length == pytest.approx(radius * np.radians(description["sweep_deg"]), rel=1e-12)
    # The spatial arc lies in the plane of its three points.
    arc3 = PATHS["arc3"]
    a, v, b = np.asarray(arc3.describe()["points"])
    normal = np.cross(v - a, b - a)
    assert np.max(np.abs((arc3.position(SIGMA) - a) @ normal)) < 1e-12


def test_polyline_sigma_is_the_arc_length_fraction():
    poly = PATHS["polyline"]
    points = np.asarray(poly.describe()["points"])
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert poly.rest_fractions == pytest.approx(np.concatenate([[0.0], np.cumsum(lengths) / lengths.sum()]))
    speed = np.linalg.norm(poly.tangent(_interior(poly, SIGMA, 1e-6)), axis=1)
    assert speed == pytest.approx(np.full(speed.size, poly.length), rel=1e-12)


@pytest.mark.parametrize("name", PATHS)
def test_closest_point_against_brute_force(name):
    path = PATHS[name]
    rng = np.random.default_rng(3)
    dense_sigma = np.linspace(0.0, 1.0, 400_001)
    dense = path.position(dense_sigma)
    for _ in range(6):
        point = path.position(rng.uniform()) + 0.2 * rng.normal(size=path.dimension)
        sigma, distance = path.closest(point)
        k = int(np.argmin(np.linalg.norm(dense - point, axis=1)))  # the dense search, then a finer one there
        fine = np.linspace(dense_sigma[max(k - 1, 0)], dense_sigma[min(k + 1, dense_sigma.size - 1)], 20_001)
        brute = float(np.min(np.linalg.norm(path.position(fine) - point, axis=1)))
        assert distance == pytest.approx(brute, abs=1e-9)
        assert distance <= brute + 1e-12  # never worse than the brute force
        assert np.linalg.norm(path.position(sigma) - point) == pytest.approx(distance, abs=1e-12)
    # Points on the path are at distance 0, at their own fraction.
    for sigma in SIGMA:
        found, distance = path.closest(path.position(sigma))
        assert distance < 1e-12
        assert found == pytest.approx(sigma, abs=1e-9)


@pytest.mark.parametrize("name", PATHS)
def test_time_law_rests_at_every_rest_fraction_and_spans_the_duration(name):
    path = PATHS[name]
    law = path.time_law
    knots = path.rest_fractions
    times = law.time(knots)
    assert abs(times[0]) < 1e-12 * path.duration and times[-1] == pytest.approx(path.duration, rel=1e-12)
    assert np.all(np.diff(times) > 0)
    # Piecewise quintic: the spans' durations sum to the whole, each proportional to its share of σ.
    assert float(np.sum(np.diff(times))) == pytest.approx(path.duration, rel=1e-12)
    assert np.diff(times) == pytest.approx(np.diff(knots) * path.duration, rel=1e-9)
    assert np.max(np.abs(law.rate(times))) < 1e-12  # σ̇ = 0 at every rest fraction
    assert np.max(np.abs(law.acceleration(times))) < 1e-12
    eps = 1e-7 * path.duration
    for t in times[1:-1]:  # continuous through each interior knot, on both sides at rest
        assert float(law.fraction(t - eps)) == pytest.approx(float(law.fraction(t + eps)), abs=1e-12)
        assert abs(float(law.rate(t - eps))) < 1e-9 and abs(float(law.rate(t + eps))) < 1e-9
    # σ̇ and σ̈ are the derivatives of σ(t) inside every span.
    t = np.linspace(0.01, 0.99, 37) * path.duration
    h = 1e-6 * path.duration
    assert law.rate(t) == pytest.approx((law.fraction(t + h) - law.fraction(t - h)) / (2 * h), abs=1e-6 / path.duration)
    assert law.fraction(law.time(SIGMA)) == pytest.approx(SIGMA, abs=1e-12)


@pytest.mark.parametrize("name", PATHS)
def test_velocity_and_acceleration_are_the_time_derivatives_of_the_position(name):
    path = PATHS[name]
    t = np.linspace(0.02, 0.98, 29) * path.duration
    h = 1e-5 * path.duration
    position = lambda s: path.position(path.time_law.fraction(s))
    assert path.velocity(t) == pytest.approx(
        (position(t + h) - position(t - h)) / (2 * h), abs=1e-7 * path.length / path.duration
    )
    accel_fd = (path.velocity(t + h) - path.velocity(t - h)) / (2 * h)
    assert path.acceleration(t) == pytest.approx(accel_fd, abs=1e-6 * path.length / path.duration**2)


@pytest.mark.parametrize("name", PATHS)
def test_paths_pickle_and_describe_themselves(name):
    path = PATHS[name]
    copy = pickle.loads(pickle.dumps(path))
    assert copy.position(SIGMA) == pytest.approx(path.position(SIGMA), abs=0.0)
    description = path.to_json()
    assert description["type"] == path.kind and description["length"] == pytest.approx(path.length)


@pytest.mark.parametrize(
    "cls, points, message",
    [
        (Polyline, [[1.0, 0.0]], "at least 2 points"),
        (Arc, [[1.0, 0.0], [0.0, 1.0]], "at least 3 points"),
        (Arc, [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]], "exactly 3 points"),
        (Arc, [[1.0, 0.0], [0.5, 0.5], [0.0, 1.0]], "collinear"),
        (Arc, [[1.0, 0.0, 0.0], [0.5, 0.5, 0.5], [0.0, 1.0, 1.0]], "collinear"),
        (Polyline, [[1.0, 0.0], [0.5, 0.5], [0.5, 0.5], [0.0, 1.0]], "points 1 and 2 are both"),
        (Spline, [[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]], "points 0 and 1 are both"),
        (Spline, [[1.0, 0.0], [0.5, float("nan")]], "NaN"),
    ],
)
def test_bad_points_are_refused(cls, points, message):
    with pytest.raises(InputValueError, match=message):
        cls(points, 10.0)

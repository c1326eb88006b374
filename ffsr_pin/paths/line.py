"""A straight line from A to B (the paper's paths, eqs 16 and 29): p(σ) = A + σ (B − A)."""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.base import Path, check_duration, check_points


class Line(Path):
    """The segment from ``start`` (A) to ``end`` (B) [m], followed in ``duration`` [s] (eq 31)."""

    kind = "line"

    def __init__(self, start: np.ndarray, end: np.ndarray, duration: float = 10.0) -> None:
        points = check_points([start, end], "path start and end", 2)
        self._start, self._end = points[0], points[1]
        self._displacement = self._end - self._start
        self.dimension = points.shape[1]
        self.duration = check_duration(duration)

    @classmethod
    def from_points(cls, points: object, duration: float = 10.0, where: str = "path.points") -> Line:
        points = check_points(points, where, 2)
        if points.shape[0] != 2:
            raise InputValueError(
                f"{where}: a line has 2 points (start and end), got {points.shape[0]}; use type polyline for more"
            )
        return cls(points[0], points[1], duration)

    def __reduce__(self):  # picklable without the cached properties
        return (Line, (self._start, self._end, self.duration))

    @property
    def displacement(self) -> np.ndarray:
        """B − A [m]: the end-effector velocity per unit rate of σ (constant on a line)."""
        return self._displacement.copy()

    def position(self, sigma):
        return self._start + np.multiply.outer(np.asarray(sigma, dtype=float), self.displacement)

    def tangent(self, sigma):
        if np.ndim(sigma) == 0:  # the follower's case, once per right-hand side: keep it cheap
            return self._displacement.copy()
        out = np.empty(np.shape(sigma) + (self.dimension,))  # filled by broadcasting: np.tile's numbers, fewer calls
        out[...] = self._displacement
        return out

    def second_derivative(self, sigma):
        return np.zeros(np.shape(sigma) + (self.dimension,))

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.displacement))

    def point(self, sigma):
        """p(σ) [m] (the name the straight-line planners use)."""
        return self.position(sigma)

    def closest(self, point: np.ndarray) -> tuple[float, float]:
        """Closed form: the orthogonal projection onto the segment."""
        point = np.asarray(point, dtype=float)[: self.dimension]
        d = self.displacement
        sigma = float(np.clip(np.dot(point - self._start, d) / np.dot(d, d), 0.0, 1.0))
        return sigma, float(np.linalg.norm(point - self.position(sigma)))

    def fraction_of(self, point: np.ndarray) -> float:
        """The fraction of the orthogonal projection of ``point`` onto the (infinite) line."""
        d = self.displacement
        return float(np.dot(np.asarray(point)[: d.size] - self._start, d) / np.dot(d, d))

    def distance_to_line(self, point: np.ndarray) -> float:
        """Distance [m] of ``point`` from the infinite line AB."""
        point = np.asarray(point)[: self.dimension]
        return float(np.linalg.norm(point - self.position(self.fraction_of(point))))

    def slope_form(self) -> dict[str, float]:
        """Eq (16a) / (29): y = K1 x + L1 (and z = K2 x + L2 in space). Needs x_A ≠ x_B."""
        dx = self.displacement[0]
        if abs(dx) < 1e-12:
            raise InputValueError("the slope form y = K x + L of eqs (16)/(29) needs a path that is not parallel to y")
        K1 = self.displacement[1] / dx
        form = {"K1": float(K1), "L1": float(self._start[1] - K1 * self._start[0])}
        if self.dimension == 3:
            K2 = self.displacement[2] / dx
            form.update(K2=float(K2), L2=float(self._start[2] - K2 * self._start[0]))
        return form

    def describe(self) -> dict:
        return {"start": self._start.tolist(), "end": self._end.tolist()}


def is_straight(path: Path) -> bool:
    """Sections IV and V integrate along, and solve on, a straight line (eqs 16, 23–29)."""
    return isinstance(path, Line)


def require_line(path: Path, method: str) -> Line:
    """``path`` if it is a :class:`Line`; else the error that ``method`` (e.g. section IV's tangency) assumes one."""
    if isinstance(path, Line):
        return path
    from ffsr_pin.errors import StraightLineRequired

    raise StraightLineRequired(
        f"{method} assumes a straight path (a line from start to end); this path is {'an' if path.kind[0] in 'aeiou' else 'a'} {path.kind}"
    )

"""A circular arc through three points [start, via, end], planar or spatial, from start through via to end.

The circle is the circumcircle of the triangle (A, V, B): with u = V − A, w = B − A and n = u × w,

    c = A + (|u|² w − |w|² u) × n / (2 |n|²),     R = |A − c|.

With e1 = (A − c)/R and e2 = n̂ × e1, the triangle A → V → B turns positively about n̂, so the arc from A
through V to B sweeps the angle Θ = angle of B in (0, 2π) and

    p(σ) = c + R (cos Θσ e1 + sin Θσ e2),   p′ = RΘ (−sin Θσ e1 + cos Θσ e2),   p″ = −Θ² (p − c).

Collinear points define no circle and are refused.
"""

from __future__ import annotations

import numpy as np

from ffsr_pin.errors import InputValueError
from ffsr_pin.paths.base import Path, check_duration, check_points

COLLINEAR = 1e-9
"""|u × w| / (|u| |w|) below this: the three points are collinear (sine of the angle at A)."""


class Arc(Path):
    """The arc of the circle through ``points`` = `[start, via, end]` [m], from start through via to end."""

    kind = "arc"

    def __init__(self, points: object, duration: float = 10.0, where: str = "path.points") -> None:
        points = check_points(points, where, 3)
        if points.shape[0] != 3:
            raise InputValueError(f"{where}: an arc has exactly 3 points [start, via, end], got {points.shape[0]}")
        if np.linalg.norm(points[2] - points[0]) < 1e-9:
            raise InputValueError(
                f"{where}: the arc's start and end coincide; a full circle is two arcs (a polyline of arcs is not supported)"
            )
        self._points = points
        self.dimension = points.shape[1]
        self.duration = check_duration(duration)
        A, V, B = (np.concatenate([p, np.zeros(3 - p.size)]) for p in points)
        u, w = V - A, B - A
        n = np.cross(u, w)
        if np.linalg.norm(n) < COLLINEAR * np.linalg.norm(u) * np.linalg.norm(w):
            raise InputValueError(
                f"{where}: the points {points.tolist()} are collinear and define no circle; move the via point off the line or use type line"
            )
        self._center = A + np.cross(u @ u * w - w @ w * u, n) / (2.0 * n @ n)
        self._radius = float(np.linalg.norm(A - self._center))
        self._e1 = (A - self._center) / self._radius
        self._e2 = np.cross(n / np.linalg.norm(n), self._e1)
        self._sweep = self._angle(B) % (2.0 * np.pi)
        self._via_fraction = float((self._angle(V) % (2.0 * np.pi)) / self._sweep)

    def __reduce__(self):  # picklable without the cached properties
        return (Arc, (self._points, self.duration))

    def _angle(self, point3: np.ndarray) -> float:
        r = point3 - self._center
        return float(np.arctan2(r @ self._e2, r @ self._e1))

    def _circle(self, sigma, derivative: int) -> np.ndarray:
        phi = np.multiply.outer(self._sweep * np.asarray(sigma, dtype=float), np.ones(1))
        c, s = np.cos(phi), np.sin(phi)
        scale = self._radius * self._sweep**derivative
        if derivative == 0:
            out = self._center + self._radius * (c * self._e1 + s * self._e2)
        elif derivative == 1:
            out = scale * (-s * self._e1 + c * self._e2)
        else:
            out = -scale * (c * self._e1 + s * self._e2)
        return out[..., : self.dimension]

    def position(self, sigma):
        return self._circle(sigma, 0)

    def tangent(self, sigma):
        return self._circle(sigma, 1)

    def second_derivative(self, sigma):
        return self._circle(sigma, 2)

    @property
    def length(self) -> float:
        return self._radius * self._sweep

    @property
    def waypoint_fractions(self) -> np.ndarray:
        return np.array([0.0, self._via_fraction, 1.0])

    def closest(self, point: np.ndarray) -> tuple[float, float]:
        """Closed form: the angle of the point's projection on the circle's plane, if on the arc; else an end."""
        point = np.asarray(point, dtype=float)[: self.dimension]
        point3 = np.concatenate([point, np.zeros(3 - point.size)])
        candidates = [0.0, 1.0]
        phi = self._angle(point3) % (2.0 * np.pi)
        if phi <= self._sweep:
            candidates.append(phi / self._sweep)
        distances = [float(np.linalg.norm(self.position(s) - point)) for s in candidates]
        k = int(np.argmin(distances))
        return float(candidates[k]), distances[k]

    def describe(self) -> dict:
        return {
            "points": self._points.tolist(),
            "center": self._center[: self.dimension].tolist(),
            "radius": self._radius,
            "sweep_deg": float(np.degrees(self._sweep)),
        }
